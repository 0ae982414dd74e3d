"""The ``warp`` backend's whole-episode rollout: every step of a batch of episodes in one XLA FFI call.

:func:`nsmbs_jax.rollout.warp_backend.make_batch_rollout` normally steps MJX (``mjx.step``, one FFI
call into MuJoCo Warp per step) inside a ``jax.lax.scan``. On a GPU at a few hundred worlds a step is
latency-bound (about 100 small kernels), and the scan adds its own per-step work: the loop's
condition, the FFI call's dispatch, the slices of the stacked controls and outputs. Here one FFI call
(``warp.jax_callable``, graph mode ``NONE``) runs the whole episode, as raw MuJoCo Warp does in
``rollout.warp_raw``:

- it copies the call's controls ``[B, N, nu]`` into buffers it keeps, resets its MuJoCo Warp data to
  the scene's start state (``Scene.initial_qpos``) and sets step 0's controls;
- it runs the steps in chunks of :func:`~nsmbs_jax.rollout.warp_backend.graph_steps` steps
  (``WarpOptions.graph_steps``), each chunk one captured CUDA graph, replayed: for each step
  ``mujoco_warp.step`` and then one kernel that writes the step's sensor row and overflow flag into
  kept outputs ``[B, N, ...]`` and sets the next step's controls (the step index is read on the
  device, and the chunk's last kernel moves it on), so a step adds one kernel to MuJoCo Warp's;
- it copies those outputs into the call's output buffers.

Buffers it keeps, not XLA's, are what the graphs read and write, so they are captured once per
rollout (on the first call) whatever addresses XLA gives later calls. On Warp's CPU device there is no
graph: the same kernels are launched one by one. The model, sensors, contact and constraint
budgets, overflow bits and determinism (``WarpOptions.deterministic``) are the step rollout's, so the
two give the same records (``tests/test_warp_backend.py``). It is the default; ``WarpOptions(rollout="step")`` picks the scan.
``WarpOptions(streams=k)`` cuts a call's worlds into ``k`` parts, each with all of the above and, on a GPU,
a CUDA stream of its own (:class:`_Streams`).

No ``from __future__ import annotations``: Warp reads the kernels' and the FFI function's annotations as types.
"""
import threading

import jax.numpy as jnp
import mujoco.mjx.third_party.mujoco_warp as mjw
import numpy as np
import warp as wp

from . import sensors
from .record import Record
from .warp_options import constraint_budget, graph_steps, not_an_overflow, opt_overrides, warp_model


@wp.func
def _set_next_ctrl(u: wp.array3d(dtype=float), s: int, w: int, j: int, ctrl: wp.array2d(dtype=float)):
    """ctrl[w, j] = u[w, s + 1, j]: step s + 1's control, if the episode has that step."""
    if s + 1 < u.shape[1]:
        ctrl[w, j] = u[w, s + 1, j]


@wp.kernel
def next_ctrl(u: wp.array3d(dtype=float), t: wp.array(dtype=int), k: int, ctrl: wp.array2d(dtype=float)):
    """ctrl[w] = u[w, s + 1] after step s = t + k (the step counter ``t`` read on the device, so a graph
    can replay it; nothing after the episode's last step). ``k = -1`` with ``t = 0`` sets step 0's."""
    w, j = wp.tid()
    _set_next_ctrl(u, t[0] + k, w, j, ctrl)


@wp.kernel
def advance(t: wp.array(dtype=int), n: int):
    """The step counter moves on by the ``n`` steps a chunk ran."""
    t[0] = t[0] + n


@wp.kernel
def _keep_step(sd: wp.array2d(dtype=float), overflow: wp.array(dtype=int), real: int, t: wp.array(dtype=int), k: int,
               u: wp.array3d(dtype=float), rows: wp.array3d(dtype=float), bad: wp.array2d(dtype=int),
               ctrl: wp.array2d(dtype=float)):
    """After step s = t + k: rows[w, s] = its sensor row, bad[w, s] = 1 where the world overflowed a budget
    (``real`` holds the overflow bits that count), and the next step's controls, as :func:`next_ctrl`
    (one launch for the three, over ``max(nsensordata, nu)`` lanes a world)."""
    w, j = wp.tid()
    s = t[0] + k
    if j < sd.shape[1]:
        rows[w, s, j] = sd[w, j]
    if j == 0:
        bad[w, s] = wp.where((overflow[w] & real) != 0, 1, 0)
    if j < u.shape[2]:
        _set_next_ctrl(u, s, w, j, ctrl)


