"""Native backend: MuJoCo's multithreaded C rollouts (``mujoco.rollout``), the fast CPU path.

The record is read from MuJoCo sensors computed in C at every step (``rollout.sensors``), except the
object's origin, the actuator forces and the clock, which come from the per-step state that the C
rollout also records (``sensors.StateColumns``, the same bits): with MuJoCo's sleeping on, each
sensor costs a sleep check in each of the three sensor stages of every step, and these are most of
the record's sensors. Where the robot asks for it
(``RobotSpec.listed_contacts``), the C threads step the scene with every contact pair listed and
MuJoCo's broadphase off (``scenes.compose.list_contact_pairs``): the same contacts, in the same order.
"""
from __future__ import annotations

import copy
import itertools
import os
from concurrent.futures import ThreadPoolExecutor

import mujoco
import numpy as np
from mujoco import rollout as mj_rollout

from . import sensors
from .record import Record


class NativeEvaluator:
    """Runs open-loop episodes of a scene with ``mujoco.rollout`` on ``threads`` C threads.

    Results are bit-identical whatever the thread count and batch size: every episode starts from
    the same initial state with a zero warm start, on an ``MjData`` reset just before it, and runs
    alone on one thread. (The reset matters with MuJoCo's sleeping on: which trees sleep is not part
    of the state that ``mujoco.rollout`` sets, so an episode run after another on the same ``MjData``
    would start with the sleep of the one before. Each episode is therefore one ``mujoco.rollout``
    call, from a pool of ``threads`` Python threads that release the GIL while it runs.)
    """

    def __init__(self, scene, threads: int | None = None, chunk: int = 256):
        self.scene = scene
        #: the record's sensor model: the layout of the ``sensordata`` that :meth:`rollout` returns
        self.model = sensors.sensor_model(scene)
        #: the model the C threads step: the lean sensor model where the actuator forces can be taken
        #: from the state (``sensors.forces_from_state``), with every contact pair listed where the
        #: robot asks for it (``RobotSpec.listed_contacts``); else the record's model itself
        self._lean = sensors.forces_from_state(self.model)
        self._columns = sensors.StateColumns(self.model) if self._lean else None
        listed = scene.robot.listed_contacts
        self.sim_model = (sensors.sensor_model(scene, lean=self._lean, listed=listed) if self._lean or listed
                          else self.model)
        if self._lean and self.sim_model.nsensordata + self._columns.ncols != self.model.nsensordata:
            raise ValueError("the lean sensor model and the state's columns do not add up to the record's sensors")
        self.threads = max(1, threads or (os.cpu_count() or 1))
        self.chunk = chunk
        self._datas = [mujoco.MjData(self.sim_model) for _ in range(self.threads)]
        self._pool = None
        self._bufs = {}
        d = mujoco.MjData(self.model)
        mujoco.mj_resetDataKeyframe(self.model, d, scene.start_key)
        self._spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
        self.initial_state = np.zeros(mujoco.mj_stateSize(self.model, self._spec))
        mujoco.mj_getState(self.model, d, self.initial_state, self._spec)

    def _buffer(self, name: str, shape: tuple) -> np.ndarray:
        """A float64 array of ``shape`` kept between calls (a view of the first ``shape[0]`` rows of the
        largest one asked for so far), so that a run's working memory is its chunk's, not its batch's."""
        b = self._bufs.get(name)
        if b is None or b.shape[0] < shape[0] or b.shape[1:] != tuple(shape[1:]):
            b = self._bufs[name] = np.zeros(shape)
        return b[:shape[0]]

    def rollout(self, ctrl: np.ndarray, each=None) -> np.ndarray:
        """ctrl [B, N, nu] -> sensordata [B, N, nsensordata] of the record's model (:attr:`model`), as if
        its sensors had all run in C (the C threads write the sensors they run straight into the array
        when :attr:`sim_model` has all the record's sensors). ``each(j, sd)``: called with episode j's
        finished ``sensordata [1, N, nsensordata]`` in the worker thread that ran it."""
        B, N, _ = np.shape(ctrl)
        sens = np.empty((B, N, self.model.nsensordata))
        self._run(ctrl, each, sens)
        return sens

    def _run(self, ctrl, each, sens=None, init=None, setup=None):
        """Runs ``ctrl [B, N, nu]`` in pieces of :attr:`chunk` episodes; ``each(j, sd)`` gets episode j's
        ``sensordata [1, N, nsensordata]`` of the record's model in the worker thread that ran it: a row
        of ``sens [B, N, nsensordata]`` when given, else a row of the worker's own that its next episode
        overwrites, so that :meth:`run` never holds the whole batch's sensor data (0.5 MB an episode on
        Kuka + mug). The C threads' outputs and these rows are kept between calls (:meth:`_buffer`).
        ``init [B, nstate]`` and ``setup``: see :meth:`run`."""
        ctrl = np.ascontiguousarray(ctrl, dtype=np.float64)
        B, N, _ = ctrl.shape
        lean, k = self._lean, self.sim_model.nsensordata
        c0 = min(self.chunk, B)
        direct = sens is not None and not lean  # the C threads write the record's sensors themselves
        part = None if direct else self._buffer("sensordata", (c0, N, k))
        state = self._buffer("state", (c0, N, self.initial_state.size)) if lean else None
        rows = self._buffer("rows", (self.threads, N, self.model.nsensordata)) if lean and sens is None else None
        for i in range(0, B, self.chunk):
            c = ctrl[i:i + self.chunk]
            nb = c.shape[0]

            def finish(j, w, c=c, i=i):  # in worker w's thread, once it has run its episodes of this piece
                if lean:  # the C threads' sensors, then the columns taken from the state
                    row = sens[i + j:i + j + 1] if sens is not None else rows[w:w + 1]
                    row[..., :k] = part[j]
                    start = self.initial_state if init is None else init[i + j]
                    self._columns(c[j:j + 1], state[j:j + 1], start, out=row[..., k:])
                else:  # the C threads wrote all the record's sensors
                    row = sens[i + j:i + j + 1] if direct else part[j:j + 1]
                if each is not None:
                    each(i + j, row)
            out = dict(sensordata=sens[i:i + nb] if direct else part[:nb])
            if lean:
                out["state"] = state[:nb]
            piece_init = None if init is None else init[i:i + nb]
            piece_setup = None if setup is None else (lambda j, m, d, i=i: setup(i + j, m, d))
            self._episodes(c, out, finish if lean or each is not None else None, piece_init, piece_setup)

    def _episodes(self, ctrl, out, then=None, init=None, setup=None):
        """:func:`run_episodes` of :attr:`sim_model` from :attr:`initial_state` (or ``init``), on this
        evaluator's ``MjData`` and thread pool; with ``setup``, on the worker threads' own copies of
        :attr:`sim_model`."""
        if self._pool is None and min(self.threads, ctrl.shape[0]) > 1:
            self._pool = ThreadPoolExecutor(self.threads, thread_name_prefix="nsmbs-native")
        models = None
        if setup is not None:
            if getattr(self, "_worker_models", None) is None:
                self._worker_models = [copy.deepcopy(self.sim_model) for _ in self._datas]
            models = self._worker_models
        run_episodes(self.sim_model, self._datas, self.initial_state[None] if init is None else init, ctrl, out,
                     self._pool, then, models=models, setup=setup)

    def run(self, ctrl: np.ndarray, out: Record | None = None, init: np.ndarray | None = None, setup=None) -> Record:
        """ctrl [B, N, nu] -> :class:`Record` of numpy arrays [B, N, ...]: each episode parsed, one at a time,
        in the worker thread that ran it (on several threads, in parallel); the same bits as :meth:`parse`
        of the whole batch, since every field is computed per episode. ``out``: a Record of arrays with
        at least B rows to write the episodes into (cast to their dtypes; :meth:`new_record`), e.g. kept
        between calls; by default new arrays.

        ``init [B, nstate]``: each episode's own initial state (``mjSTATE_FULLPHYSICS`` of
        :attr:`model`; default :attr:`initial_state` for all). ``setup(j, model, data)``: called in the
        worker thread before episode j with that worker's copy of :attr:`sim_model` (and its
        ``MjData``), to write episode j's model fields (a robustness trial's frictions, masses, force
        caps); it must write every field it changes, since the copy keeps the previous episode's values.
        The actuator-force columns taken from the state use this evaluator's model, so under a changed
        force cap they, and the energy, are the unchanged model's."""
        B, N, _ = np.shape(ctrl)
        if out is None:
            out = self.new_record(B, N)
        if init is not None and np.shape(init) != (B, self.initial_state.size):
            raise ValueError(f"init must have shape [{B}, {self.initial_state.size}], got {list(np.shape(init))}")

        def each(j, sd):
            for o, x in zip(out, self.parse(sd)):
                o[j] = x[0]
        self._run(ctrl, each, init=None if init is None else np.ascontiguousarray(init, np.float64), setup=setup)
        return out

    def new_record(self, rows: int, N: int, floats=np.float64) -> Record:
        """A zeroed :class:`Record` of ``rows`` episodes of N steps in :meth:`parse`'s dtypes, its float
        fields in ``floats``."""
        like = self.parse(np.zeros((1, N, self.model.nsensordata)))
        dtype = lambda x: floats if x.dtype == np.float64 else x.dtype
        return Record(*(np.zeros((rows,) + x.shape[1:], dtype(x)) for x in like))

    def parse(self, sd: np.ndarray) -> Record:
        return sensors.parse(self.scene, self.model, sd)


