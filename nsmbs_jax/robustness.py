"""Robustness of a repertoire's grasps: every entry re-run under perturbed starts and physics.

A simulated grasp may hold only because the object stood exactly where the search met it. The
paper's real Baxter kept 8 % (pin, gamepad) to 30 % (mug) of sampled grasps (§VI); replaying each
grasp under perturbations and keeping the ones that succeed in most trials is a cheap filter before
a real robot tries them. :func:`robustness` runs ``trials`` perturbed copies of every entry (or of a
sample) as one batch on the native backend, the same perturbations for every entry (trial t is the
same draw for all), and writes ``robustness.npz`` and ``robustness.json`` beside the repertoire.

The default :class:`Perturbation` is the authors' (``applynoveltygrasping.py``, ``--quality``): the
object moved uniformly within a 2 cm disc, turned uniformly within 10 degrees, and its sliding,
torsional and rolling friction each multiplied by one of ``1/f, 1, f`` (f = 2, 10 and 10).
:data:`PRESETS` also offers ``wide``, a domain-randomisation set that adds the object's mass,
the actuators' force caps and an offset on every joint target, with larger moves and turns.
"""
from __future__ import annotations

import dataclasses
import json
import math
import os
import time

import jax
import numpy as np

from .errors import InputError

#: the entries' results, one row per scored repertoire entry (see :func:`robustness`)
NPZ = "robustness.npz"
#: the settings and the summary of the last :func:`robustness` of a run
JSON = "robustness.json"


@dataclasses.dataclass(frozen=True)
class Perturbation:
    """Ranges of one robustness trial's perturbation (each drawn independently per trial).

    position: the object's start moved uniformly within a disc of this radius (m).
    yaw: the object turned about the vertical uniformly within +- this (degrees).
    friction: every contact's sliding friction multiplied by one of ``1/f, 1, f`` (uniformly): with
      Bullet's product rule, which the scenes follow for the object, that is the object's own friction
      scaled, against the fingers, the table and the floor alike; 1 leaves it.
    torsional_friction, rolling_friction: the same for the torsional and rolling coefficients. MuJoCo
      uses them only on contacts of condim 4 and 6; the scenes' object contacts have condim 3, so these
      two change nothing there (they are kept for the reference's set and for scenes that use them).
    mass: the object's mass and inertia multiplied by a uniform factor in ``[1 - m, 1 + m]``.
    actuator: every actuator's force cap multiplied by its own uniform factor in ``[1 - a, 1 + a]``.
    target_noise: a Gaussian offset of this standard deviation (rad) on each arm joint's target for
      the whole episode, clipped to the joint's range: a calibration error of the joint encoders.
    """

    position: float = 0.02
    yaw: float = 10.0
    friction: float = 2.0
    torsional_friction: float = 10.0
    rolling_friction: float = 10.0
    mass: float = 0.0
    actuator: float = 0.0
    target_noise: float = 0.0

    def __post_init__(self):
        for f in dataclasses.fields(self):
            v = getattr(self, f.name)
            if not isinstance(v, (int, float)) or isinstance(v, bool) or not math.isfinite(v):
                raise InputError(f"perturbation {f.name} must be a finite number, got {v!r}")
            if v < 0:
                raise InputError(f"perturbation {f.name} must be >= 0, got {v}")
        for name in ("friction", "torsional_friction", "rolling_friction"):
            if getattr(self, name) < 1:
                raise InputError(f"perturbation {name} is a factor f (one of 1/f, 1, f) and must be >= 1, got {getattr(self, name)}")
        for name in ("mass", "actuator"):
            if getattr(self, name) >= 1:
                raise InputError(f"perturbation {name} must be below 1 (a factor in [1 - {name}, 1 + {name}]), got {getattr(self, name)}")

    @classmethod
    def none(cls) -> "Perturbation":
        """No perturbation: every trial is the unperturbed episode, bit for bit."""
        return cls(position=0.0, yaw=0.0, friction=1.0, torsional_friction=1.0, rolling_friction=1.0)


#: named sets: the authors' (``reference``, the default) and a wider domain-randomisation set
PRESETS = {
    "reference": Perturbation(),
    "wide": Perturbation(position=0.03, yaw=20.0, friction=2.0, torsional_friction=10.0, rolling_friction=10.0,
                         mass=0.3, actuator=0.2, target_noise=0.01),
    "none": Perturbation.none(),
}

