"""Outcome: each success clause on hand-built records, eligibility, quaternion sign, mug styles."""
import jax.numpy as jnp
import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from nsmbs_jax.outcome import CLAUSES, END_PARTS, STYLES, canonical_quat, episode_outcome, style_of, success_clauses
from nsmbs_jax.rollout.record import Record

T, HOLD, DT = 400, 100, 0.01
N = T + HOLD
TG = 200


def good_record():
    z = np.zeros(N, bool)
    obj = np.zeros((N, 3))
    obj[:, 2] = np.where(np.arange(N) > TG + 60, 0.1, 0.0)
    touch = np.arange(N) >= TG + 10
    on_table = np.arange(N) <= TG + 60
    q = np.tile([0.0, 1.0, 0.0, 0.0], (N, 1))
    return dict(obj_pos=obj, ee_pos=np.tile([0.1, 0.2, 0.3], (N, 1)), ee_quat=q, touch=touch, pen=np.where(touch, 0.001, 0.0),
                obj_table=on_table, obj_floor=z.copy(), robot_table=z.copy(), self_contact=z.copy(),
                parts=np.zeros(N, np.int32), effort=np.cumsum(np.ones(N)), finite=np.ones(N, bool))


def outcome(rec, tg=TG, parts=False):
    r = Record(**{k: jnp.asarray(v) for k, v in rec.items()})
    return episode_outcome(r, jnp.asarray(tg), T, DT, parts)


def test_good_record_succeeds_with_all_components():
    o = outcome(good_record())
    assert bool(o.success) and bool(o.valid)
    assert np.asarray(o.masks).tolist() == [True, True, True, True]
    assert int(o.t_touch) == TG + 10
    np.testing.assert_allclose(np.asarray(o.components[:3]), [0, 0, 0.1 - 0.2], atol=1e-6)
    assert float(o.energy) == pytest.approx(T)


@pytest.mark.parametrize("clause", ["late_touch", "not_on_table", "dropped_in_hold", "deep_penetration", "robot_on_table",
                                    "on_floor", "self_collision", "non_finite"])
def test_each_clause_alone_breaks_success(clause):
    r = good_record()
    if clause == "late_touch":
        late = TG + int(1.0 / DT) + 5
        r["touch"] = np.arange(N) >= late
        r["pen"] = np.where(r["touch"], 0.001, 0)
        r["obj_table"] = np.arange(N) <= late + 5
    elif clause == "not_on_table":
        r["obj_table"][TG] = False
    elif clause == "dropped_in_hold":
        r["touch"][T + 50:] = False
        r["obj_floor"][T + 80:] = True
    elif clause == "deep_penetration":
        r["pen"][T - 1] = 0.006
    elif clause == "robot_on_table":
        r["robot_table"][N - 1] = True
    elif clause == "on_floor":
        r["obj_floor"][T - 1] = True
    elif clause == "self_collision":
        r["self_contact"][30] = True
    elif clause == "non_finite":
        r["finite"][300:] = False
    o = outcome(r)
    assert not bool(o.success)
    # nsmbs clauses names the one clause (and end part) that fails
    c = success_clauses(Record(**{k: jnp.asarray(v) for k, v in r.items()}), jnp.asarray(TG), T, DT)
    failing = {k for k in (*CLAUSES, *END_PARTS) if not bool(c[k])}
    assert failing == {"late_touch": {"touch_at_close"}, "not_on_table": {"rest_at_close"},
                       "dropped_in_hold": {"held_after_hold"}, "deep_penetration": {"held_at_end", "end_penetration_ok"},
                       "robot_on_table": {"held_after_hold"}, "on_floor": {"held_at_end", "end_object_off_floor"},
                       "self_collision": {"valid"}, "non_finite": {"valid"}}[clause]
    m = np.asarray(o.masks).tolist()
    if clause in ("self_collision", "non_finite"):
        assert not bool(o.valid) and m == [False] * 4
    else:
        assert m == [True, True, False, False]


def test_good_record_passes_every_clause():
    c = success_clauses(Record(**{k: jnp.asarray(v) for k, v in good_record().items()}), jnp.asarray(TG), T, DT)
    assert all(bool(c[k]) for k in (*CLAUSES, *END_PARTS, "touched"))


def test_touch_within_window_and_already_touched():
    r = good_record()
    w = TG + int(1.0 / DT)
    r["touch"] = np.arange(N) >= w  # exactly 1 s after closing: still fine
    r["obj_table"] = np.arange(N) <= w + 5
    assert bool(outcome(r).success)
    r = good_record()
    r["touch"] = np.arange(N) >= 20  # touched long before closing: fine, first touch recorded
    assert bool(outcome(r).success) and int(outcome(r).t_touch) == 20


def test_untouched_only_b1():
    r = good_record()
    r["touch"][:] = False
    o = outcome(r)
    assert np.asarray(o.masks).tolist() == [True, False, False, False] and int(o.t_touch) == -1


@settings(max_examples=50, deadline=None)
@given(st.lists(st.floats(-1, 1, allow_nan=False), min_size=4, max_size=4))
def test_canonical_quaternion(q):
    q = np.array(q)
    if np.linalg.norm(q) < 1e-3:
        return
    a, b = np.asarray(canonical_quat(jnp.asarray(q))), np.asarray(canonical_quat(jnp.asarray(-q)))
    np.testing.assert_allclose(a, b, atol=1e-6)
    assert a[0] >= 0 and np.linalg.norm(a) == pytest.approx(1, abs=1e-5)


def test_b2_b4_are_canonical():
    r = good_record()
    r["ee_quat"] = np.tile([-0.5, 0.5, -0.5, 0.5], (N, 1))
    o = outcome(r)
    np.testing.assert_allclose(np.asarray(o.components[3:7]), [0.5, -0.5, 0.5, -0.5], atol=1e-6)
    np.testing.assert_allclose(np.asarray(o.components[10:14]), [0.5, -0.5, 0.5, -0.5], atol=1e-6)


def test_styles():
    cases = {8: "handle", 8 | 1 | 2: "handle", 1 | 2: "in-out", 1: "in", 1 | 4: "in", 2: "out", 2 | 4: "out", 0: "none"}
    for bits, name in cases.items():
        assert STYLES[int(style_of(jnp.asarray(bits)))] == name
    r = good_record()
    r["parts"][:] = 1 | 2
    assert STYLES[int(outcome(r, parts=True).style)] == "in-out"
    assert STYLES[int(outcome(r, parts=False).style)] == "none"


@pytest.mark.parametrize("yaw,moved,want", [(0.0, (0.3, 0.1), (0.3, 0.1)),
                                             # Baxter's frame: the reference's world x is our -y, its y our x
                                             (-np.pi / 2, (0.1, -0.3), (0.3, 0.1)),
                                             (-np.pi / 2, (0.5, 0.0), (0.0, 0.2))])  # clipped to the box's y in [-0.15, 0.2]
def test_b1_is_measured_in_the_reference_frame(yaw, moved, want):
    rec = good_record()
    rec["obj_pos"] = rec["obj_pos"].copy()
    rec["obj_pos"][T - 1, :2] = moved
    r = Record(**{k: jnp.asarray(v) for k, v in rec.items()})
    b1 = np.asarray(episode_outcome(r, jnp.asarray(TG), T, DT, False, yaw).components[:2])
    np.testing.assert_allclose(b1, want, atol=1e-6)
