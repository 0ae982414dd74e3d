"""What each group of the native backend's sensors costs a step: raw ``mujoco.rollout`` of the model
the C threads step (the lean sensor model, with the contact pairs listed where the robot asks for it:
``NativeEvaluator.sim_model``), of the same model with no sensors, and of it with one group dropped
at a time, in alternating rounds of one process (``nsmbs_jax.bench.alternating`` / ``pair_ratio``).

Groups: ``frame`` (the tool point's position and orientation), ``hand-object`` (the hand on the
object, or on each mug part), ``support`` (object or robot on the table or floor), ``self`` (the
robot on itself). Each row: the no-sensor model's time over the variant's (median of per-round
ratios), so 1.0 is no cost and 0.9 is 10 % slower than no sensors at all.

    python benchmarks/sensor_split.py kuka_iiwa14/mug kuka_iiwa14/cube [--batch 32] [--repeats 6] [--json out.json]
"""
import argparse
import re

import numpy as np

from nsmbs_jax.bench import alternating, device_label, pair_ratio, raw_rollout, write_rows
from nsmbs_jax.evaluate import make_evaluator
from nsmbs_jax.rollout import sensors


def group_of(element: str) -> str:
    """The group of one lean sensor element (see the module's docstring)."""
    if element.startswith("<frame"):
        return "frame"
    if 'geom2="table"' in element or 'geom2="floor"' in element:
        return "support"
    subtrees = re.findall(r'subtree[12]="([^"]*)"', element)
    return "self" if len(subtrees) == 2 and subtrees[0] == subtrees[1] else "hand-object"


def variants(scene, listed):
    """Models to time, by name: all lean sensors, none, and all but each group."""
    elements = sensors.sensor_elements(scene, lean=True)
    groups = list(dict.fromkeys(group_of(e) for e in elements))
    out = {"all": elements, "none": ()}
    out.update({f"all but {g}": tuple(e for e in elements if group_of(e) != g) for g in groups})
    return {name: (len(els), sensors.model_with_sensors(scene, els, listed)) for name, els in out.items()}


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("scenes", nargs="+")
    p.add_argument("--batch", type=int, default=32)
    p.add_argument("--repeats", type=int, default=6)
    p.add_argument("--steps", type=int, help="cut episodes to this many steps (tiny runs)")
    p.add_argument("--json")
    a = p.parse_args(argv)
    rows, device = [], device_label()
    print(f"device {device}\n| scene | sensors kept | sensors | no sensors / model |\n|---|---|---|---|", flush=True)
    for key in a.scenes:
        ev = make_evaluator(*key.split("/"), "native", threads=1)
        nat = ev._native
        g = np.random.default_rng(0).uniform(-1, 1, (a.batch, ev.genome_size))
        ctrl = np.ascontiguousarray(np.asarray(ev.controls(g)[0])[:, :a.steps], dtype=np.float64)
        init = np.repeat(nat.initial_state[None], a.batch, 0)
        models = variants(nat.scene, nat.scene.robot.listed_contacts)
        fns = {name: raw_rollout(m, init, ctrl, 1) for name, (_, m) in models.items()}
        for f in fns.values():
            f()  # first call outside the rounds
        times = dict(zip(fns, alternating(list(fns.values()), a.repeats)))
        for name, (n, _) in models.items():
            row = dict(scene=key, batch=a.batch, steps=int(ctrl.shape[1]), variant=name, sensors=n,
                       none_over_variant=pair_ratio(times["none"], times[name]), round_s=list(times[name]), device=device)
            rows.append(row)
            print(f"| {key} | {name} | {n} | {row['none_over_variant']:.3f} |", flush=True)
        if a.json:
            write_rows(a.json, rows)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
