"""Genome -> open-loop joint targets (SPEC §3), as pure JAX functions.

A genome ``theta`` in [-1, 1]^(3 n + 1) holds three joint-space waypoints and one gripper gene ``g``.
The arm's command approaches the interpolated targets as the reference's position motors move their
joints: each second by ``RobotSpec.arm_gain`` times the remaining distance (Bullet's default gain:
24/s, a 42 ms time constant), at most at the robot's joint speed caps (without a gain: at the cap
until it is there). The gripper command switches from open to closed at
``t_grasp = floor((g + 1) / 2 * T)`` and never reopens, and approaches the switched target the same
way (``GripperSpec.gain`` / ``speed``). After T the arm is frozen at its last command and the gripper
stays closed for the extra hold second.

Each arm servo's command leads that path by ``kv / kp`` times its rate: a position servo's damping
pulls towards zero speed, so a plain target lags a moving one by ``kv / kp`` times its speed (0.05
rad on Baxter's wrist at 0.52 rad/s); with the lead the servo follows the motor's path (a PD on the
tracking error), as the reference's joints do (docs/fidelity.md).
"""
from __future__ import annotations

from dataclasses import dataclass

import jax
import jax.numpy as jnp
import numpy as np

INTERPOLATIONS = ("cubic", "quadratic-spline")


@dataclass(frozen=True)
class PolicyParams:
    """Host-side constants of a scene's policy (built once from a :class:`~nsmbs_jax.scenes.Scene`)."""

    lower: np.ndarray  # [n] joint limits
    upper: np.ndarray
    start: np.ndarray  # [n] start pose
    vmax: np.ndarray  # [n] commanded-speed caps (rad/s)
    dt: float
    n_steps: int  # T in steps
    n_hold: int
    ctrl_base: np.ndarray  # [nu] ctrl vector at rest (arm start pose, gripper open)
    arm_act: np.ndarray  # [n]
    grip_act: np.ndarray  # [m]
    grip_open: np.ndarray  # [m]
    grip_closed: np.ndarray  # [m]
    interpolation: str = "cubic"
    spline_basis: np.ndarray | None = None  # [T, 4] (quadratic-spline only, :func:`quadratic_spline_basis`)
    lead: np.ndarray | None = None  # [n] velocity lead of the servo commands (s): the arm servos' kv / kp
    grip_gain: float | None = None  # the gripper command's approach rate (1/s), None: it jumps
    grip_vmax: float | None = None  # cap on the gripper command's speed (units a second), None: no cap
    arm_gain: float | None = None  # the arm command's approach rate (1/s), None: it moves at its cap

    @classmethod
    def from_scene(cls, scene, interpolation: str = "cubic") -> "PolicyParams":
        from .errors import InputError
        if interpolation not in INTERPOLATIONS:
            raise InputError(f"unknown interpolation '{interpolation}' (known: {', '.join(INTERPOLATIONS)})")
        r = scene.robot
        basis = (quadratic_spline_basis(scene.n_steps, scene.options.timestep, r.control_steps)
                 if interpolation == "quadratic-spline" else None)
        return cls(lower=scene.arm_lower, upper=scene.arm_upper, start=np.array(r.start_pose, float),
                   vmax=np.array(r.speed_limits, float), dt=scene.options.timestep, n_steps=scene.n_steps,
                   n_hold=scene.n_hold, ctrl_base=scene.ctrl_open, arm_act=scene.arm_act, grip_act=scene.grip_act,
                   grip_open=np.array(r.gripper.open, float), grip_closed=scene.ctrl_closed_grip,
                   interpolation=interpolation, spline_basis=basis,
                   lead=np.asarray(r.arm_kv, float) / np.asarray(r.arm_kp, float), grip_gain=r.gripper.gain,
                   grip_vmax=r.gripper.speed, arm_gain=r.arm_gain)

    @property
    def n_dof(self) -> int:
        return len(self.lower)


def denormalize(a, lower, upper):
    """Maps normalised values ``a`` in [-1, 1] to joint values in [lower, upper]."""
    return lower + (a + 1.0) / 2.0 * (upper - lower)


def grasp_step(g, n_steps):
    """``t_grasp`` in steps for gripper gene ``g``: floor((g + 1) / 2 * T), in [0, T]."""
    return jnp.clip(jnp.floor((g + 1.0) / 2.0 * n_steps), 0, n_steps).astype(jnp.int32)


def cubic_targets(theta_wp, start_norm, n_steps):
    """Paper: waypoints at T/3, 2T/3 and T joined from the start by smooth cubic (zero-velocity) segments.

    Args: theta_wp [3, n] normalised waypoints, start_norm [n] normalised start pose.
    Returns: [n_steps, n] normalised targets for steps 1..T.
    """
    knots = jnp.concatenate([start_norm[None], theta_wp], axis=0)  # [4, n]
    t = jnp.arange(1, n_steps + 1) / n_steps * 3.0  # segment coordinate in [0, 3]
    seg = jnp.clip(jnp.floor(t).astype(jnp.int32), 0, 2)
    s = jnp.clip(t - seg, 0.0, 1.0)
    h = (3.0 * s**2 - 2.0 * s**3)[:, None]
    return knots[seg] + (knots[seg + 1] - knots[seg]) * h


