"""The evaluator contract: ``evaluate(genomes [B, G]) -> Outcome`` on either backend.

``make_evaluator(robot, object, backend=...)`` returns an :class:`Evaluator` whose ``__call__``
runs a batch. With ``backend="mjx"`` (MJX's JAX implementation) or ``backend="warp"`` (MJX's MuJoCo
Warp implementation, CUDA kernels) the call is a pure JAX function (``Evaluator.pure``) that a
search can call inside its own ``jit``; with ``backend="native"`` it runs MuJoCo's C rollouts on
host threads (controls and outcomes are still computed by the same JAX functions).
"""
from __future__ import annotations

from dataclasses import dataclass

import jax
import jax.numpy as jnp
import numpy as np

from .errors import InputError
from .outcome import Outcome, batch_outcome
from .policy import PolicyParams, batch_controls
from .rollout.record import Record
from .scenes import SceneOptions, build_scene

BACKENDS = ("native", "mjx", "warp")
JITTABLE = ("mjx", "warp")  # backends whose evaluation is a pure JAX function


def default_backend() -> str:
    """``native`` on the CPU. With an accelerator: ``warp`` where warp-lang is installed (on Kuka + cube
    MuJoCo Warp ran 13.8 M physics steps/s at 16,384 worlds on an H100, where MJX-JAX needs 65,536
    worlds and a 6/6 solver for 1 M: benchmarks/RESULTS.md), else ``mjx``."""
    platform = jax.default_backend()
    if platform not in ("gpu", "tpu", "cuda", "rocm"):
        return "native"
    from .rollout.warp_backend import available
    return "warp" if platform in ("gpu", "cuda") and available() is None else "mjx"


#: episodes per compiled program on the CPU (see :class:`Evaluator`)
CPU_CHUNK = 64
#: episodes per compiled program of the JIT backends on an accelerator: a card runs more steps a second
#: the more worlds it steps at once (warp, H100: 1.30 M steps/s at 512, 13.8 M at 16,384), and chunks
#: run one after another, so a batch cut in two costs twice the latency: 100 seeds' 5,000 children took
#: 2.40 s a generation as one chunk, 4.37 s as two of 4,096 and 3.89 s as two of 2,500 (H100,
#: benchmarks/search_split.py); one chunk held 3.1 GB of the card's memory
ACCELERATOR_CHUNK = 16384


def default_chunk(backend: str) -> int:
    """:data:`CPU_CHUNK` for ``native`` and for MJX/Warp on the CPU, else :data:`ACCELERATOR_CHUNK`
    (a search's children, up to 327 seeds of 50, are then one chunk)."""
    return CPU_CHUNK if backend == "native" or jax.default_backend() == "cpu" else ACCELERATOR_CHUNK


