"""Policy: genome -> joint targets, against a slow NumPy reference."""
import jax.numpy as jnp
import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from nsmbs_jax.policy import (PolicyParams, authors_knots, controls, cubic_targets, denormalize, grasp_step,
                              quadratic_spline_targets)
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
    frac = 1.0 if p.arm_gain is None else min(1.0, p.arm_gain * p.dt)  # the reference's motor approach
    for k in range(T - 1):
        q = q + np.clip(frac * (tgt[k] - q), -p.vmax * p.dt, p.vmax * p.dt)
        cmd.append(q.copy())
    cmd += [cmd[-1]] * p.n_hold
    cmd = np.array(cmd)
    if p.lead is not None:  # servo command = target + (kv / kp) x the target's rate, step by step
        for k in range(len(cmd) - 1, 0, -1):
            cmd[k] = cmd[k] + p.lead * (cmd[k] - cmd[k - 1]) / p.dt
    tg = int(np.clip(np.floor((theta[-1] + 1) / 2 * T), 0, T))
    ctrl = np.tile(p.ctrl_base, (T + p.n_hold, 1))
    ctrl[:, p.arm_act] = cmd
    g = np.array(p.grip_open, float)
    for k in range(T + p.n_hold):
        want = p.grip_closed if k >= tg else p.grip_open
        frac = 1.0 if p.grip_gain is None else min(1.0, p.grip_gain * p.dt)
        cap = np.inf if p.grip_vmax is None else p.grip_vmax * p.dt
        g = g + np.clip(frac * (np.asarray(want) - g), -cap, cap)
        ctrl[k, p.grip_act] = g
    return ctrl, tg


@pytest.fixture(scope="module")
def servo_params():
    return PolicyParams.from_scene(build_scene("kuka_iiwa14", "cube"))


@pytest.fixture(scope="module")
def params(servo_params):
    """Without the servos' velocity lead: the controls are the commanded targets themselves."""
    import dataclasses
    return dataclasses.replace(servo_params, lead=None)


def test_lead_is_the_servos_damping_over_stiffness(servo_params):
    r = build_scene("kuka_iiwa14", "cube").robot
    np.testing.assert_allclose(servo_params.lead, np.array(r.arm_kv) / np.array(r.arm_kp))


@settings(max_examples=8, deadline=None)
@given(st.integers(0, 2**31 - 1), st.booleans())
def test_controls_match_reference(params, servo_params, seed, lead):
    params = servo_params if lead else params
    th = np.random.default_rng(seed).uniform(-1, 1, 3 * params.n_dof + 1)
    ctrl, tg = controls(jnp.asarray(th), params)
    rc, rtg = ref_controls(th, params)
    assert int(tg) == rtg
    # float32 accumulation over T steps; the lead scales a step's rounding by lead / dt (20 here)
    np.testing.assert_allclose(np.asarray(ctrl), rc, atol=1e-3 if lead else 1e-4)


def test_rate_limit_and_gripper_never_reopens(params):
    th = np.ones(3 * params.n_dof + 1)
    th[-1] = -0.5
    ctrl = np.asarray(controls(jnp.asarray(th), params)[0])
    dq = np.abs(np.diff(ctrl[:, params.arm_act], axis=0))
    assert (dq <= params.vmax * params.dt + 1e-6).all()
    opened = np.all(np.isclose(ctrl[:, params.grip_act], params.grip_open), axis=1)
    first = np.argmin(opened)  # the first step whose command has left open
    assert not opened[first:].any() and opened[:first].all()
    assert first == int(np.floor(0.25 * params.n_steps))
    np.testing.assert_allclose(ctrl[-1, params.grip_act], params.grip_closed, atol=1e-4)
    # the hold second: arm frozen at its last command, gripper closed
    assert np.allclose(ctrl[params.n_steps:, params.arm_act], ctrl[params.n_steps - 1, params.arm_act])


@settings(max_examples=4, deadline=None)
@given(st.integers(0, 2**31 - 1), st.sampled_from(["baxter", "kuka_iiwa14"]))
def test_fingers_close_as_the_reference_motors(seed, robot):
    """The finger command approaches closed as a Bullet position motor does: 24/s of the remaining
    distance, at most the cap (Baxter 0.65 m/s, which never binds on its 2 cm; Kuka 0.5 rad/s, which
    does: its 0.45 rad take 0.9 s), against the slow NumPy reference step by step."""
    p = PolicyParams.from_scene(build_scene(robot, "cube"))
    assert p.grip_gain == 24.0 and p.grip_vmax == {"baxter": 0.65, "kuka_iiwa14": 0.5}[robot]
    th = np.random.default_rng(seed).uniform(-1, 1, 3 * p.n_dof + 1)
    th[-1] = -0.6  # closing at 20 % of T
    ctrl, tg = controls(jnp.asarray(th), p)
    rc, _ = ref_controls(th, p)
    g = np.asarray(ctrl)[:, p.grip_act]
    np.testing.assert_allclose(g, rc[:, p.grip_act], atol=1e-5)
    assert (np.abs(np.diff(g, axis=0)) <= p.grip_vmax * p.dt + 1e-6).all()
    tg, span = int(tg), np.abs(np.asarray(p.grip_closed) - p.grip_open).max()
    left = lambda k: np.abs(g[k] - p.grip_closed).max() / span  # share of the stroke still to go
    assert abs(left(tg - 1) - 1.0) < 1e-6 and 0 < left(tg) < 1 - 1e-3
    t90 = next(k for k in range(len(g) - tg) if left(tg + k) < 0.1)
    want = 0.096 if robot == "baxter" else 0.81  # ln 10 / 24 s; Kuka: 0.9 x 0.45 rad at 0.5 rad/s
    assert abs(t90 * p.dt - want) < 0.03, t90 * p.dt


