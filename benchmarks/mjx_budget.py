"""What MJX's contact budget buys: the ``mjx`` backend's rollout (``rollout.mjx_backend.make_rollout``)
with the robot's ``contact_budget`` against the same rollout with a budget above every contact slot
(MJX's JAX implementation then keeps a slot for every point of every candidate pair), in alternating rounds of one process, at each batch size.

Each row: contact slots and constraint rows a world, median ms a step of the batch, physics steps/s,
and the speed-up of the budget over no budget (median of per-round ratios). ``--solver IT LS``
(repeatable) times both at each solver cap pair in turn (default: the scene's 20/10); 6/6 is the
cheapest pair that kept every fixture grasp (benchmarks/RESULTS.md, "Cheaper physics settings").
The JSON file is rewritten after each batch size, so a run cut short keeps what it measured.

    python benchmarks/mjx_budget.py --scenes kuka_iiwa14/cube kuka_iiwa14/mug --batches 16 --steps 50
    python benchmarks/mjx_budget.py --batches 4096 16384 --steps 200 --solver 20 10 --solver 6 6 --json out.json  # GPU
"""
import argparse
import dataclasses
import statistics
import time

import jax
import jax.numpy as jnp
import numpy as np
from mujoco import mjx

from nsmbs_jax.bench import alternating, device_label, pair_ratio, write_rows
from nsmbs_jax.evaluate import make_evaluator
from nsmbs_jax.rollout import mjx_backend
from nsmbs_jax.scenes import SceneOptions


def variants(scene):
    """The scene with its robot's budget, and with one that caps nothing."""
    slots = int(np.asarray(mjx.make_data(scene.model)._impl.contact.dim).size)
    uncapped = dataclasses.replace(scene, robot=dataclasses.replace(scene.robot, contact_budget=slots))
    return {"budget": scene, "none": uncapped}


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--scenes", nargs="+", default=["kuka_iiwa14/cube"])
    p.add_argument("--batches", type=int, nargs="+", default=[16])
    p.add_argument("--steps", type=int, default=50, help="steps of each episode (from the start of the genomes' controls)")
    p.add_argument("--repeats", type=int, default=3)
    p.add_argument("--solver", nargs=2, type=int, action="append", metavar=("IT", "LS"),
                   help="solver iterations / line-search cap pair (repeatable; default: the scene's)")
    p.add_argument("--json")
    a = p.parse_args(argv)
    rows, device = [], device_label()
    solvers = [tuple(x) for x in a.solver] if a.solver else [None]
    print(f"device {device}\n| scene | solver | batch | budget | slots | rows | ms a step | steps/s | "
          "speed-up over none |\n|---|---|---|---|---|---|---|---|---|", flush=True)
    for key, it in ((k, it) for k in a.scenes for it in solvers):
        opts = SceneOptions() if it is None else SceneOptions(iterations=it[0], ls_iterations=it[1])
        ev = make_evaluator(*key.split("/"), "native", threads=1, options=opts)
        solver = f"{ev.scene.options.iterations}/{ev.scene.options.ls_iterations}"
        for B in a.batches:
            g = np.random.default_rng(0).uniform(-1, 1, (B, ev.genome_size))
            ctrl = jnp.asarray(np.asarray(ev.controls(g)[0])[:, :a.steps], jnp.float32)
            fns, info = {}, {}
            for name, scene in variants(ev.scene).items():
                d = mjx.make_data(mjx_backend.mjx_model(scene))
                info[name] = (int(d._impl.contact.dist.shape[0]), int(d._impl.efc_J.shape[0]), scene.contact_budget)
                f = jax.jit(jax.vmap(mjx_backend.make_rollout(scene)))
                t = time.perf_counter()
                jax.block_until_ready(f(ctrl))
                info[name] += (time.perf_counter() - t,)
                fns[name] = lambda f=f: jax.block_until_ready(f(ctrl))
            names = list(fns)
            times = dict(zip(names, alternating([fns[n] for n in names], a.repeats)))
            for name in names:
                slots, efc, budget, compile_s = info[name]
                s = statistics.median(times[name])
                row = dict(scene=key, solver=solver, batch=B, variant=name, contact_budget=budget, contact_slots=slots, constraint_rows=efc,
                           steps=a.steps, ms_per_step=1e3 * s / a.steps, steps_per_s=B * a.steps / s,
                           speedup_over_none=pair_ratio(times["none"], times[name]), compile_s=compile_s,
                           device=device)
                rows.append(row)
                print(f"| {key} | {solver} | {B} | {name} ({budget}) | {slots} | {efc} | {row['ms_per_step']:.3f} | "
                      f"{row['steps_per_s'] / 1e6:.3f} M | {row['speedup_over_none']:.2f} |", flush=True)
            if a.json:
                write_rows(a.json, rows)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
