"""report.stats: Holm's correction against a slow reference, Mann-Whitney rows, the report's table."""
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from nsmbs_jax.report.stats import compare, holm, markdown


def holm_reference(p):
    """Holm's procedure as written: step i (smallest first) adjusts by (m - i), never below the step before."""
    m = len(p)
    order = sorted(range(m), key=lambda i: (p[i], i))
    out, running = [0.0] * m, 0.0
    for step, i in enumerate(order):
        running = max(running, min(1.0, (m - step) * p[i]))
        out[i] = running
    return out


@settings(max_examples=200, deadline=None)
@given(st.lists(st.floats(0, 1), min_size=0, max_size=30))
def test_holm_matches_the_procedure(p):
    got = holm(p)
    np.testing.assert_allclose(got, holm_reference(p), rtol=1e-12, atol=0)
    assert np.all(got >= np.asarray(p)) and np.all(got <= 1)


def test_holm_of_a_known_family():
    np.testing.assert_allclose(holm([0.01, 0.04, 0.03, 0.005]), [0.03, 0.06, 0.06, 0.02])


def test_compare_separates_shifted_conditions_and_not_equal_ones():
    rng = np.random.default_rng(0)
    groups = {"a": {"successes": list(rng.normal(0, 1, 20))}, "b": {"successes": list(rng.normal(3, 1, 20))},
              "c": {"successes": list(rng.normal(0, 1, 20))}}
    rows = {(r["a"], r["b"]): r for r in compare(groups, metrics=("successes",))}
    assert set(rows) == {("a", "b"), ("a", "c"), ("b", "c")}
    assert rows["a", "b"]["significant"] and rows["b", "c"]["significant"]
    assert not rows["a", "c"]["significant"]
    assert all(r["p_holm"] >= r["p"] for r in rows.values())
    # U of a against b: the number of pairs with a's value above b's (ties count half)
    x, y = np.asarray(groups["a"]["successes"]), np.asarray(groups["b"]["successes"])
    assert rows["a", "b"]["U"] == pytest.approx(((x[:, None] > y[None]).sum() + 0.5 * (x[:, None] == y[None]).sum()))


def test_compare_skips_missing_values_and_too_small_groups():
    groups = {"a": {"first_success_generation": [3, None, 5]}, "b": {"first_success_generation": [None, 7]},
              "c": {"first_success_generation": [1, 2]}, "d": {}}
    rows = compare(groups, metrics=("first_success_generation",))
    assert [(r["a"], r["b"], r["n_a"], r["n_b"]) for r in rows] == [("a", "c", 2, 2)]
    equal = compare({"a": {"coverage": [0.0, 0.0]}, "b": {"coverage": [0.0, 0.0, 0.0]}}, metrics=("coverage",))
    assert equal[0]["p"] == 1.0 and not equal[0]["significant"]
    assert "No pair" in markdown([])


def test_markdown_marks_significant_rows():
    rows = compare({"x": {"coverage": [0.1, 0.2, 0.15, 0.12, 0.11, 0.13]}, "y": {"coverage": [0.5, 0.6, 0.55, 0.52, 0.51, 0.58]}},
                   metrics=("coverage",))
    md = markdown(rows)
    assert "| coverage | x | y |" in md and " *" in md
