"""The paper's metrics: repertoire size, B4 coverage, sample efficiency, first success, run success rate."""
from __future__ import annotations

import functools

import numpy as np

N_CELLS = 1000


@functools.lru_cache(maxsize=4)
def quaternion_cells(n_cells: int = N_CELLS, seed: int = 0, n_samples: int = 100_000, iters: int = 30,
                     rows: int = 8192) -> np.ndarray:
    """CVT centroids [n, 4] on the canonical hemisphere of unit quaternions (w >= 0), from uniform
    samples of S^3 (normalised Gaussians), spherical k-means with the sign-invariant |<p, q>| metric.

    Each iteration labels the samples ``rows`` at a time in one kept buffer: the same labels as one
    [n_samples, n_cells] product of all samples (bit for bit on the machines tested,
    ``tests/test_metrics.py``), without its 800 MB temporaries at the defaults (21 s down to 5.7 s on
    two cores). Computed once a process, at a run's first success (``runs.runner``)."""
    rng = np.random.default_rng(seed)
    x = rng.normal(size=(n_samples, 4))
    x /= np.linalg.norm(x, axis=1, keepdims=True)
    x[x[:, 0] < 0] *= -1
    c = x[rng.choice(n_samples, n_cells, replace=False)]
    rows = max(1, min(rows, n_samples))
    lab = np.empty(n_samples, np.intp)
    buf = np.empty((rows, n_cells))
    for _ in range(iters):
        for i in range(0, n_samples, rows):
            p = np.matmul(x[i:i + rows], c.T, out=buf[:min(rows, n_samples - i)])
            lab[i:i + rows] = np.argmax(np.abs(p, out=p), axis=1)
        sgn = np.sign(np.sum(x * c[lab], axis=1, keepdims=True))
        s = np.zeros_like(c)
        np.add.at(s, lab, x * sgn)
        n = np.linalg.norm(s, axis=1, keepdims=True)
        c = np.where(n > 0, s / np.maximum(n, 1e-12), c)
        c[c[:, 0] < 0] *= -1
    return c


def quaternion_cell(q: np.ndarray) -> np.ndarray:
    """CVT cell index of each quaternion [N, 4] (q and -q fall in the same cell)."""
    c = quaternion_cells()
    q = np.asarray(q, float)
    return np.argmax(np.abs(q @ c.T), axis=1) if len(q) else np.zeros(0, int)


def summarize_seed(successes_total, init_successes, evaluations, init_evaluations, cells_filled, first_gen):
    se_den = evaluations - init_evaluations
    return {"successes": int(successes_total), "coverage": float(cells_filled) / N_CELLS,
            "sample_efficiency": float(successes_total - init_successes) / se_den if se_den > 0 else 0.0,
            "first_success_generation": first_gen}


def aggregate(per_seed: list[dict], style_counts=None) -> dict:
    out = {}
    for k in ("successes", "coverage", "sample_efficiency"):
        v = np.array([s[k] for s in per_seed], float)
        out[k] = {"mean": float(v.mean()), "std": float(v.std()), "min": float(v.min()), "max": float(v.max())}
    firsts = [s["first_success_generation"] for s in per_seed if s["first_success_generation"] is not None]
    out["first_success_generation"] = {"mean": float(np.mean(firsts)) if firsts else None, "values": [s["first_success_generation"] for s in per_seed]}
    out["successful_run_rate"] = float(np.mean([s["successes"] > 0 for s in per_seed]))
    if style_counts is not None:
        from ..outcome import STYLES
        tot = max(sum(style_counts.values()), 1)
        out["style_shares"] = {STYLES[k]: style_counts.get(k, 0) / tot for k in range(1, len(STYLES))}
    return out
