"""Our collision primitives against the reference's collision meshes, link by link.

The reference collides each mesh of its URDF as Bullet does: a Wavefront file's groups (``o``/``g``,
as a V-HACD decomposition writes them) one convex hull each, any other mesh one convex hull. Ours are
the primitives of the scene's body of the same name. For every link that has a mesh in theirs and
geoms in ours, the table gives both volumes and their overlap as intersection over union (IoU), and
the share of their volume that ours covers, by Monte Carlo points in the link frame.

    python benchmarks/collision_hulls.py --robot pepper --urdf ~/.qibullet/1.4.3/pepper.urdf \
        --links l_wrist LFinger11_link LFinger13_link LThumb1_link LThumb2_link LForeArm

The URDF's mesh paths are taken relative to the URDF's folder (qibullet's installer puts its Pepper
URDF beside its ``meshes`` folder). Meshes are not a dependency: this is a check of the scene's
numbers against the reference's, run where the reference's files are.
"""
from __future__ import annotations

import argparse
import os
import struct
import sys
import xml.etree.ElementTree as ET

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def _rpy(r, p, y):
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    return np.array([[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
                     [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
                     [-sp, cp * sr, cp * cr]])


def mesh_parts(path: str, scale) -> list[np.ndarray]:
    """The vertex sets Bullet makes convex hulls of: one per group of a .obj, one for an .stl."""
    if path.lower().endswith(".obj"):
        groups, cur = {}, "all"
        for line in open(path):
            if line.startswith(("o ", "g ")):
                cur = line.split()[1] if len(line.split()) > 1 else cur
            elif line.startswith("v "):
                groups.setdefault(cur, []).append([float(x) for x in line.split()[1:4]])
        parts = [np.array(v) for v in groups.values() if len(v) >= 4]
    else:
        b = open(path, "rb").read()
        if b[:5] == b"solid" and b"facet" in b[:400]:
            v = [[float(x) for x in ln.split()[1:4]] for ln in b.decode(errors="ignore").splitlines()
                 if ln.strip().startswith("vertex")]
        else:
            n = struct.unpack("<I", b[80:84])[0]
            rec = np.frombuffer(b[84:84 + 50 * n], dtype=np.dtype([("n", "<3f4"), ("v", "<9f4"), ("a", "<u2")]))
            v = rec["v"].reshape(-1, 3)
        parts = [np.asarray(v, float)]
    return [p * np.asarray(scale, float) for p in parts]


def reference_hulls(urdf: str) -> dict[str, list[np.ndarray]]:
    """link name -> its collision meshes' convex parts, vertices in the link frame."""
    root, out = ET.parse(urdf).getroot(), {}
    for link in root.findall("link"):
        for col in link.findall("collision"):
            mesh = col.find("geometry/mesh")
            if mesh is None:
                continue
            o = col.find("origin")
            xyz = np.array([float(x) for x in (o.get("xyz", "0 0 0") if o is not None else "0 0 0").split()])
            rpy = [float(x) for x in (o.get("rpy", "0 0 0") if o is not None else "0 0 0").split()]
            path = os.path.join(os.path.dirname(urdf), mesh.get("filename").replace("package://", ""))
            scale = [float(x) for x in mesh.get("scale", "1 1 1").split()]
            R = _rpy(*rpy)
            out.setdefault(link.get("name"), []).extend(p @ R.T + xyz for p in mesh_parts(path, scale))
    return out


def _inside_hulls(x, hulls):
    from scipy.spatial import Delaunay
    inside = np.zeros(len(x), bool)
    for h in hulls:
        inside |= Delaunay(h).find_simplex(x) >= 0
    return inside


def _inside_geoms(m, body, x):
    """Points x [n, 3] in the body's frame inside any of its collision geoms."""
    import mujoco
    inside = np.zeros(len(x), bool)
    for g in np.flatnonzero(m.geom_bodyid == body):
        if m.geom_contype[g] == 0 and m.geom_conaffinity[g] == 0:
            continue
        R = np.zeros(9)
        mujoco.mju_quat2Mat(R, m.geom_quat[g])
        q = (x - m.geom_pos[g]) @ R.reshape(3, 3)  # in the geom's frame
        s, t = m.geom_size[g], m.geom_type[g]
        if t == mujoco.mjtGeom.mjGEOM_BOX:
            inside |= np.all(np.abs(q) <= s, axis=1)
        elif t == mujoco.mjtGeom.mjGEOM_CAPSULE:
            z = np.clip(q[:, 2], -s[1], s[1])
            inside |= np.hypot(np.hypot(q[:, 0], q[:, 1]), q[:, 2] - z) <= s[0]
        elif t == mujoco.mjtGeom.mjGEOM_SPHERE:
            inside |= np.linalg.norm(q, axis=1) <= s[0]
        elif t == mujoco.mjtGeom.mjGEOM_CYLINDER:
            inside |= (np.hypot(q[:, 0], q[:, 1]) <= s[0]) & (np.abs(q[:, 2]) <= s[1])
        elif t == mujoco.mjtGeom.mjGEOM_ELLIPSOID:
            inside |= np.sum((q / s) ** 2, axis=1) <= 1
        else:
            raise SystemExit(f"geom type {t} of body {m.body(body).name} is not handled")
    return inside


def _geom_box(m, body):
    """A bounding box of the body's collision geoms in its frame (from MuJoCo's geom AABBs)."""
    import mujoco
    lo, hi = np.full(3, np.inf), np.full(3, -np.inf)
    for g in np.flatnonzero(m.geom_bodyid == body):
        R = np.zeros(9)
        mujoco.mju_quat2Mat(R, m.geom_quat[g])
        R = R.reshape(3, 3)
        c = m.geom_pos[g] + R @ m.geom_aabb[g][:3]
        e = np.abs(R) @ m.geom_aabb[g][3:]
        lo, hi = np.minimum(lo, c - e), np.maximum(hi, c + e)
    return lo, hi


def compare(robot: str, urdf: str, links: list[str] | None = None, n: int = 200_000, seed: int = 0) -> list[dict]:
    """One row per link: volumes (cm^3), IoU and the share of theirs that ours covers."""
    from nsmbs_jax.scenes import build_scene
    m = build_scene(robot, "cube").model
    hulls, rows, rng = reference_hulls(urdf), [], np.random.default_rng(seed)
    for name in links or sorted(hulls):
        if name not in hulls:
            raise SystemExit(f"link {name} has no collision mesh in {urdf}")
        try:
            body = m.body(name).id
        except KeyError:
            continue
        pts = np.vstack(hulls[name])
        glo, ghi = _geom_box(m, body)
        lo, hi = np.minimum(pts.min(0), glo) - 1e-3, np.maximum(pts.max(0), ghi) + 1e-3
        x = rng.uniform(lo, hi, (n, 3))
        a, b = _inside_hulls(x, hulls[name]), _inside_geoms(m, body, x)
        cell = np.prod(hi - lo) / n * 1e6
        rows.append(dict(link=name, parts=len(hulls[name]), theirs_cm3=a.sum() * cell, ours_cm3=b.sum() * cell,
                         iou=(a & b).sum() / max((a | b).sum(), 1), covered=(a & b).sum() / max(a.sum(), 1)))
    return rows


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--robot", required=True)
    ap.add_argument("--urdf", required=True, help="the reference's URDF (its meshes relative to its folder)")
    ap.add_argument("--links", nargs="+", help="links to compare (default: every link with a mesh in both)")
    ap.add_argument("--points", type=int, default=200_000)
    a = ap.parse_args()
    if not os.path.isfile(a.urdf):
        print(f"collision_hulls: no URDF at {a.urdf}", file=sys.stderr)
        sys.exit(2)
    print("| link | their convex parts | theirs (cm^3) | ours (cm^3) | IoU | of theirs inside ours |")
    print("|---|---|---|---|---|---|")
    for r in compare(a.robot, a.urdf, a.links, a.points):
        print(f"| {r['link']} | {r['parts']} | {r['theirs_cm3']:.1f} | {r['ours_cm3']:.1f} | {r['iou']:.2f} | {r['covered']:.0%} |")


if __name__ == "__main__":
    main()
