"""Where ours loses to raw ``mujoco.rollout`` on the native backend: the per-step sensors (in C) and
everything else of ours (controls, parsing, outcome). Rounds in alternating order, medians of the
per-round ratios (``nsmbs_jax.bench.alternating`` / ``pair_ratio``), and the medians in seconds of
the parts that run once per batch on one Python thread (the sensor parse and the outcome), which
weigh more the more threads the rollouts get.

    python benchmarks/overhead_split.py kuka_iiwa14/cube kuka_iiwa14/mug baxter/pin [--batch 8] [--repeats 8] [--threads 1 2]
"""
import argparse
import statistics

import jax
import numpy as np

from nsmbs_jax.bench import alternating, pair_ratio, raw_rollout
from nsmbs_jax.evaluate import make_evaluator


def split(scene_key, batch, repeats, threads=1):
    ev = make_evaluator(*scene_key.split("/"), "native", threads=threads)
    g = np.random.default_rng(0).uniform(-1, 1, (batch, ev.genome_size))
    ctrl, tg = ev.controls(g)
    ctrl = np.ascontiguousarray(np.asarray(ctrl), dtype=np.float64)
    init = np.repeat(ev._native.initial_state[None], batch, 0)

    def raw(model):
        return raw_rollout(model, init, ctrl, threads)

    ev(g)  # warm the jitted control/outcome functions
    sd = raw(ev._native.model)()[1]
    rec = ev._native.parse(sd)
    plain, sensors, full, parse, outcome = alternating(
        [raw(ev.scene.model), raw(ev._native.model), lambda: ev(g), lambda: ev._native.parse(sd),
         lambda: jax.block_until_ready(ev._in_chunks(ev._outcome, rec, np.asarray(tg)))], repeats)
    return (pair_ratio(plain, sensors), pair_ratio(plain, full), statistics.median(full), statistics.median(parse),
            statistics.median(outcome))


if __name__ == "__main__":
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("scenes", nargs="+")
    p.add_argument("--batch", type=int, default=8)
    p.add_argument("--repeats", type=int, default=8)
    p.add_argument("--threads", type=int, nargs="+", default=[1])
    a = p.parse_args()
    for sc in a.scenes:
        for th in a.threads:
            r1, r2, full, parse, outcome = split(sc, a.batch, a.repeats, th)
            print(f"{sc} threads {th}: raw/sensor-rollout {r1:.3f}  raw/full-evaluator {r2:.3f}  evaluation {full:.3f} s,"
                  f" of which on one thread: parse {parse:.3f} s, outcome {outcome:.3f} s ({100 * (parse + outcome) / full:.1f} %)",
                  flush=True)
