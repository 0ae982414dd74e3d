"""Where ours loses to raw ``mujoco.rollout`` on the native backend: the per-step sensors (in C) and
everything else of ours (controls, parsing, outcome). Rounds in alternating order, medians of the
per-round ratios (``nsmbs_jax.bench.alternating`` / ``pair_ratio``).

    python benchmarks/overhead_split.py kuka_iiwa14/cube kuka_iiwa14/mug baxter/pin [--batch 8] [--repeats 8]
"""
import argparse

import jax.numpy as jnp
import mujoco
import numpy as np
from mujoco import rollout as mj_rollout

from nsmbs_jax.bench import alternating, pair_ratio
from nsmbs_jax.evaluate import make_evaluator


def split(scene_key, batch, repeats):
    ev = make_evaluator(*scene_key.split("/"), "native", threads=1)
    g = np.random.default_rng(0).uniform(-1, 1, (batch, ev.genome_size))
    ctrl = np.ascontiguousarray(np.asarray(ev._controls(jnp.asarray(g))[0]), dtype=np.float64)
    init = np.repeat(ev._native.initial_state[None], batch, 0)

    def raw(model):
        data = [mujoco.MjData(model)]
        return lambda: mj_rollout.rollout(model, data, init, ctrl, initial_warmstart=np.zeros((batch, model.nv)))

    ev(g)  # warm the jitted control/outcome functions
    plain, sensors, full = alternating([raw(ev.scene.model), raw(ev._native.model), lambda: ev(g)], repeats)
    return pair_ratio(plain, sensors), pair_ratio(plain, full)


if __name__ == "__main__":
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("scenes", nargs="+")
    p.add_argument("--batch", type=int, default=8)
    p.add_argument("--repeats", type=int, default=8)
    a = p.parse_args()
    for sc in a.scenes:
        r1, r2 = split(sc, a.batch, a.repeats)
        print(f"{sc}: raw/sensor-rollout {r1:.3f}  raw/full-evaluator {r2:.3f}", flush=True)
