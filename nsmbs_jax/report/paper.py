"""The paper's published numbers (Morel et al., ICRA 2022; SPEC §8) beside a report's groups.

Anchors are keyed by (algorithm, robot, object); each holds what the paper gives for that
condition at its budget: repertoire size (mean and standard deviation over 10 runs at 1000
generations), the share of successful children a generation around generation 400, the share of
runs with a grasp, and, for the mug, which grasp styles the robot makes (§V-A, Fig. 3).
"""
from __future__ import annotations

from ..outcome import STYLES

#: the styles the paper finds each robot able to hold the mug in (§V-A): handle on all three,
#: in-out on Kuka and Baxter, out on Kuka only, in on Baxter only
STYLES_POSSIBLE = {"baxter": ("handle", "in-out", "in"), "kuka_iiwa14": ("handle", "in-out", "out"), "pepper": ("handle",)}

#: (algo, robot, object) -> the paper's numbers for that condition; ``runs_with_grasp`` on Baxter's
#: objects is the range the paper gives over the five objects (§V-C: 7 of 10 to 10 of 10)
ANCHORS = {
    ("nsmbs", "baxter", "mug"): {"generations": 1000, "repertoire": (13148, 4574), "efficiency_400_pct": 25.0,
                                 "runs_with_grasp": (7, 10)},
    ("nsmbs", "pepper", "mug"): {"generations": 1000, "repertoire": (3490, 4706)},
    ("nsmbs", "kuka_iiwa14", "mug"): {"generations": 1000, "repertoire": (3929, 2262)},
    **{("nsmbs", "baxter", o): {"generations": 1000, "runs_with_grasp": (7, 10)} for o in ("cube", "sphere", "pin", "gamepad")},
}


def anchor(algo: str, robot: str, obj: str) -> dict | None:
    """The paper's numbers for a condition, or None where it gives none."""
    return ANCHORS.get((algo, robot, obj))


def _pct(v):
    return "-" if v is None else f"{v:.1f} %"


def _condition(row: dict, algo: str, robot: str, obj: str) -> str:
    """The row's report label where it names the scene, else algorithm, robot/object and the label's options."""
    g = row.get("group")
    if not g:
        return f"{algo} {robot}/{obj}"
    return g if f"{robot}/{obj}" in g else f"{algo} {robot}/{obj}" + g[len(algo):]


def table(rows: list[dict], conditions: list[tuple]) -> str | None:
    """A markdown table of each report row beside the paper's numbers for its condition
    (``conditions[i]`` = (algo, robot, object) of ``rows[i]``, named by the row's ``group`` where it has
    one: the report's label, which names the options its runs differ in); None where no row has an anchor."""
    lines = ["| condition | generations (paper) | repertoire, ours | paper | successful children 381-400, ours | paper "
             "| runs with a grasp, ours | paper | mug styles, ours (handle / in-out / out / in) | styles the paper finds |",
             "|" + "---|" * 10]
    any_anchor = False
    for r, (algo, robot, obj) in zip(rows, conditions):
        a = anchor(algo, robot, obj)
        if a is None:
            continue
        any_anchor = True
        rep = a.get("repertoire")
        runs = a.get("runs_with_grasp")
        styles = "-"
        if obj == "mug" and r.get("style_handle_pct") is not None:
            styles = " / ".join(f"{r[f'style_{s}_pct']:.1f}" for s in STYLES[1:]) + " %"
        possible = ", ".join(STYLES_POSSIBLE.get(robot, ())) if obj == "mug" else "-"
        n_runs = r["runs"]
        lines.append(
            f"| {_condition(r, algo, robot, obj)} | {r['generations']} ({a['generations']}) "
            f"| {r['repertoire_mean']:.0f} +- {r['repertoire_std']:.0f} | {'-' if rep is None else f'{rep[0]} +- {rep[1]}'} "
            f"| {_pct(r.get('efficiency_381_400_pct'))} | {_pct(a.get('efficiency_400_pct'))} "
            f"| {round(r['successful_run_rate_pct'] * n_runs / 100)} of {n_runs} "
            f"| {'-' if runs is None else f'{runs[0]} to {runs[1]} of 10 (over the objects)'} | {styles} | {possible} |")
    return "\n".join(lines) + "\n" if any_anchor else None
