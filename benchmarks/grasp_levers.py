"""Which physics a set of grasps depends on: the same genomes replayed on the native backend, once as
the scene is and once under each single change to the model (a lever), counting the grasps kept.

A style of grasp that one lever removes while another style keeps most of its grasps points at what
holds it: Pepper's in-out mug grasps fall to 1 of 100 with half the fingers' torque caps, where its
handle grasps keep 47 (experiments/README.md §V-A). Open-loop replays are sensitive to any change
near contact, so read a lever against the others, not against the baseline alone.

    python benchmarks/grasp_levers.py --robot pepper --object mug -g io.npy -g handle.npy [--run RUN]
        [--levers baseline "finger torque x0.5" "elliptic cone + contact friction x0.7" ...]
        [--interpolation quadratic-spline] [--reference ref_io.json --reference ref_handle.json]
        [--threads N] [-o levers.json]

``-g`` takes genomes written by ``reference_side_by_side.py genomes`` (``--from-run RUN --style S``);
``--run`` replays with that run's physics options and interpolation. ``--reference`` takes the
reference's episodes of the same genomes (``reference_side_by_side.py reference``, run with the
same interpolation): each lever's grasps are then split into those the reference makes too, ours
only and the reference's only, so a lever that brings our physics nearer the reference's shows as
more grasps in both and fewer on one side.
"""
import argparse
import json
import os
import sys

import mujoco
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def _hand_actuators(m, sc):
    return [int(i) for i in np.atleast_1d(sc.grip_act)]


def _contact_geoms(m, sc):
    """The object's and the hand's geoms."""
    from reference_side_by_side import _subtree
    bodies = set(_subtree(m, sc.object_body)) | set(_subtree(m, sc.hand_root_body))
    return [g for g in range(m.ngeom) if m.geom_bodyid[g] in bodies]


def _joint_name(m, i):
    """The name of the joint actuator ``i`` drives."""
    return mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_JOINT, m.actuator_trnid[i, 0])


def _scale_caps(f):
    def lever(m, sc):
        for i in _hand_actuators(m, sc):
            m.actuator_forcerange[i] *= f
    return lever


def _scale_gain(f):
    def lever(m, sc):
        for i in _hand_actuators(m, sc):
            m.actuator_gainprm[i, 0] *= f
            m.actuator_biasprm[i, 1] *= f
    return lever


def _stall_gains(gains):
    """Each named hand joint's servo gain set to ``gains[name]`` (N m/rad), damping scaled with it."""
    def lever(m, sc):
        for i in _hand_actuators(m, sc):
            name = _joint_name(m, i)
            f = gains[name] / m.actuator_gainprm[i, 0]
            m.actuator_gainprm[i, 0] *= f
            m.actuator_biasprm[i, 1:3] *= f
    return lever


#: Pepper's finger motors in the reference held against an immovable mug (``reference_side_by_side.py
#: hold --static-object`` on 100 in-out and 100 handle grasps): the median motor torque over joint
#: error after 1 s, N m/rad. Bullet's position motor against a stop gives far less than its cap: its
#: impulse grows by about the joint's inertia times its target speed in each of the solver's iterations
_PEPPER_STALL = {**{f"LFinger{i}{k}": g for i in (1, 2, 3, 4) for k, g in ((1, 0.25), (2, 0.25), (3, 0.025))},
                 "LThumb1": 0.25, "LThumb2": 0.1}


def _caps_of(caps):
    """Each named hand joint's torque cap set to ``caps()[name]`` (N m); the other joints as they are."""
    def lever(m, sc):
        caps_ = caps()
        for i in _hand_actuators(m, sc):
            name = _joint_name(m, i)
            if name in caps_:
                m.actuator_forcerange[i] = (-caps_[name], caps_[name])
    return lever


def _kuka_tip_stall():
    """What Kuka's fingertip motors press with at most in the reference: Bullet's position motor against
    a stop (``compose.bullet_motor``'s cap) with the tip joints' effective inertia 1.06e-4 kg m^2
    (``reference_side_by_side.py inertia``), their 0.5 rad/s and 10 N m: 0.636 N m. The base joints
    (2.39e-3) reach their 10 N m cap."""
    from nsmbs_jax.scenes.compose import bullet_motor
    cap = bullet_motor(1.06e-4, 10.0, 0.5)[2]
    return {j: cap for j in ("left_base_tip_joint", "right_base_tip_joint")}


def _contacts(field, value):
    def lever(m, sc):
        for g in _contact_geoms(m, sc):
            getattr(m, field)[g, :len(value)] = value
    return lever


def _contact_friction(f):
    def lever(m, sc):
        for g in _contact_geoms(m, sc):
            m.geom_friction[g, 0] *= f
    return lever


def _cone(m, sc):
    m.opt.cone = mujoco.mjtCone.mjCONE_ELLIPTIC


#: the model fields the levers change
_FIELDS = ("actuator_forcerange", "actuator_gainprm", "actuator_biasprm", "geom_solref", "geom_solimp", "geom_friction")

#: each lever changes a compiled model in place (the hand: the gripper's actuators; contacts: the
#: object's and the hand's geoms)
LEVERS = {
    "baseline": lambda m, sc: None,
    "finger torque x0.5": _scale_caps(0.5),
    "finger torque x0": _scale_caps(0.0),
    "finger gain x0.1": _scale_gain(0.1),
    "finger gains as the reference's stall": _stall_gains(_PEPPER_STALL),
    "fingertip torque as the reference's stall": _caps_of(_kuka_tip_stall),
    "elliptic cone": _cone,
    "stiffer contacts (solref 0.002)": _contacts("geom_solref", (0.002,)),
    "harder contacts (solimp 0.99)": _contacts("geom_solimp", (0.99, 0.999)),
    "contact friction x0.7": _contact_friction(0.7),
}


