"""Record -> behaviour components b1..b4, eligibility masks, success, energy, mug grasp style (SPEC §4-5).

Pure JAX on fixed-shape arrays, shared by both backends (the native backend's numpy record is
converted on the way in). Record index k is the state at time k * dt.
"""
from __future__ import annotations

import flax.struct
import jax
import jax.numpy as jnp
import numpy as np

COMPONENTS = ("b1", "b2", "b3", "b4")
COMPONENT_SLICES = ((0, 3), (3, 7), (7, 10), (10, 14))
DESCRIPTOR_SIZE = 14
B1_LOW = np.array([-0.35, -0.15, -0.2])
B1_HIGH = np.array([0.35, 0.2, 0.5])
B1_Z_OFFSET = -0.2  # our z is measured from the table top; the reference frame had the table near -0.2
STYLES = ("none", "handle", "in-out", "out", "in")
PEN_MAX = 0.005
TOUCH_WINDOW_S = 1.0


@flax.struct.dataclass
class Outcome:
    """Fixed-shape outcome of a batch of evaluations (the evaluator contract)."""

    components: jnp.ndarray  # [B, 14]: b1 (3) | b2 (4) | b3 (3) | b4 (4)
    masks: jnp.ndarray  # [B, 4] eligibility of b1..b4
    success: jnp.ndarray  # [B]
    valid: jnp.ndarray  # [B]
    energy: jnp.ndarray  # [B]
    t_touch: jnp.ndarray  # [B] first touch step, -1 if never
    t_grasp: jnp.ndarray  # [B]
    style: jnp.ndarray  # [B] index into STYLES (0 unless a successful mug grasp)
    touched: jnp.ndarray  # [B]


def canonical_quat(q):
    """Sign-canonical unit quaternion (w >= 0; for w == 0 the first non-zero of x, y, z is > 0)."""
    q = q / jnp.maximum(jnp.linalg.norm(q, axis=-1, keepdims=True), 1e-12)
    lead = jnp.where(q[..., 0] != 0, q[..., 0], jnp.where(q[..., 1] != 0, q[..., 1], jnp.where(q[..., 2] != 0, q[..., 2], q[..., 3])))
    return jnp.where((lead < 0)[..., None], -q, q)


def _first(mask, start=0):
    """First index >= start where mask [N] is true, or -1."""
    n = mask.shape[-1]
    k = jnp.arange(n)
    m = mask & (k >= start)
    return jnp.where(m.any(), jnp.argmax(m), -1)


def style_of(parts):
    """Mug grasp style from the bitmask of mug parts the hand touches (inner 1, outer 2, bottom 4, handle 8)."""
    inner, outer, handle = (parts & 1) != 0, (parts & 2) != 0, (parts & 8) != 0
    any_part = parts != 0
    return jnp.where(handle, 1, jnp.where(inner & outer, 2, jnp.where(inner, 4, jnp.where(any_part, 3, 0))))


# the success test's clauses (SPEC §5), in the order :func:`success_clauses` gives them; success is all of
# the first five, and the ``end_*`` parts make up ``held_at_end``
CLAUSES = ("valid", "touch_at_close", "rest_at_close", "held_at_end", "held_after_hold")
END_PARTS = ("end_object_off_table", "end_object_off_floor", "end_robot_off_table", "end_gripper_touches",
             "end_penetration_ok")


