"""Contacts and solver iterations of a run's population, generation by generation (CPU).

    python benchmarks/contacts_over_run.py RUN_DIR [RUN_DIR ...] [--generations 0 100 200] [--per-seed 20]
        [--engine c|warp] [--json out.json]

A batched GPU step (MJX, MuJoCo Warp) costs what its busiest world costs: the constraint solver's
loop runs until the last world of the batch converges, and arrays are sized for the most contacts.
So if a search's later generations take longer on the card than its first, the likely cause is
that an evolved population touches the object more often. This script checks that on the CPU.
It reads the population that a run directory checkpointed at each listed generation
(``--per-seed`` genomes of every seed; default: every checkpoint it kept, which is its newest few,
so give a short run of the same config too for the early generations: a native run repeats bit
for bit), replays each genome's episode with MuJoCo's C step on the
scene model the GPU backends run (``warp_model``: sleeping off, box-box as in C) and the evaluator's own controls, and
reports per generation:
  - ``ncon_mean`` and ``nefc_mean``: contacts and constraint rows a world carries, averaged over steps;
  - ``niter_mean``: solver iterations a world needs, averaged over steps;
  - ``niter_batch_max_mean``: over steps, the mean of the most iterations any sampled world needs
    (what a batch of these worlds would wait for);
  - ``touching_share``: share of steps with any hand-object contact.
With ``--engine c`` (the default) the replay is MuJoCo C's, whose solver is not the GPU's, so its
iteration counts are a proxy. ``--engine warp`` replays the sampled genomes as one batch of MuJoCo
Warp worlds on Warp's CPU device, with the warp backend's own model, budgets and options
(``rollout.warp_episode``), so its counts are the GPU solver's (float32, the same kernels; only
their timing differs on a card).
"""
from __future__ import annotations

import argparse
import json
import os
import sys

import numpy as np


def episode_profile(model, data, key, ctrl, scene):
    """Per-step ncon, nefc, solver iterations and hand-object contact (``record.contact_flags``, the
    evaluator's own test) of one episode ``ctrl [N, nu]`` from keyframe ``key``."""
    import mujoco

    from nsmbs_jax.rollout.record import contact_flags
    N = ctrl.shape[0]
    ncon, nefc, niter, touch = (np.zeros(N, np.int32) for _ in range(4))
    mujoco.mj_resetDataKeyframe(model, data, key)
    for t in range(N):
        data.ctrl[:] = ctrl[t]
        mujoco.mj_step(model, data)
        n = data.ncon
        ncon[t], nefc[t], niter[t] = n, data.nefc, data.solver_niter[0]
        if n:
            c = data.contact
            touch[t] = contact_flags(scene.geom_class, scene.geom_part, c.geom1[:n], c.geom2[:n], c.dist[:n],
                                     np.ones(n, bool))["touch"]
    return ncon, nefc, niter, touch


