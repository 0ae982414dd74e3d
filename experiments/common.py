"""Shared command line of the experiment scripts: --generations --seeds --backend --out --quick."""
from __future__ import annotations

import argparse
import json
import os
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

from nsmbs_jax.runs import RunConfig, sweep  # noqa: E402
from nsmbs_jax.search import ALGORITHMS, SearchConfig  # noqa: E402

QUICK = dict(generations=3, seeds=2, mu=12, lam=6, k=3)

ALGOS = tuple(ALGORITHMS)  # nsmbs, nsmbs-no-b2, nsmbs-no-b3, ns, map-elites, random, random-ea

#: the paper's experiments: (robot, object, algorithm) cells, the paper's budget (generations, seeds)
#: and, by robot, RunConfig fields that differ from the scene defaults. Pepper's hand links have
#: Bullet's default 0.5 in the reference (a mug contact of 0.25) and 1.0 in the scene, which keeps a
#: known Pepper + cube grasp, and its fingers press as Bullet's position motors do, far under their
#: caps, where the scene's servos reach them: §V-A's Pepper runs with the reference's friction and
#: motors (docs/fidelity.md).
EXPERIMENTS = {
    "multi_robot": dict(section="§V-A", cells=[(r, "mug", "nsmbs") for r in ("baxter", "pepper", "kuka_iiwa14")],
                        generations=1000, seeds=10, options={"pepper": {"hand_friction": 0.5, "gripper_motors": "bullet"}}),
    "comparison": dict(section="§V-B", cells=[("baxter", "mug", a) for a in ALGOS], generations=2000, seeds=20),
    "objects": dict(section="§V-C", cells=[("baxter", o, "nsmbs") for o in ("cube", "sphere", "mug", "pin", "gamepad")],
                    generations=1000, seeds=10),
}


def parse(description, generations, seeds):
    p = argparse.ArgumentParser(description=description)
    p.add_argument("--generations", type=int, default=generations)
    p.add_argument("--seeds", type=int, default=seeds)
    p.add_argument("--backend", default=None, help="native, mjx or warp (default: warp where warp-lang is installed with an accelerator, else mjx with one, else native)")
    p.add_argument("--threads", type=int, default=None)
    p.add_argument("--out", default=None)
    p.add_argument("--quick", action="store_true", help=f"a smoke run: {QUICK}")
    p.add_argument("--overwrite", action="store_true")
    return p.parse_args()


def configs(args, cells, options=None):
    """RunConfigs for (robot, object, algo) cells with the paper's sizes, or the quick ones; ``options``:
    RunConfig fields by robot (an experiment's ``options``)."""
    q = args.quick
    search = dict(mu=QUICK["mu"], lam=QUICK["lam"], k=QUICK["k"], archive_size=200, archive_add=3, me_cells=50) if q else {}
    gens = QUICK["generations"] if q else args.generations
    seeds = QUICK["seeds"] if q else args.seeds
    return [RunConfig(robot=r, object=o, algo=a, seeds=seeds, generations=gens, backend=args.backend, threads=args.threads,
                      checkpoint_every=max(1, min(50, gens)), search=SearchConfig(algo=a, **search),
                      **(options or {}).get(r, {})) for r, o, a in cells]


def execute(name, args, cells, options=None):
    out = args.out or os.path.join("runs", name + ("-quick" if args.quick else ""))
    t = time.time()
    summaries = sweep(configs(args, cells, options), out, overwrite=args.overwrite)
    from nsmbs_jax.report.figures import report
    dirs = [os.path.join(out, f"{r}-{o}-{a}") for r, o, a in cells]
    paths = report(dirs, os.path.join(out, "report"))
    print(f"\n{name}: {len(cells)} conditions in {time.time() - t:.0f} s -> {out}")
    print(open(os.path.join(out, "report", "table.md")).read())
    with open(os.path.join(out, "summaries.json"), "w") as fh:
        json.dump(summaries, fh, indent=1)
    return summaries, paths
