"""MJX backend: ``jax.lax.scan`` over steps, ``vmap`` over the batch; jit-compilable inside a larger program.

The record is computed from MJX's fixed-size contact list with the same rules as the native
backend's sensors (``record.contact_flags``). That list is capped at the scene's
``contact_budget`` per contact dimension (:func:`mjx_model`).
"""
from __future__ import annotations

import functools

import jax
import jax.numpy as jnp
import mujoco
import numpy as np
from mujoco import mjx

from .record import Record, contact_flags


def mjx_model(scene) -> mujoco.MjModel:
    """The MjModel that MJX steps: the scene's as the device gets it (``scenes.device_model``: sleeping
    off) with MJX's ``max_contact_points`` set to ``Scene.contact_budget``.

    Without it, MJX's JAX implementation gives every contact point that every candidate geom pair
    could make a slot, and constraint rows for it, at every step: 98 slots and 343 rows on Kuka +
    cube, 764 and 3,007 on Kuka + mug, where MJX's own fixture grasps meet at most 12 and 33 active
    contacts. With it, MJX keeps the ``contact_budget`` most penetrating contacts of each contact
    dimension (32 and 64 there); contacts that are not active exert no force, so while no more than
    that many are active the physics is the same (up to the order of the sums). A step where the
    budget may have dropped an active contact is caught by :func:`budget_full`. The speed it buys:
    ``benchmarks/mjx_budget.py`` (benchmarks/RESULTS.md)."""
    from ..scenes import device_model
    spec = scene.spec.copy()
    spec.add_numeric(name="max_contact_points", data=[scene.contact_budget])
    return device_model(spec.compile())


def capped_ends(scene, d0=None) -> np.ndarray:
    """Indices, in MJX's capped contact list, of the last contact of each contact dimension whose
    candidates outnumber the budget (MJX lists the contacts by dimension, each capped group sorted
    from the most penetrating: ``top_k``). ``d0``: an MJX Data of :func:`put_scene`'s model, if the
    caller has one already (else one is made)."""
    if d0 is None:
        d0 = mjx.make_data(put_scene(scene))
    full = np.asarray(mjx.make_data(scene.model)._impl.contact.dim)
    dims = np.asarray(d0._impl.contact.dim)
    budget = scene.contact_budget
    return np.array([np.flatnonzero(dims == c)[-1] for c in np.unique(dims) if (full == c).sum() > budget],
                    dtype=np.int32)


def budget_full(active, ends) -> jnp.ndarray:
    """Whether a capped group's least penetrating kept contact is active (``active [C]``, ``ends`` from
    :func:`capped_ends`): then more contacts of its dimension may have been active than the budget
    kept, and the step is not to be trusted."""
    return active[ends].any() if len(ends) else jnp.zeros((), bool)


@functools.lru_cache(maxsize=16)
def put_scene(scene):
    """:func:`mjx_model` of the scene on the device (``mjx.put_model``); raises a one-line error if MJX
    cannot run it."""
    from ..errors import InputError
    try:
        return mjx.put_model(mjx_model(scene))
    except Exception as exc:
        raise InputError(f"MJX cannot run scene {scene.name}: {str(exc).splitlines()[0]}") from None


def _episode(scene):
    """``(mx, d0, episode)``: the scene's device model, its start Data and ``episode(mx, d0, ctrl [N, nu])
    -> Record [N, ...]``, one episode stepped on the model given (pure; vmap it)."""
    mx = put_scene(scene)
    geom_class = jnp.asarray(scene.geom_class)
    geom_part = jnp.asarray(scene.geom_part)
    obj, ee = scene.object_body, scene.ee_body
    d0 = mjx.make_data(mx)
    ends = jnp.asarray(capped_ends(scene, d0))
    d0 = d0.replace(qpos=jnp.asarray(scene.initial_qpos()), ctrl=jnp.asarray(scene.ctrl_open))

    def one_step(mx, carry, u):
        d, energy = carry
        d = d.replace(ctrl=u)
        d = mjx.step(mx, d)
        c = d._impl.contact
        active = (c.dist - c.includemargin) <= 0
        flags = contact_flags(geom_class, geom_part, c.geom[:, 0], c.geom[:, 1], c.dist, active)
        finite = jnp.isfinite(d.qpos).all() & jnp.isfinite(d.qvel).all() & ~budget_full(active, ends)
        rec = Record(obj_pos=d.xpos[obj], ee_pos=d.xpos[ee], ee_quat=d.xquat[ee], touch=flags["touch"], pen=flags["pen"],
                     obj_table=flags["obj_table"], obj_floor=flags["obj_floor"], robot_table=flags["robot_table"],
                     self_contact=flags["self_contact"], parts=flags["parts"].astype(jnp.int32),
                     effort=energy + jnp.abs(d.actuator_force).sum(), finite=finite)
        return (d, rec.effort), rec

    def episode(mx, d0, ctrl):
        _, rec = jax.lax.scan(functools.partial(one_step, mx), (d0, jnp.zeros(())), ctrl)
        return rec._replace(finite=jnp.cumprod(rec.finite.astype(jnp.int32)).astype(bool))

    return mx, d0, episode


def make_rollout(scene):
    """Returns ``rollout(ctrl [N, nu]) -> Record [N, ...]`` for one episode (pure; vmap it)."""
    mx, d0, episode = _episode(scene)
    return lambda ctrl: episode(mx, d0, ctrl)


#: model fields a world of :func:`make_world_rollout` may set for itself
WORLD_FIELDS = ("geom_friction", "pair_friction", "actuator_forcerange")


def make_world_rollout(scene):
    """Returns ``rollout(ctrl [N, nu], qpos [nq], fields) -> Record [N, ...]`` for one episode that starts
    from ``qpos`` and steps a model whose :data:`WORLD_FIELDS` named in ``fields`` (a dict of arrays
    shaped as the model's) are its own (pure; vmap it over all three for a batch of worlds, each with
    its own start and fields). Given the model's own values it is :func:`make_rollout`'s episode."""
    mx, d0, episode = _episode(scene)

    def rollout(ctrl, qpos, fields):
        unknown = set(fields) - set(WORLD_FIELDS)
        if unknown:
            raise ValueError(f"not a per-world field: {', '.join(sorted(unknown))}")
        return episode(mx.replace(**fields), d0.replace(qpos=qpos), ctrl)

    return rollout
