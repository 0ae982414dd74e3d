"""Policy: genome -> joint targets, against a slow NumPy reference."""
import jax.numpy as jnp
import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from nsmbs_jax.policy import PolicyParams, controls, cubic_targets, denormalize, grasp_step, quadratic_spline_targets
from nsmbs_jax.scenes import build_scene


def ref_controls(theta, p):
    n = p.n_dof
    lo, hi, start = p.lower, p.upper, p.start
    s0 = 2 * (start - lo) / (hi - lo) - 1
    knots = [s0] + [theta[3 * 0 + i * n: (i + 1) * n] for i in range(3)]
    T = p.n_steps
    tgt = []
    for k in range(1, T + 1):
        t = 3.0 * k / T
        seg = min(int(np.floor(t)), 2)
        s = min(max(t - seg, 0), 1)
        h = 3 * s * s - 2 * s ** 3
        tgt.append(lo + (knots[seg] + (knots[seg + 1] - knots[seg]) * h + 1) / 2 * (hi - lo))
    q = start.copy()
    cmd = [start.copy()]
    for k in range(T - 1):
        q = q + np.clip(tgt[k] - q, -p.vmax * p.dt, p.vmax * p.dt)
        cmd.append(q.copy())
    cmd += [cmd[-1]] * p.n_hold
    tg = int(np.clip(np.floor((theta[-1] + 1) / 2 * T), 0, T))
    ctrl = np.tile(p.ctrl_base, (T + p.n_hold, 1))
    ctrl[:, p.arm_act] = np.array(cmd)
    for k in range(T + p.n_hold):
        ctrl[k, p.grip_act] = p.grip_closed if k >= tg else p.grip_open
    return ctrl, tg


@pytest.fixture(scope="module")
def params():
    return PolicyParams.from_scene(build_scene("kuka_iiwa14", "cube"))


@settings(max_examples=8, deadline=None)
@given(st.integers(0, 2**31 - 1))
def test_controls_match_reference(params, seed):
    th = np.random.default_rng(seed).uniform(-1, 1, 3 * params.n_dof + 1)
    ctrl, tg = controls(jnp.asarray(th), params)
    rc, rtg = ref_controls(th, params)
    assert int(tg) == rtg
    np.testing.assert_allclose(np.asarray(ctrl), rc, atol=1e-4)  # float32 accumulation over T steps


def test_rate_limit_and_gripper_never_reopens(params):
    th = np.ones(3 * params.n_dof + 1)
    th[-1] = -0.5
    ctrl = np.asarray(controls(jnp.asarray(th), params)[0])
    dq = np.abs(np.diff(ctrl[:, params.arm_act], axis=0))
    assert (dq <= params.vmax * params.dt + 1e-6).all()
    closed = np.all(np.isclose(ctrl[:, params.grip_act], params.grip_closed), axis=1)
    first = np.argmax(closed)
    assert closed[first:].all() and not closed[:first].any()
    assert first == int(np.floor(0.25 * params.n_steps))
    # the hold second: arm frozen at its last command, gripper closed
    assert np.allclose(ctrl[params.n_steps:, params.arm_act], ctrl[params.n_steps - 1, params.arm_act])


def test_waypoints_are_reached_without_speed_cap(params):
    import dataclasses
    fast = dataclasses.replace(params, vmax=np.full(params.n_dof, 1e6))
    th = np.random.default_rng(3).uniform(-1, 1, 3 * params.n_dof + 1)
    ctrl = np.asarray(controls(jnp.asarray(th), fast)[0])[:, fast.arm_act]
    T = fast.n_steps
    for i, k in enumerate((T // 3, 2 * T // 3, T)):
        want = denormalize(th[i * fast.n_dof:(i + 1) * fast.n_dof], fast.lower, fast.upper)
        np.testing.assert_allclose(ctrl[k - 1 + 1 if k < T else T], want, atol=1e-3)


def test_grasp_step_mapping():
    assert int(grasp_step(jnp.asarray(-1.0), 100)) == 0
    assert int(grasp_step(jnp.asarray(1.0), 100)) == 100
    assert int(grasp_step(jnp.asarray(0.0), 101)) == 50


def test_quadratic_spline_passes_knots_and_clips():
    wp = jnp.array([[0.5], [-0.5], [0.9]])
    out = np.asarray(quadratic_spline_targets(wp, jnp.array([0.0]), 600))[:, 0]
    for frac, v in ((1 / 6, 0.5), (1 / 2, -0.5), (5 / 6, 0.9)):
        assert out[int(frac * 600) - 1] == pytest.approx(v, abs=1e-2)
    assert (np.abs(out) <= 1).all()
    cub = np.asarray(cubic_targets(wp, jnp.array([0.0]), 600))[:, 0]
    assert cub[199] == pytest.approx(0.5, abs=1e-6) and cub[599] == pytest.approx(0.9, abs=1e-6)