def success_clauses(rec, t_grasp, n_steps: int, dt: float) -> dict:
    """The grasp-success test of one episode clause by clause (``rec`` per-step arrays [N, ...]):
    ``valid`` (finite, no self-contact), ``touch_at_close`` (the gripper touches the object at
    t_grasp or first within ``TOUCH_WINDOW_S`` after), ``rest_at_close`` (the object on the table at
    t_grasp), ``held_at_end`` (at the motion's last step the object off table and floor, the robot off
    the table, the gripper on the object, penetration within ``PEN_MAX``; each part also given as
    ``end_*``) and ``held_after_hold`` (the same after the frozen hold). ``success`` is the five
    together; ``touched`` (any touch during the motion, b2's eligibility) comes along."""
    N = rec.touch.shape[0]
    T = n_steps
    last, end = T - 1, N - 1
    tg = jnp.clip(t_grasp, 0, T - 1)
    t_after = _first(rec.touch, tg)
    window = int(round(TOUCH_WINDOW_S / dt))

    def parts(k):
        return (~rec.obj_table[k], ~rec.obj_floor[k], ~rec.robot_table[k], rec.touch[k], rec.pen[k] <= PEN_MAX)

    at_end = parts(last)
    c = {"valid": rec.finite.all() & ~rec.self_contact.any(),
         "touch_at_close": rec.touch[tg] | ((t_after >= 0) & (t_after - tg <= window)),
         "rest_at_close": rec.obj_table[tg],
         "held_at_end": jnp.stack(at_end).all(),
         "held_after_hold": jnp.stack(parts(end)).all(),
         "touched": rec.touch[:T].any()}
    c.update(zip(END_PARTS, at_end))
    c["success"] = jnp.stack([c[k] for k in CLAUSES]).all()
    return c


def episode_outcome(rec, t_grasp, n_steps: int, dt: float, has_parts: bool, frame_yaw: float = 0.0):
    """Outcome of one episode; ``rec`` holds per-step arrays [N, ...] (N = T + hold steps).

    ``frame_yaw``: the yaw of the reference's world frame in the scene's (``RobotSpec.reference_yaw``);
    b1's horizontal displacement is expressed in the reference's frame, where its clipping box lies."""
    T = n_steps
    last = T - 1
    c = success_clauses(rec, t_grasp, n_steps, dt)
    valid, touched, success = c["valid"], c["touched"], c["success"]
    t_touch = _first(rec.touch[:T])
    p0 = rec.obj_pos[0]
    dx, dy = rec.obj_pos[last, 0] - p0[0], rec.obj_pos[last, 1] - p0[1]
    c, s = np.cos(frame_yaw), np.sin(frame_yaw)  # into the reference's frame: rotate by -frame_yaw
    b1 = jnp.clip(jnp.array([c * dx + s * dy, -s * dx + c * dy, rec.obj_pos[last, 2] - p0[2] + B1_Z_OFFSET]), B1_LOW, B1_HIGH)
    b2 = canonical_quat(rec.ee_quat[T // 2])
    kt = jnp.maximum(t_touch, 0)
    b3 = rec.ee_pos[kt] - p0
    b4 = canonical_quat(rec.ee_quat[kt])
    comps = jnp.concatenate([b1, b2, b3, b4])
    masks = jnp.stack([valid, valid & touched, success, success])
    comps = jnp.where(jnp.isfinite(comps), comps, 0.0)
    energy = jnp.where(valid, rec.effort[last], 0.0)  # the record's effort is cumulative
    style = jnp.where(success & has_parts, style_of(rec.parts[last]), 0)
    return Outcome(components=comps, masks=masks, success=success, valid=valid, energy=energy,
                   t_touch=t_touch.astype(jnp.int32), t_grasp=t_grasp.astype(jnp.int32), style=style.astype(jnp.int32),
                   touched=touched & valid)


def batch_clauses(rec, t_grasp, n_steps: int, dt: float) -> dict:
    """vmap of :func:`success_clauses` over the batch axis: name -> [B] booleans."""
    return jax.vmap(lambda r, tg: success_clauses(r, tg, n_steps, dt))(rec, t_grasp)


def batch_outcome(rec, t_grasp, n_steps: int, dt: float, has_parts: bool, frame_yaw: float = 0.0) -> Outcome:
    """vmap of :func:`episode_outcome` over the batch axis."""
    return jax.vmap(lambda r, tg: episode_outcome(r, tg, n_steps, dt, has_parts, frame_yaw))(rec, t_grasp)