def warp_profile(scene, ctrl):
    """The same per-step counts as :func:`episode_profile` for a batch ``ctrl [B, N, nu]``, stepped as
    the warp backend's episode rollout steps it (its ``_Episodes`` data on Warp's CPU device, one step
    a chunk so that every step's counts can be read). Returns four ``[B, N]`` arrays."""
    import warp as wp

    from nsmbs_jax.rollout.record import contact_flags
    from nsmbs_jax.rollout.warp_episode import _Episodes
    B, N, _ = ctrl.shape
    ncon, nefc, niter, touch = (np.zeros((B, N), np.int32) for _ in range(4))
    with wp.ScopedDevice("cpu"):
        run = _Episodes(scene, B, N, scene.contact_budget)
        run.start(wp.array(np.asarray(ctrl, np.float32)))
        d, c = run.d, run.d.contact
        for t in range(N):
            run.chunks.chunk(1)
            n = int(d.nacon.numpy()[0])
            world = c.worldid.numpy()[:n]
            ncon[:, t] = np.bincount(world, minlength=B)
            nefc[:, t], niter[:, t] = d.nefc.numpy(), d.solver_niter.numpy()
            g = c.geom.numpy()[:n]
            dist = c.dist.numpy()[:n]
            for w in np.unique(world):
                k = world == w
                touch[w, t] = contact_flags(scene.geom_class, scene.geom_part, g[k, 0], g[k, 1], dist[k],
                                            np.ones(int(k.sum()), bool))["touch"]
    return ncon, nefc, niter, touch


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("run_dirs", nargs="+", metavar="RUN_DIR")
    p.add_argument("--generations", type=int, nargs="+", help="checkpointed generations (default: all that are kept)")
    p.add_argument("--per-seed", type=int, default=20, help="genomes of each seed's population to replay")
    p.add_argument("--engine", choices=("c", "warp"), default="c",
                   help="replay with MuJoCo C (default) or with MuJoCo Warp on Warp's CPU device (the GPU's solver)")
    p.add_argument("--json", help="write the rows here")
    a = p.parse_args(argv)

    import nsmbs_jax  # noqa: F401  (XLA flags before jax starts)
    import mujoco

    from nsmbs_jax.errors import InputError
    from nsmbs_jax.evaluate import make_evaluator
    from nsmbs_jax.runs import RunConfig, checkpoint
    from nsmbs_jax.rollout.warp_backend import warp_model

    if a.per_seed < 1:
        raise InputError(f"--per-seed must be >= 1, got {a.per_seed}")
    todo, cfg = [], None  # (generation, checkpoint folder)
    for run_dir in a.run_dirs:
        cfg_path = os.path.join(run_dir, "config.json")
        if not os.path.isfile(cfg_path):
            raise InputError(f"{run_dir} is not a run directory (no config.json)")
        with open(cfg_path) as fh:
            c = RunConfig.from_stored(json.load(fh))
        if cfg is not None and (c.robot, c.object, c.search) != (cfg.robot, cfg.object, cfg.search):
            raise InputError(f"{run_dir} is another scene or search than {a.run_dirs[0]}")
        cfg = c
        ck = os.path.join(run_dir, "checkpoints")
        todo += [(g, ck) for g in checkpoint.available(ck) if a.generations is None or g in a.generations]
    todo = sorted(dict(todo).items())  # one folder per generation
    missing = sorted(set(a.generations or []) - {g for g, _ in todo})
    if missing or not todo:
        raise InputError(f"no checkpoint for generation(s) {missing or 'any'} in {', '.join(a.run_dirs)}")

    ev = make_evaluator(cfg.robot, cfg.object, "native", threads=1, interpolation=cfg.interpolation,
                        options=cfg.scene_options())
    sc = ev.scene
    m = warp_model(sc.model)
    d = mujoco.MjData(m)
    rows = []
    for g, ck in todo:
        genomes = np.asarray(checkpoint.load(ck, g)["state"]["pop"]["genomes"])  # [runs, mu, G]
        pick = genomes[:, :a.per_seed].reshape(-1, genomes.shape[-1])
        ctrl, _ = ev.controls(np.clip(pick, -1, 1))
        if a.engine == "warp":
            ncon, nefc, niter, touch = warp_profile(sc, np.asarray(ctrl))
        else:
            prof = [episode_profile(m, d, sc.start_key, c, sc) for c in np.asarray(ctrl, np.float64)]
            ncon, nefc, niter, touch = (np.stack(x) for x in zip(*prof))  # [episodes, N]
        row = {"run": os.path.dirname(ck), "scene": f"{cfg.robot}/{cfg.object}", "generation": g, "episodes": len(ctrl),
               "engine": a.engine,
               "solver": f"{cfg.iterations}/{cfg.ls_iterations}", "ncon_mean": float(ncon.mean()),
               "nefc_mean": float(nefc.mean()), "niter_mean": float(niter.mean()),
               "niter_batch_max_mean": float(niter.max(0).mean()), "ncon_batch_max_mean": float(ncon.max(0).mean()),
               "touching_share": float(touch.mean())}
        rows.append(row)
        print(json.dumps(row), flush=True)
    print("| generation | episodes | contacts | constraint rows | solver iterations | batch's most iterations | steps touching |")
    print("|---|---|---|---|---|---|---|")
    for r in rows:
        print(f"| {r['generation']} | {r['episodes']} | {r['ncon_mean']:.2f} | {r['nefc_mean']:.1f} | {r['niter_mean']:.2f} | "
              f"{r['niter_batch_max_mean']:.2f} | {100 * r['touching_share']:.1f} % |")
    if a.json:
        with open(a.json, "w") as fh:
            json.dump(rows, fh, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
