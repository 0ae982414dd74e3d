"""What a cheaper physics setting costs in fidelity: each robot x object grasp fixture (a known-good
grasp and its near miss, ``tests/fixtures/grasps.json``) run with the reference options and with
each variant, on the native backend (MuJoCo's C solver, the same physics the GPU backends run).

    python benchmarks/solver_fidelity.py --variant 6/6 --variant 4/10 --variant dt0.01

A variant is ``ITER/LS`` (solver and line-search iterations), ``dtSECONDS`` (timestep), ``awake``
(MuJoCo's sleeping off; the reference has it on, as every CPU scene does) or several joined with
``+`` (``dt0.01+6/6``). For each fixture it prints whether success/failure of both
genomes is the reference's and how far the object's final position (b1) moved; the last line counts
the good grasps each variant keeps. A variant that loses good grasps changes what the search finds.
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
        else:
            it, ls = part.split("/")
            kw.update(iterations=int(it), ls_iterations=int(ls))
    return SceneOptions(**kw)


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--variant", action="append", required=True, help="ITER/LS, dtSECONDS, awake, or several joined by +")
    p.add_argument("--threads", type=int, default=2)
    a = p.parse_args(argv)
    import nsmbs_jax  # noqa: F401
    from helpers import FIXTURES, fixture_genomes

    from nsmbs_jax.evaluate import make_evaluator
    variants = {v: parse_variant(v) for v in a.variant}
    kept = {v: 0 for v in variants}
    print("| fixture | " + " | ".join(variants) + " |")
    print("|---|" + "---|" * len(variants))
    for key in FIXTURES:
        r, o = key.split("/")
        g = fixture_genomes(key)
        ref = make_evaluator(r, o, "native", threads=a.threads)(g)
        cells = []
        for v, opt in variants.items():
            out = make_evaluator(r, o, "native", options=opt, threads=a.threads)(g)
            same = np.asarray(out.success).tolist() == np.asarray(ref.success).tolist()
            kept[v] += bool(out.success[0])
            db1 = float(np.abs(np.asarray(out.components[:, :3]) - np.asarray(ref.components[:, :3])).max())
            cells.append(f"{'same' if same else '**differs**'}, b1 {db1 * 1000:.1f} mm")
        print(f"| {key} | " + " | ".join(cells) + " |", flush=True)
    print("| good grasps kept | " + " | ".join(f"{kept[v]}/{len(FIXTURES)}" for v in variants) + " |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