def start_episode(mw, d, q0, u, t):
    """Every world of ``d`` back to the start state (``q0`` its joint positions), the step counter ``t`` to
    0, and step 0's controls from ``u``."""
    mjw.reset_data(mw, d)
    wp.copy(d.qpos, q0)
    t.zero_()
    wp.launch(next_ctrl, dim=(u.shape[0], u.shape[2]), inputs=[u, t, -1], outputs=[d.ctrl])


class StepChunks:
    """Runs an episode's ``nstep`` steps as chunks of up to ``per`` steps (``warp_backend.graph_steps``).

    ``body(k)`` launches the kernels of step ``t + k``, with ``t`` the step counter on the device; a
    chunk of ``n`` steps is ``body(0) .. body(n - 1)`` and then :func:`advance` by ``n``. On a GPU each
    chunk size (``per`` and the remainder) is one CUDA graph, captured by :meth:`prepare` and replayed:
    ``ceil(nstep / per)`` graph launches an episode. On the CPU the kernels are launched one by one,
    the same kernels in the same order, so both give the same values."""

    def __init__(self, body, t, nstep: int, per: int):
        self.body, self.t, self.N, self.per = body, t, nstep, max(1, min(per, nstep))
        self.graphs = None
        self.ready = False

    def sizes(self) -> list[int]:
        full, rest = divmod(self.N, self.per)
        return [self.per] * full + ([rest] if rest else [])

    def chunk(self, n: int):
        for k in range(n):
            self.body(k)
        wp.launch(advance, dim=1, inputs=[self.t, n])

    def prepare(self, reset):
        """Once: ``reset()``, one chunk of one step (it loads the kernels, which a capture cannot), and on
        a GPU each chunk size's graph captured. The caller resets again before it runs (capturing runs nothing)."""
        if self.ready:
            return
        reset()
        self.chunk(1)
        if wp.get_device().is_cuda:
            graphs = {}
            for n in sorted(set(self.sizes())):
                with wp.ScopedCapture() as cap:
                    self.chunk(n)
                graphs[n] = cap.graph
            self.graphs = graphs
        self.ready = True

    def launch(self, n: int, stream=None):
        """One chunk of ``n`` steps: its graph replayed on ``stream`` (the current stream if None), or on
        the CPU its kernels launched."""
        if self.graphs is not None:
            wp.capture_launch(self.graphs[n], stream=stream)
        else:
            self.chunk(n)


class _Episodes:
    """MuJoCo Warp model, data and kept buffers for ``nworld`` episodes of ``nstep`` steps, made on the
    device of the first call (an FFI call runs on the device XLA picked). ``model`` is the scene's device
    sensor model (made here if not given)."""

    def __init__(self, scene, nworld: int, nstep: int, contacts: int, model=None, q0=None, fields=None):
        self.scene, self.B, self.N, self.contacts = scene, nworld, nstep, contacts
        self.m = model if model is not None else warp_model(sensors.sensor_model(scene))  # as the step rollout runs it
        self.world_q0, self.world_fields = q0, fields or {}
        self.ready = False

    def make(self):
        """The MuJoCo Warp model, data and kept buffers, on the current device (once)."""
        if self.ready:
            return
        m, B, N = self.m, self.B, self.N
        self.mw = mw = mjw.put_model(m)
        for k, v in opt_overrides().items():
            setattr(mw.opt, k, v)
        self.d = mjw.make_data(m, nworld=B, naconmax=self.contacts * B, njmax=constraint_budget(m, self.contacts))
        q0 = self.world_q0 if self.world_q0 is not None else np.tile(self.scene.initial_qpos(), (B, 1))
        self.q0 = wp.array(np.asarray(q0, np.float32))
        for name, values in self.world_fields.items():  # MuJoCo Warp reads field[world % len(field)]
            old = getattr(mw, name)
            setattr(mw, name, wp.array(np.asarray(values, np.float32), dtype=old.dtype))
        self.u = wp.zeros((B, N, m.nu), dtype=float)
        self.rows = wp.zeros((B, N, m.nsensordata), dtype=float)
        self.bad = wp.zeros((B, N), dtype=int)
        self.t = wp.zeros(1, dtype=int)
        self.real = int(~not_an_overflow())
        self.chunks = StepChunks(self._step, self.t, N, graph_steps())
        self.ready = True

    def _step(self, k: int):
        B, m, d = self.B, self.m, self.d
        mjw.step(self.mw, d)
        wp.launch(_keep_step, dim=(B, max(m.nsensordata, m.nu)),
                  inputs=[d.sensordata, d.overflow, self.real, self.t, k, self.u], outputs=[self.rows, self.bad, d.ctrl])

    def _reset(self):
        start_episode(self.mw, self.d, self.q0, self.u, self.t)

    def start(self, ctrl, lo: int = 0):
        """Ready to run the episodes of controls ``ctrl[lo : lo + B]`` (``ctrl`` a Warp array ``[>= lo + B, N,
        nu]``): the data made and, once, the kernels loaded and the graphs captured
        (:meth:`StepChunks.prepare`), the controls kept, and every world at the start state with step
        0's controls set."""
        self.make()
        per = self.N * self.m.nu
        wp.copy(self.u, ctrl, src_offset=lo * per, count=self.B * per)
        self.chunks.prepare(self._reset)
        self._reset()

    def finish(self, rows, bad, lo: int = 0):
        """The episodes' sensor rows and overflow flags into worlds ``lo : lo + B`` of ``rows`` and ``bad``."""
        per = self.N * self.m.nsensordata
        wp.copy(rows, self.rows, dest_offset=lo * per, count=self.B * per)
        wp.copy(bad, self.bad, dest_offset=lo * self.N, count=self.B * self.N)