#: help text of each field, for the command line
FIELD_HELP = {
    "position": "object start moved within a disc of this radius (m)",
    "yaw": "object turned within +- this (degrees)",
    "friction": "sliding friction times one of 1/f, 1, f",
    "torsional_friction": "torsional friction times one of 1/f, 1, f (condim 4 and 6 only)",
    "rolling_friction": "rolling friction times one of 1/f, 1, f (condim 6 only)",
    "mass": "object mass and inertia times a factor in [1 - m, 1 + m]",
    "actuator": "each actuator's force cap times a factor in [1 - a, 1 + a]",
    "target_noise": "std of a per-trial offset on each arm joint target (rad)",
}


@dataclasses.dataclass(frozen=True)
class Trials:
    """The draws of ``trials`` perturbations (numpy arrays, one row a trial)."""

    dxy: np.ndarray  # [T, 2] object start offset (m)
    dyaw: np.ndarray  # [T] object turn (rad)
    friction: np.ndarray  # [T, 3] factors on (sliding, torsional, rolling)
    mass: np.ndarray  # [T] factor on the object's mass and inertia
    actuator: np.ndarray  # [T, nu] factors on the force caps
    target: np.ndarray  # [T, n_dof] offsets on the arm joint targets (rad)


def draw(key, p: Perturbation, trials: int, nu: int, n_dof: int) -> Trials:
    """``trials`` perturbations of ``p`` from the ``jax.random`` key ``key``; a range of zero (a factor
    of 1) gives exactly 0 (1) in every trial."""
    k = jax.random.split(key, 8)
    u = lambda i, shape: np.asarray(jax.random.uniform(k[i], shape, dtype=np.float32), np.float64)
    r = p.position * np.sqrt(u(0, (trials,)))
    a = 2 * np.pi * u(1, (trials,))
    dxy = np.stack([r * np.cos(a), r * np.sin(a)], -1)
    dyaw = np.deg2rad(p.yaw) * (2 * u(2, (trials,)) - 1)
    pick = np.asarray(jax.random.randint(k[3], (trials, 3), 0, 3))  # 0: 1/f, 1: 1, 2: f
    f = np.array([p.friction, p.torsional_friction, p.rolling_friction], np.float64)
    friction = np.where(pick == 0, 1 / f, np.where(pick == 2, f, 1.0))
    mass = 1 + p.mass * (2 * u(4, (trials,)) - 1)
    actuator = 1 + p.actuator * (2 * u(5, (trials, nu)) - 1)
    target = p.target_noise * np.asarray(jax.random.normal(k[6], (trials, n_dof), dtype=np.float32), np.float64)
    return Trials(dxy=dxy, dyaw=dyaw, friction=friction, mass=mass, actuator=actuator, target=target)


def _yaw_quat(q, yaw):
    """The unit quaternion (w, x, y, z) ``q`` turned by ``yaw`` about the world's z axis."""
    c, s = math.cos(yaw / 2), math.sin(yaw / 2)
    w, x, y, z = q
    return np.array([c * w - s * z, c * x - s * y, c * y + s * x, c * z + s * w])


def _moved(scene, qpos, trials: Trials, i: int) -> np.ndarray:
    """``qpos`` with the object moved and turned as trial ``i`` says (unchanged, bit for bit, by a zero move)."""
    q = np.array(qpos, np.float64)
    a = scene.object_qpos_adr
    if trials.dxy[i].any() or trials.dyaw[i] != 0:
        q[a:a + 2] += trials.dxy[i]
        q[a + 3:a + 7] = _yaw_quat(q[a + 3:a + 7].copy(), trials.dyaw[i])
    return q


def _trial_controls(ev, genomes, trials: Trials):
    """Per-step controls ``[n T, N, nu]`` and grasp steps ``[n T]`` of ``n`` checked genomes under every
    trial (entry-major: episode ``e * T + t`` is entry e under trial t), each trial's offset added to
    the arm joints' targets within their ranges (no offset: the evaluator's own controls)."""
    T = len(trials.dyaw)
    ctrl, tg = ev.controls(genomes)
    ctrl, tg = np.repeat(np.asarray(ctrl), T, axis=0), np.repeat(np.asarray(tg), T, axis=0)
    if trials.target.any():
        s = ev.scene
        off = np.tile(trials.target, (len(genomes), 1))[:, None, :]
        ctrl[:, :, s.arm_act] = np.clip(ctrl[:, :, s.arm_act] + off, s.arm_lower, s.arm_upper)
    return ctrl, tg