def test_waypoints_are_reached_without_speed_cap(params):
    import dataclasses
    fast = dataclasses.replace(params, vmax=np.full(params.n_dof, 1e6), arm_gain=None)
    th = np.random.default_rng(3).uniform(-1, 1, 3 * params.n_dof + 1)
    ctrl = np.asarray(controls(jnp.asarray(th), fast)[0])[:, fast.arm_act]
    T = fast.n_steps
    for i, k in enumerate((T // 3, 2 * T // 3, T)):
        want = denormalize(th[i * fast.n_dof:(i + 1) * fast.n_dof], fast.lower, fast.upper)
        np.testing.assert_allclose(ctrl[k - 1 + 1 if k < T else T], want, atol=1e-3)


def test_arm_command_trails_a_ramp_by_the_motor_time_constant(params):
    """Bullet's position motor on a target moving at v (under the cap): speed gain x distance, so the
    joint settles v / gain behind it (42 ms at 24/s) and moves at v; every robot's arm has it."""
    from nsmbs_jax.policy import motor_approach
    for robot in ("baxter", "kuka_iiwa14", "pepper"):
        assert PolicyParams.from_scene(build_scene(robot, "cube")).arm_gain == 24.0
    dt, v, gain = params.dt, 0.1, params.arm_gain
    t = np.arange(1, 2001) * dt
    q = np.asarray(motor_approach(jnp.asarray(v * t[:, None]), jnp.zeros(1), dt, gain, np.array([0.5])))[:, 0]
    frac = gain * dt  # the discrete step's steady lag: v dt (1 - frac) / frac
    np.testing.assert_allclose(v * t[-1] - q[-1], v * dt * (1 - frac) / frac, rtol=1e-3)
    assert v / gain - 1.01 * v * dt < v * t[-1] - q[-1] < v / gain  # the continuous motor's v / gain, within a step
    fast = np.asarray(motor_approach(jnp.asarray(10.0 * t[:, None]), jnp.zeros(1), dt, gain, np.array([0.5])))[:, 0]
    np.testing.assert_allclose(np.diff(fast), 0.5 * dt, atol=1e-6)  # a target faster than the cap: the cap


def test_grasp_step_mapping():
    assert int(grasp_step(jnp.asarray(-1.0), 100)) == 0
    assert int(grasp_step(jnp.asarray(1.0), 100)) == 100
    assert int(grasp_step(jnp.asarray(0.0), 101)) == 50


def _authors_targets(start, wp, control_steps, n_steps, dt):
    """The authors' controller, step by step as they wrote it (SciPy's interp1d through knots at the
    middles of the thirds, one target a control step, clipped), as a slow reference."""
    from scipy.interpolate import interp1d
    interval = int(control_steps / 3)
    x = [0] + [int(interval / 2 + i * interval) for i in range(3)]
    f = interp1d(x, np.vstack([start[None], wp]), kind="quadratic", axis=0, bounds_error=False, fill_value="extrapolate")
    ctrl_dt = n_steps * dt / control_steps
    out = []
    for k in range(1, n_steps + 1):
        c = min(int(round(k * dt / ctrl_dt, 9)), control_steps)
        out.append(np.clip(f(c), -1, 1))
    return np.array(out)


@pytest.mark.parametrize("robot", ["baxter", "kuka_iiwa14", "pepper"])
def test_quadratic_spline_is_the_authors_interpolation(robot):
    scene = build_scene(robot, "cube")
    p = PolicyParams.from_scene(scene, "quadratic-spline")
    rng = np.random.default_rng(3)
    n = scene.n_dof
    start = rng.uniform(-0.5, 0.5, n)
    wp = rng.uniform(-1, 1, (3, n))
    got = np.asarray(quadratic_spline_targets(jnp.asarray(wp), jnp.asarray(start), p.spline_basis))
    want = _authors_targets(start, wp, scene.robot.control_steps, scene.n_steps, scene.options.timestep)
    np.testing.assert_allclose(got, want, atol=1e-5)
    # the knots: a physics step inside a knot's control step holds that waypoint (clipped)
    ctrl_dt = scene.n_steps * scene.options.timestep / scene.robot.control_steps
    k = np.arange(1, scene.n_steps + 1)
    c_of_k = np.floor(k * scene.options.timestep / ctrl_dt + 1e-9)
    checked = 0
    for c, v in zip(authors_knots(scene.robot.control_steps)[1:], wp):
        for i in np.flatnonzero(c_of_k == c):
            np.testing.assert_allclose(got[i], np.clip(v, -1, 1), atol=1e-5)
            checked += 1
    assert checked >= (3 if ctrl_dt >= scene.options.timestep else 0)
    assert (np.abs(got) <= 1).all()


def test_baxter_knots_are_the_authors():
    assert authors_knots(200).tolist() == [0, 33, 99, 165]
    assert authors_knots(2000).tolist() == [0, 333, 999, 1665]
