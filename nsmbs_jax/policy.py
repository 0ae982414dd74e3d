"""Genome -> open-loop joint targets (SPEC §3), as pure JAX functions.

A genome ``theta`` in [-1, 1]^(3 n + 1) holds three joint-space waypoints and one gripper gene ``g``.
The commanded targets are rate-limited to the robot's joint speed caps, then the gripper command
switches from open to closed at ``t_grasp = floor((g + 1) / 2 * T)`` and never reopens. After T the
arm is frozen at its last command and the gripper stays closed for the extra hold second.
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

    @classmethod
    def from_scene(cls, scene, interpolation: str = "cubic") -> "PolicyParams":
        from .errors import InputError
        if interpolation not in INTERPOLATIONS:
            raise InputError(f"unknown interpolation '{interpolation}' (known: {', '.join(INTERPOLATIONS)})")
        r = scene.robot
        return cls(lower=scene.arm_lower, upper=scene.arm_upper, start=np.array(r.start_pose, float),
                   vmax=np.array(r.speed_limits, float), dt=scene.options.timestep, n_steps=scene.n_steps,
                   n_hold=scene.n_hold, ctrl_base=scene.ctrl_open, arm_act=scene.arm_act, grip_act=scene.grip_act,
                   grip_open=np.array(r.gripper.open, float), grip_closed=scene.ctrl_closed_grip,
                   interpolation=interpolation)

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


def quadratic_spline_targets(theta_wp, start_norm, n_steps):
    """Authors' code: a C1 quadratic spline through 4 knots (start at step 0, waypoints at T/6, T/2,
    5T/6) that starts at rest, is extrapolated to T, and is clipped to [-1, 1]."""
    tk = jnp.array([0.0, 1 / 6, 1 / 2, 5 / 6])
    y = jnp.concatenate([start_norm[None], theta_wp], axis=0)  # [4, n]
    h = tk[1:] - tk[:-1]
    b = [jnp.zeros_like(start_norm)]
    c = []
    for i in range(3):
        ci = (y[i + 1] - y[i] - b[i] * h[i]) / h[i] ** 2
        c.append(ci)
        b.append(b[i] + 2 * ci * h[i])
    b, c = jnp.stack(b[:3]), jnp.stack(c)
    t = jnp.arange(1, n_steps + 1) / n_steps
    seg = jnp.clip(jnp.searchsorted(tk[1:], t, side="left"), 0, 2)
    dt = (t - tk[seg])[:, None]
    return jnp.clip(y[seg] + b[seg] * dt + c[seg] * dt**2, -1.0, 1.0)


def rate_limit(q_target, q0, max_step):
    """Commanded targets that follow ``q_target`` [N, n] from ``q0`` moving at most ``max_step`` per step."""
    def body(q, tgt):
        q = q + jnp.clip(tgt - q, -max_step, max_step)
        return q, q
    _, out = jax.lax.scan(body, q0, q_target)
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
        norm = quadratic_spline_targets(wp, start_norm, p.n_steps)
    q_star = denormalize(norm, lower, upper)
    q_cmd = rate_limit(q_star, start, jnp.asarray(p.vmax) * p.dt)  # [T, n]
    q_cmd = jnp.concatenate([start[None], q_cmd[:-1]], axis=0)  # ctrl at step k aims at the target of step k
    q_cmd = jnp.concatenate([q_cmd, jnp.repeat(q_cmd[-1:], p.n_hold, axis=0)], axis=0)
    tg = grasp_step(theta[3 * n], p.n_steps)
    k = jnp.arange(p.n_steps + p.n_hold)
    closed = (k >= tg)[:, None]
    grip = jnp.where(closed, jnp.asarray(p.grip_closed)[None], jnp.asarray(p.grip_open)[None])
    ctrl = jnp.broadcast_to(jnp.asarray(p.ctrl_base), (p.n_steps + p.n_hold, len(p.ctrl_base)))
    ctrl = ctrl.at[:, p.arm_act].set(q_cmd).at[:, p.grip_act].set(grip)
    return ctrl, tg


def batch_controls(genomes, p: PolicyParams):
    """vmap of :func:`controls` over genomes [B, G] -> ([B, N, nu], [B])."""
    return jax.vmap(lambda th: controls(th, p))(genomes)