class TrialRunner:
    """Runs perturbed copies of episodes on a native :class:`~nsmbs_jax.evaluate.Evaluator`."""

    def __init__(self, ev, trials: Trials):
        if ev.backend != "native":
            raise InputError("robustness trials run on the native backend")
        import mujoco
        self.ev, self.t = ev, trials
        s, nat = ev.scene, ev._native
        m = nat.sim_model
        self.T = len(trials.dyaw)
        # each trial's initial state: the start keyframe with the object moved and turned
        d = mujoco.MjData(nat.model)
        spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
        self.init = np.empty((self.T, nat.initial_state.size))
        for i in range(self.T):
            mujoco.mj_resetDataKeyframe(nat.model, d, s.start_key)
            d.qpos[:] = _moved(s, d.qpos, trials, i)
            mujoco.mj_getState(nat.model, d, self.init[i], spec)
        self.base = dict(geom_friction=m.geom_friction.copy(), pair_friction=m.pair_friction.copy(),
                         body_mass=m.body_mass.copy(), body_inertia=m.body_inertia.copy(),
                         actuator_forcerange=m.actuator_forcerange.copy())
        self.obj = s.object_body
        self.changes_mass = bool((trials.mass != 1).any())

    def setup(self, j, m, d):
        """Writes trial ``j % T``'s model fields into a worker's model copy (all of them, every time)."""
        import mujoco
        i, b = j % self.T, self.base
        f = self.t.friction[i]
        m.geom_friction[:] = b["geom_friction"] * f
        if m.npair:
            m.pair_friction[:] = b["pair_friction"] * f[[0, 0, 1, 2, 2]]
        m.actuator_forcerange[:] = b["actuator_forcerange"] * self.t.actuator[i][:, None]
        if self.changes_mass:
            m.body_mass[:] = b["body_mass"]
            m.body_inertia[:] = b["body_inertia"]
            m.body_mass[self.obj] *= self.t.mass[i]
            m.body_inertia[self.obj] *= self.t.mass[i]
            mujoco.mj_setConst(m, d)

    def outcomes(self, genomes):
        """The outcomes of ``genomes [n, G]`` under every trial: success ``[n, T]`` (and the Outcome of
        the n x T episodes, entry-major: episode ``e * T + t`` is entry e under trial t)."""
        ev, T = self.ev, self.T
        g = ev.check(genomes)
        ctrl, tg = _trial_controls(ev, g, self.t)
        init = np.tile(self.init, (len(g), 1))
        out = ev.native_outcome(ctrl, tg, init=init, setup=self.setup)
        return np.asarray(out.success).reshape(len(g), T), out


def _world_starts_and_fields(scene, m, trials: Trials):
    """Per trial: the start ``qpos [T, nq]`` (the object moved and turned) and the model fields of
    model ``m`` that the trial scales, ``{name: [T, ...]}`` (friction, force caps)."""
    T = len(trials.dyaw)
    q0 = np.stack([_moved(scene, scene.initial_qpos(), trials, i) for i in range(T)])
    f = trials.friction
    fields = {"geom_friction": m.geom_friction[None] * f[:, None, :],
              "actuator_forcerange": m.actuator_forcerange[None] * trials.actuator[:, :, None]}
    if m.npair:
        fields["pair_friction"] = m.pair_friction[None] * f[:, None][:, :, [0, 0, 1, 2, 2]]
    return q0, fields


class _WorldTrialRunner:
    """Trials as one batch of ``entries`` genomes x ``T`` trials whose worlds each start from their
    trial's object pose and step their trial's friction and force caps (world ``e * T + t``: entry e,
    trial t); a subclass sets ``self.rollout(ctrl [B, N, nu]) -> Record``. The object's mass is not
    among the per-world fields: its derived constants are the model's (MuJoCo's ``mj_setConst``), so
    a mass range runs on the native backend."""

    backend = ""

    def __init__(self, ev, trials: Trials, entries: int = 16):
        if ev.backend != self.backend:
            raise InputError(f"{type(self).__name__} runs on the {self.backend} backend")
        if (trials.mass != 1).any():
            raise InputError("a mass perturbation runs on the native backend (--backend native): the device "
                             "backends keep the constants derived from the masses at the model's compile")
        self.ev, self.t, self.T, self.entries = ev, trials, len(trials.dyaw), int(entries)

    def _tile(self, x):
        """``x [T, ...]`` for every world of a batch (world e * T + t: trial t)."""
        return np.tile(x, (self.entries,) + (1,) * (x.ndim - 1))

    def outcomes(self, genomes):
        """As :meth:`TrialRunner.outcomes`: success ``[n, T]`` and the Outcome of the n x T episodes."""
        ev, T, E = self.ev, self.T, self.entries
        g = ev.check(genomes)
        succ, outs = [], []
        for i in range(0, len(g), E):
            part = g[i:i + E]
            pad = E - len(part)
            full = np.concatenate([part, np.repeat(part[:1], pad, 0)]) if pad else part
            ctrl, tg = _trial_controls(ev, full, self.t)
            rec = self.rollout(jax.numpy.asarray(ctrl, jax.numpy.float32))
            out = ev._in_chunks(ev._outcome, rec, np.asarray(tg))
            out = jax.tree.map(lambda x: np.asarray(x)[:len(part) * T], out)
            succ.append(out.success.reshape(len(part), T))
            outs.append(out)
        return np.concatenate(succ), jax.tree.map(lambda *x: np.concatenate(x), *outs)


