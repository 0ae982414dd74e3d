"""The ``warp`` backend's whole-episode rollout: every step of a batch of episodes in one XLA FFI call.

:func:`nsmbs_jax.rollout.warp_backend.make_batch_rollout` normally steps MJX (``mjx.step``, one FFI
call into MuJoCo Warp per step) inside a ``jax.lax.scan``. On a GPU at a few hundred worlds a step is
latency-bound (about 100 small kernels), and the scan adds its own per-step work: the loop's
condition, the FFI call's dispatch, the slices of the stacked controls and outputs. Here one FFI call
(``warp.jax_callable``, graph mode ``NONE``) runs the whole episode, as raw MuJoCo Warp does in
``rollout.warp_raw``:

- it copies the call's controls ``[B, N, nu]`` into buffers it keeps, resets its MuJoCo Warp data to
  the scene's start state (``Scene.initial_qpos``, ``Scene.ctrl_open``);
- it replays one captured CUDA graph per step: this step's controls (the step index is read on the
  device), ``mujoco_warp.step``, then the step's sensor row and overflow flag written into kept
  outputs ``[B, N, ...]``;
- it copies those outputs into the call's output buffers.

Buffers it keeps, not XLA's, are what the graph reads and writes, so the graph is captured once per
rollout (on the first call) whatever addresses XLA gives later calls. On Warp's CPU device there is no
graph: each step's kernels are launched one by one. The model, sensors, contact and constraint
budgets, overflow bits and determinism (``NSMBS_WARP_DETERMINISTIC``) are the step rollout's, so the
two give the same records (``tests/test_warp_backend.py``). It is the default; ``NSMBS_WARP_ROLLOUT=step`` picks the scan.

No ``from __future__ import annotations``: Warp reads the kernels' and the FFI function's annotations as types.
"""
import threading

import jax.numpy as jnp
import mujoco.mjx.third_party.mujoco_warp as mjw
import numpy as np
import warp as wp

from ..scenes import awake
from . import sensors
from .record import Record
from .warp_backend import constraint_budget, not_an_overflow, opt_overrides


@wp.kernel
def this_step_ctrl(u: wp.array3d(dtype=float), t: wp.array(dtype=int), ctrl: wp.array2d(dtype=float)):
    """ctrl[w] = u[w, t]: this step's controls, the step index read on the device (so a graph can replay it)."""
    w, j = wp.tid()
    ctrl[w, j] = u[w, t[0], j]


@wp.kernel
def _keep_step(sd: wp.array2d(dtype=float), overflow: wp.array(dtype=int), real: int, t: wp.array(dtype=int),
               rows: wp.array3d(dtype=float), bad: wp.array2d(dtype=int)):
    """rows[w, t] = the step's sensor row; bad[w, t] = 1 where the world overflowed a budget (``real``
    holds the overflow bits that count)."""
    w, j = wp.tid()
    k = t[0]
    rows[w, k, j] = sd[w, j]
    if j == 0:
        bad[w, k] = wp.where((overflow[w] & real) != 0, 1, 0)


@wp.kernel
def tick(t: wp.array(dtype=int)):
    """t += 1: the next step's index."""
    t[0] = t[0] + 1


class _Episodes:
    """MuJoCo Warp model, data and kept buffers for ``nworld`` episodes of ``nstep`` steps, made on the
    device of the first call (an FFI call runs on the device XLA picked)."""

    def __init__(self, scene, nworld: int, nstep: int, contacts: int):
        self.scene, self.B, self.N, self.contacts = scene, nworld, nstep, contacts
        self.m = awake(sensors.sensor_model(scene))  # as the step rollout runs it
        self.ready = False
        self.lock = threading.Lock()

    def _make(self):
        m, B, N = self.m, self.B, self.N
        self.mw = mw = mjw.put_model(m)
        for k, v in opt_overrides().items():
            setattr(mw.opt, k, v)
        self.d = mjw.make_data(m, nworld=B, naconmax=self.contacts * B, njmax=constraint_budget(m, self.contacts))
        self.q0 = wp.array(np.tile(self.scene.initial_qpos(), (B, 1)).astype(np.float32))
        self.c0 = wp.array(np.tile(np.asarray(self.scene.ctrl_open, np.float32), (B, 1)))
        self.u = wp.zeros((B, N, m.nu), dtype=float)
        self.rows = wp.zeros((B, N, m.nsensordata), dtype=float)
        self.bad = wp.zeros((B, N), dtype=int)
        self.t = wp.zeros(1, dtype=int)
        self.real = int(~not_an_overflow())
        self.graph = None
        self.ready = True

    def _step(self):
        B, m, d = self.B, self.m, self.d
        wp.launch(this_step_ctrl, dim=(B, m.nu), inputs=[self.u, self.t], outputs=[d.ctrl])
        mjw.step(self.mw, d)
        wp.launch(_keep_step, dim=(B, m.nsensordata), inputs=[d.sensordata, d.overflow, self.real, self.t],
                  outputs=[self.rows, self.bad])
        wp.launch(tick, dim=1, inputs=[self.t])

    def _reset(self):
        mjw.reset_data(self.mw, self.d)
        wp.copy(self.d.qpos, self.q0)
        wp.copy(self.d.ctrl, self.c0)
        self.t.zero_()

    def __call__(self, ctrl, rows, bad):
        with self.lock:
            if not self.ready:
                self._make()
            wp.copy(self.u, ctrl)
            if self.graph is None and wp.get_device().is_cuda:
                self._reset()
                self._step()  # loads the kernels, which a capture cannot
                with wp.ScopedCapture() as cap:
                    self._step()
                self.graph = cap.graph
            self._reset()
            for _ in range(self.N):
                if self.graph is not None:
                    wp.capture_launch(self.graph)
                else:
                    self._step()
            wp.copy(rows, self.rows)
            wp.copy(bad, self.bad)


def make_episode_rollout(scene, nworld: int, nstep: int, contacts: int):
    """Returns ``rollout(ctrl [nworld, nstep, nu]) -> Record [nworld, nstep, ...]`` (jittable): the
    whole episode in one FFI call (see the module's docstring)."""
    runner = _Episodes(scene, nworld, nstep, contacts)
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
