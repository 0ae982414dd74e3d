"""Paper §VI: which simulated grasps survive perturbation, object by object, beside the real Baxter.

Scores the repertoires of the objects experiment (the run folders ``objects.py`` writes, Baxter with
the cube, sphere, mug, pin and gamepad) with ``nsmbs robustness`` and sets each object's mean
robustness beside the paper's real-robot transfer ranking (§V-C: the mug highest at 30 % of sampled
grasps, then the cube, the sphere, and the gamepad and the pin lowest at 8 %), with Spearman's rho
over the five objects.

    python experiments/robustness.py runs/objects [--trials 20] [--sample 200] [--preset reference] [--seed 0]

Writes ``robustness_vs_transfer.json`` and ``robustness_vs_transfer.md`` into the objects folder.
"""
import argparse
import json
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

#: the paper's order of real-world transfer (1: best); the gamepad and the pin tie at 8 %
TRANSFER_RANK = {"mug": 1, "cube": 2, "sphere": 3, "gamepad": 4.5, "pin": 4.5}


def compare(means: dict) -> dict:
    """Spearman's rho between the objects' mean robustness and the paper's transfer order."""
    from scipy.stats import spearmanr
    objs = [o for o in TRANSFER_RANK if means.get(o) is not None]
    if len(objs) < 3:
        return {"objects": objs, "rho": None, "p": None}
    res = spearmanr([means[o] for o in objs], [-TRANSFER_RANK[o] for o in objs])
    return {"objects": objs, "rho": float(res.statistic), "p": float(res.pvalue)}


def main(argv=None):
    from nsmbs_jax.errors import InputError
    from nsmbs_jax.robustness import PRESETS, robustness
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("objects_dir", help="the --out folder of experiments/objects.py")
    p.add_argument("--trials", type=int, default=20, help="perturbed re-runs per entry (the reference's 20)")
    p.add_argument("--sample", type=int, default=200, help="entries scored per object")
    p.add_argument("--preset", default="reference", choices=sorted(PRESETS))
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--threads", type=int, default=None)
    a = p.parse_args(argv)
    rows = {}
    for obj in TRANSFER_RANK:
        d = os.path.join(a.objects_dir, f"baxter-{obj}-nsmbs")
        if not os.path.isdir(d):
            print(f"{obj}: no run folder {d}", file=sys.stderr)
            continue
        try:
            r = robustness(d, trials=a.trials, seed=a.seed, sample=a.sample, perturbation=PRESETS[a.preset],
                           preset=a.preset, threads=a.threads)
        except InputError as exc:  # no grasp yet for this object
            print(f"{obj}: {exc}", file=sys.stderr)
            continue
        rows[obj] = {k: r[k] for k in ("entries", "repertoire", "mean", "share_at_least_0_5", "share_at_least_0_8",
                                       "by_style", "seconds", "episodes_per_s")}
    out = {"trials": a.trials, "sample": a.sample, "preset": a.preset, "seed": a.seed, "objects": rows,
           "transfer_rank": TRANSFER_RANK, "spearman": compare({o: r["mean"] for o, r in rows.items()})}
    with open(os.path.join(a.objects_dir, "robustness_vs_transfer.json"), "w") as fh:
        json.dump(out, fh, indent=1)
    lines = ["| object | entries scored (of) | mean robustness | robustness >= 0.8 | paper's transfer rank |", "|---|---|---|---|---|"]
    for o in TRANSFER_RANK:
        r = rows.get(o)
        lines.append(f"| {o} | " + (f"{r['entries']} ({r['repertoire']}) | {r['mean']:.3f} | {100 * r['share_at_least_0_8']:.1f} %"
                                    if r else "no repertoire | - | -") + f" | {TRANSFER_RANK[o]} |")
    s = out["spearman"]
    lines.append("")
    lines.append(f"Spearman's rho over {len(s['objects'])} objects: " + (f"{s['rho']:.2f} (p = {s['p']:.2f})" if s["rho"] is not None
                                                                         else "not computed (fewer than 3 objects)"))
    text = "\n".join(lines) + "\n"
    with open(os.path.join(a.objects_dir, "robustness_vs_transfer.md"), "w") as fh:
        fh.write(text)
    print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