class WarpTrialRunner(_WorldTrialRunner):
    """Trials on a ``warp`` :class:`~nsmbs_jax.evaluate.Evaluator`: MuJoCo Warp's per-world model fields
    (:func:`~nsmbs_jax.rollout.warp_episode.make_world_rollout`), one call a batch."""

    backend = "warp"

    def __init__(self, ev, trials: Trials, entries: int = 16):
        super().__init__(ev, trials, entries)
        from .rollout import sensors
        from .rollout.warp_episode import make_world_rollout
        from .rollout.warp_options import warp_model
        s = ev.scene
        q0, fields = _world_starts_and_fields(s, warp_model(sensors.sensor_model(s)), trials)
        steps = s.n_steps + s.n_hold  # an episode's control steps (its time and the extra hold second)
        self.rollout = jax.jit(make_world_rollout(s, self.entries * self.T, steps, s.contact_budget, self._tile(q0),
                                                  {k: self._tile(v) for k, v in fields.items()}))


class MJXTrialRunner(_WorldTrialRunner):
    """Trials on an ``mjx`` :class:`~nsmbs_jax.evaluate.Evaluator`: one episode function vmapped over the
    worlds' controls, start poses and model fields (:func:`~nsmbs_jax.rollout.mjx_backend.make_world_rollout`),
    one jitted call a batch."""

    backend = "mjx"

    def __init__(self, ev, trials: Trials, entries: int = 16):
        super().__init__(ev, trials, entries)
        from .rollout.mjx_backend import make_world_rollout, mjx_model, put_scene
        q0, fields = _world_starts_and_fields(ev.scene, mjx_model(ev.scene), trials)
        mx = put_scene(ev.scene)  # the device model's dtypes
        q0 = jax.numpy.asarray(self._tile(q0), mx.qpos0.dtype)
        fields = {k: jax.numpy.asarray(self._tile(v), getattr(mx, k).dtype) for k, v in fields.items()}
        world = jax.vmap(make_world_rollout(ev.scene))
        self.rollout = jax.jit(lambda ctrl: world(ctrl, q0, fields))


RUNNERS = {"native": TrialRunner, "warp": WarpTrialRunner, "mjx": MJXTrialRunner}


#: episodes a call by default, per backend (:func:`robustness`'s ``batch``)
BATCH = {"native": 512, "warp": 16384, "mjx": 4096}


