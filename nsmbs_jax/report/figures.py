"""``nsmbs report``: the paper's figures and a table from run directories."""
from __future__ import annotations

import csv
import json
import os
from collections import defaultdict

import numpy as np

from ..errors import InputError


def load_run(d: str) -> dict:
    try:
        with open(os.path.join(d, "summary.json")) as fh:
            summary = json.load(fh)
    except FileNotFoundError:
        raise InputError(f"{d} is not a finished run directory (no summary.json)") from None
    except json.JSONDecodeError as exc:
        raise InputError(f"{d}/summary.json is corrupt: {exc}") from None
    curves, evals, touched = defaultdict(dict), defaultdict(dict), defaultdict(dict)
    mp = os.path.join(d, "metrics.jsonl")
    if os.path.exists(mp):
        with open(mp) as fh:
            for line in fh:
                try:
                    m = json.loads(line)
                except json.JSONDecodeError:
                    continue
                run = (m.get("variant", 0), m["seed"])
                curves[run][m["generation"]] = m["generation_sample_efficiency"]
                evals[run][m["generation"]] = m["evaluations"]
                if "generation_touched" in m:  # older run folders lack the field
                    touched[run][m["generation"]] = m["generation_touched"]
    # each generation's share of children whose hand touched the object: its touches over its evaluations
    touch_curves = {run: {g: t / (evals[run][g] - evals[run][g - 1]) for g, t in c.items()
                          if g > 0 and g - 1 in evals[run] and evals[run][g] > evals[run][g - 1]}
                    for run, c in touched.items()}
    return {"dir": d, "summary": summary, "curves": curves, "touch_curves": touch_curves, "robustness": _robustness(d),
            "options": _options(d)}


# config.json's keys that do not change what a run finds (or that runs of one condition may differ in):
# which seeds and how long, how many threads, how often it checkpoints, its software and the warp
# backend's execution settings
_NOT_CONDITION = {"robot", "object", "algo", "seeds", "seed", "generations", "threads", "checkpoint_every",
                  "versions", "environment", "warp"}


def _options(d: str) -> dict:
    """A run's result-changing options from its ``config.json``, read as a resumed run reads it (fields
    an older folder lacks take their defaults), flat (``search.mu``); {} where the folder has no
    readable config."""
    from ..runs.config import RunConfig
    try:
        with open(os.path.join(d, "config.json")) as fh:
            cfg = RunConfig.from_stored(json.load(fh)).to_dict()
    except (FileNotFoundError, json.JSONDecodeError, InputError):
        return {}
    flat = {}
    for k, v in cfg.items():
        if k in _NOT_CONDITION:
            continue
        if isinstance(v, dict) and v:
            flat.update({f"{k}.{kk}": vv for kk, vv in v.items()})
        else:
            flat[k] = v
    return flat


def _robustness(d: str) -> dict | None:
    """The scored entries of a run (``nsmbs robustness``): robustness, energy, generation and style of
    each, or None where the run has no scores."""
    from .. import robustness as rb
    r = rb.load(d)
    if r is None or not len(r["index"]):
        return None
    from ..runs.repertoire import load_repertoire
    rep = load_repertoire(os.path.join(d, "repertoire.npz"))
    i = r["index"]
    return {"robustness": r["robustness"], "energy": rep["energy"][i], "generation": rep["generation"][i],
            "style": rep["style"][i]}


def moving_mean(x, w: int) -> np.ndarray:
    """Centred moving mean of ``x`` over ``w`` samples that, near either end, averages only the samples
    inside the series (zero padding would pull the last and first generations towards 0)."""
    x = np.asarray(x, dtype=float)
    w = min(int(w), x.size)
    if w <= 1:
        return x.copy()
    k = np.ones(w)
    return np.convolve(x, k, mode="same") / np.convolve(np.ones_like(x), k, mode="same")


def curve_band(a, w: int):
    """Seeds' per-generation percentages ``a`` [seeds, generations] -> (mean, low, high): the moving
    mean over ``w`` generations of the seeds' mean, and a band of one standard deviation over seeds
    (smoothed alike) about it, cut to the 0-100 % a share can take (a wide spread between seeds
    would otherwise draw a band below 0 %)."""
    a = np.asarray(a, dtype=float)
    mean, std = moving_mean(a.mean(0), w), moving_mean(a.std(0), w)
    return mean, np.clip(mean - std, 0.0, 100.0), np.clip(mean + std, 0.0, 100.0)


