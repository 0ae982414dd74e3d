"""URDF -> MuJoCo conversion: yourdfpy parses and validates, MuJoCo's compiler converts.

The converter keeps every URDF link as a MuJoCo body (``fusestatic`` off) so that forward kinematics
can be compared link by link, drops visual geometry, and turns collision cylinders into capsules of
the same overall length (MJX cannot collide cylinders with boxes; capsules collide with everything).
"""
from __future__ import annotations

import os
import re
import xml.etree.ElementTree as ET
from dataclasses import dataclass

import mujoco
import numpy as np

from ..errors import InputError


@dataclass(frozen=True)
class ImportOptions:
    """Options of :func:`import_urdf`.

    Attributes:
      cylinders_as_capsules: replace collision cylinders by capsules of equal overall length.
      ee_link: optional link name to mark with an ``ee`` site (checked to exist).
      finger_links: optional link names whose geoms are marked as fingers (checked to exist).
    """

    cylinders_as_capsules: bool = True
    ee_link: str | None = None
    finger_links: tuple[str, ...] = ()


def _parse(path: str):
    import yourdfpy

    if not os.path.isfile(path):
        raise InputError(f"URDF file not found: {path}")
    try:
        root = ET.parse(path).getroot()
    except ET.ParseError as exc:
        raise InputError(f"malformed URDF {path}: {exc}") from None
    links = {e.get("name") for e in root.findall("link")}
    for joint in root.findall("joint"):
        for end in ("parent", "child"):
            e = joint.find(end)
            name = e.get("link") if e is not None else None
            if name not in links:
                what = f"{end} link '{name}', which no <link> defines" if name else f"no {end} link"
                raise InputError(f"malformed URDF {path}: joint '{joint.get('name')}' names {what}")
    base = os.path.dirname(os.path.abspath(path))
    try:
        urdf = yourdfpy.URDF.load(path, load_meshes=False, build_scene_graph=True,
                                  build_collision_scene_graph=False, mesh_dir=base)
    except Exception as exc:  # yourdfpy raises many kinds
        raise InputError(f"malformed URDF {path}: {str(exc).splitlines()[0] if str(exc) else type(exc).__name__}") from None
    if not urdf.validate():
        raise InputError(f"invalid URDF {path}: yourdfpy validation failed (missing links, joints or duplicate names)")
    for link in urdf.robot.links:
        for item in list(link.collisions) + list(link.visuals):
            mesh = item.geometry.mesh if item.geometry is not None else None
            if mesh is not None:
                fname = mesh.filename
                local = fname.split("://", 1)[-1]
                cands = [os.path.join(base, local), os.path.join(base, os.path.basename(local))]
                if not any(os.path.isfile(c) for c in cands):
                    raise InputError(f"URDF {path}: link '{link.name}' references a missing mesh '{fname}'")
    return urdf


def load_urdf(path: str):
    """Parse and validate a URDF with yourdfpy (one-line :class:`InputError` on any problem)."""
    return _parse(path)


def import_urdf(path: str, options: ImportOptions = ImportOptions()) -> mujoco.MjSpec:
    """Converts a URDF file to a MuJoCo :class:`mujoco.MjSpec` (one body per URDF link)."""
    urdf = _parse(path)
    link_names = set(urdf.link_map)
    for name in ((options.ee_link,) if options.ee_link else ()) + tuple(options.finger_links):
        if name not in link_names:
            raise InputError(f"URDF {path}: unknown link '{name}' (links: {', '.join(sorted(link_names))})")
    text = open(path).read()
    # the MuJoCo compiler extension element: keep every link, drop visuals
    ext = '<mujoco><compiler fusestatic="false" discardvisual="true" strippath="false"/></mujoco>'
    text, n = re.subn(r"(<robot\b[^>]*>)", r"\1" + ext, text, count=1)
    if n != 1:
        raise InputError(f"malformed URDF {path}: no <robot> element")
    try:
        spec = mujoco.MjSpec.from_string(text)
        spec.meshdir = os.path.dirname(os.path.abspath(path))
        spec.compile()
    except Exception as exc:
        raise InputError(f"URDF {path} does not compile in MuJoCo: {str(exc).splitlines()[0]}") from None
    if options.cylinders_as_capsules:
        for geom in spec.geoms:
            if geom.type == mujoco.mjtGeom.mjGEOM_CYLINDER:
                r, half = geom.size[0], geom.size[1]
                geom.type = mujoco.mjtGeom.mjGEOM_CAPSULE
                geom.size = [r, max(half - r, 1e-4), 0]
    if options.ee_link:
        spec.body(options.ee_link).add_site(name="ee", size=[0.005, 0, 0])
    for i, geom in enumerate(spec.geoms):
        if not geom.name:
            geom.name = f"{geom.parent.name}_geom{i}"
    for link in options.finger_links:
        for g in spec.body(link).geoms:
            g.name = f"finger_{g.name}"
    return spec


def urdf_to_mjcf(path: str, out: str, options: ImportOptions = ImportOptions()) -> None:
    """Writes the MJCF of a URDF, atomically: no half-written file is ever left at ``out``."""
    spec = import_urdf(path, options)
    spec.compile()
    xml = spec.to_xml()
    tmp = out + ".tmp"
    with open(tmp, "w") as fh:
        fh.write(xml)
    os.replace(tmp, out)


def urdf_link_poses(urdf, q: dict[str, float]) -> dict[str, np.ndarray]:
    """World 4x4 poses of every link of a yourdfpy URDF at joint values ``q`` (others at 0)."""
    cfg = np.array([q.get(j, 0.0) for j in urdf.actuated_joint_names])
    urdf.update_cfg(cfg)
    return {name: urdf.get_transform(name) for name in urdf.link_map}