def run_episodes(model, datas, init, ctrl, out, pool=None, then=None, models=None, setup=None):
    """Runs the episodes ``ctrl [nb, N, nu]`` of ``model`` from ``init [nb or 1, nstate]`` with a zero
    warm start into the arrays ``out`` (``mujoco.rollout`` outputs [nb, N, ...]), one episode per
    call on a freshly reset ``MjData`` (which trees sleep is not part of the state that
    ``mujoco.rollout`` sets), each of ``datas`` on a thread of ``pool`` (or all on this thread when
    there is no pool or one episode); ``then(j, w)`` runs on the same thread for each episode j it ran,
    once it has run them all, w the index in ``datas`` of the ``MjData`` that ran it (numpy releases the
    GIL in its loops). Not right after each episode: numpy's passes over an episode's arrays push the
    ``MjData`` out of the core's caches, and the next episode paid for it: the whole evaluation was 2 to
    4 % faster this way (Kuka + mug and Pepper + cube on one thread, Kuka + cube on two).

    ``models``: one model a worker (copies of ``model``) that ``setup(j, models[w], datas[w])`` changes
    before episode j runs on it."""
    (nb, N, _), one = ctrl.shape, init.shape[0] == 1
    warm = np.zeros((1, model.nv))
    todo = itertools.count()

    def work(w):
        d, mine = datas[w], []
        m = model if models is None else models[w]
        while (j := next(todo)) < nb:
            if setup is not None:
                setup(j, m, d)
            mujoco.mj_resetData(m, d)
            mj_rollout.rollout([m], [d], init if one else init[j:j + 1], ctrl[j:j + 1], nstep=N, skip_checks=True,
                               initial_warmstart=warm, **{k: v[j:j + 1] for k, v in out.items()})
            mine.append(j)
        if then is not None:
            for j in mine:
                then(j, w)
    n = min(len(datas), nb)
    if pool is None or n == 1:
        work(0)
        return
    for f in [pool.submit(work, w) for w in range(n)]:
        f.result()