def aligned(curves) -> tuple[np.ndarray, np.ndarray]:
    """Per-seed curves (dicts generation -> value) -> (the generations after 0 that every curve has,
    values [curves, those generations]). Runs of different lengths meet at the shortest; a run
    continued from records without a field has that field only from where it was continued."""
    cs = [c for c in curves if any(k > 0 for k in c)]
    if not cs:
        return np.zeros(0, int), np.zeros((0, 0))
    x = np.array(sorted(set.intersection(*({k for k in c if k > 0} for c in cs))), dtype=int)
    return x, np.array([[c[k] for k in x] for c in cs], dtype=float).reshape(len(cs), x.size)


def _width(labels) -> float:
    """A figure width (inches, at least 4) that gives each of ``labels`` room for its longest line at 10 pt."""
    longest = max((len(line) for g in labels for line in g.split("\n")), default=0)
    return max(4.0, len(labels) * max(1.3, 0.09 * longest + 0.3))


def group_labels(runs) -> list[str]:
    """One condition label per run: its algorithm, its robot/object where the runs span several
    scenes, and every recorded option (``hand_friction``, ``search.mu``, the backend ...) in which
    runs of the same algorithm and scene differ, so that runs of different conditions are never
    pooled. Options are written only in the lines of the runs that differ (``key=value``)."""
    scenes = {(r["summary"]["robot"], r["summary"]["object"]) for r in runs}
    base = [f"{r['summary']['algo']}" + (f"\n{r['summary']['robot']}/{r['summary']['object']}" if len(scenes) > 1 else "")
            for r in runs]
    by_base = defaultdict(list)
    for i, b in enumerate(base):
        by_base[b].append(i)
    labels = list(base)
    for b, idx in by_base.items():
        opts = [runs[i].get("options", {}) for i in idx]
        keys = sorted({k for o in opts for k in o})
        differ = [k for k in keys if len({json.dumps(o.get(k), sort_keys=True) for o in opts}) > 1]
        for i, o in zip(idx, opts):
            if differ:
                labels[i] = b + "\n" + " ".join(f"{k}={o.get(k)}" for k in differ)
    return labels


