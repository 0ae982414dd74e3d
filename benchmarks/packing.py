"""Is a packed sweep faster than its runs one after another? The comparison experiment's conditions
(by default the seven algorithms on Baxter + mug, paper sizes) run as one pack (``sweep(...,
pack=True)``: one evaluation of all conditions' children a generation) and one by one
(``pack=False``), in alternating rounds of one process, each round in fresh folders. Target on one
GPU: packed at least 4x faster; the row also projects the full experiment (``--project-generations``).

    python benchmarks/packing.py --backend native --seeds 2 --generations 4 [--rounds 2] [--threads 2]
    python benchmarks/packing.py --backend warp --seeds 20 --generations 20 --rounds 1
        [--robot baxter --object mug] [--algos nsmbs ns ...] [--json out.json]

Per mode and round: the wall time of the sweep, and its generations' time (``timing.jsonl``'s
chunks after each run's first, which compiled it, so start-up and compiles are left out: at least
two chunks, so at least 2 generations on the native backend and 20 on MJX/Warp, whose chunks are 10
generations; packed:
the pack's chunks, one by one: the sum over runs). ``ratio`` is the median over rounds of one by
one / packed generation time; ``projected_minutes`` is ``project-generations`` times the packed
seconds a generation, at these seeds.
"""
from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, ".."))

def steady_seconds(out, packed):
    """Seconds a generation of the sweep in ``out`` after each run's first chunk (one by one: summed
    over the runs; packed: the pack's, which every member's timing line holds alike)."""
    per = []
    for d in sorted(os.listdir(out)):
        with open(os.path.join(out, d, "timing.jsonl")) as fh:
            t = json.loads(fh.readline())
        later = t["chunk_seconds"][1:]
        per.append(sum(s for _, s in later) / sum(n for n, _ in later))
    return max(per) if packed else sum(per)


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--robot", default="baxter")
    p.add_argument("--object", default="mug")
    p.add_argument("--algos", nargs="+", default=None, help="default: all seven (nsmbs_jax.search.ALGORITHMS)")
    p.add_argument("--backend", default=None, help="native, mjx or warp (default: the machine's default)")
    p.add_argument("--threads", type=int, default=None)
    p.add_argument("--seeds", type=int, default=2)
    p.add_argument("--generations", type=int, default=None,
                   help="at least two chunks, since the first compiles (default: 4 native, 20 MJX/Warp)")
    p.add_argument("--rounds", type=int, default=2)
    p.add_argument("--mu", type=int, default=None, help="population (default: the paper's)")
    p.add_argument("--lam", type=int, default=None, help="children a generation (default: the paper's)")
    p.add_argument("--project-generations", type=int, default=2000)
    p.add_argument("--json")
    a = p.parse_args(argv)

    import nsmbs_jax  # noqa: F401
    from nsmbs_jax.bench import device_label, write_rows
    from nsmbs_jax.evaluate import default_backend
    from nsmbs_jax.runs import RunConfig, sweep
    from nsmbs_jax.runs.runner import chunk_generations
    from nsmbs_jax.search import ALGORITHMS, SearchConfig

    a.algos = a.algos or list(ALGORITHMS)
    backend = a.backend or default_backend()
    chunk = chunk_generations(backend)
    a.generations = a.generations or max(4, 2 * chunk)
    if a.generations < 2 * chunk:
        p.error(f"--generations must be at least {2 * chunk} on {backend} (two chunks of {chunk}: the first compiles)")
    sizes = {k: v for k, v in (("mu", a.mu), ("lam", a.lam)) if v is not None}
    configs = [RunConfig(robot=a.robot, object=a.object, algo=g, seeds=a.seeds, generations=a.generations,
                         backend=backend, threads=a.threads, checkpoint_every=a.generations,
                         search=SearchConfig(algo=g, **sizes)) for g in a.algos]
    lam = configs[0].search.lam
    times = {"packed": [], "one_by_one": []}
    walls = {"packed": [], "one_by_one": []}
    for r in range(a.rounds):
        for mode in (("packed", "one_by_one") if r % 2 == 0 else ("one_by_one", "packed")):
            with tempfile.TemporaryDirectory() as tmp:
                t = time.perf_counter()
                sweep(configs, tmp, progress=False, pack=mode == "packed")
                walls[mode].append(time.perf_counter() - t)
                times[mode].append(steady_seconds(tmp, mode == "packed"))
            print(f"round {r} {mode}: {times[mode][-1]:.3f} s a generation, {walls[mode][-1]:.1f} s in all",
                  file=sys.stderr)
    ratios = sorted(b / p_ for p_, b in zip(times["packed"], times["one_by_one"]))
    packed_s = statistics.median(times["packed"])
    row = {"benchmark": "packing", "robot": a.robot, "object": a.object, "backend": backend, "threads": a.threads,
           "algos": list(a.algos), "seeds": a.seeds, "lam": lam, "episodes_per_generation": len(configs) * a.seeds * lam,
           "generations": a.generations, "rounds": a.rounds,
           "packed_s_per_generation": packed_s,
           "one_by_one_s_per_generation": statistics.median(times["one_by_one"]),
           "ratio": statistics.median(ratios), "ratio_min": ratios[0], "ratio_max": ratios[-1],
           "packed_wall_s": walls["packed"], "one_by_one_wall_s": walls["one_by_one"],
           "project_generations": a.project_generations,
           "projected_minutes": packed_s * a.project_generations / 60, "device": device_label()}
    print(json.dumps(row, indent=1))
    if a.json:
        write_rows(a.json, [row])


if __name__ == "__main__":
    main()
