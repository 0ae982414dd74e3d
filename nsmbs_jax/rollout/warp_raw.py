"""Raw MuJoCo Warp, nothing of ours: the ceiling that ``nsmbs bench`` compares the ``warp`` backend with.

Imported only by the benchmark (it needs warp-lang). It runs its steps as the episode rollout does
(``rollout.warp_episode.StepChunks``: chunks of ``WarpOptions.graph_steps`` steps, one captured graph
each, the next step's controls set by ``next_ctrl`` after each step) and cuts its worlds into the
same parts (``WarpOptions.streams``), so the ceiling and the default rollout feed MuJoCo Warp the same
way, and the ratio between them is what ours adds.
"""
import mujoco.mjx.third_party.mujoco_warp as mjw
import numpy as np
import warp as wp

from .warp_backend import constraint_budget, determinism, graph_steps, warp_model, world_streams
from .warp_episode import StepChunks, cuda_streams, interleaved, next_ctrl, split_worlds, start_episode


def raw_warp(scene, ctrl, streams: int | None = None):
    """``run()``: one batch of raw MuJoCo Warp with the given controls ``[B, N, nu]`` (``mujoco_warp.step``
    on the plain scene model, made by ``warp_model`` as in the ``warp`` backend: no sensors, nothing of ours; on
    a GPU captured CUDA graphs of chunks of steps, replayed), from the scene's start state. The ceiling
    of the ``warp`` backend, as raw ``mujoco.rollout`` is of ``native``. Its worlds are cut into
    ``streams`` parts (default: ``WarpOptions.streams``, as the backend cuts them), each with data of
    its own and, on a GPU, a CUDA stream of its own, run side by side (``warp_episode.interleaved``).
    The first run (compile, capture) happens here."""
    m = warp_model(scene.model)
    nu = ctrl.shape[2]
    mw = mjw.put_model(m)
    mw.opt.warn_overflow = 0
    mw.opt.deterministic = determinism()  # as the backend runs it (WarpOptions.deterministic)
    budget = scene.contact_budget
    jobs, datas = [], []
    for lo, B in split_worlds(ctrl.shape[0], world_streams() if streams is None else streams):
        d = mjw.make_data(m, nworld=B, naconmax=budget * B, njmax=constraint_budget(m, budget))
        q0 = wp.array(np.tile(scene.initial_qpos(), (B, 1)).astype(np.float32))
        u = wp.array(np.asarray(ctrl[lo:lo + B], np.float32))
        t = wp.zeros(1, dtype=int)

        def step(k, d=d, u=u, t=t, B=B):
            mjw.step(mw, d)
            wp.launch(next_ctrl, dim=(B, nu), inputs=[u, t, k], outputs=[d.ctrl])

        def reset(d=d, q0=q0, u=u, t=t):
            start_episode(mw, d, q0, u, t)

        chunks = StepChunks(step, t, ctrl.shape[1], graph_steps())
        chunks.prepare(reset)  # compiles the kernels, captures the graphs
        jobs.append((reset, chunks, lambda: None))
        datas.append(d)
    ss = cuda_streams(len(jobs))

    def run():
        interleaved(jobs, ss)
        wp.synchronize()
    run()
    run.data = datas  # the batch's final state, a part each, for checks
    return run