@dataclass
class Evaluator:
    """``evaluate(genomes [B, G]) -> Outcome`` of one scene on one backend.

    ``chunk``: the batch is cut into pieces of ``min(chunk, B)`` episodes (the last one padded with
    copies of the first genome), each through one compiled program of that shape, so an episode's
    result does not depend on the batch it came in (once ``B >= chunk``). Default
    :func:`default_chunk`."""

    scene: object
    policy: PolicyParams
    backend: str
    threads: int | None = None
    chunk: int | None = None

    def __post_init__(self):
        s = self.scene
        if self.chunk is None:
            self.chunk = default_chunk(self.backend)
        self._outcome = jax.jit(lambda rec, tg: batch_outcome(rec, tg, s.n_steps, s.options.timestep, s.obj.has_parts,
                                                                        s.robot.reference_yaw))
        self._controls = jax.jit(lambda g: batch_controls(g, self.policy))
        if self.backend == "native":
            from .rollout.native import NativeEvaluator
            self._native = NativeEvaluator(s, threads=self.threads)
        else:
            if self.backend == "warp":
                from .rollout.warp_backend import make_batch_rollout
                self._rollout = lambda ctrl: make_batch_rollout(s, ctrl.shape[0])(ctrl)
            else:
                from .rollout.mjx_backend import make_rollout
                self._rollout = jax.vmap(make_rollout(s))
            self._jit_pure = jax.jit(self.pure)
            self._jit_rollout = jax.jit(self._rollout)

    @property
    def genome_size(self) -> int:
        return self.scene.genome_size

    @property
    def jittable(self) -> bool:
        """Whether :meth:`pure` is there: a search then evaluates inside its own ``jit`` (MJX, Warp)."""
        return self.backend in JITTABLE

    def check(self, genomes) -> np.ndarray:
        g = np.asarray(genomes, dtype=np.float64)
        if g.ndim != 2 or g.shape[1] != self.genome_size:
            raise InputError(f"genomes must have shape [B, {self.genome_size}] for {self.scene.robot.name} "
                             f"(3 x {self.scene.n_dof} waypoint genes + 1 gripper gene), got {list(g.shape)}")
        if not np.isfinite(g).all() or (np.abs(g) > 1).any():
            raise InputError("genome values must be finite and within [-1, 1]")
        return g

    def pure(self, genomes) -> Outcome:
        """MJX and Warp only: jittable ``genomes [B, G] -> Outcome``, evaluated in chunks of
        ``min(chunk, B)`` episodes (the last one padded), one after another (``lax.map``). A genome gets
        the same bits in any batch of two chunks or more; a batch of one chunk compiles without the
        loop and may round a reduction (the energy) differently in its last bit."""
        if self.backend not in JITTABLE:
            raise RuntimeError("Evaluator.pure is the MJX/Warp path; the native backend runs on host threads")
        B = genomes.shape[0]
        c = min(self.chunk, B)
        pad = (-B) % c
        genomes = genomes.astype(jnp.float32)
        if pad:
            genomes = jnp.concatenate([genomes, jnp.repeat(genomes[:1], pad, axis=0)])
        s = self.scene

        def one_chunk(gk):  # controls, physics and outcome of c genomes: one program whatever B is
            ctrl, tg = batch_controls(gk, self.policy)
            return batch_outcome(self._rollout(ctrl), tg, s.n_steps, s.options.timestep, s.obj.has_parts,
                                 s.robot.reference_yaw)
        out = jax.lax.map(one_chunk, genomes.reshape(((B + pad) // c, c) + genomes.shape[1:]))
        return jax.tree.map(lambda x: x.reshape((B + pad,) + x.shape[2:])[:B], out)

    def _in_chunks(self, f, *args, c=None, rows=None):
        """``f`` (jitted, batch-first) applied to slices of ``c`` (default ``chunk``) rows of ``args``
        (the last one padded), results joined: each genome goes through one compiled program of one
        shape whatever batch it came in, so its result does not depend on the batch (a jitted function
        of a whole batch may round differently at another batch size, as jaxlib 0.11's CPU compiler does).
        ``rows``: the batch B, where some ``args`` already hold the padded B + pad rows (those are used
        as they are: each row's result depends on that row alone); the others are padded with copies
        of their first row."""
        B = rows or jax.tree.leaves(args)[0].shape[0]
        c = c or self.chunk
        pad = (-B) % c
        args = jax.tree.map(lambda x: np.concatenate([x, np.repeat(x[:1], pad, 0)]) if pad and x.shape[0] == B else x, args)
        parts = [f(*jax.tree.map(lambda x: x[i:i + c], args)) for i in range(0, B + pad, c)]
        return jax.tree.map(lambda *p: jnp.concatenate(p)[:B], *parts)

    def _record_rows(self, rows: int, N: int) -> Record:
        """The native backend's record of a batch for its outcome: ``rows`` episodes of N steps (the batch
        and the last chunk's padding), kept between calls, in the dtypes the outcome reads (float32, the
        same bits as jax's own conversion of the float64 record), so that neither a padded copy nor a
        float64 record of the batch is made. Rows past the batch hold zeros or earlier episodes."""
        kept = getattr(self, "_kept_record", None)
        if kept is None or kept[0].shape[0] < rows or kept[0].shape[1] != N:
            kept = self._kept_record = self._native.new_record(rows, N, np.float32)
        return Record(*(x[:rows] for x in kept))

    def controls(self, genomes) -> tuple[jnp.ndarray, jnp.ndarray]:
        """Per-step controls ``[B, N, nu]`` and ``t_grasp`` ``[B]`` of a batch of (checked) genomes, the
        same bits for a genome whatever batch it is in (replays and exports match the search)."""
        return self._in_chunks(self._controls, np.asarray(genomes, np.float32))

    def trajectories(self, genomes) -> tuple[Record, np.ndarray, np.ndarray]:
        """Per-step records, controls ``[B, N, nu]`` and t_grasp of a batch (for replay and export)."""
        g = self.check(genomes)
        ctrl, tg = self.controls(g)
        if self.backend == "native":
            return self._native.run(np.asarray(ctrl)), np.asarray(ctrl), np.asarray(tg)
        # the chunks ``__call__`` runs (physics is costly: a small batch is not padded to ``chunk``)
        rec = self._in_chunks(self._jit_rollout, ctrl, c=min(self.chunk, ctrl.shape[0]))
        return jax.tree.map(np.asarray, rec), np.asarray(ctrl), np.asarray(tg)

    def records(self, genomes) -> tuple[Record, np.ndarray]:
        """Per-step records and t_grasp for a batch (for tests, replay and export)."""
        rec, _, tg = self.trajectories(genomes)
        return rec, tg

    def native_outcome(self, ctrl, tg, init=None, setup=None) -> Outcome:
        """Native only: the outcome of episodes given by their controls ``ctrl [B, N, nu]`` and grasp steps
        ``tg [B]`` (:meth:`controls`), each from its own initial state ``init [B, nstate]`` and on a
        model that ``setup`` changes first where given (:meth:`rollout.native.NativeEvaluator.run`):
        the path of :meth:`__call__`, so with neither the same bits."""
        if self.backend != "native":
            raise RuntimeError("Evaluator.native_outcome runs on the native backend")
        ctrl = np.asarray(ctrl)
        B, c = ctrl.shape[0], self.chunk
        rec = self._native.run(ctrl, out=self._record_rows(B + (-B) % c, ctrl.shape[1]), init=init, setup=setup)
        return self._in_chunks(self._outcome, rec, np.asarray(tg), rows=B)

    def __call__(self, genomes) -> Outcome:
        g = self.check(genomes)
        if self.backend == "native":
            out = self.native_outcome(*self.controls(g))
        else:
            out = self._jit_pure(jnp.asarray(g, jnp.float32))
        # Synchronous on both paths (the outcome is jitted, so jax would return before it is computed):
        # a timing of this call covers the whole evaluation, and jaxlib 0.10's CPU client hangs for good
        # when a process exits while a dispatched rollout is still running, which an unread result would
        # allow. (Inside a search the evaluation is ``pure`` under the search's own jit, not this call.)
        return jax.block_until_ready(out)


def make_evaluator(robot: str, obj: str, backend: str | None = None, *, threads: int | None = None,
                   interpolation: str = "cubic", options: SceneOptions = SceneOptions(), chunk: int | None = None) -> Evaluator:
    """Builds the evaluator of a robot/object scene on ``backend`` (default: :func:`default_backend`);
    ``chunk``: episodes per compiled program (default :func:`default_chunk`, see :class:`Evaluator`)."""
    backend = backend or default_backend()
    if backend not in BACKENDS:
        raise InputError(f"unknown backend '{backend}' (known: {', '.join(BACKENDS)})")
    if threads is not None and threads < 1:
        raise InputError(f"threads must be >= 1, got {threads}")
    if chunk is not None and chunk < 1:
        raise InputError(f"chunk must be >= 1, got {chunk}")
    if backend == "warp":
        from .rollout.warp_backend import available
        why = available()
        if why:
            raise InputError(why)
    scene = build_scene(robot, obj, options)
    return Evaluator(scene=scene, policy=PolicyParams.from_scene(scene, interpolation), backend=backend,
                     threads=threads, chunk=chunk)