def robustness(run_dir, trials: int = 32, seed: int = 0, sample: int | None = None,
               perturbation: Perturbation = Perturbation(), preset: str | None = None, threads: int | None = None,
               batch: int | None = None, progress: bool = True, backend: str | None = None) -> dict:
    """Scores every repertoire entry of ``run_dir`` (or ``sample`` of them, drawn with ``seed``) by the
    share of ``trials`` perturbed re-runs that succeed, on the native backend with the run's physics
    options. Writes ``robustness.npz`` (``index`` [n] int64 rows of the repertoire, ``successes`` [n]
    int32, ``robustness`` [n] float32, ``trial_success`` [n, trials] bool, ``trial_dxy`` [trials, 2],
    ``trial_dyaw`` [trials], ``trial_friction`` [trials, 3], ``trial_mass`` [trials],
    ``trial_actuator`` [trials, nu], ``trial_target`` [trials, n_dof]) and ``robustness.json`` (the
    settings, the mean, the share at or above 0.5 and 0.8, and per mug style); returns the summary.
    The run's physics options and, on warp, its ``warp`` options (``config.json``) hold for the trials.
    Deterministic for a given seed on the CPU. Episodes run ``batch`` at a time (default
    :data:`BATCH`: 512 on the native backend; 16,384 worlds on warp, where a call of fewer worlds
    costs about as much as a full one, ``benchmarks/RESULTS.md``).

    ``backend``: ``native`` (MuJoCo's C rollouts on host threads, every perturbation), ``mjx``
    (:class:`MJXTrialRunner`: per-world model fields in one vmapped program; no mass range) or ``warp``
    (:class:`WarpTrialRunner`: per-world model fields on a GPU; no mass range); default ``warp``
    where :func:`~nsmbs_jax.evaluate.default_backend` is, else ``native``."""
    from .evaluate import make_evaluator
    from .outcome import STYLES
    from .runs.folder import run_config, run_repertoire, scene_options
    if not isinstance(trials, int) or trials < 1:
        raise InputError(f"--trials must be an integer >= 1, got {trials}")
    if sample is not None and sample < 1:
        raise InputError(f"--sample must be >= 1, got {sample}")
    from .evaluate import default_backend
    backend = backend or ("warp" if default_backend() == "warp" else "native")
    if backend not in RUNNERS:
        raise InputError(f"robustness trials run on the native, mjx or warp backend, not '{backend}'")
    batch = BATCH[backend] if batch is None else batch
    if not isinstance(batch, int) or batch < 1:
        raise InputError(f"--batch must be an integer >= 1, got {batch}")
    if backend != "native" and perturbation.mass:
        raise InputError("a mass perturbation runs on the native backend (--backend native): the device backends "
                         "keep the constants derived from the masses at the model's compile")
    cfg = run_config(run_dir)
    rep = run_repertoire(run_dir)
    n_all = len(rep["genome"])
    key = jax.random.PRNGKey(seed)
    k_draw, k_sample = jax.random.split(key)
    if sample is not None and sample < n_all:
        index = np.sort(np.asarray(jax.random.choice(k_sample, n_all, (sample,), replace=False)))
    else:
        index = np.arange(n_all)
    from .rollout.warp_options import WarpOptions, use
    with use(WarpOptions.from_dict(cfg.get("warp") or {})):  # the run's warp options, as it ran
        ev = make_evaluator(cfg["robot"], cfg["object"], backend, threads=threads or cfg.get("threads"),
                            interpolation=cfg.get("interpolation", "cubic"), options=scene_options(cfg))
        draws = draw(k_draw, perturbation, trials, ev.scene.model.nu, ev.scene.n_dof)
        per = max(1, batch // trials)  # entries a batch
        runner = (TrialRunner(ev, draws) if backend == "native"
                  else RUNNERS[backend](ev, draws, entries=min(per, len(index))))
        wins = np.zeros((len(index), trials), bool)
        t0 = time.perf_counter()
        bar = None
        if progress:
            from tqdm import tqdm
            bar = tqdm(total=len(index), desc=f"robustness {cfg['robot']}/{cfg['object']}", unit="entry")
        for i in range(0, len(index), per):
            rows = index[i:i + per]
            wins[i:i + len(rows)], _ = runner.outcomes(rep["genome"][rows].astype(np.float64))
            if bar is not None:
                bar.update(len(rows))
        if bar is not None:
            bar.close()
    seconds = time.perf_counter() - t0
    succ = wins.sum(1).astype(np.int32)
    score = (succ / trials).astype(np.float32)
    data = dict(index=index.astype(np.int64), successes=succ, robustness=score, trial_success=wins,
                trial_dxy=draws.dxy, trial_dyaw=draws.dyaw, trial_friction=draws.friction, trial_mass=draws.mass,
                trial_actuator=draws.actuator, trial_target=draws.target)
    styles = rep["style"][index]
    by_style = {STYLES[k]: float(score[styles == k].mean()) for k in np.unique(styles) if k > 0} if len(index) else {}
    summary = dict(robot=cfg["robot"], object=cfg["object"], backend=backend, trials=trials, seed=seed, sample=sample,
                   preset=preset, perturbation=dataclasses.asdict(perturbation), entries=int(len(index)),
                   repertoire=int(n_all), mean=float(score.mean()) if len(index) else None,
                   share_at_least_0_5=float((score >= 0.5).mean()) if len(index) else None,
                   share_at_least_0_8=float((score >= 0.8).mean()) if len(index) else None,
                   by_style=by_style, seconds=seconds, episodes_per_s=len(index) * trials / max(seconds, 1e-9))
    tmp = os.path.join(run_dir, NPZ + ".tmp.npz")
    np.savez_compressed(tmp, **data)
    os.replace(tmp, os.path.join(run_dir, NPZ))
    with open(os.path.join(run_dir, JSON + ".tmp"), "w") as fh:
        json.dump(summary, fh, indent=1)
    os.replace(os.path.join(run_dir, JSON + ".tmp"), os.path.join(run_dir, JSON))
    return summary


def load(run_dir) -> dict | None:
    """``robustness.npz`` of a run as a dict of arrays, or None where the run has none."""
    path = os.path.join(run_dir, NPZ)
    if not os.path.exists(path):
        return None
    with np.load(path) as z:
        return {k: z[k] for k in z.files}
