"""What a cheaper physics setting costs in fidelity: each robot x object grasp fixture (a known-good
grasp and its near miss, ``tests/fixtures/grasps.json``) run with the reference options and with
each variant, on the native backend (MuJoCo's C solver, the same physics the GPU backends run).

    python benchmarks/solver_fidelity.py --variant 6/6 --variant 4/10 --variant dt0.01

A variant is ``ITER/LS`` (solver and line-search iterations), ``dtSECONDS`` (timestep), ``awake``
(MuJoCo's sleeping off; the reference has it on, as every CPU scene does), ``euler`` (the Euler
integrator; the reference is implicitfast) or several joined with ``+`` (``dt0.01+6/6``). For each
fixture it prints whether success/failure of both genomes is the reference's and how far the object's final position (b1) moved; the last line counts
the good grasps each variant keeps. A variant that loses good grasps changes what the search finds.

Two genomes a scene are a thin test. ``--neighbours N`` adds N genomes around each good grasp
(the grasp plus Gaussian noise of ``--sigma``, clipped to [-1, 1]; ``--seed`` picks them): a mix of
grasps and misses near the boundary between them, where a coarser setting is most likely to flip
the outcome. A second table then gives, for each fixture and variant, how many neighbours keep the
reference's success/failure, the successes under each, and the median b1 shift:

    python benchmarks/solver_fidelity.py --variant dt0.01 --variant dt0.0075 --neighbours 64
"""
import argparse
import os
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "tests"))


def parse_variant(text):
    from nsmbs_jax.scenes import SceneOptions
    kw = {}
    for part in text.split("+"):
        if part.startswith("dt"):
            kw["timestep"] = float(part[2:])
        elif part == "awake":
            kw["sleep"] = False
        elif part == "euler":
            kw["integrator"] = "euler"
        else:
            it, ls = part.split("/")
            kw.update(iterations=int(it), ls_iterations=int(ls))
    return SceneOptions(**kw)


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--variant", action="append", required=True, help="ITER/LS, dtSECONDS, awake, euler, or several joined by +")
    p.add_argument("--threads", type=int, default=2)
    p.add_argument("--neighbours", type=int, default=0, help="genomes around each good grasp (0: none)")
    p.add_argument("--sigma", type=float, default=0.01, help="their Gaussian noise")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--fixtures", nargs="+", help="only these fixtures (robot/object)")
    p.add_argument("--json", help="also write one row per fixture and variant here")
    a = p.parse_args(argv)
    import nsmbs_jax  # noqa: F401
    from helpers import FIXTURES, fixture_genomes

    from nsmbs_jax.evaluate import make_evaluator
    variants = {v: parse_variant(v) for v in a.variant}
    keys = a.fixtures or list(FIXTURES)
    unknown = sorted(set(keys) - set(FIXTURES))
    if unknown:
        p.error(f"no fixture {', '.join(unknown)} (fixtures: {', '.join(FIXTURES)})")
    if a.neighbours < 0 or a.sigma <= 0:
        p.error("--neighbours must be >= 0 and --sigma > 0")
    from nsmbs_jax.bench import write_rows
    kept = {v: 0 for v in variants}
    near, rows = {}, []
    print("| fixture | " + " | ".join(variants) + " |")
    print("|---|" + "---|" * len(variants))
    rng = np.random.default_rng(a.seed)
    for key in keys:
        r, o = key.split("/")
        g = fixture_genomes(key)
        if a.neighbours:
            g = np.concatenate([g, np.clip(g[0] + a.sigma * rng.standard_normal((a.neighbours, g.shape[1])), -1, 1)])
        ref = make_evaluator(r, o, "native", threads=a.threads)(g)
        cells = []
        for v, opt in variants.items():
            row = dict(fixture=key, variant=v, sigma=a.sigma, seed=a.seed,
                       **compare(ref, make_evaluator(r, o, "native", options=opt, threads=a.threads)(g)))
            rows.append(row)
            near[key, v] = row
            kept[v] += row["good_kept"]
            cells.append(f"{'same' if row['same'] else '**differs**'}, b1 {row['b1_shift_mm']:.1f} mm")
            if a.json:
                write_rows(a.json, rows)
        print(f"| {key} | " + " | ".join(cells) + " |", flush=True)
    print("| good grasps kept | " + " | ".join(f"{kept[v]}/{len(keys)}" for v in variants) + " |")
    if a.neighbours:
        print(f"\n{a.neighbours} neighbours of each good grasp (sigma {a.sigma}, seed {a.seed}): neighbours that keep the"
              " reference's outcome, successes (reference -> variant), median b1 shift")
        print("\n| fixture | " + " | ".join(variants) + " |")
        print("|---|" + "---|" * len(variants))
        counts = ("neighbours_same", "neighbours", "reference_successes", "variant_successes")
        for key in keys:
            print(f"| {key} | " + " | ".join("{}/{} same, {} -> {}, b1 {:.1f} mm".format(
                *(near[key, v][c] for c in counts), near[key, v]["b1_median_shift_mm"]) for v in variants) + " |")
        tot = {v: [sum(near[k, v][c] for k in keys) for c in counts] for v in variants}
        print("| all | " + " | ".join(f"{t[0]}/{t[1]} same ({100 * t[0] / t[1]:.1f} %), {t[2]} -> {t[3]}"
                                      for t in tot.values()) + " |")
    return 0


def compare(ref, out):
    """One fixture's outcomes under a variant against the reference's: for its two genomes (good grasp,
    near miss) whether both keep their success/failure, whether the good grasp still grasps, and the
    largest b1 shift; for the neighbours after them (if any) how many keep their outcome, the successes
    under each, and the median b1 shift (None without neighbours). Shifts in mm."""
    rs, vs = np.asarray(ref.success), np.asarray(out.success)
    db1 = 1000 * np.abs(np.asarray(out.components[:, :3]) - np.asarray(ref.components[:, :3])).max(axis=1)
    n = rs[2:]
    return dict(same=bool((rs[:2] == vs[:2]).all()), good_kept=bool(vs[0]), b1_shift_mm=float(db1[:2].max()),
                neighbours=len(n), neighbours_same=int((n == vs[2:]).sum()), reference_successes=int(n.sum()),
                variant_successes=int(vs[2:].sum()), b1_median_shift_mm=float(np.median(db1[2:])) if len(n) else None)


if __name__ == "__main__":
    sys.exit(main())
