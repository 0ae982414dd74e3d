"""How closely the ``warp`` backend meets the native one: each fixture's known-good grasp, its near
miss and ``--neighbours`` perturbed copies of the grasp (where an outcome flips most easily), run by
both backends in one process; per fixture, the episodes whose success differs and how far the
object's final position (b1) lies from native's.

    python benchmarks/warp_parity.py --fixtures kuka_iiwa14/cube baxter/mug --neighbours 6
    NSMBS_WARP_BOX_BOX=gjk python benchmarks/warp_parity.py ...     # MuJoCo Warp's own box-box collider

Runs on Warp's CPU device where there is no GPU (about 20 s a fixture at 8 episodes on 2 cores).
Native runs MuJoCo's C physics in float64, MuJoCo Warp float32, so b1 may differ by float noise;
a flip or a centimetre is a different episode.
"""
import argparse
import json
import os
import sys
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "tests"))


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--fixtures", nargs="+", default=["kuka_iiwa14/cube", "baxter/mug", "kuka_iiwa14/gamepad"])
    p.add_argument("--neighbours", type=int, default=6, help="perturbed copies of each good grasp")
    p.add_argument("--sigma", type=float, default=0.01, help="their Gaussian noise")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--json", help="also write one row per fixture here")
    a = p.parse_args(argv)
    import nsmbs_jax  # noqa: F401
    from helpers import FIXTURES

    from nsmbs_jax.bench import write_rows
    from nsmbs_jax.errors import InputError
    from nsmbs_jax.evaluate import make_evaluator
    from nsmbs_jax.rollout.warp_backend import box_box

    rng = np.random.default_rng(a.seed)
    collider, rows = box_box(), []
    for key in a.fixtures:
        if key not in FIXTURES:
            raise InputError(f"no fixture {key} (known: {', '.join(sorted(FIXTURES))})")
        f = FIXTURES[key]
        good = np.asarray(f["good"], np.float32)
        near = np.clip(good + a.sigma * rng.normal(size=(a.neighbours, good.size)), -1, 1)
        g = np.concatenate([good[None], np.asarray(f["near_miss"], np.float32)[None], near]).astype(np.float32)
        r, o = key.split("/")
        out, secs = {}, {}
        for backend in ("native", "warp"):
            t = time.perf_counter()
            out[backend] = make_evaluator(r, o, backend, threads=2, chunk=len(g))(g)
            secs[backend] = time.perf_counter() - t
        sn, sw = (np.asarray(out[b].success).tolist() for b in ("native", "warp"))
        b1 = np.abs(np.asarray(out["warp"].components[:, :3]) - np.asarray(out["native"].components[:, :3])).max(axis=1)
        row = {"fixture": key, "box_box": collider, "episodes": len(g), "flips": int(sum(x != y for x, y in zip(sn, sw))),
               "native_success": sn, "warp_success": sw, "b1_diff_mm": [round(1e3 * float(x), 1) for x in b1],
               "seconds": secs}
        rows.append(row)
        print(json.dumps(row), flush=True)
    print("\n| fixture | box-box | episodes | success differs | b1 within 1 mm | largest b1 difference (mm) |")
    print("|---|---|---|---|---|---|")
    for w in rows:
        d = w["b1_diff_mm"]
        print(f"| {w['fixture']} | {w['box_box']} | {w['episodes']} | {w['flips']} | {sum(x <= 1 for x in d)} | {max(d)} |")
    if a.json:
        write_rows(a.json, rows)
    return 0


if __name__ == "__main__":
    sys.exit(main())