def split_worlds(nworld: int, k: int) -> list[tuple[int, int]]:
    """``(first world, worlds)`` of each of the ``min(k, nworld)`` nearly equal parts that ``nworld``
    worlds are cut into."""
    return [(int(a[0]), len(a)) for a in np.array_split(np.arange(nworld), max(1, min(k, nworld)))]


def cuda_streams(n: int) -> list:
    """``n`` new CUDA streams on the current device, or ``[None] * n`` (the current stream) on the CPU or
    for one part."""
    if n > 1 and wp.get_device().is_cuda:
        return [wp.Stream(wp.get_device()) for _ in range(n)]
    return [None] * n


def interleaved(parts, streams):
    """Runs parts of a batch side by side: ``parts`` are ``(start, chunks, finish)``, ``start()`` and
    ``finish()`` callables and ``chunks`` a :class:`StepChunks`, and ``streams`` a stream each (or None:
    the current stream). Each part's ``start`` runs on its stream once that stream has waited for the
    current one (where the inputs are ready); then the parts' chunks are launched in turn, chunk by
    chunk, so that every stream has work queued from the first chunk on (a stream's queue of pending
    launches is finite: one part's whole episode queued first could hold the host until that part had
    nearly run); then each ``finish``, and the current stream waits for every part's."""
    call = wp.get_stream() if any(s is not None for s in streams) else None
    for (start, _, _), stream in zip(parts, streams):
        with wp.ScopedStream(stream):  # waits for the current stream on entry
            start()
    plans = [chunks.sizes() for _, chunks, _ in parts]
    for i in range(max(len(p) for p in plans)):
        for (_, chunks, _), stream, plan in zip(parts, streams, plans):
            if i < len(plan):
                chunks.launch(plan[i], stream)
    for (_, _, finish), stream in zip(parts, streams):
        with wp.ScopedStream(stream, sync_enter=False):
            finish()
    if call is not None:
        for stream in streams:
            call.wait_stream(stream)


