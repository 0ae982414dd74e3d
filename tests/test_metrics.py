"""runs.metrics: the B4 coverage cells against an obvious NumPy k-means, and the per-seed / aggregate figures."""
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from nsmbs_jax.runs import metrics


def reference_cells(n_cells, seed, n_samples, iters):
    """Spherical k-means with |<p, q>|, written plainly: every sample against every centroid at once."""
    rng = np.random.default_rng(seed)
    x = rng.normal(size=(n_samples, 4))
    x /= np.linalg.norm(x, axis=1, keepdims=True)
    x[x[:, 0] < 0] *= -1
    c = x[rng.choice(n_samples, n_cells, replace=False)]
    for _ in range(iters):
        lab = np.argmax(np.abs(x @ c.T), axis=1)
        sgn = np.sign(np.sum(x * c[lab], axis=1, keepdims=True))
        s = np.zeros_like(c)
        for i in range(n_samples):
            s[lab[i]] += x[i] * sgn[i]
        n = np.linalg.norm(s, axis=1, keepdims=True)
        c = np.where(n > 0, s / np.maximum(n, 1e-12), c)
        c[c[:, 0] < 0] *= -1
    return c


@pytest.mark.parametrize("rows", [1000, 333, 64, 5000])
def test_cells_match_the_plain_kmeans_at_any_row_block(rows):
    want = reference_cells(40, 3, 1000, 6)
    got = metrics.quaternion_cells.__wrapped__(40, 3, 1000, 6, rows=rows)
    assert np.array_equal(got, want)


def test_default_cells_are_unit_quaternions_on_the_canonical_hemisphere():
    c = metrics.quaternion_cells()
    assert c.shape == (metrics.N_CELLS, 4)
    assert np.allclose(np.linalg.norm(c, axis=1), 1.0)
    assert (c[:, 0] >= 0).all()
    assert len(np.unique(c, axis=0)) == metrics.N_CELLS
    assert metrics.quaternion_cells() is c  # computed once a process
    assert np.array_equal(metrics.quaternion_cell(c), np.arange(metrics.N_CELLS))  # a centroid is in its own cell


@settings(max_examples=40, deadline=None)
@given(st.lists(st.lists(st.floats(-1, 1, allow_nan=False), min_size=4, max_size=4), min_size=1, max_size=20))
def test_a_quaternion_and_its_negative_share_a_cell(qs):
    q = np.array(qs)
    q = q[np.linalg.norm(q, axis=1) > 1e-3]
    if not len(q):
        return
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    assert np.array_equal(metrics.quaternion_cell(q), metrics.quaternion_cell(-q))
    c = metrics.quaternion_cells()
    cell = metrics.quaternion_cell(q)
    best = np.abs(q @ c.T).max(axis=1)
    assert np.allclose(np.abs(np.sum(q * c[cell], axis=1)), best)  # the nearest centroid, sign aside


def test_no_quaternions_no_cells():
    assert metrics.quaternion_cell(np.zeros((0, 4))).shape == (0,)


def test_seed_summary_and_aggregate():
    a = metrics.summarize_seed(30, 2, 1100, 100, 50, 12)
    assert a == {"successes": 30, "coverage": 0.05, "sample_efficiency": 0.028, "first_success_generation": 12}
    b = metrics.summarize_seed(0, 0, 100, 100, 0, None)  # only the initial population: no efficiency
    assert b["sample_efficiency"] == 0.0 and b["first_success_generation"] is None
    agg = metrics.aggregate([a, b], style_counts={1: 3, 3: 1})
    assert agg["successes"] == {"mean": 15.0, "std": 15.0, "min": 0.0, "max": 30.0}
    assert agg["first_success_generation"] == {"mean": 12.0, "values": [12, None]}
    assert agg["successful_run_rate"] == 0.5
    assert agg["style_shares"] == {"handle": 0.75, "in-out": 0.0, "out": 0.25, "in": 0.0}
    assert "style_shares" not in metrics.aggregate([b])
    assert metrics.aggregate([b])["first_success_generation"]["mean"] is None
