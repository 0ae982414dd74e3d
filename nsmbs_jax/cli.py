"""The ``nsmbs`` command line. Every bad input ends in one line on stderr and exit code 2."""
from __future__ import annotations

import argparse
import os
import sys

from .cli_search import GRIPPER_SLOT_HELP
from .errors import InputError


def _cmd_scenes(args):
    from .scenes import OBJECTS, ROBOTS
    from .scenes.urdf_import import load_urdf

    print(f"{'robot':12s} {'dof':>3s} {'genome':>6s} {'T (s)':>6s}  {'speed cap rad/s':16s} {'ee link':18s} description")
    for r in ROBOTS.values():
        caps = "/".join(f"{v:g}" for v in sorted(set(r.speed_limits)))
        print(f"{r.name:12s} {r.n_dof:3d} {r.genome_size:6d} {r.episode_s:6.2f}  {caps:16s} {r.ee_link:18s} {r.description}")
        u = load_urdf(r.urdf_path)
        lims = ", ".join(f"{j} [{u.joint_map[j].limit.lower:+.3f},{u.joint_map[j].limit.upper:+.3f}]" for j in r.arm_joints)
        print(f"{'':12s} joints: {lims}")
    print()
    print(f"{'object':10s} {'mass kg':>7s}  {'size (m)':20s} description")
    for o in OBJECTS.values():
        print(f"{o.name:10s} {o.mass:7.2f}  {' x '.join(f'{v:.3f}' for v in o.size):20s} {o.description}")
    if args.pairs:
        from .scenes import build_scene, candidate_pairs
        print()
        print("candidate collision pairs per scene:")
        for r in ROBOTS:
            print(f"  {r:12s} " + "  ".join(f"{o}={len(candidate_pairs(build_scene(r, o).model))}" for o in OBJECTS))


def _cmd_scene(args):
    from .scenes import SceneOptions, build_scene

    scene = build_scene(args.robot, args.object, SceneOptions(gripper_slot=args.gripper_slot))
    if args.output:
        _check_writable(args.output)
        xml = scene.spec.to_xml()
        tmp = args.output + ".tmp"
        with open(tmp, "w") as fh:
            fh.write(xml)
        import mujoco
        try:
            mujoco.MjModel.from_xml_path(tmp)
        except Exception as exc:
            os.remove(tmp)
            raise InputError(f"internal error: the written MJCF does not load: {exc}") from None
        os.replace(tmp, args.output)
        print(f"wrote {args.output} ({scene.model.nbody} bodies, {scene.model.nq} qpos, {scene.model.nu} actuators)")
    if args.png:
        from .report.render import render_scene_png
        _check_writable(args.png)
        render_scene_png(scene, args.png, height=args.height, width=args.width)
        print(f"wrote {args.png}")
    if not args.output and not args.png:
        raise InputError("nothing to do: give -o scene.xml and/or --png picture.png")


def _cmd_import_urdf(args):
    from .scenes.urdf_import import ImportOptions, urdf_to_mjcf

    _check_writable(args.output)
    opts = ImportOptions(ee_link=args.ee_link, finger_links=tuple(args.finger_link or ()))
    urdf_to_mjcf(args.urdf, args.output, opts)
    print(f"wrote {args.output}")


def _check_writable(path):
    d = os.path.dirname(os.path.abspath(path))
    if not os.path.isdir(d):
        raise InputError(f"output folder does not exist: {d}")


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="nsmbs", description="Repertoires of diverse grasping trajectories (NSMBS, JAX + MuJoCo).")
    sub = p.add_subparsers(dest="command", required=True)
    s = sub.add_parser("scenes", help="table of robots and objects with their key metadata")
    s.add_argument("--pairs", action="store_true", help="also count candidate collision pairs per scene")
    s.set_defaults(func=_cmd_scenes)
    s = sub.add_parser("scene", help="write a composed robot+object scene as one MJCF file and/or a picture")
    s.add_argument("robot")
    s.add_argument("object")
    s.add_argument("-o", "--output", help="MJCF file to write")
    s.add_argument("--png", help="render the scene headless to this PNG file")
    s.add_argument("--gripper-slot", type=int, dest="gripper_slot", metavar="SLOT", help=GRIPPER_SLOT_HELP)
    s.add_argument("--width", type=int, default=640)
    s.add_argument("--height", type=int, default=480)
    s.set_defaults(func=_cmd_scene)
    s = sub.add_parser("import-urdf", help="convert a URDF (primitive or mesh collision shapes) to MJCF")
    s.add_argument("urdf")
    s.add_argument("-o", "--output", required=True)
    s.add_argument("--ee-link", help="link to mark with an 'ee' site")
    s.add_argument("--finger-link", action="append", help="link whose geoms are fingers (repeatable)")
    s.set_defaults(func=_cmd_import_urdf)
    from . import cli_search
    cli_search.add_commands(sub)
    return p


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    if argv[:1] == ["bench"]:  # its own argument parser
        from .bench import main as bench_main
        return bench_main(argv[1:])
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        rc = args.func(args)
    except InputError as exc:
        print(f"nsmbs: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("nsmbs: interrupted", file=sys.stderr)
        return 130
    return int(rc or 0)


if __name__ == "__main__":
    sys.exit(main())