def replay(robot, obj, genome_sets, levers, run=None, threads=None, interpolation=None):
    """{lever: [grasps kept of each genome set]} on the native backend."""
    res = outcomes(robot, obj, genome_sets, levers, run, threads, interpolation)
    return {name: [int(s.sum()) for s in sets] for name, sets in res.items()}


def outcomes(robot, obj, genome_sets, levers, run=None, threads=None, interpolation=None):
    """{lever: [each genome set's success, one bool a genome]} on the native backend; ``interpolation``
    overrides the run's (default cubic, the package's)."""
    from nsmbs_jax.errors import InputError
    from nsmbs_jax.evaluate import make_evaluator
    from nsmbs_jax.scenes import SceneOptions
    unknown = [v for name in levers for v in name.split(" + ") if v not in LEVERS]
    if unknown:
        raise InputError(f"unknown lever {', '.join(map(repr, unknown))} (known: {', '.join(map(repr, LEVERS))})")
    opts, interp = SceneOptions(), "cubic"
    if run:
        from nsmbs_jax.runs.folder import run_config, scene_options
        cfg = run_config(run)
        opts, interp = scene_options(cfg), cfg.get("interpolation", "cubic")
    interp = interpolation or interp
    ev = make_evaluator(robot, obj, "native", threads=threads, interpolation=interp, options=opts)
    # the C threads step models of their own (shared by every evaluator of the scene): change those,
    # and put every field a lever touches back before the next
    models = list({id(x): x for x in (ev._native.sim_model, ev._native.model)}.values())
    kept = [({f: getattr(m, f).copy() for f in _FIELDS}, int(m.opt.cone)) for m in models]

    def restore():
        for m, (fields, cone) in zip(models, kept):
            for f, v in fields.items():
                getattr(m, f)[:] = v
            m.opt.cone = cone
    out = {}
    for name in levers:
        try:
            for m in models:
                for part in name.split(" + "):  # levers joined by " + " act together
                    LEVERS[part](m, ev.scene)
            out[name] = [np.asarray(ev(g).success, bool) for g in genome_sets]
        finally:
            restore()
    return out


def main(argv=None):
    from nsmbs_jax.errors import InputError
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--robot", required=True)
    p.add_argument("--object", required=True)
    p.add_argument("-g", "--genomes", action="append", required=True, help="a .npy of genomes (repeat for more sets)")
    p.add_argument("--run", default=None, help="replay with this run folder's physics options")
    p.add_argument("--levers", nargs="+", default=list(LEVERS), help=f"of: {', '.join(LEVERS)}; levers joined by ' + ' act together")
    p.add_argument("--interpolation", choices=["cubic", "quadratic-spline"], default=None,
                   help="instead of the run's (default cubic); the reference's is quadratic-spline")
    p.add_argument("--reference", action="append", default=None, metavar="REF_JSON",
                   help="the reference's episodes of the same genomes (reference_side_by_side.py reference), one a -g "
                        "in its order: each lever's grasps are then split into those the reference makes too and not")
    p.add_argument("--threads", type=int, default=None)
    p.add_argument("-o", "--output", default=None)
    a = p.parse_args(argv)
    try:
        sets = [np.load(f) for f in a.genomes]
        refs = None
        if a.reference is not None:
            if len(a.reference) != len(sets):
                raise InputError(f"{len(a.reference)} --reference for {len(sets)} -g: give one a genome set")
            refs = [np.array([bool(e["grasped"]) for e in json.load(open(f))["episodes"]]) for f in a.reference]
            wrong = [f for f, r, g in zip(a.reference, refs, sets) if len(r) != len(g)]
            if wrong:
                raise InputError(f"{wrong[0]} has another number of episodes than its genomes")
        res = outcomes(a.robot, a.object, sets, a.levers, a.run, a.threads, a.interpolation)
    except (InputError, OSError, ValueError, KeyError) as exc:
        print(f"grasp_levers: {exc}", file=sys.stderr)
        return 2
    names = [os.path.basename(f) for f in a.genomes]
    kept = {lever: [int(s.sum()) for s in got] for lever, got in res.items()}
    split = None
    if refs is not None:  # [both, ours only, the reference's only] for each set
        split = {lever: [[int((s & r).sum()), int((s & ~r).sum()), int((~s & r).sum())] for s, r in zip(got, refs)]
                 for lever, got in res.items()}
        print("grasps: all (in both / ours only / the reference's only); the reference: "
              + ", ".join(f"{n} {int(r.sum())}" for n, r in zip(names, refs)))
    print("| lever | " + " | ".join(f"{n} ({len(s)})" for n, s in zip(names, sets)) + " |")
    print("|---|" + "---|" * len(sets))
    for lever, k in kept.items():
        cells = [str(x) if split is None else f"{x} ({'/'.join(map(str, split[lever][i]))})" for i, x in enumerate(k)]
        print(f"| {lever} | " + " | ".join(cells) + " |")
    if a.output:
        doc = dict(robot=a.robot, object=a.object, genomes=names, sizes=[len(s) for s in sets], kept=kept,
                   interpolation=a.interpolation)
        if split is not None:
            doc.update(reference=[int(r.sum()) for r in refs], both_ours_only_reference_only=split)
        with open(a.output, "w") as fh:
            json.dump(doc, fh, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
