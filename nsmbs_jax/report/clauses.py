"""``nsmbs clauses``: which clause of the grasp-success test (SPEC §5) a run's population fails.

A search can reach the object long before it lifts it (``generation_touched`` in metrics.jsonl shows
how often its children touch). This re-runs the population of one checkpoint on the native backend
with the run's own physics options and counts, seed by seed, the members that pass each clause of
the success test and each part of the end condition, so a stalled run says what it is missing: a
touch when the gripper closes, the object resting then, or a hold at the end.
"""
from __future__ import annotations

import os

import numpy as np

from ..errors import InputError


def population_clauses(run_dir: str, generation: int | None = None, threads: int | None = None) -> dict:
    """Share of a checkpoint's population passing each clause: ``{"generation", "robot", "object",
    "clauses": [names], "seeds": {seed: {name: share}}, "all": {name: share}}``. The population is
    evaluated once, for its per-step records."""
    import jax

    from ..evaluate import make_evaluator
    from ..outcome import CLAUSES, END_PARTS, batch_clauses
    from ..runs import checkpoint
    from ..runs.runner import stored_config

    cfg = stored_config(run_dir)
    ck = os.path.join(run_dir, "checkpoints")
    have = checkpoint.available(ck) if os.path.isdir(ck) else []
    if not have:
        raise InputError(f"{run_dir} has no checkpoint to read a population from")
    g = have[-1] if generation is None else generation
    if g not in have:
        raise InputError(f"{run_dir} has no checkpoint of generation {g} (it has {', '.join(map(str, have))})")
    genomes = np.asarray(checkpoint.load(ck, g)["state"]["pop"]["genomes"])  # [runs, mu, G]
    ev = make_evaluator(cfg.robot, cfg.object, "native", threads=threads or cfg.threads,
                        interpolation=cfg.interpolation, options=cfg.scene_options())
    R, mu = genomes.shape[:2]
    flat = genomes.reshape(R * mu, -1)
    rec, tg = ev.records(flat)
    c = jax.device_get(batch_clauses(rec, np.asarray(tg), ev.scene.n_steps, ev.scene.options.timestep))
    names = [*CLAUSES, "success", "touched", *END_PARTS]
    seeds = cfg.seed + np.arange(R) % cfg.seeds
    per = {int(seeds[i]): {k: float(np.asarray(c[k]).reshape(R, mu)[i].mean()) for k in names} for i in range(R)}
    return {"generation": int(g), "robot": cfg.robot, "object": cfg.object, "clauses": names, "seeds": per,
            "all": {k: float(np.mean(c[k])) for k in names}}


def format_table(res: dict) -> str:
    """The shares as a markdown table, one column a seed and one for all."""
    seeds = list(res["seeds"])
    head = f"{res['robot']} + {res['object']}, population of generation {res['generation']} (share passing)"
    lines = [head, "", "| clause | " + " | ".join(f"seed {s}" for s in seeds) + " | all |",
             "|---|" + "---|" * (len(seeds) + 1)]
    for k in res["clauses"]:
        lines.append(f"| {k} | " + " | ".join(f"{100 * res['seeds'][s][k]:.0f} %" for s in seeds)
                     + f" | {100 * res['all'][k]:.1f} % |")
    return "\n".join(lines)