def report(dirs, out: str) -> list[str]:
    try:
        import matplotlib
    except ImportError:
        raise InputError("nsmbs report draws with matplotlib, which is not installed: pip install -e \".[plot]\"") from None
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    runs = [load_run(d) for d in dirs]
    groups = defaultdict(list)
    for r, g in zip(runs, group_labels(runs)):
        groups[g].append(r)
    fig_dir = os.path.join(out, "figures")
    os.makedirs(fig_dir, exist_ok=True)
    written = []

    def save(fig, name):
        fig.tight_layout()
        p = os.path.join(fig_dir, name)
        fig.savefig(p, dpi=120)
        plt.close(fig)
        written.append(p)

    def per_seed(key, scale=1.0):
        return {g: [s[key] * scale for r in rs for s in r["summary"]["seeds"] if s[key] is not None] for g, rs in groups.items()}

    def boxplot(data, title, ylabel, name):
        fig, ax = plt.subplots(figsize=(_width(data), 3.6))
        labels = list(data)
        ax.boxplot([data[k] if data[k] else [np.nan] for k in labels], tick_labels=labels)
        ax.set_title(title)
        ax.set_ylabel(ylabel)
        ax.grid(alpha=0.3)
        save(fig, name)

    boxplot(per_seed("coverage", 100), "Diversity coverage of B4", "coverage (% of 1000 cells)", "coverage.png")
    boxplot(per_seed("sample_efficiency", 100), "Sample efficiency", "successful evaluations (%)", "sample_efficiency.png")
    boxplot(per_seed("first_success_generation"), "First success (successful runs only)", "generation", "first_success.png")

    def per_generation(key, ylabel, title, name):
        """Mean over seeds of a per-generation share (``key``: "curves" or "touch_curves"), one line a group;
        no figure when no run has the records."""
        fig, ax = plt.subplots(figsize=(6, 3.6))
        drawn = False
        for g, rs in groups.items():
            x, a = aligned([c for r in rs for c in r[key].values()])
            if not x.size:
                continue
            a = 100 * a
            mean, lo, hi = curve_band(a, max(1, x.size // 20))
            ax.plot(x, mean, label=g.replace("\n", " "))
            ax.fill_between(x, lo, hi, alpha=0.2)
            drawn = True
        if not drawn:
            plt.close(fig)
            return
        ax.set_xlabel("generation")
        ax.set_ylabel(ylabel)
        ax.set_title(f"{title} (mean over seeds, band ± 1 std)", fontsize=10)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
        save(fig, name)

    per_generation("curves", "successful children (%)", "Sample efficiency per generation",
                   "sample_efficiency_per_generation.png")
    per_generation("touch_curves", "children touching the object (%)", "Children that touch the object",
                   "touched_per_generation.png")

    fig, ax = plt.subplots(figsize=(_width(groups), 3.4))
    rates = {g: 100 * np.mean([s["successes"] > 0 for r in rs for s in r["summary"]["seeds"]]) for g, rs in groups.items()}
    ax.bar(list(rates), list(rates.values()), color="tab:green")
    ax.set_ylim(0, 105)
    ax.set_ylabel("runs with a grasp (%)")
    ax.set_title("Successful run rate")
    save(fig, "successful_run_rate.png")

    mug = {g: rs for g, rs in groups.items() if rs[0]["summary"]["object"] == "mug"}
    if mug:
        from ..outcome import STYLES
        fig, ax = plt.subplots(figsize=(_width(mug), 3.4))
        bottom = np.zeros(len(mug))
        for st in STYLES[1:]:
            v = np.array([np.mean([r["summary"]["aggregate"].get("style_shares", {}).get(st, 0) for r in rs]) * 100 for rs in mug.values()])
            ax.bar(list(mug), v, bottom=bottom, label=st)
            bottom += v
        ax.set_ylabel("share of successful grasps (%)")
        ax.set_title("Mug grasp styles")
        ax.legend(fontsize=7)
        save(fig, "mug_styles.png")

    scored = {g: [r["robustness"] for r in rs if r["robustness"] is not None] for g, rs in groups.items()}
    scored = {g: {k: np.concatenate([x[k] for x in v]) for k in v[0]} for g, v in scored.items() if v}
    if scored:
        fig, axes = plt.subplots(1, 3, figsize=(max(9.0, 3 + _width(scored)), 3.4))
        labels = list(scored)
        axes[0].boxplot([scored[g]["robustness"] for g in labels], tick_labels=labels)
        axes[0].set_ylabel("robustness (share of trials)")
        axes[0].set_title("Robustness per entry")
        for g in labels:
            axes[1].scatter(scored[g]["energy"], scored[g]["robustness"], s=6, alpha=0.5, label=g.replace("\n", " "))
            axes[2].scatter(scored[g]["generation"], scored[g]["robustness"], s=6, alpha=0.5)
        axes[1].set_xlabel("energy (sum of |actuator force|)")
        axes[1].set_title("against energy")
        axes[2].set_xlabel("generation found")
        axes[2].set_title("against generation")
        axes[1].legend(fontsize=6)
        for a in axes:
            a.grid(alpha=0.3)
            a.set_ylim(-0.05, 1.05)
        save(fig, "robustness.png")
        mug_scored = {g: v for g, v in scored.items() if groups[g][0]["summary"]["object"] == "mug"}
        if mug_scored:
            from ..outcome import STYLES
            data = {f"{g}\n{STYLES[k]}": v["robustness"][v["style"] == k] for g, v in mug_scored.items()
                    for k in range(1, len(STYLES)) if (v["style"] == k).any()}
            boxplot(data, "Robustness per mug grasp style", "robustness (share of trials)", "robustness_mug_styles.png")

    rows = []
    for g, rs in groups.items():
        seeds = [s for r in rs for s in r["summary"]["seeds"]]
        fs = [s["first_success_generation"] for s in seeds if s["first_success_generation"] is not None]
        rows.append({"group": g.replace("\n", " "), "runs": len(seeds),
                     "generations": rs[0]["summary"]["generations"],
                     "repertoire_mean": np.mean([s["successes"] for s in seeds]), "repertoire_std": np.std([s["successes"] for s in seeds]),
                     "coverage_pct": 100 * np.mean([s["coverage"] for s in seeds]),
                     "sample_efficiency_pct": 100 * np.mean([s["sample_efficiency"] for s in seeds]),
                     "successful_run_rate_pct": 100 * np.mean([s["successes"] > 0 for s in seeds]),
                     "first_success_generation": np.mean(fs) if fs else None,
                     "first_success_median": float(np.median(fs)) if fs else None,
                     **window_efficiency(rs), **style_columns(rs)})
        if scored:
            rows[-1]["robustness_mean"] = float(scored[g]["robustness"].mean()) if g in scored else None
    from .stats import compare, markdown
    tests = compare({g.replace("\n", " "): per_seed_metrics(rs) for g, rs in groups.items()})
    stats_p = os.path.join(out, "stats.md")
    with open(stats_p, "w") as fh:
        fh.write(markdown(tests))
    with open(os.path.join(out, "stats.json"), "w") as fh:
        json.dump(tests, fh, indent=1)
    csv_p = os.path.join(out, "table.csv")
    with open(csv_p, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    written.append(write_per_generation(groups, os.path.join(out, "per_generation.csv")))
    from .paper import table as paper_table
    ptab = paper_table(rows, [(rs[0]["summary"]["algo"], rs[0]["summary"]["robot"], rs[0]["summary"]["object"])
                              for rs in groups.values()])
    if ptab is not None:
        with open(os.path.join(out, "paper.md"), "w") as fh:
            fh.write(ptab)
        written.append(os.path.join(out, "paper.md"))
    md_p = os.path.join(out, "table.md")
    with open(md_p, "w") as fh:
        fh.write("| " + " | ".join(rows[0]) + " |\n|" + "---|" * len(rows[0]) + "\n")
        for r in rows:
            fh.write("| " + " | ".join(_fmt(v) for v in r.values()) + " |\n")
    return written + [csv_p, md_p, stats_p, os.path.join(out, "stats.json")]


def window_efficiency(runs, window=(381, 400), last: int = 20) -> dict:
    """The share of successful children a generation (%), averaged over ``window``'s generations
    (the paper's "after 400 generations"; None where a run stops short of it) and over each run's
    ``last`` generations, then over the runs."""
    at, end = [], []
    for r in runs:
        for c in r["curves"].values():
            gens = sorted(g for g in c if g > 0)
            if not gens:
                continue
            inside = [c[g] for g in range(window[0], window[1] + 1) if g in c]
            if len(inside) == window[1] - window[0] + 1:
                at.append(np.mean(inside))
            end.append(np.mean([c[g] for g in gens[-last:]]))
    return {f"efficiency_{window[0]}_{window[1]}_pct": 100 * float(np.mean(at)) if at else None,
            f"efficiency_last_{last}_pct": 100 * float(np.mean(end)) if end else None}


def style_columns(runs) -> dict:
    """The mug grasp styles' shares of the successful grasps (%), the mean over runs of each run's
    shares (the summary's ``style_shares``); None off the mug (every row of a report has the columns)."""
    from ..outcome import STYLES
    if runs[0]["summary"]["object"] != "mug":
        return {f"style_{st}_pct": None for st in STYLES[1:]}
    shares = [r["summary"]["aggregate"].get("style_shares", {}) for r in runs]
    return {f"style_{st}_pct": 100 * float(np.mean([sh.get(st, 0.0) for sh in shares])) for st in STYLES[1:]}


def write_per_generation(groups, path: str) -> str:
    """``per_generation.csv``: for each group and generation that all its runs reached, the mean and
    standard deviation over runs of the share of successful children and the mean share of
    children touching the object (%), the compact record of a run's curves."""
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["group", "generation", "runs", "successful_children_pct_mean", "successful_children_pct_std",
                    "touched_pct_mean"])
        for g, rs in groups.items():
            x, a = aligned([c for r in rs for c in r["curves"].values()])
            xt, t = aligned([c for r in rs for c in r["touch_curves"].values()])
            touch = dict(zip(xt.tolist(), (100 * t.mean(0)).tolist())) if xt.size else {}
            for i, gen in enumerate(x.tolist()):
                tv = touch.get(gen)
                w.writerow([g.replace("\n", " "), gen, a.shape[0], f"{100 * a[:, i].mean():.3f}",
                            f"{100 * a[:, i].std():.3f}", "" if tv is None else f"{tv:.3f}"])
    return path


def per_seed_metrics(runs) -> dict:
    """{metric: one value per run (seed)} of loaded run folders, for :func:`~nsmbs_jax.report.stats.compare`:
    the summary's ``successes`` (repertoire size), ``coverage``, ``sample_efficiency`` and
    ``first_success_generation``, and ``final_generation_sample_efficiency``, the mean share of
    successful children over the last 5 % of a run's generations (at least one)."""
    out = {k: [] for k in ("successes", "coverage", "sample_efficiency", "first_success_generation")}
    out["final_generation_sample_efficiency"] = []
    for r in runs:
        for s in r["summary"]["seeds"]:
            for k in ("successes", "coverage", "sample_efficiency", "first_success_generation"):
                out[k].append(s.get(k))
        for c in r["curves"].values():
            gens = sorted(g for g in c if g > 0)
            if gens:
                last = gens[-max(1, len(gens) // 20):]
                out["final_generation_sample_efficiency"].append(float(np.mean([c[g] for g in last])))
    return out


def _fmt(v):
    if v is None:
        return "-"
    if isinstance(v, float):
        return f"{v:.2f}"
    return str(v)
