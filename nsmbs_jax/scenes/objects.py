"""The five objects of the paper, built from collision primitives only.

Each builder adds geoms to an (empty) object body whose origin sits on the table top, at the centre
of the object's footprint. Masses are the reference ones; MuJoCo derives inertia from the geoms.
The mug is truly hollow: inner wall, outer wall, bottom and handle are separate welded bodies
(``mug_inner``, ``mug_outer``, ``mug_bottom``, ``mug_handle``) so contacts name the part touched.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

import mujoco
import numpy as np

from ..errors import InputError

BOX, SPHERE, CAPSULE = mujoco.mjtGeom.mjGEOM_BOX, mujoco.mjtGeom.mjGEOM_SPHERE, mujoco.mjtGeom.mjGEOM_CAPSULE
MUG_PARTS = ("inner", "outer", "bottom", "handle")

#: Bullet collides a mesh as its convex parts grown by a collision margin: the reference's mug rests
#: 0.9 mm above its mesh's bottom, and its handle's contact points lie that far outside the mesh. The
#: shapes built here after the reference's meshes (the mug; Kuka's finger meshes in its URDF) carry it.
BULLET_MESH_MARGIN = 0.0009


@dataclass(frozen=True)
class ObjectSpec:
    """One object.

    Attributes:
      contact_factor: how many times the robot's ``contact_budget`` its scenes need
        (``Scene.contact_budget``): a hand around the mug's walls and handle, each made of many boxes,
        meets more contacts at once (MJX: 33 in Kuka's fixture grasp, 12 on the cube).
      friction: the object's sliding friction in the reference, by robot (key ``"*"``: every other
        robot). The reference's physics (Bullet) multiplies the two bodies' coefficients; the scene
        gives each of the object's contacts that product (``scenes.compose.OBJECT_FRICTION``).
      reference_yaw: the yaw (rad) that turns the object as built here into the reference's object as
        it lies in the reference's world (its mesh's axes): the mug's handle towards the world's -x,
        the gamepad's long side along x with its grips towards -y.
      gripper_slot: the finger slot the reference mounts on a robot's gripper for this object, by
        robot (robots with :class:`~nsmbs_jax.scenes.robots.FingerSlots`; others use their default).
    """

    name: str
    mass: float
    size: tuple[float, float, float]  # bounding box (x, y, z), metres
    build: Callable
    description: str
    has_parts: bool = False
    contact_factor: int = 1
    friction: dict = field(default_factory=lambda: {"*": 1.0})
    gripper_slot: dict = field(default_factory=dict)
    reference_yaw: float = 0.0

    def friction_for(self, robot: str) -> float:
        return float(self.friction.get(robot, self.friction["*"]))


def _geom(body, name, kind, size, pos=(0, 0, 0), quat=(1, 0, 0, 0), mass=None, rgba=(0.8, 0.4, 0.2, 1)):
    g = body.add_geom(name=name, type=kind, size=list(size) + [0] * (3 - len(size)), pos=list(pos),
                      quat=list(quat), rgba=list(rgba))
    if mass is not None:
        g.mass = mass
    return g


def _zrot(a):
    return (np.cos(a / 2), 0, 0, np.sin(a / 2))


def build_cube(body):
    h = 0.0275
    _geom(body, "cube", BOX, (h, h, h), (0, 0, h), mass=0.1, rgba=(0.9, 0.2, 0.2, 1))


def build_sphere(body):
    r = 0.0275
    _geom(body, "sphere", SPHERE, (r,), (0, 0, r), mass=0.1, rgba=(0.2, 0.5, 0.9, 1))


def build_mug(body, n_sides: int = 8):
    """Octagonal mug with the reference's measures as Bullet collides them (``mug.obj`` at scale 0.0038,
    measured from its 40 convex parts, each face out by :data:`BULLET_MESH_MARGIN`): 9.0 cm across the
    body (the octagon's mean radius), 10.8 cm tall, a 7 mm wall split into an inner and an outer skin,
    a 14 mm bottom, and a handle 15.2 mm thick that reaches 8.1 cm from the axis, its bars 2.6 and
    8.5 cm above the bottom."""
    e = BULLET_MESH_MARGIN
    r_mean, t, height, bottom = 0.045 + e, (0.007 + 2 * e) / 2, 0.108 + 2 * e, 0.014 + 2 * e
    apothem_out = r_mean / (np.log(1 / np.cos(np.pi / n_sides) + np.tan(np.pi / n_sides)) / (np.pi / n_sides))
    r_out = apothem_out / np.cos(np.pi / n_sides)
    side = 2 * r_out * np.sin(np.pi / n_sides) + 0.002  # a little overlap closes the corners
    parts = {p: body.add_body(name=f"mug_{p}") for p in MUG_PARTS}
    m_wall = 0.2 * 0.3 / n_sides
    color = {"inner": (0.95, 0.95, 0.9, 1), "outer": (0.2, 0.6, 0.4, 1), "bottom": (0.5, 0.5, 0.5, 1), "handle": (0.9, 0.6, 0.1, 1)}
    zc = (height + bottom) / 2
    hz = (height - bottom) / 2
    for k in range(n_sides):
        a = 2 * np.pi * k / n_sides
        for part, d in (("outer", apothem_out - t / 2), ("inner", apothem_out - 1.5 * t)):
            s = side * d / (apothem_out - t / 2)
            _geom(parts[part], f"mug_{part}_{k}", BOX, (t / 2, s / 2, hz), (d * np.cos(a), d * np.sin(a), zc), _zrot(a),
                  mass=m_wall, rgba=color[part])
    ab = (apothem_out - 2 * t) / np.sqrt(2) * 1.0
    for k in range(2):
        _geom(parts["bottom"], f"mug_bottom_{k}", BOX, (ab, ab, bottom / 2), (0, 0, bottom / 2), _zrot(k * np.pi / 4),
              mass=0.025, rgba=color["bottom"])
    # the handle on the -y side, against a face of the octagon (ObjectSpec.reference_yaw turns it as
    # the reference's mug lies): two bars from the wall and a grip between them, capsules of the
    # reference handle's thickness
    r_h, z_low, z_high = 0.0076 + e, 0.026 + e, 0.085 + e
    y0, y1 = -apothem_out, -(0.081 + e - r_h)  # the wall, the grip's axis
    hq = (np.cos(np.pi / 4), np.sin(np.pi / 4), 0, 0)  # capsule axis along y
    for name, z in (("top", z_high), ("bottom", z_low)):
        _geom(parts["handle"], f"mug_handle_{name}", CAPSULE, (r_h, (y0 - y1) / 2), (0, (y0 + y1) / 2, z), hq, mass=0.01,
              rgba=color["handle"])
    _geom(parts["handle"], "mug_handle_grip", CAPSULE, (r_h, (z_high - z_low) / 2), (0, y1, (z_low + z_high) / 2), mass=0.01,
          rgba=color["handle"])


def build_pin(body):
    """Miniature bowling pin, 13 cm tall, 7 cm wide (capsule belly, neck and head) standing on a small flat foot."""
    rgba = (0.95, 0.95, 0.95, 1)
    _geom(body, "pin_foot", BOX, (0.018, 0.018, 0.003), (0, 0, 0.003), mass=0.01, rgba=rgba)
    _geom(body, "pin_belly", CAPSULE, (0.035, 0.01), (0, 0, 0.047), mass=0.07, rgba=rgba)
    _geom(body, "pin_neck", CAPSULE, (0.014, 0.012), (0, 0, 0.093), mass=0.01, rgba=(0.8, 0.1, 0.1, 1))
    _geom(body, "pin_head", SPHERE, (0.02,), (0, 0, 0.11), mass=0.01, rgba=rgba)


def build_gamepad(body):
    """Gamepad, about 16 x 10 x 7 cm: a flat body with two slanted grips, a front lip and two sticks.

    It rests on the grip ends and the front lip (x points away from the grips, y across)."""
    rgba = (0.15, 0.15, 0.18, 1)
    _geom(body, "gamepad_body", BOX, (0.035, 0.055, 0.013), (0.01, 0, 0.032), mass=0.11, rgba=rgba)
    _geom(body, "gamepad_lip", BOX, (0.008, 0.045, 0.011), (0.037, 0, 0.011), mass=0.02, rgba=rgba)
    for s in (1, -1):
        p0, p1 = np.array([0.0, s * 0.05, 0.032]), np.array([-0.04, s * 0.062, 0.016])
        d = p1 - p0
        L = np.linalg.norm(d)
        z = d / L
        axis = np.cross([0, 0, 1], z)
        ang = np.arccos(z[2])
        axis = axis / np.linalg.norm(axis)
        q = (np.cos(ang / 2), *(np.sin(ang / 2) * axis))
        _geom(body, f"gamepad_grip_{'l' if s > 0 else 'r'}", CAPSULE, (0.016, L / 2), (p0 + p1) / 2, q, mass=0.03, rgba=rgba)
        _geom(body, f"gamepad_stick_{'l' if s > 0 else 'r'}", SPHERE, (0.011,), (0.0, s * 0.025, 0.056), mass=0.005,
              rgba=(0.3, 0.3, 0.35, 1))


OBJECTS: dict[str, ObjectSpec] = {
    # frictions and slots: the reference's get_object() of each robot's environment and the objects'
    # URDFs (<contact> and <baxter slot=...> tags); an object without a value has Bullet's default 0.5
    "cube": ObjectSpec("cube", 0.1, (0.055, 0.055, 0.055), build_cube, "5.5 cm cube, 0.1 kg",
                       friction={"kuka_iiwa14": 0.8, "*": 0.5}),
    "sphere": ObjectSpec("sphere", 0.1, (0.055, 0.055, 0.055), build_sphere, "5.5 cm ball, 0.1 kg",
                         friction={"kuka_iiwa14": 0.7, "*": 0.8}),
    "mug": ObjectSpec("mug", 0.2, (0.09, 0.126, 0.108), build_mug, "hollow mug with handle, 9 x 10.8 cm, 0.2 kg", has_parts=True,
                      contact_factor=2, friction={"*": 0.5}, gripper_slot={"baxter": 2}, reference_yaw=-np.pi / 2),
    "pin": ObjectSpec("pin", 0.1, (0.07, 0.07, 0.13), build_pin, "standing miniature bowling pin, 13 cm, 0.1 kg",
                      friction={"*": 1.0}, gripper_slot={"baxter": 2}),
    "gamepad": ObjectSpec("gamepad", 0.2, (0.1, 0.16, 0.07), build_gamepad, "gamepad with two grips, 16 x 10 x 7 cm, 0.2 kg",
                          friction={"*": 1.0}, reference_yaw=np.pi / 2),
}


def get_object(name: str) -> ObjectSpec:
    try:
        return OBJECTS[name]
    except KeyError:
        raise InputError(f"unknown object '{name}' (known: {', '.join(OBJECTS)})") from None
