"""Replay a genome headless (video, gif or frame strip) and export repertoires as learning datasets."""
from __future__ import annotations

import os

import numpy as np

from ..errors import InputError
from ..runs.folder import run_config, run_repertoire, scene_options  # noqa: F401  (scene_options: replay's callers)


def replay_frames(robot, obj, genome, fps=25, width=640, height=480, interpolation="cubic", options=None):
    """Frames [F, H, W, 3] of one episode (T plus the hold second) of ``genome`` (native physics;
    ``options``: the scene's ``SceneOptions``, default the reference)."""
    import mujoco

    from ..evaluate import make_evaluator
    from .render import FrameRenderer
    from ..scenes import SceneOptions
    ev = make_evaluator(robot, obj, "native", threads=1, interpolation=interpolation, options=options or SceneOptions())
    g = ev.check(np.asarray(genome)[None])
    ctrl, _ = ev.controls(g)
    ctrl = np.asarray(ctrl)[0]
    m = ev.scene.model
    d = mujoco.MjData(m)
    ev.scene.reset(d)
    every = max(1, int(round(1.0 / (fps * m.opt.timestep))))
    frames = []
    with FrameRenderer(m, height, width) as r:
        for k in range(ctrl.shape[0]):
            d.ctrl[:] = ctrl[k]
            mujoco.mj_step(m, d)
            if k % every == 0:
                frames.append(r.frame(d))
    return np.array(frames)


def replay(output, *, run_dir=None, index=None, genome_file=None, robot=None, obj=None, fps=25):
    from .render import save_frames
    if run_dir is not None:
        cfg = run_config(run_dir)
        rep = run_repertoire(run_dir)
        n = rep["genome"].shape[0]
        if index is None or not 0 <= index < n:
            raise InputError(f"--index must be in [0, {n - 1}] for {run_dir}")
        genome, robot, obj, interp = rep["genome"][index], cfg["robot"], cfg["object"], cfg.get("interpolation", "cubic")
        options = scene_options(cfg)
    else:
        if not (genome_file and robot and obj):
            raise InputError("give a run directory with --index, or --genome G.npy with --robot and --object")
        try:
            genome = np.load(genome_file)
        except Exception as exc:
            raise InputError(f"cannot read {genome_file}: {str(exc).splitlines()[0]}") from None
        genome = genome[index or 0] if genome.ndim == 2 else genome
        interp, options = "cubic", None
    frames = replay_frames(robot, obj, genome, fps=fps, interpolation=interp, options=options)
    save_frames(frames, output, fps=fps)
    return output


def export(run_dir, output, stride=10, chunk=64, min_robustness=None):
    """Writes every successful trajectory of a run as one ``.npz`` for learning pipelines (schema:
    docs/run-directory.md). With a ``robustness.npz`` (``nsmbs robustness``) the dataset carries each
    entry's ``robustness``; ``min_robustness`` keeps only the scored entries at or above it."""
    from ..evaluate import make_evaluator
    from .. import robustness as rb
    if stride < 1:
        raise InputError(f"--stride must be >= 1, got {stride}")
    if min_robustness is not None and not 0 <= min_robustness <= 1:
        raise InputError(f"--min-robustness must be within [0, 1], got {min_robustness}")
    cfg = run_config(run_dir)
    rep = run_repertoire(run_dir)
    scores = rb.load(run_dir)
    if min_robustness is not None and scores is None:
        raise InputError(f"{run_dir} has no {rb.NPZ}: run nsmbs robustness {run_dir} first")
    if scores is not None:
        score = np.full(len(rep["genome"]), np.nan, np.float32)
        score[scores["index"]] = scores["robustness"]
        rep["robustness"] = score
        if min_robustness is not None:
            keep = np.flatnonzero(score >= min_robustness)  # unscored entries (NaN) are left out
            if keep.size == 0:
                raise InputError(f"no entry of {run_dir} has robustness >= {min_robustness}")
            rep = {k: v[keep] for k, v in rep.items()}
    ev = make_evaluator(cfg["robot"], cfg["object"], "native", threads=cfg.get("threads"), interpolation=cfg.get("interpolation", "cubic"),
                        options=scene_options(cfg))
    s = ev.scene
    G = rep["genome"].astype(np.float64)
    tq, pos, quat, obj = [], [], [], []
    for i in range(0, len(G), chunk):
        g = G[i:i + chunk]
        rec, ctrl, _ = ev.trajectories(g)
        tq.append(np.asarray(ctrl)[:, ::stride][:, :, s.arm_act].astype(np.float32))
        pos.append(np.asarray(rec.ee_pos)[:, ::stride].astype(np.float32))
        quat.append(np.asarray(rec.ee_quat)[:, ::stride].astype(np.float32))
        obj.append(np.asarray(rec.obj_pos)[:, ::stride].astype(np.float32))
    n_steps = ctrl.shape[1]
    data = dict(genome=G.astype(np.float32), joint_targets=np.concatenate(tq), ee_pos=np.concatenate(pos),
                ee_quat=np.concatenate(quat), object_pos=np.concatenate(obj),
                t=(np.arange(0, n_steps, stride) * s.options.timestep).astype(np.float32),
                seed=rep["seed"], generation=rep["generation"], style=rep["style"], energy=rep["energy"], variant=rep["variant"],
                **({"robustness": rep["robustness"]} if "robustness" in rep else {}),
                joint_names=np.array(s.robot.arm_joints), robot=np.array(cfg["robot"]), object=np.array(cfg["object"]))
    tmp = output + ".tmp.npz"
    np.savez_compressed(tmp, **data)
    os.replace(tmp, output)
    return {k: v.shape for k, v in data.items()}