class _Streams:
    """A call's ``nworld`` worlds cut into ``k`` parts of nearly equal size (``warp_backend.world_streams``),
    each an :class:`_Episodes` of its own (model, data, kept buffers, graphs). On a GPU each part runs on
    a CUDA stream of its own (:func:`interleaved`): a step at a few hundred worlds is a chain of about
    100 small kernels, each too short to fill the card, so the parts' chains can run side by side. The
    parts share nothing that a step writes, so their records are each world's records as one part would
    give them (on Warp's CPU device, where the parts' chunks of steps run in turn, bit for bit:
    ``tests/test_warp_backend.py``). ``k = 1`` runs the one part on the call's stream. ``q0`` and
    ``fields``: per-world start positions and model fields (:func:`make_world_rollout`), cut with the worlds."""

    def __init__(self, scene, nworld: int, nstep: int, contacts: int, k: int, q0=None, fields=None):
        m = warp_model(sensors.sensor_model(scene))
        split = split_worlds(nworld, k)
        self.los = [lo for lo, _ in split]
        cut = lambda x, lo, n: None if x is None else x[lo:lo + n]  # a part's worlds of per-world values
        self.parts = [_Episodes(scene, n, nstep, contacts, model=m, q0=cut(q0, lo, n),
                                fields={f: cut(v, lo, n) for f, v in (fields or {}).items()}) for lo, n in split]
        self.m = m
        self.streams = None
        self.lock = threading.Lock()

    @property
    def ready(self) -> bool:
        """Whether every part's data has been made (on the first call)."""
        return all(p.ready for p in self.parts)

    def __call__(self, ctrl, rows, bad):
        with self.lock:
            if self.streams is None:  # the first call: on its device
                self.streams = cuda_streams(len(self.parts))
                for part in self.parts:
                    part.make()
            interleaved([(lambda p=p, lo=lo: p.start(ctrl, lo), p.chunks, lambda p=p, lo=lo: p.finish(rows, bad, lo))
                         for p, lo in zip(self.parts, self.los)], self.streams)


#: model fields a world of :func:`make_world_rollout` may have its own value of, with their per-world shapes
WORLD_FIELDS = {"geom_friction": ("ngeom", 3), "pair_friction": ("npair", 5), "actuator_forcerange": ("nu", 2)}


def make_world_rollout(scene, nworld: int, nstep: int, contacts: int, q0, fields: dict):
    """:func:`make_episode_rollout` of worlds that differ: world ``w`` starts from joint positions
    ``q0[w]`` (``[nworld, nq]``) and runs on its own ``fields[name][w]`` for each named model field
    (one of :data:`WORLD_FIELDS`, ``[nworld, ...]``), MuJoCo Warp's per-world model fields. The other
    fields, and everything derived from the model at its compile, are the scene's."""
    from ..errors import InputError
    m = warp_model(sensors.sensor_model(scene))
    q0 = np.asarray(q0)
    if q0.shape != (nworld, m.nq):
        raise InputError(f"q0 must have shape [{nworld}, {m.nq}], got {list(q0.shape)}")
    for name, v in fields.items():
        if name not in WORLD_FIELDS:
            raise InputError(f"{name} is not a per-world field here (known: {', '.join(WORLD_FIELDS)})")
        size, width = WORLD_FIELDS[name]
        if np.shape(v) != (nworld, getattr(m, size), width):
            raise InputError(f"{name} must have shape [{nworld}, {getattr(m, size)}, {width}], got {list(np.shape(v))}")
    return _rollout_of(scene, _Streams(scene, nworld, nstep, contacts, 1, q0=q0, fields=fields), nworld, nstep)


def make_episode_rollout(scene, nworld: int, nstep: int, contacts: int, streams: int = 1):
    """Returns ``rollout(ctrl [nworld, nstep, nu]) -> Record [nworld, nstep, ...]`` (jittable): the
    whole episode in one FFI call (see the module's docstring), its worlds in ``streams`` parts
    (:class:`_Streams`)."""
    return _rollout_of(scene, _Streams(scene, nworld, nstep, contacts, streams), nworld, nstep)


def _rollout_of(scene, runner, nworld: int, nstep: int):
    """The jittable rollout of ``runner`` (a callable ``(ctrl, rows, bad)`` on Warp arrays with a model ``m``)."""
    m = runner.m

    def episodes(ctrl: wp.array3d(dtype=float), rows: wp.array3d(dtype=float), bad: wp.array2d(dtype=int)):
        runner(ctrl, rows, bad)

    call = wp.jax_callable(episodes, num_outputs=2, graph_mode=wp.JaxCallableGraphMode.NONE, vmap_method=None)

    def rollout(ctrl) -> Record:
        if ctrl.shape[:2] != (nworld, nstep):
            raise ValueError(f"this rollout runs {nworld} worlds of {nstep} steps, got controls of shape {ctrl.shape}")
        sd, bad = call(ctrl.astype(jnp.float32),
                       output_dims={"rows": (nworld, nstep, m.nsensordata), "bad": (nworld, nstep)})
        rec = sensors.parse(scene, m, sd, jnp)
        ok = jnp.cumprod(1 - bad, axis=1).astype(bool)
        return rec._replace(finite=rec.finite & ok)

    rollout.runner = runner
    return rollout
