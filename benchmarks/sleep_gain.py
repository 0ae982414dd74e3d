"""What MuJoCo's sleeping (``SceneOptions.sleep``, on by default on the CPU) buys and what it changes,
scene by scene, on the native backend:

- speed: whole evaluations per second with sleeping on and off, timed interleaved in one process
  (the gain is the median of the per-round ratios), on uniform random genomes (what a search's
  first generations look like: the object is rarely touched) and on genomes scattered around the
  scene's fixture grasp (``N(good, sigma)``, clipped: most of them touch the object);
- outcomes: on the scattered genomes, how many successes each setting finds and how many episodes
  change outcome between them (these genomes sit on the edge of a grasp, where any small change of
  the physics flips some).

    python benchmarks/sleep_gain.py --scenes kuka_iiwa14/cube baxter/mug --batch 64 --repeats 4
    python benchmarks/sleep_gain.py --json sleep.json          (every scene with a fixture)
"""
import argparse
import json
import os
import statistics
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "tests"))


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--scenes", nargs="*", help="ROBOT/OBJECT (default: every scene with a grasp fixture)")
    p.add_argument("--batch", type=int, default=64)
    p.add_argument("--threads", type=int, default=1)
    p.add_argument("--repeats", type=int, default=4, help="interleaved rounds of the timing")
    p.add_argument("--sigma", type=float, default=0.08, help="spread of the genomes around the fixture grasp")
    p.add_argument("--json")
    a = p.parse_args(argv)
    import nsmbs_jax  # noqa: F401
    from helpers import FIXTURES

    from nsmbs_jax.bench import device_label, alternating, pair_ratio, write_rows
    from nsmbs_jax.evaluate import make_evaluator
    from nsmbs_jax.scenes import SceneOptions
    rows = []
    for key in a.scenes or sorted(FIXTURES):
        r, o = key.split("/")
        on = make_evaluator(r, o, "native", threads=a.threads)
        off = make_evaluator(r, o, "native", threads=a.threads, options=SceneOptions(sleep=False))
        rng = np.random.default_rng(0)
        uniform = rng.uniform(-1, 1, (a.batch, on.genome_size))
        row = {"scene": key, "batch": a.batch, "threads": a.threads, "device": device_label()}
        sets = {"uniform": uniform}
        if key in FIXTURES:
            good = np.asarray(FIXTURES[key]["good"])
            sets["near_grasp"] = np.clip(good + rng.normal(0, a.sigma, (a.batch, on.genome_size)), -1, 1)
        for name, g in sets.items():
            on(g[:2]), off(g[:2])  # warm the jitted controls and outcome
            t_on, t_off = alternating([lambda: on(g), lambda: off(g)], a.repeats)
            row[f"{name}_evals_per_s_sleep"] = a.batch / statistics.median(t_on)
            row[f"{name}_evals_per_s_awake"] = a.batch / statistics.median(t_off)
            row[f"{name}_gain"] = pair_ratio(t_off, t_on)
        if "near_grasp" in sets:
            x, y = on(sets["near_grasp"]), off(sets["near_grasp"])
            sx, sy = np.asarray(x.success), np.asarray(y.success)
            db1 = np.abs(np.asarray(x.components[:, :3]) - np.asarray(y.components[:, :3])).max(-1)
            row.update(near_touched=int(np.asarray(y.touched).sum()), near_success_sleep=int(sx.sum()),
                       near_success_awake=int(sy.sum()), near_flips=int((sx != sy).sum()),
                       near_b1_median_mm=float(np.median(db1) * 1e3))
        rows.append(row)
        print(json.dumps(row), flush=True)
        if a.json:
            write_rows(a.json, rows)
    print("\n| scene | uniform: evals/s awake -> asleep (gain) | near grasp: gain | near grasp: touched, successes awake / asleep, flips |")
    print("|---|---|---|---|")
    for w in rows:
        near = (f"{w['near_grasp_gain']:.2f}x", f"{w['near_touched']}/{a.batch}, {w['near_success_awake']} / "
                f"{w['near_success_sleep']}, {w['near_flips']}") if "near_grasp_gain" in w else ("-", "-")
        print(f"| {w['scene']} | {w['uniform_evals_per_s_awake']:.1f} -> {w['uniform_evals_per_s_sleep']:.1f} "
              f"({w['uniform_gain']:.2f}x) | {near[0]} | {near[1]} |")
    if rows:
        print(f"\nmedian gain: uniform {statistics.median(w['uniform_gain'] for w in rows):.2f}x"
              + (f", near grasp {statistics.median(w['near_grasp_gain'] for w in rows if 'near_grasp_gain' in w):.2f}x"
                 if any("near_grasp_gain" in w for w in rows) else ""))
    return 0


if __name__ == "__main__":
    sys.exit(main())
