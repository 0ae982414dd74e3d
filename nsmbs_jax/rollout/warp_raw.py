"""Raw MuJoCo Warp, nothing of ours: the ceiling that ``nsmbs bench`` compares the ``warp`` backend with.

Imported only by the benchmark (it needs warp-lang). Its two small kernels (this step's controls,
the step counter) are the episode rollout's (``rollout.warp_episode``), so the ceiling and the
default rollout feed MuJoCo Warp the same way.
"""
import mujoco.mjx.third_party.mujoco_warp as mjw
import numpy as np
import warp as wp

from ..scenes import awake
from .warp_backend import constraint_budget, determinism
from .warp_episode import this_step_ctrl, tick


def raw_warp(scene, ctrl):
    """``run()``: one batch of raw MuJoCo Warp with the given controls ``[B, N, nu]`` (``mujoco_warp.step``
    on the plain scene model, sleeping off as in the ``warp`` backend: no sensors, nothing of ours; on
    a GPU one captured CUDA graph per step, replayed), from the scene's start state. The ceiling of the ``warp`` backend, as raw
    ``mujoco.rollout`` is of ``native``. The first run (compile, capture) happens here."""
    m = awake(scene.model)
    B, N, nu = ctrl.shape
    mw = mjw.put_model(m)
    mw.opt.warn_overflow = 0
    mw.opt.deterministic = determinism()  # as the backend runs it (NSMBS_WARP_DETERMINISTIC)
    k = scene.contact_budget
    d = mjw.make_data(m, nworld=B, naconmax=k * B, njmax=constraint_budget(m, k))
    q0 = wp.array(np.tile(scene.initial_qpos(), (B, 1)).astype(np.float32))
    u = wp.array(np.asarray(ctrl, np.float32))
    t = wp.zeros(1, dtype=int)

    def one():
        wp.launch(this_step_ctrl, dim=(B, nu), inputs=[u, t], outputs=[d.ctrl])
        mjw.step(mw, d)
        wp.launch(tick, dim=1, inputs=[t])
    one()  # compiles the kernels
    graph = None
    if wp.get_device().is_cuda:
        with wp.ScopedCapture() as cap:
            one()
        graph = cap.graph

    def run():
        mjw.reset_data(mw, d)
        wp.copy(d.qpos, q0)
        t.zero_()
        for _ in range(N):
            wp.capture_launch(graph) if graph is not None else one()
        wp.synchronize()
    run()
    run.data = d  # the batch's final state, for checks
    return run
