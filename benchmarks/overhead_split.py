"""Where ours loses to raw ``mujoco.rollout`` on the native backend: the C rollout of the model our
evaluator steps (the lean sensor model, with the contact pairs listed on Kuka and Baxter:
``NativeEvaluator.sim_model``; raw runs the scene as built, so this ratio can pass 1) and everything else of ours
(controls, the object-origin, actuator-force and clock columns from the state, parsing, outcome). Rounds in
alternating order, medians of the per-round ratios (``nsmbs_jax.bench.alternating`` / ``pair_ratio``),
and the medians in seconds of the parts that run once per batch on one Python thread (the state
columns, the sensor parse and the outcome), which weigh more the more threads the rollouts get.
``all sensors in C`` times the record's full sensor model instead (what the evaluator ran before
session 16).

    python benchmarks/overhead_split.py kuka_iiwa14/cube kuka_iiwa14/mug baxter/pin [--batch 8] [--repeats 8] [--threads 1 2]
"""
import argparse
import statistics

import jax
import numpy as np

from nsmbs_jax.bench import alternating, pair_ratio, raw_rollout
from nsmbs_jax.evaluate import make_evaluator
from nsmbs_jax.rollout import sensors


def split(scene_key, batch, repeats, threads=1):
    ev = make_evaluator(*scene_key.split("/"), "native", threads=threads)
    nat = ev._native
    g = np.random.default_rng(0).uniform(-1, 1, (batch, ev.genome_size))
    ctrl, tg = ev.controls(g)
    ctrl = np.ascontiguousarray(np.asarray(ctrl), dtype=np.float64)
    init = np.repeat(nat.initial_state[None], batch, 0)

    def raw(model):
        return raw_rollout(model, init, ctrl, threads)

    ev(g)  # warm the jitted control/outcome functions
    state = raw(nat.sim_model)()[0]
    sd = nat.rollout(ctrl)
    rec = nat.parse(sd)
    lean = nat._lean
    columns = (lambda c=sensors.StateColumns(nat.model): c(ctrl, state, nat.initial_state)) if lean else (lambda: None)
    plain, sim, allc, full, cols, parse, outcome = alternating(
        [raw(ev.scene.model), raw(nat.sim_model), raw(nat.model), lambda: ev(g), columns, lambda: nat.parse(sd),
         lambda: jax.block_until_ready(ev._in_chunks(ev._outcome, rec, np.asarray(tg)))], repeats)
    return {"raw/evaluator's C rollout": pair_ratio(plain, sim), "raw/all sensors in C": pair_ratio(plain, allc),
            "raw/full evaluator": pair_ratio(plain, full), "evaluation_s": statistics.median(full),
            "state columns_s": statistics.median(cols), "parse_s": statistics.median(parse),
            "outcome_s": statistics.median(outcome)}


if __name__ == "__main__":
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("scenes", nargs="+")
    p.add_argument("--batch", type=int, default=8)
    p.add_argument("--repeats", type=int, default=8)
    p.add_argument("--threads", type=int, nargs="+", default=[1])
    a = p.parse_args()
    for sc in a.scenes:
        for th in a.threads:
            r = split(sc, a.batch, a.repeats, th)
            one = r["state columns_s"] + r["parse_s"] + r["outcome_s"]
            print(f"{sc} threads {th}: " + "  ".join(f"{k} {v:.3f}" for k, v in r.items())
                  + f"  (one-thread parts {100 * one / r['evaluation_s']:.1f} % of the evaluation)", flush=True)
