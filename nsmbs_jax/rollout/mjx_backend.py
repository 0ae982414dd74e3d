"""MJX backend: ``jax.lax.scan`` over steps, ``vmap`` over the batch; jit-compilable inside a larger program.

The record is computed from MJX's fixed-size contact list with the same rules as the native
backend's sensors (``record.contact_flags``).
"""
from __future__ import annotations

import functools

import jax
import jax.numpy as jnp
import mujoco
import numpy as np
from mujoco import mjx

from .record import Record, contact_flags


@functools.lru_cache(maxsize=16)
def put_scene(scene):
    """The scene's MjModel on the device (``mjx.put_model``, sleeping off: ``scenes.awake``); raises a
    one-line error if MJX cannot run it."""
    from ..errors import InputError
    from ..scenes import awake
    try:
        return mjx.put_model(awake(scene.model))
    except Exception as exc:
        raise InputError(f"MJX cannot run scene {scene.name}: {str(exc).splitlines()[0]}") from None


def make_rollout(scene):
    """Returns ``rollout(ctrl [N, nu]) -> Record [N, ...]`` for one episode (pure; vmap it)."""
    mx = put_scene(scene)
    m = scene.model
    geom_class = jnp.asarray(scene.geom_class)
    geom_part = jnp.asarray(scene.geom_part)
    obj, ee = scene.object_body, scene.ee_body
    d0 = mjx.make_data(mx)
    d0 = d0.replace(qpos=jnp.asarray(scene.initial_qpos()), ctrl=jnp.asarray(scene.ctrl_open))

    def one_step(carry, u):
        d, energy = carry
        d = d.replace(ctrl=u)
        d = mjx.step(mx, d)
        c = d._impl.contact
        active = (c.dist - c.includemargin) <= 0
        flags = contact_flags(geom_class, geom_part, c.geom[:, 0], c.geom[:, 1], c.dist, active)
        finite = jnp.isfinite(d.qpos).all() & jnp.isfinite(d.qvel).all()
        rec = Record(obj_pos=d.xpos[obj], ee_pos=d.xpos[ee], ee_quat=d.xquat[ee], touch=flags["touch"], pen=flags["pen"],
                     obj_table=flags["obj_table"], obj_floor=flags["obj_floor"], robot_table=flags["robot_table"],
                     self_contact=flags["self_contact"], parts=flags["parts"].astype(jnp.int32),
                     effort=energy + jnp.abs(d.actuator_force).sum(), finite=finite)
        return (d, rec.effort), rec

    def rollout(ctrl):
        _, rec = jax.lax.scan(one_step, (d0, jnp.zeros(())), ctrl)
        return rec._replace(finite=jnp.cumprod(rec.finite.astype(jnp.int32)).astype(bool))

    return rollout
