"""The small per-step record that both backends return (the evaluator's only physics output).

Index k of every field describes the state at time k * dt, when control k is applied.
"""
from __future__ import annotations

from typing import NamedTuple

import jax.numpy as jnp
import numpy as np

from ..scenes.compose import ARM, FINGER, FLOOR, HAND, OBJECT, STATIC, TABLE


class Record(NamedTuple):
    obj_pos: jnp.ndarray  # [B, N, 3] object body origin
    ee_pos: jnp.ndarray  # [B, N, 3] gripper tool point
    ee_quat: jnp.ndarray  # [B, N, 4] gripper orientation (w, x, y, z)
    touch: jnp.ndarray  # [B, N] a finger geom (the robot's touch_root subtree) in contact with the object
    pen: jnp.ndarray  # [B, N] deepest finger-object penetration (m, >= 0)
    obj_table: jnp.ndarray  # [B, N] object touches the table
    obj_floor: jnp.ndarray  # [B, N] object touches the floor
    robot_table: jnp.ndarray  # [B, N] some robot geom touches the table
    self_contact: jnp.ndarray  # [B, N] disallowed robot self-contact
    parts: jnp.ndarray  # [B, N] bit k set: the fingers touch mug part k (inner, outer, bottom, handle)
    effort: jnp.ndarray  # [B, N] running sum over steps 0..k and actuators of |actuator force| (energy)
    finite: jnp.ndarray  # [B, N] the simulation state is finite and was not reset


def contact_flags(geom_class, geom_part, g1, g2, dist, active):
    """Per-step record flags from a list of contacts (geom ids, signed distance, active mask).

    Works on numpy or jax arrays of contacts [C]; returns a dict of scalars.
    """
    xp = jnp if not isinstance(g1, np.ndarray) else np
    c1, c2 = geom_class[g1], geom_class[g2]

    def pair(a, b):
        return active & ((((c1 & a) != 0) & ((c2 & b) != 0)) | (((c1 & b) != 0) & ((c2 & a) != 0)))

    hand_obj = pair(FINGER, OBJECT)
    robot = ARM | HAND | FINGER | STATIC
    part = xp.where(c1 == OBJECT, geom_part[g1], geom_part[g2])
    bits = xp.where(hand_obj & (part >= 0), xp.left_shift(1, xp.maximum(part, 0)), 0)
    return dict(
        touch=hand_obj.any(),
        pen=xp.max(xp.where(hand_obj, -dist, 0.0), initial=0.0),
        obj_table=pair(OBJECT, TABLE).any(),
        obj_floor=pair(OBJECT, FLOOR).any(),
        robot_table=pair(ARM | HAND | FINGER, TABLE).any(),
        self_contact=(active & ((c1 & robot) != 0) & ((c2 & robot) != 0)).any(),
        parts=_bit_or(bits, xp),
    )


def _bit_or(bits, xp):
    out = 0
    for k in range(4):
        out = out | xp.where(((bits >> k) & 1).any(), 1 << k, 0)
    return out
