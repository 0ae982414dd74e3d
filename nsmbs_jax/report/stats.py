"""Differences between conditions over seeds, as a reviewer asks for them: two-sided Mann-Whitney U
tests between every pair of conditions, one family per metric, Holm-corrected within the family.

``compare(groups)`` takes ``{condition: {metric: [one value per seed]}}`` and returns one row per
metric and pair; ``markdown(rows)`` is the table ``nsmbs report`` writes (``stats.md``) and prints.
"""
from __future__ import annotations

import itertools

import numpy as np

#: the per-seed metrics compared (summary fields, and the last generations' sample efficiency)
METRICS = ("successes", "coverage", "sample_efficiency", "final_generation_sample_efficiency", "first_success_generation")


def holm(p) -> np.ndarray:
    """Holm's step-down adjusted p-values of a family of tests (same order as ``p``): the i-th smallest
    is multiplied by (m - i), made non-decreasing and capped at 1."""
    p = np.asarray(p, float)
    m = p.size
    if m == 0:
        return p
    order = np.argsort(p, kind="stable")
    adj = np.maximum.accumulate((m - np.arange(m)) * p[order])
    out = np.empty(m)
    out[order] = np.minimum(adj, 1.0)
    return out


def compare(groups: dict, metrics=METRICS, alpha: float = 0.05) -> list[dict]:
    """Rows ``metric, a, b, n_a, n_b, median_a, median_b, U, p, p_holm, significant`` for every pair
    of conditions with at least two values each (a metric without such pairs has no rows). ``U`` is
    the statistic of ``a``; ``p`` the exact two-sided p-value where scipy computes it exactly
    (small samples without ties), else its normal approximation."""
    from scipy.stats import mannwhitneyu
    rows = []
    for metric in metrics:
        fam = []
        for a, b in itertools.combinations(groups, 2):
            x = np.asarray([v for v in groups[a].get(metric, []) if v is not None], float)
            y = np.asarray([v for v in groups[b].get(metric, []) if v is not None], float)
            if x.size < 2 or y.size < 2:
                continue
            if np.all(x == x[0]) and np.all(y == x[0]):
                u, p = x.size * y.size / 2, 1.0  # all equal: no evidence either way
            else:
                r = mannwhitneyu(x, y, alternative="two-sided")
                u, p = float(r.statistic), float(r.pvalue)
            fam.append({"metric": metric, "a": a, "b": b, "n_a": int(x.size), "n_b": int(y.size),
                        "median_a": float(np.median(x)), "median_b": float(np.median(y)), "U": u, "p": p})
        for row, ph in zip(fam, holm([r["p"] for r in fam])):
            row["p_holm"] = float(ph)
            row["significant"] = bool(ph < alpha)
        rows.extend(fam)
    return rows


def markdown(rows, alpha: float = 0.05) -> str:
    """The rows as a Markdown table (``*`` marks Holm-corrected p below ``alpha``)."""
    if not rows:
        return "No pair of conditions has two or more seeds to compare.\n"
    head = "| metric | a | b | median a | median b | U | p | p (Holm) |\n|---|---|---|---|---|---|---|---|\n"
    body = "".join(f"| {r['metric']} | {r['a']} | {r['b']} | {r['median_a']:.4g} | {r['median_b']:.4g} | {r['U']:.1f} | "
                   f"{r['p']:.3g} | {r['p_holm']:.3g}{' *' if r['significant'] else ''} |\n" for r in rows)
    return (f"Two-sided Mann-Whitney U over seeds, Holm-corrected per metric (* p < {alpha}).\n\n"
            + head + body)
