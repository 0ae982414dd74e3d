"""The per-step record as MuJoCo sensors: one sensor model and one parser for the backends that read sensors.

The native backend (C rollouts) and the ``warp`` backend (MJX's MuJoCo Warp implementation) both
run the scene with these sensors appended and turn ``sensordata [..., N, nsensordata]`` into a
:class:`~nsmbs_jax.rollout.record.Record` with :func:`parse`, in numpy or in jax.numpy:

* contact sensors on subtrees: hand-object touch and deepest penetration, object-table,
  object-floor, robot-table, robot self-contact, and (mug) the hand on each mug part;
* frame sensors: object origin, tool point position and orientation;
* actuator forces (the effort/energy term) and the clock (a reset by MuJoCo's instability
  guard shows as a clock jump).
"""
from __future__ import annotations

import functools
import re

import mujoco
import numpy as np

from ..scenes.objects import MUG_PARTS
from .record import Record


@functools.lru_cache(maxsize=16)
def sensor_model(scene) -> mujoco.MjModel:
    """The scene's model with the record's sensors appended (same bodies, geoms and state size)."""
    m = scene.model
    body = lambda i: m.body(i).name
    hand, obj, robot, ee = body(scene.hand_root_body), body(scene.object_body), body(scene.robot_root_body), body(scene.ee_body)
    s = [f'<framepos objtype="xbody" objname="{obj}"/>', f'<framepos objtype="xbody" objname="{ee}"/>',
         f'<framequat objtype="xbody" objname="{ee}"/>',
         f'<contact subtree1="{hand}" subtree2="{obj}" data="found dist" reduce="mindist" num="1"/>',
         f'<contact subtree1="{obj}" geom2="table" data="found" num="1"/>',
         f'<contact subtree1="{obj}" geom2="floor" data="found" num="1"/>',
         f'<contact subtree1="{robot}" geom2="table" data="found" num="1"/>',
         f'<contact subtree1="{robot}" subtree2="{robot}" data="found" num="1"/>']
    if scene.obj.has_parts:
        s += [f'<contact subtree1="{hand}" body2="mug_{p}" data="found" num="1"/>' for p in MUG_PARTS]
    s += [f'<actuatorfrc actuator="{m.actuator(i).name}"/>' for i in range(m.nu)]
    s += ['<clock/>']
    xml = scene.spec.to_xml()
    xml = re.sub(r"</mujoco>\s*$", "<sensor>" + "".join(s) + "</sensor></mujoco>", xml)
    return mujoco.MjSpec.from_string(xml).compile()


def parse(scene, model: mujoco.MjModel, sd, xp=np) -> Record:
    """``sensordata [B, N, nsensordata]`` of :func:`sensor_model` -> :class:`Record` (``xp``: numpy or jax.numpy).

    An episode stays ``finite`` up to its first step with a non-finite sensor value or a clock that
    is off the expected ``k * dt`` (MuJoCo reset the state).
    """
    m = model
    cols = [sd[..., m.sensor_adr[k]: m.sensor_adr[k] + m.sensor_dim[k]] for k in range(m.nsensor)]
    obj_pos, ee_pos, ee_quat = cols[0], cols[1], cols[2]
    hand = cols[3]
    touch = hand[..., 0] > 0
    pen = xp.where(touch, xp.maximum(-hand[..., 1], 0.0), 0.0)
    obj_table, obj_floor, robot_table, self_c = (cols[k][..., 0] > 0 for k in (4, 5, 6, 7))
    i = 8
    parts = xp.zeros(sd.shape[:2], np.int32)
    if scene.obj.has_parts:
        for k in range(4):
            parts = parts | xp.where(cols[i + k][..., 0] > 0, 1 << k, 0).astype(np.int32)
        i += 4
    effort = xp.cumsum(xp.abs(xp.concatenate(cols[i:i + m.nu], axis=-1)).sum(-1), axis=1)
    clock = cols[i + m.nu][..., 0]
    N = sd.shape[1]
    expect = xp.arange(N) * m.opt.timestep
    finite = xp.isfinite(sd).all(-1) & (xp.abs(clock - expect) < 0.5 * m.opt.timestep)
    finite = xp.cumprod(finite.astype(np.int32), axis=1).astype(bool)
    return Record(obj_pos=obj_pos, ee_pos=ee_pos, ee_quat=ee_quat, touch=touch, pen=pen, obj_table=obj_table,
                  obj_floor=obj_floor, robot_table=robot_table, self_contact=self_c, parts=parts,
                  effort=effort, finite=finite)
