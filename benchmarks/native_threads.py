"""Why the native backend's C rollouts scale worse with threads than raw ``mujoco.rollout``: the same
controls through ``mujoco.rollout`` in several variants, each at several thread counts, all in
alternating rounds of one process.

Variants:
  plain         the plain scene (no sensors), outputs allocated by each call (what ``nsmbs bench`` calls raw);
  plain-reuse   the plain scene, output arrays allocated once and reused (no fresh pages to fault in);
  plain-fresh   the plain scene, each episode its own call on a freshly reset ``MjData`` from a pool of
                Python threads (``bench.raw_fresh_rollout``: what ``nsmbs bench`` calls raw fresh);
  sensor        the model the evaluator's C threads step (``NativeEvaluator.sim_model``: the scene with
                the record's contact and frame sensors, and its contact pairs listed on Kuka and
                Baxter), outputs allocated by each call;
  sensor-reuse  the sensor scene, output arrays reused;
  sensor-pool   the sensor scene, output arrays reused and a thread pool kept across calls;
  evaluator     what the native backend runs (``NativeEvaluator.rollout``: that model, one episode per
                ``mujoco.rollout`` call on a freshly reset ``MjData`` from a pool of Python threads, each
                thread computing its episode's object-origin, actuator-force and clock columns from the
                recorded state);
  evaluation    a whole native evaluation of the genomes (``Evaluator.__call__``: controls, that rollout,
                the record's parse and the outcome), what ``nsmbs bench`` times as ours.

Each row: median seconds, speed-up over the same variant on one thread, and the median ratio to
``plain`` at the same thread count (above 1 is faster than raw).

    python benchmarks/native_threads.py kuka_iiwa14/cube --batch 64 --threads 1 2 4 8 --repeats 5
    python benchmarks/native_threads.py kuka_iiwa14/cube --variants plain plain-fresh evaluator --json rows.json

``--json`` writes the rows (with each variant's per-round times, the machine and mujoco's version).
"""
import argparse
import statistics

import mujoco
import numpy as np
from mujoco import rollout as mj_rollout

from nsmbs_jax.bench import alternating, device_label, pair_ratio, raw_fresh_rollout, raw_rollout, write_rows
from nsmbs_jax.evaluate import make_evaluator

VARIANTS = ("plain", "plain-reuse", "plain-fresh", "sensor", "sensor-reuse", "sensor-pool", "evaluator", "evaluation")


def timers(genomes, ctrl, threads, scene_key, variants=VARIANTS):
    ev = make_evaluator(*scene_key.split("/"), "native", threads=threads)
    B, N, _ = ctrl.shape
    init = np.repeat(ev._native.initial_state[None], B, 0)
    out = {}
    for name in [v for v in variants if v not in ("evaluator", "evaluation")]:
        model = ev.scene.model if name.startswith("plain") else ev._native.sim_model  # the model our C threads step
        if name == "plain-fresh":
            out[name] = raw_fresh_rollout(model, init, ctrl, threads)
            continue
        kw = {}
        if name.endswith(("reuse", "pool")):
            nstate = mujoco.mj_stateSize(model, mujoco.mjtState.mjSTATE_FULLPHYSICS)
            kw = dict(state=np.zeros((B, N, nstate)), sensordata=np.zeros((B, N, model.nsensordata)))
        # a thread pool of its own for "pool", kept across calls (rollout()'s persistent_pool is one
        # global pool, restarted whenever the thread count changes, as it does from row to row here)
        if name.endswith("pool"):
            kw["run"] = mj_rollout.Rollout(nthread=threads if threads > 1 else 0).rollout
        out[name] = raw_rollout(model, init, ctrl, threads, **kw)
    if "evaluator" in variants:
        out["evaluator"] = lambda: ev._native.rollout(ctrl)
    if "evaluation" in variants:
        out["evaluation"] = lambda: ev(genomes)
    return out


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("scene")
    p.add_argument("--batch", type=int, default=64)
    p.add_argument("--threads", type=int, nargs="+", default=[1, 2])
    p.add_argument("--repeats", type=int, default=5)
    p.add_argument("--variants", nargs="+", choices=VARIANTS, default=list(VARIANTS),
                   help="which to time (plain always, the ratios' reference)")
    p.add_argument("--json", help="write the rows to this file")
    a = p.parse_args(argv)
    ev = make_evaluator(*a.scene.split("/"), "native", threads=1)
    g = np.random.default_rng(0).uniform(-1, 1, (a.batch, ev.genome_size))
    ctrl = np.ascontiguousarray(np.asarray(ev.controls(g)[0]), dtype=np.float64)
    print(f"{a.scene}: batch {a.batch}, {ctrl.shape[1]} steps, nsensordata {ev._native.model.nsensordata}, "
          f"nstate {mujoco.mj_stateSize(ev.scene.model, mujoco.mjtState.mjSTATE_FULLPHYSICS)}", flush=True)
    variants = [v for v in VARIANTS if v == "plain" or v in a.variants]
    fns = {th: timers(g, ctrl, th, a.scene, variants) for th in a.threads}
    flat = [(th, name) for th in a.threads for name in variants]
    for f in fns.values():  # one call each first: thread pools, first-touch of reused buffers
        for fn in f.values():
            fn()
    times = dict(zip(flat, alternating([fns[th][name] for th, name in flat], a.repeats)))
    one = a.threads[0]
    print(f"| variant | threads | s | speed-up over {one} thread(s) | ratio to plain |\n|---|---|---|---|---|")
    rows, device = [], device_label()
    for th, name in flat:
        t = times[th, name]
        row = dict(scene=a.scene, batch=a.batch, steps=int(ctrl.shape[1]), variant=name, threads=th,
                   median_s=statistics.median(t), speedup_over_first_threads=pair_ratio(times[one, name], t),
                   ratio_to_plain=pair_ratio(times[th, "plain"], t), round_s=list(t), device=device,
                   mujoco=mujoco.__version__)
        rows.append(row)
        print(f"| {name} | {th} | {row['median_s']:.3f} | {row['speedup_over_first_threads']:.2f} | "
              f"{row['ratio_to_plain']:.3f} |", flush=True)
    if a.json:
        write_rows(a.json, rows)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