def authors_knots(control_steps: int) -> np.ndarray:
    """The control steps at which the authors' controller places its knots: the start pose at 0 and
    the three waypoints in the middle of the episode's thirds, ``int(I / 2) + i I`` with
    ``I = int(control_steps / 3)`` (Baxter, 200 steps: 0, 33, 99, 165)."""
    interval = int(control_steps / 3)
    return np.array([0] + [int(interval / 2 + i * interval) for i in range(3)])


def quadratic_spline_basis(n_steps: int, dt: float, control_steps: int) -> np.ndarray:
    """The authors' interpolation as a fixed linear map: ``[n_steps, 4]`` weights that turn the four
    knot values (start pose, three waypoints) into the target of each physics step 1..T.

    The authors' controller (grab-babling, ``InterpolateKeyPointsGrip``) interpolates the knots of
    :func:`authors_knots` with SciPy's ``interp1d(kind="quadratic", fill_value="extrapolate")`` and
    holds each control step's target for the physics steps of that control step; the episode's T is
    ``control_steps`` control steps. A quadratic interpolating spline is linear in the knot values,
    so its weights are computed once here, on the host, by interpolating the identity."""
    from scipy.interpolate import interp1d
    ctrl_dt = n_steps * dt / control_steps
    k = np.arange(1, n_steps + 1)
    c = np.minimum(np.floor(k * dt / ctrl_dt + 1e-9), control_steps)  # control step that step k falls in
    return interp1d(authors_knots(control_steps), np.eye(4), kind="quadratic", axis=0, fill_value="extrapolate")(c)


def quadratic_spline_targets(theta_wp, start_norm, basis):
    """Authors' code: their quadratic spline through the start pose and the three waypoints
    (:func:`quadratic_spline_basis`), extrapolated past the last knot and clipped to [-1, 1].

    Args: theta_wp [3, n] normalised waypoints, start_norm [n], basis [T, 4].
    Returns: [T, n] normalised targets for steps 1..T."""
    knots = jnp.concatenate([start_norm[None], theta_wp], axis=0)  # [4, n]
    return jnp.clip(jnp.asarray(basis, knots.dtype) @ knots, -1.0, 1.0)


def motor_approach(target, q0, dt, gain=None, vmax=None):
    """A position motor's path to ``target`` [N, m] from ``q0``: each step it moves ``gain * dt`` of the
    remaining distance (all of it without a gain), at most ``vmax * dt`` (no cap without one)."""
    frac = 1.0 if gain is None else min(1.0, gain * dt)
    cap = jnp.inf if vmax is None else vmax * dt

    def body(q, tgt):
        q = q + jnp.clip(frac * (tgt - q), -cap, cap)
        return q, q
    _, out = jax.lax.scan(body, q0, target)
    return out


def controls(theta, p: PolicyParams):
    """Full control sequence [T + hold, nu] and t_grasp for one genome ``theta`` [3 n + 1]."""
    n = p.n_dof
    lower, upper, start = jnp.asarray(p.lower), jnp.asarray(p.upper), jnp.asarray(p.start)
    start_norm = 2.0 * (start - lower) / (upper - lower) - 1.0
    wp = theta[: 3 * n].reshape(3, n)
    if p.interpolation == "cubic":
        norm = cubic_targets(wp, start_norm, p.n_steps)
    else:
        norm = quadratic_spline_targets(wp, start_norm, p.spline_basis)
    q_star = denormalize(norm, lower, upper)
    q_cmd = motor_approach(q_star, start, p.dt, p.arm_gain, np.asarray(p.vmax))  # [T, n]
    q_cmd = jnp.concatenate([start[None], q_cmd[:-1]], axis=0)  # ctrl at step k aims at the target of step k
    q_cmd = jnp.concatenate([q_cmd, jnp.repeat(q_cmd[-1:], p.n_hold, axis=0)], axis=0)
    if p.lead is not None:  # the servo's damping then acts on the error's rate, not on the joint's speed
        vel = jnp.diff(q_cmd, axis=0, prepend=q_cmd[:1]) / p.dt
        q_cmd = q_cmd + jnp.asarray(p.lead) * vel
    tg = grasp_step(theta[3 * n], p.n_steps)
    k = jnp.arange(p.n_steps + p.n_hold)
    closed = (k >= tg)[:, None]
    grip = jnp.where(closed, jnp.asarray(p.grip_closed)[None], jnp.asarray(p.grip_open)[None])
    if p.grip_gain is not None or p.grip_vmax is not None:
        grip = motor_approach(grip, jnp.asarray(p.grip_open, grip.dtype), p.dt, p.grip_gain, p.grip_vmax)
    ctrl = jnp.broadcast_to(jnp.asarray(p.ctrl_base), (p.n_steps + p.n_hold, len(p.ctrl_base)))
    ctrl = ctrl.at[:, p.arm_act].set(q_cmd).at[:, p.grip_act].set(grip)
    return ctrl, tg


def batch_controls(genomes, p: PolicyParams):
    """vmap of :func:`controls` over genomes [B, G] -> ([B, N, nu], [B])."""
    return jax.vmap(lambda th: controls(th, p))(genomes)
