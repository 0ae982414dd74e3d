"""The same genomes in the authors' pybullet Baxter, Kuka or Pepper environment and in ours: how often
each touches and grasps the object (on the mug: in which style), and how often the reference stops an
episode at a self-collision (Pepper's never stops: their evaluation turns the check off for it).

The reference side needs the authors' repository (``aamorel/grab-babling``, branch ``yakumo``, its
``gym-grabbing`` folder) and a Python with pybullet 3.2.7, numpy, scipy and pyquaternion; Pepper also
needs qibullet 1.4.6 and its robot meshes in ``~/.qibullet`` (qibullet's own installer, which runs on
Python 3.5 to 3.9: ``qibullet/robot_data/installers/meshes_installer_3X``, then its URDFs copied
beside the meshes). None of it is a dependency of nsmbs_jax. Their environment imports gym, scikit-learn, stable-baselines3 and torch for
learning code no episode runs: empty stand-ins are put in their place (torch's only where it is not
installed). Three visual meshes their repository stores outside git (the Baxter torso and
pedestal, the gripper with fingers, the gamepad's visual) may be missing from a checkout: pybullet
refuses a URDF with a missing visual mesh, so give one with ``--mesh-stand-in FILE`` (any mesh; it
is drawn, never collided).

    # 1. genomes (uniform in [-1, 1], rounded to 3 decimals as their evaluation does; or --near OBJECT:
    #    the object's known grasp and its neighbours; or --scripted OBJECT: approaches to it from above);
    #    every step takes --robot baxter (default) or kuka_iiwa14
    python benchmarks/reference_side_by_side.py genomes --n 400 --seed 0 -o g.npy
    # 2. the reference, with the pybullet Python
    PYBULLET_PYTHON benchmarks/reference_side_by_side.py reference --grab GRAB --object cube -g g.npy -o ref_cube.json
    # 3. ours, same genomes, the authors' interpolation
    python benchmarks/reference_side_by_side.py ours --object cube -g g.npy -o ours_cube.json
    # 4. the table
    python benchmarks/reference_side_by_side.py compare ref_*.json ours_*.json
    # the grasps of a run, of one mug style: do they hold in the reference? (Pepper: --robot pepper)
    python benchmarks/reference_side_by_side.py genomes --robot pepper --from-run RUN --style in-out --n 100 -o io.npy
    PYBULLET_PYTHON benchmarks/reference_side_by_side.py reference --grab GRAB --robot pepper --object mug -g io.npy --interpolation cubic -o ref_io.json
    python benchmarks/reference_side_by_side.py ours --robot pepper --object mug -g io.npy --run RUN -o ours_io.json
    # grasp states: ours at the motion's last step, set in the reference's scene and held there for 1 s
    python benchmarks/reference_side_by_side.py states --robot pepper --object mug -g io.npy --run RUN -o st_io.json
    PYBULLET_PYTHON benchmarks/reference_side_by_side.py hold --grab GRAB --robot pepper --object mug --states st_io.json -o hold_io.json
    #   (--static-object: the object immovable, the hand's motors pressing on a rigid stop)
    # each joint's effective inertia in the reference (what its Bullet motor presses with scales with it)
    PYBULLET_PYTHON benchmarks/reference_side_by_side.py inertia --grab GRAB --robot pepper
    # arm tracking: the reference's joints and endpoint at every control step, then ours against them
    PYBULLET_PYTHON benchmarks/reference_side_by_side.py track --grab GRAB -g g.npy --index 0 3 -o track.json
    python benchmarks/reference_side_by_side.py track-compare track.json -g g.npy

Reference episodes follow their evaluation (``applynoveltygrasping.py``: Baxter 200 control steps of 10
Bullet steps, Kuka 2000 of one, Pepper 1500 of one with six joint genes a waypoint, their quadratic
keypoint controller started from the joint state, the gripper closed from the gripper gene's step on): touched = a contact of the object with one of their contact links
at any step; self-collision = a robot-robot contact outside their exclusion list, which ends the
episode; grasped = their success test (no object-table, object-floor or robot-table contact, a
contact link touching without penetration deeper than 5 mm at the last step; the first touch after
closing within 1 s; the object on the table when closing), then 1 s with the arm held and the
gripper closed, after which the same test must hold. A mug grasp's style is read at the motion's
last step from where their contact links touch the mug (:class:`MugParts`), as ours reads it from
the part bodies it touches.
"""
from __future__ import annotations

import argparse
import json
import os
import sys
import time
import types

import numpy as np


def _stand_ins():
    """Modules their package imports for learning code that no episode here runs."""
    def stub(name, **attrs):
        m = types.ModuleType(name)
        m.__dict__.update(attrs)
        sys.modules[name] = m
        return m

    class _Space:
        def __init__(self, *a, **k):
            self.shape = a[0].shape if a and hasattr(a[0], "shape") else k.get("shape")

    spaces = stub("gym.spaces", Box=_Space, Dict=_Space)
    stub("gym", Env=object, GoalEnv=object, spaces=spaces)
    stub("sklearn")
    stub("sklearn.cluster", KMeans=object)
    try:  # used only inside their learning classes' methods
        import torch  # noqa: F401
    except ImportError:
        stub("torch")
    for name in ("stable_baselines3", "stable_baselines3.common"):
        stub(name)
    stub("stable_baselines3.common.torch_layers", create_mlp=None)
    stub("stable_baselines3.common.policies", BaseModel=object)
    stub("stable_baselines3.common.preprocessing", get_action_dim=None)
    stub("stable_baselines3.common.distributions", **{n: object for n in (
        "DiagGaussianDistribution", "SquashedDiagGaussianDistribution", "CategoricalDistribution",
        "MultiCategoricalDistribution", "BernoulliDistribution", "StateDependentNoiseDistribution")})


#: the reference's episode per robot (applynoveltygrasping.py): control steps, Bullet steps a control step
EPISODE = {"baxter": (200, 10), "kuka_iiwa14": (2000, 1), "pepper": (1500, 1)}
#: joint genes a waypoint (GENE_PER_KEYPOINTS): Pepper's hip roll and five left-arm joints
GENES = {"baxter": 7, "kuka_iiwa14": 7, "pepper": 6}
#: robots whose episode the reference ends at a self-collision (Pepper's has AUTO_COLLIDE = False)
STOPS_AT_SELF_COLLISION = {"baxter", "kuka_iiwa14"}
STYLES = ("none", "handle", "in-out", "out", "in")  # nsmbs_jax.outcome.STYLES


def _reference_env(grab: str, obj: str, robot: str = "baxter"):
    envs = os.path.join(grab, "gym-grabbing", "gym_grabbing", "envs")
    if not os.path.isdir(envs):
        raise SystemExit(f"no gym-grabbing/gym_grabbing/envs under {grab}")
    _stand_ins()
    for name, path in (("gym_grabbing", os.path.dirname(envs)), ("gym_grabbing.envs", envs)):
        m = types.ModuleType(name)
        m.__path__ = [path]  # the packages' __init__ would import every robot (qibullet for Pepper)
        m.__file__ = os.path.join(path, "__init__.py")  # Kuka's environment finds its files from it
        sys.modules[name] = m
    from gym_grabbing.envs.utils import InterpolateKeyPointsGrip
    if robot == "kuka_iiwa14":
        from gym_grabbing.envs.kuka_grasping import KukaGrasping
        return KukaGrasping(obj=obj, steps_to_roll=EPISODE[robot][1]), InterpolateKeyPointsGrip
    if robot == "pepper":  # needs qibullet and its robot meshes (qibullet's installer puts them in ~/.qibullet)
        from gym_grabbing.envs.pepper_grasping import PepperGrasping
        return PepperGrasping(obj=obj, steps_to_roll=EPISODE[robot][1]), InterpolateKeyPointsGrip
    from gym_grabbing.envs.baxter_grasping import BaxterGrasping
    return BaxterGrasping(obj=obj, fixed_arm=False, steps_to_roll=EPISODE[robot][1]), InterpolateKeyPointsGrip


def _reference_root(env, robot):
    """Where the reference's robot root stands in its world: Baxter's fixed place, else the base link's
    frame (pybullet's base pose is that of its centre of mass)."""
    if robot == "baxter":
        return [0.0, -0.8, -0.07483]
    p = env.p
    com, orn = p.getBasePositionAndOrientation(env.robot_id)
    local = p.getDynamicsInfo(env.robot_id, -1)[3]
    return list(p.multiplyTransforms(com, orn, *p.invertTransform(local, (0, 0, 0, 1)))[0])


def _link(env, i):
    return "base" if i < 0 else env.p.getJointInfo(env.robot_id, i)[12].decode()


class CubicKeyPointsGrip:
    """Our default interpolation (``nsmbs_jax.policy.cubic_targets``) as a controller of their
    environment: zero-velocity cubic segments from the start pose to the waypoints at T/3, 2T/3 and T,
    one target a control step; the gripper open (1) until the gene's step, then closed (-1), as theirs."""

    def __init__(self, individual, n_iter, genes_per_keypoint, nb_keypoints, initial):
        g = np.asarray(individual, float)
        self.knots = np.vstack([np.asarray(initial, float)[None], g[:-1].reshape(nb_keypoints, genes_per_keypoint)])
        self.n_iter, self.grip_time = n_iter, int((g[-1] + 1) / 2 * n_iter)

    def get_action(self, i, _o=None):
        t = 3.0 * min(i + 1, self.n_iter) / self.n_iter
        seg = min(int(np.floor(t)), 2)
        s = min(max(t - seg, 0.0), 1.0)
        a = self.knots[seg] + (self.knots[seg + 1] - self.knots[seg]) * (3 * s * s - 2 * s ** 3)
        return np.append(np.clip(a, -1, 1), 1 if i < self.grip_time else -1)


class MugParts:
    """The part of the reference's mug that a contact point lies on, from where it lies in the mug's
    frame: its axis is found from ``mug.obj`` as their URDF places it (the body's side away from the
    handle 4.5 cm from the axis), then a point more than 5 cm from the axis is on the handle, one within
    4.15 cm (the middle of the 7 mm wall) on the inner skin or, at most 16 mm up, the bottom, and the
    rest on the outer skin; the bits are ours (``rollout.record``: inner 1, outer 2, bottom 4, handle 8)."""

    R_OUT, R_HANDLE, R_MID, BOTTOM = 0.045, 0.05, 0.0415, 0.016

    def __init__(self, env):
        path = os.path.join(os.path.dirname(sys.modules["gym_grabbing.envs"].__file__), "objects", "mug", "mug.obj")
        v = np.array([[float(x) for x in line.split()[1:4]] for line in open(path) if line.startswith("v ")])
        c, s = np.cos(1.57), np.sin(1.57)  # mug.urdf's collision origin: rpy (1.57, 0, 1.57) = Rz Rx, and its scale
        rot = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]]) @ np.array([[1, 0, 0], [0, c, -s], [0, s, c]])
        w = v * 0.0038 @ rot.T
        lo, hi = w.min(0), w.max(0)
        self.axis = np.array([hi[0] - self.R_OUT, (lo[1] + hi[1]) / 2])  # the handle points to -x
        self.z0, self.env = lo[2], env

    def bits(self, links):
        """Bitmask of the parts that the robot links ``links`` touch now."""
        p, b = self.env.p, 0
        pos, orn = p.getBasePositionAndOrientation(self.env.obj_id)
        inv = p.invertTransform(pos, orn)
        for c in p.getContactPoints(bodyA=self.env.robot_id, bodyB=self.env.obj_id):
            if c[3] not in links:
                continue
            q = np.array(p.multiplyTransforms(*inv, c[6], (0, 0, 0, 1))[0])
            r = np.hypot(*(q[:2] - self.axis))
            b |= 8 if r > self.R_HANDLE else (4 if q[2] - self.z0 < self.BOTTOM else 1) if r < self.R_MID else 2
        return b

    @staticmethod
    def style(bits):
        """``nsmbs_jax.outcome.style_of`` on one bitmask."""
        return 1 if bits & 8 else 2 if (bits & 3) == 3 else 4 if bits & 1 else 3 if bits else 0


def _reference_episode(env, controller_cls, genome, n_iter=200, steps_per_action=10, genes=7, stops=True, parts=None):
    """One episode as their evaluation runs it; ``stops``: a self-collision ends it (else it is only
    recorded); ``parts``: a :class:`MugParts`, to read the grasp's style at the motion's last step."""
    controller = controller_cls(genome, n_iter=n_iter, genes_per_keypoint=genes, nb_keypoints=3,
                                initial=env.get_joint_state(position=True))
    self_collided, style = False, 0
    touched, closed, closing, close_touch, table_at_close, touch_step = False, False, None, np.inf, False, -1
    for i in range(n_iter):
        _, r, _, inf = env.step(controller.get_action(i))
        if i >= controller.grip_time and not closed:
            closed, closing, table_at_close = True, i, len(inf["contact object table"]) > 0
        if inf["touch"]:
            if not touched:
                touch_step = i
            touched = True
            if closing:  # as theirs: a truth test, so closing at step 0 never counts a touch
                close_touch, closing = i - closing, None
        if inf["autocollision"] and stops:
            pairs = sorted({tuple(sorted((_link(env, c[3]), _link(env, c[4])))) for c in inf["contact robot robot"]
                            if set(c[3:5]) not in env.allowed_collision_pair})
            return dict(touched=touched, grasped=False, self_collision=True, stop_step=i, touch_step=touch_step,
                        pairs=[list(p) for p in pairs])
        self_collided |= bool(inf["autocollision"])
    if parts is not None:
        style = parts.style(parts.bits(set(env.contact_ids)))
    grasp = bool(r) and close_touch < 240 / steps_per_action and table_at_close
    if grasp:
        hold = np.hstack((env.get_joint_state(position=True, normalized=True), -1))
        for _ in range(int(240 / steps_per_action)):
            _, r, _, inf = env.step(hold)
        grasp = bool(r)
    row = dict(touched=touched, grasped=grasp, self_collision=False, stop_step=-1, touch_step=touch_step)
    if not stops:
        row["self_contact"] = self_collided
    if parts is not None:
        row["style"] = STYLES[style] if grasp else "none"
    return row


#: tool-point heights above the table at which a scripted approach closes, per object (metres)
SCRIPTED_HEIGHTS = {"cube": (0.03, 0.02), "sphere": (0.03, 0.02), "mug": (0.09, 0.06, 0.11),
                    "pin": (0.1, 0.085, 0.06), "gamepad": (0.04, 0.03)}


def cmd_genomes(a):
    rng = np.random.default_rng(a.seed)
    if a.scripted:  # approaches from above through our kinematics (the arms' are the same): most come near
        sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "tests", "fixtures"))
        from make_fixtures import scripted
        from nsmbs_jax.scenes import build_scene
        scene = build_scene(a.robot, a.scripted)
        hs = SCRIPTED_HEIGHTS[a.scripted]
        g = np.array([np.concatenate([scripted(scene, hs[i % len(hs)], rng, jitter=a.sigma)[0], [rng.uniform(-0.1, 0.1)]])
                      for i in range(a.n)])
        g = np.round(g, 3)
    elif a.from_run:  # grasps a run found, of one style: does the reference hold them too?
        from nsmbs_jax.outcome import STYLES as ours
        from nsmbs_jax.runs.folder import run_repertoire
        rep = run_repertoire(a.from_run)
        idx = np.flatnonzero(rep["style"] == ours.index(a.style)) if a.style else np.flatnonzero(rep["style"] >= 0)
        if not idx.size:
            raise SystemExit(f"{a.from_run}'s repertoire holds no {a.style or ''} grasp")
        g = rep["genome"][np.sort(rng.choice(idx, min(a.n, idx.size), replace=False))]
    elif a.near:  # neighbours of a known grasp: the pipelines' grasp physics, not only their arms
        fx = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "tests", "fixtures", "grasps.json")
        good = np.array(json.load(open(fx))[f"{a.robot}/{a.near}"]["good"])
        g = np.clip(good + rng.normal(0, a.sigma, (a.n, len(good))), -1, 1)
        g[0] = good
        g = np.round(g, 3)
    else:
        g = np.round(rng.uniform(-1, 1, (a.n, 3 * GENES[a.robot] + 1)), 3)  # 3 waypoints + the gripper gene
    np.save(a.output, g)
    print(f"wrote {a.output}: {g.shape}")


def _mesh_stand_ins(grab, stand_in):
    """``stand_in`` copied where a visual mesh of theirs with its extension is missing."""
    if not stand_in:
        return
    base = os.path.join(grab, "gym-grabbing", "gym_grabbing", "envs")
    for rel in ("robots/baxter_description/meshes/torso/base_link.DAE", "robots/baxter_description/meshes/base/PEDESTAL.DAE",
                "robots/baxter_description/meshes/electric_gripper/electric_gripper_w_fingers.DAE",
                "objects/dualshock/dualshock_4.obj"):
        p = os.path.join(base, rel)
        if not os.path.exists(p) and os.path.splitext(p)[1].lower() == os.path.splitext(stand_in)[1].lower():
            import shutil
            shutil.copyfile(stand_in, p)


def cmd_reference(a):
    _mesh_stand_ins(a.grab, a.mesh_stand_in)
    obj = {"gamepad": "dualshock"}.get(a.object, a.object)
    env, ctrl = _reference_env(a.grab, obj, a.robot)
    if a.interpolation == "cubic":
        ctrl = CubicKeyPointsGrip
    genomes = np.load(a.genomes)
    rows, t0 = [], time.time()
    n_iter, per = EPISODE[a.robot]
    parts = MugParts(env) if a.object == "mug" else None
    for k, g in enumerate(genomes):
        env.reset(load="state")
        rows.append(_reference_episode(env, ctrl, g, n_iter=n_iter, steps_per_action=per, genes=GENES[a.robot],
                                       stops=a.robot in STOPS_AT_SELF_COLLISION, parts=parts))
        if (k + 1) % 50 == 0:
            print(f"{k + 1}/{len(genomes)} episodes, {(k + 1) / (time.time() - t0):.2f} a second", flush=True)
    who = "reference (pybullet, grab-babling yakumo)" + (", cubic" if a.interpolation == "cubic" else "")
    _write(a.output, who, a.object, rows, time.time() - t0, a.robot)


def cmd_ours(a):
    from nsmbs_jax.evaluate import make_evaluator
    from nsmbs_jax.runs.folder import run_config, scene_options
    from nsmbs_jax.scenes import SceneOptions
    genomes = np.load(a.genomes)
    t0 = time.time()
    opts, interp, who = SceneOptions(), a.interpolation, f"nsmbs_jax (native, {a.interpolation})"
    if a.run:  # the run's scene, physics options and interpolation
        cfg = run_config(a.run)
        if (cfg["robot"], cfg["object"]) != (a.robot, a.object):
            raise SystemExit(f"{a.run} is a {cfg['robot']} + {cfg['object']} run, not {a.robot} + {a.object}")
        opts, interp = scene_options(cfg), cfg.get("interpolation", "cubic")
        who = f"nsmbs_jax (native, {interp}, the run's options" + (f", hand friction {opts.hand_friction:g})" if opts.hand_friction else ")")
    out = make_evaluator(a.robot, a.object, "native", threads=a.threads, interpolation=interp, options=opts)(genomes)
    # touched: any touch in T, also in an episode marked invalid (ours simulates on after a self-contact)
    rows = [dict(touched=bool(tt >= 0), grasped=bool(s), self_collision=not bool(v), stop_step=-1, touch_step=int(tt))
            for s, v, tt in zip(np.asarray(out.success), np.asarray(out.valid), np.asarray(out.t_touch))]
    if a.object == "mug":
        for r, st in zip(rows, np.asarray(out.style)):
            r["style"] = STYLES[int(st)]
    _write(a.output, who, a.object, rows, time.time() - t0, a.robot)


def cmd_states(a):
    """Our state at the motion's last step (before the hold) of each genome: every hinge joint by name, the
    object's and the hand root's poses, and the hand-object contacts' normal forces."""
    import mujoco
    from nsmbs_jax.evaluate import make_evaluator
    from nsmbs_jax.runs.folder import run_config, scene_options
    from nsmbs_jax.scenes import SceneOptions
    opts, interp = SceneOptions(), a.interpolation
    if a.run:
        cfg = run_config(a.run)
        opts, interp = scene_options(cfg), cfg.get("interpolation", "cubic")
    ev = make_evaluator(a.robot, a.object, "native", threads=1, interpolation=interp, options=opts)
    sc, m = ev.scene, ev.scene.model
    genomes = np.load(a.genomes)
    out = ev(genomes)
    hinges = [m.joint(j).name for j in range(m.njnt) if m.jnt_type[j] == mujoco.mjtJoint.mjJNT_HINGE]
    obj, hand = set(_subtree(m, sc.object_body)), set(_subtree(m, sc.hand_root_body))
    rows, f6 = [], np.zeros(6)
    for k, g in enumerate(genomes):
        ctrl = np.asarray(ev.controls(g[None])[0][0])
        d = mujoco.MjData(m)
        sc.reset(d)
        for t in range(sc.n_steps):
            d.ctrl[:] = ctrl[t]
            mujoco.mj_step(m, d)
        normal = 0.0
        for i in range(d.ncon):
            b1, b2 = m.geom_bodyid[d.contact[i].geom1], m.geom_bodyid[d.contact[i].geom2]
            if (b1 in obj and b2 in hand) or (b2 in obj and b1 in hand):
                mujoco.mj_contactForce(m, d, i, f6)
                normal += float(f6[0])
        rows.append(dict(success=bool(np.asarray(out.success)[k]), style=STYLES[int(np.asarray(out.style)[k])],
                         q={n: float(d.qpos[m.jnt_qposadr[m.joint(n).id]]) for n in hinges},
                         object=[d.xpos[sc.object_body].tolist(), d.xquat[sc.object_body].tolist()],
                         hand=[d.xpos[sc.hand_root_body].tolist(), d.xquat[sc.hand_root_body].tolist()],
                         hand_object_normal_n=normal))
    d = mujoco.MjData(m)
    sc.reset(d)
    mujoco.mj_forward(m, d)
    with open(a.output, "w") as fh:
        json.dump(dict(robot=a.robot, object=a.object, hand_link=m.body(sc.hand_root_body).name,
                       object_rest=[d.xpos[sc.object_body].tolist(), d.xquat[sc.object_body].tolist()],
                       base_pos=list(sc.robot.base_pos), reference_yaw=sc.robot.reference_yaw, rows=rows), fh)
    print(f"wrote {a.output}: {len(rows)} states, {sum(r['success'] for r in rows)} of them our grasps")


def cmd_hold(a):
    """Each of our states (``states``) set in the reference's scene: their arm and finger joints to ours, their
    object where ours lies against the hand root (the hand root in the same place in both: the two arms'
    kinematics are the same, and the object keeps its rest offset between the two object frames), then
    the reference's 1 s hold (arm held, gripper closed) and its success test. Each row keeps, after 1,
    10, 50 and all of the hold's steps, the summed normal force of the robot's contacts with the object,
    how far the object has dropped and each hand joint's [position, applied motor torque], beside our
    hand-object normal force at the motion's end. ``--static-object`` makes the object immovable, so the
    traces show the hand's motors against a rigid stop."""
    st = json.load(open(a.states))
    if (st["robot"], st["object"]) != (a.robot, a.object):
        raise SystemExit(f"{a.states} holds {st['robot']} + {st['object']} states, not {a.robot} + {a.object}")
    _mesh_stand_ins(a.grab, a.mesh_stand_in)
    env, _ = _reference_env(a.grab, {"gamepad": "dualshock"}.get(a.object, a.object), a.robot)
    p, steps = env.p, EPISODE[a.robot][1]
    env.reset(load="state")
    rest_theirs = p.getBasePositionAndOrientation(env.obj_id)
    c, s_ = np.cos(st["reference_yaw"]), np.sin(st["reference_yaw"])
    turn = np.array([[c, s_, 0], [-s_, c, 0], [0, 0, 1]])  # our world's axes in theirs
    turn_q = p.getQuaternionFromEuler((0, 0, -st["reference_yaw"]))
    root = np.array(_reference_root(env, a.robot))

    def theirs(pose):  # a pose of our world (position, w-x-y-z quaternion) in theirs
        pos, (w, x, y, z) = pose
        return (turn @ (np.asarray(pos) - np.array(st["base_pos"])) + root).tolist(), \
            p.multiplyTransforms((0, 0, 0), turn_q, (0, 0, 0), (x, y, z, w))[1]

    joints = {p.getJointInfo(env.robot_id, i)[1].decode(): i for i in range(p.getNumJoints(env.robot_id))}
    hand = next((i for i in range(p.getNumJoints(env.robot_id)) if _link(env, i) == st["hand_link"]), None)
    if hand is None:
        raise SystemExit(f"the reference's {a.robot} has no link {st['hand_link']} to hold our object against")
    offset = p.multiplyTransforms(*p.invertTransform(*theirs(st["object_rest"])), *rest_theirs)
    names = {i: p.getJointInfo(env.robot_id, i)[1].decode() for i in joints.values()}

    def below_hand(i):  # a joint that moves a link of the hand
        while i > hand:
            i = p.getJointInfo(env.robot_id, i)[16]
        return i == hand
    fingers = [i for i in sorted(names) if i > hand and below_hand(i) and p.getJointInfo(env.robot_id, i)[2] != p.JOINT_FIXED]
    rows, mass = [], p.getDynamicsInfo(env.obj_id, -1)[0]
    for r in st["rows"]:
        env.reset(load="state")
        p.changeDynamics(env.obj_id, -1, mass=0.0 if a.static_object else mass)  # mass 0: pybullet's immovable body
        for n, v in r["q"].items():
            if n in joints:
                p.resetJointState(env.robot_id, joints[n], v)
        hand_ours = theirs(r["hand"])
        in_hand = p.multiplyTransforms(*p.invertTransform(*hand_ours), *theirs(r["object"]))
        hand_theirs = p.getLinkState(env.robot_id, hand)[4:6]
        pose = p.multiplyTransforms(*p.multiplyTransforms(*hand_theirs, *in_hand), *offset)
        p.resetBasePositionAndOrientation(env.obj_id, *pose)
        p.resetBaseVelocity(env.obj_id, (0, 0, 0), (0, 0, 0))
        p.performCollisionDetection()
        deepest = min([q[8] for q in p.getClosestPoints(env.robot_id, env.obj_id, 0.0)], default=0.0)
        z0 = pose[0][2]
        hold = np.hstack((env.get_joint_state(position=True, normalized=True), -1))
        r_, trace, n = False, [], int(240 / steps)
        for k in range(n):
            _, r_, _, _ = env.step(hold)
            if k in (0, 9, 49, n - 1):  # the squeeze, the object's drop and the fingers' joints as the hold goes on
                trace.append(dict(step=k + 1, normal_n=sum(c[9] for c in p.getContactPoints(env.robot_id, env.obj_id)),
                                  drop_mm=1000 * (z0 - p.getBasePositionAndOrientation(env.obj_id)[0][2]),
                                  fingers={names[j]: [js[0], js[3]] for j, js in
                                           zip(fingers, p.getJointStates(env.robot_id, fingers))}))
        rows.append(dict(ours=r["success"], style=r["style"], held=bool(r_), penetration_mm=1000 * deepest,
                         drop_mm=trace[-1]["drop_mm"], ours_normal_n=r.get("hand_object_normal_n"), trace=trace))
    with open(a.output, "w") as fh:
        json.dump(dict(robot=a.robot, object=a.object, rows=rows), fh)
    ours = [r for r in rows if r["ours"]]
    print(f"wrote {a.output}: of our {len(ours)} grasps, {sum(r['held'] for r in ours)} hold in the reference's 1 s "
          f"(median deepest penetration when set {np.median([r['penetration_mm'] for r in ours]) if ours else 0:.1f} mm; "
          f"median hand-object normal force after 10 steps {np.median([r['trace'][1]['normal_n'] for r in ours]) if ours else 0:.1f} N, "
          f"ours at the motion's end {np.median([r['ours_normal_n'] or 0 for r in ours]) if ours else 0:.1f} N)")


def cmd_inertia(a):
    """Each movable joint's effective inertia in the reference, 1 / (M^-1)_ii of its multibody at the scene's
    start: what a Bullet position motor of that joint presses with against a stop scales with
    (``bullet_motor_stall.py``; ``GripperSpec.bullet_inertia``)."""
    env, _ = _reference_env(a.grab, "cube", a.robot)
    p, rid = env.p, env.robot_id
    env.reset(load="state")
    movable = [i for i in range(p.getNumJoints(rid)) if p.getJointInfo(rid, i)[2] != p.JOINT_FIXED]
    m = np.array(p.calculateMassMatrix(rid, [p.getJointState(rid, i)[0] for i in movable]))
    inv = np.linalg.inv(m)[-len(movable):, -len(movable):]  # the joints' block (after a floating base's)
    print("| joint | inertia (kg m^2 or kg) |\n|---|---|")
    for k, i in enumerate(movable):
        print(f"| {p.getJointInfo(rid, i)[1].decode()} | {1 / inv[k, k]:.3g} |")


def _write(path, who, obj, rows, seconds, robot):
    summary = {k: float(np.mean([r[k] for r in rows])) for k in ("touched", "grasped", "self_collision")}
    with open(path, "w") as fh:
        json.dump(dict(pipeline=who, robot=robot, object=obj, n=len(rows), seconds=seconds, share=summary,
                       episodes=rows), fh)
    print(f"wrote {path}: " + ", ".join(f"{k} {100 * v:.2f} %" for k, v in summary.items()))


def cmd_track(a):
    """Per control step: the endpoint, the 7 arm joints, a self-collision flag, then (``--object``) the
    gripper's joints, the object's position, whether a contact link touches it and whether the robot
    touches the table."""
    _mesh_stand_ins(a.grab, a.mesh_stand_in)
    env, ctrl = _reference_env(a.grab, {"gamepad": "dualshock"}.get(a.object, a.object), a.robot)
    if a.interpolation == "cubic":
        ctrl = CubicKeyPointsGrip
    genomes, out = np.load(a.genomes), {}
    n_iter, _ = EPISODE[a.robot]
    n = GENES[a.robot]
    # Pepper's endpoint: the wrist link's frame (their end effector, link 34, has no counterpart in ours)
    wrist = next((i for i in range(env.p.getNumJoints(env.robot_id)) if _link(env, i) == "l_wrist"), None) \
        if a.robot == "pepper" else None
    for k in a.index:
        env.reset(load="state")
        c = ctrl(genomes[k], n_iter=n_iter, genes_per_keypoint=n, nb_keypoints=3, initial=env.get_joint_state(position=True))
        rows = []
        for i in range(n_iter):
            _, _, _, inf = env.step(c.get_action(i))
            end = env.p.getLinkState(env.robot_id, wrist)[4] if wrist is not None else inf["end effector position"]
            rows.append(list(end) + list(inf["joint positions"][:n]) + [bool(inf["autocollision"])]
                        + list(inf["joint positions"][n:]) + list(inf["object position"]) + [bool(inf["touch"])]
                        + [any(c[8] <= 0 for c in inf["contact robot table"])])  # Bullet lists points up to 2 cm apart
        out[str(k)] = rows
    root = _reference_root(env, a.robot)
    with open(a.output, "w") as fh:
        json.dump(dict(robot=a.robot, object=a.object, interpolation=a.interpolation, root=root, episodes=out), fh)
    print(f"wrote {a.output}: {len(out)} episodes")


def _subtree(m, root):
    """The bodies of ``root``'s subtree."""
    def under(b):
        while b > 0 and b != root:
            b = m.body_parentid[b]
        return b == root
    return [b for b in range(m.nbody) if under(b)]


def cmd_track_compare(a):
    """Our endpoint and arm joints against the reference's at each of its control steps, same genome,
    the authors' interpolation (the reference's world turned into ours: its Baxter faces its +y with its
    root 0.925 m above the floor; its Kuka stands unrotated). Baxter's endpoint is ``left_gripper``,
    Kuka's its tool point; for a Kuka track, also the gripper's joints, the object's place (its centre
    of mass in both: exact for the cube and sphere, whose reference inertial frame is their centre) and
    the first touch and the first robot-table contact."""
    import mujoco
    from nsmbs_jax.evaluate import make_evaluator
    ref = json.load(open(a.track))
    robot, obj = ref.get("robot", "baxter"), ref.get("object", "cube")
    from nsmbs_jax.scenes import SceneOptions
    from nsmbs_jax.runs.folder import run_config, scene_options
    opts = scene_options(run_config(a.run)) if a.run else SceneOptions()  # the run's scene and physics options
    ev = make_evaluator(robot, obj, "native", threads=1, interpolation=ref.get("interpolation", "quadratic-spline"), options=opts)
    sc, genomes = ev.scene, np.load(a.genomes)
    m = sc.model
    body = m.body({"baxter": "left_gripper", "pepper": "l_wrist"}.get(robot, sc.robot.ee_link)).id
    grip_q = [m.jnt_qposadr[m.joint(j).id] for j in sc.robot.gripper.joints]
    n_iter, n = EPISODE[robot][0], GENES[robot]
    root = np.array(ref["root"])
    kuka = robot != "baxter"  # Kuka and Pepper: the object, touches and table contacts too
    grip = robot == "kuka_iiwa14"  # Pepper's hand: one joint of theirs against fourteen of ours, not compared
    print("| genome | reference self-collides | endpoint distance, mean / max (mm) | joint difference, mean / max (rad) |"
          + (" gripper joints after 1 s, max (rad) |" if grip else "")
          + (" object apart at the end (mm) | first touch, control step: theirs / ours |"
             " first robot-table contact: theirs / ours |" if kuka else ""))
    print("|---|---|---|---|" + ("---|" if grip else "") + ("---|---|---|" if kuka else ""))
    for k, rows in ref["episodes"].items():
        rows = np.array(rows, dtype=float)
        ctrl = np.asarray(ev.controls(genomes[int(k)][None])[0][0])
        d = mujoco.MjData(m)
        sc.reset(d)
        pos, q, g, ob, touch = [], [], [], [], []
        touch_geoms = set(np.flatnonzero(np.isin(m.geom_bodyid, _subtree(m, sc.touch_root_body)))) if kuka else set()
        obj_bodies = _subtree(m, sc.object_body)  # the mug's parts are bodies of their own
        obj_geoms = set(np.flatnonzero(np.isin(m.geom_bodyid, obj_bodies))) if kuka else set()
        table_geoms = {m.geom("table").id} if kuka else set()
        robot_geoms = set(np.flatnonzero((m.geom_bodyid != 0) & ~np.isin(m.geom_bodyid, obj_bodies))) if kuka else set()
        on_table = []
        for t in range(sc.n_steps):
            d.ctrl[:] = ctrl[t]
            mujoco.mj_step(m, d)
            pos.append(d.xpos[body].copy())
            q.append(d.qpos[sc.arm_qpos_adr].copy())
            if kuka:
                g.append(d.qpos[grip_q].copy())
                ob.append(d.subtree_com[sc.object_body].copy())  # theirs: the base's centre of mass
                touch.append(any({int(c.geom1), int(c.geom2)} & touch_geoms and {int(c.geom1), int(c.geom2)} & obj_geoms
                                 for c in d.contact[:d.ncon]))
                on_table.append(any({int(c.geom1), int(c.geom2)} & table_geoms and {int(c.geom1), int(c.geom2)} & robot_geoms
                                    for c in d.contact[:d.ncon]))
        at = np.clip(((np.arange(n_iter) + 1) * sc.n_steps) // n_iter, 1, sc.n_steps) - 1  # each control step's end
        c, s_ = np.cos(sc.robot.reference_yaw), np.sin(sc.robot.reference_yaw)
        to_ours = lambda p: (p - root) @ np.array([[c, s_, 0], [-s_, c, 0], [0, 0, 1]]) + np.array(sc.robot.base_pos)
        e = 1000 * np.linalg.norm(np.array(pos)[at] - to_ours(rows[:, :3]), axis=1)
        dq = np.abs(np.array(q)[at] - rows[:, 3:3 + n]).max(1)
        line = f"| {k} | {'yes' if rows[:, 3 + n].any() else 'no'} | {e.mean():.1f} / {e.max():.1f} | {dq.mean():.3f} / {dq.max():.3f} |"
        g0 = 4 + n + (4 if grip else 1)  # the object's columns: after the gripper's joints (Pepper's: one)
        if grip:
            tg = rows[:, 4 + n:8 + n][:, [0, 2, 1, 3]]  # theirs: left finger, left tip, right finger, right tip
            dg = np.abs(np.array(g)[at] - tg)[240:].max()  # after the reference's fingers have opened (1 s)
            line += f" {dg:.3f} |"
        if kuka:
            do = 1000 * np.linalg.norm(np.array(ob)[at[-1]] - to_ours(rows[-1, g0:g0 + 3]))
            ours_t = np.array(touch)[at]
            first = lambda f: (int(np.argmax(f)) if np.any(f) else "-")
            table_theirs = first(rows[:, g0 + 4]) if rows.shape[1] > g0 + 4 else "?"
            line += f" {do:.1f} | {first(rows[:, g0 + 3])} / {first(ours_t)} | {table_theirs} / {first(np.array(on_table)[at])} |"
        print(line)


def cmd_compare(a):
    """Per object and pipeline: the share that self-collides (the reference stops there; ours simulates
    on and marks the episode invalid), and among the rest the shares that touch and grasp, each with its
    binomial standard error (at least that of half an episode); then, per object, how often the two
    pipelines agree genome by genome."""
    res = [json.load(open(p)) for p in a.files]
    pct = lambda k, n: f"{100 * k / n:.2f} % ± {100 * np.sqrt(max(k * (n - k), 0.25 * n) / n ** 3):.2f}" if n else "-"
    print("| robot | object | pipeline | episodes | self-collision | touched (of the rest) | grasped (of the rest) |")
    print("|---|---|---|---|---|---|---|")
    for r in sorted(res, key=lambda r: (r.get("robot", "baxter"), r["object"], r["pipeline"])):
        e = r["episodes"]
        sc = sum(x["self_collision"] for x in e)
        rest = [x for x in e if not x["self_collision"]]
        print(f"| {r.get('robot', 'baxter')} | {r['object']} | {r['pipeline']} | {len(e)} | {pct(sc, len(e))} | "
              f"{pct(sum(x['touched'] for x in rest), len(rest))} | {pct(sum(x['grasped'] for x in rest), len(rest))} |")
    by = {}
    for r in res:
        key = f"{r.get('robot', 'baxter')} | {r['object']} | {'cubic' if 'cubic' in r['pipeline'] else 'quadratic-spline'}"
        by.setdefault(key, {})["ref" if r["pipeline"].startswith("reference") else "ours"] = r["episodes"]
    print("\n| robot | object | targets | self-collision in both / reference only / ours only | touched in both / reference only / ours only "
          "| grasped in both / reference only / ours only |")
    print("|---|---|---|---|---|---|")
    for o, d in sorted(by.items()):
        if len(d) < 2 or len(d["ref"]) != len(d["ours"]):
            continue
        f = lambda k: "{} / {} / {}".format(*(sum(bool(x[k]) == u and bool(y[k]) == v for x, y in zip(d["ref"], d["ours"]))
                                                for u, v in ((True, True), (True, False), (False, True))))
        print(f"| {o} | {f('self_collision')} | {f('touched')} | {f('grasped')} |")
    styled = [r for r in res if r["object"] == "mug" and all("style" in x for x in r["episodes"])]
    if styled:  # the mug's grasps by style, and genome by genome: held in the same style by both
        print("\n| robot | pipeline | episodes | " + " | ".join(f"grasped {s}" for s in STYLES[1:]) + " |")
        print("|---|---|---|" + "---|" * (len(STYLES) - 1))
        for r in sorted(styled, key=lambda r: (r.get("robot", "baxter"), r["pipeline"])):
            e = r["episodes"]
            print(f"| {r.get('robot', 'baxter')} | {r['pipeline']} | {len(e)} | "
                  + " | ".join(str(sum(x["grasped"] and x["style"] == s for x in e)) for s in STYLES[1:]) + " |")
        ref = [r for r in styled if r["pipeline"].startswith("reference")]
        ours = [r for r in styled if not r["pipeline"].startswith("reference")]
        for x, y in ((x, y) for x in ref for y in ours if len(x["episodes"]) == len(y["episodes"])):
            same = sum(u["grasped"] and v["grasped"] and u["style"] == v["style"] for u, v in zip(x["episodes"], y["episodes"]))
            print(f"\n{x['pipeline']} vs {y['pipeline']}: {same} of {len(x['episodes'])} grasped in the same style by both")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = ap.add_subparsers(dest="cmd", required=True)
    robot = dict(choices=list(EPISODE), default="baxter", help="the robot (default baxter)")
    interp = dict(choices=["quadratic-spline", "cubic"], default="quadratic-spline",
                  help="the joint targets: the authors' quadratic spline (their controller, the default) or our cubic "
                       "default (a controller of the same targets in their environment)")
    s = sub.add_parser("genomes")
    s.add_argument("--robot", **robot)
    s.add_argument("--n", type=int, default=400)
    s.add_argument("--seed", type=int, default=0)
    s.add_argument("--near", choices=["cube", "sphere", "mug", "pin", "gamepad"],
                   help="around this object's known grasp (tests/fixtures/grasps.json) instead of uniform")
    s.add_argument("--scripted", choices=["cube", "sphere", "mug", "pin", "gamepad"],
                   help="scripted approaches to this object from above (inverse kinematics to above it, at it "
                        "and lifted, the tool point jittered by --sigma m, closing at 45 to 55 %% of T, about when the authors' interpolation passes the second "
                        "waypoint)")
    s.add_argument("--from-run", metavar="RUN_DIR", help="grasps drawn from this run's repertoire instead (as found, "
                   "not rounded); replay them with `ours --run RUN_DIR`")
    s.add_argument("--style", choices=["handle", "in-out", "out", "in"], help="with --from-run: grasps of this mug style only")
    s.add_argument("--sigma", type=float, default=0.05,
                   help="with --near: the neighbours' Gaussian spread; with --scripted: the tool point's (m)")
    s.add_argument("-o", "--output", required=True)
    s.set_defaults(func=cmd_genomes)
    s = sub.add_parser("reference")
    s.add_argument("--grab", required=True, help="checkout of aamorel/grab-babling (branch yakumo)")
    s.add_argument("--robot", **robot)
    s.add_argument("--object", required=True, choices=["cube", "sphere", "mug", "pin", "gamepad"])
    s.add_argument("-g", "--genomes", required=True)
    s.add_argument("-o", "--output", required=True)
    s.add_argument("--mesh-stand-in", help="a mesh file put where a visual mesh of theirs is missing")
    s.add_argument("--interpolation", **interp)
    s.set_defaults(func=cmd_reference)
    s = sub.add_parser("ours")
    s.add_argument("--robot", **robot)
    s.add_argument("--object", required=True, choices=["cube", "sphere", "mug", "pin", "gamepad"])
    s.add_argument("-g", "--genomes", required=True)
    s.add_argument("-o", "--output", required=True)
    s.add_argument("--threads", type=int, default=None)
    s.add_argument("--interpolation", **interp)
    s.add_argument("--run", metavar="RUN_DIR", help="the scene options and interpolation of this run (its grasps: genomes --from-run)")
    s.set_defaults(func=cmd_ours)
    s = sub.add_parser("states")
    s.add_argument("--robot", **robot)
    s.add_argument("--object", required=True, choices=["cube", "sphere", "mug", "pin", "gamepad"])
    s.add_argument("-g", "--genomes", required=True)
    s.add_argument("-o", "--output", required=True)
    s.add_argument("--interpolation", **interp)
    s.add_argument("--run", metavar="RUN_DIR", help="the scene options and interpolation of this run")
    s.set_defaults(func=cmd_states)
    s = sub.add_parser("hold")
    s.add_argument("--grab", required=True)
    s.add_argument("--robot", **robot)
    s.add_argument("--object", required=True, choices=["cube", "sphere", "mug", "pin", "gamepad"])
    s.add_argument("--states", required=True, help="the output of `states`")
    s.add_argument("--mesh-stand-in", help="a mesh file put where a visual mesh of theirs is missing")
    s.add_argument("--static-object", action="store_true", help="the object immovable (the hand's motors against a rigid stop)")
    s.add_argument("-o", "--output", required=True)
    s.set_defaults(func=cmd_hold)
    s = sub.add_parser("inertia")
    s.add_argument("--grab", required=True)
    s.add_argument("--robot", **robot)
    s.set_defaults(func=cmd_inertia)
    s = sub.add_parser("track")
    s.add_argument("--grab", required=True)
    s.add_argument("--robot", **robot)
    s.add_argument("--object", default="cube", choices=["cube", "sphere", "mug", "pin", "gamepad"])
    s.add_argument("--mesh-stand-in", help="a mesh file put where a visual mesh of theirs is missing")
    s.add_argument("-g", "--genomes", required=True)
    s.add_argument("--index", type=int, nargs="+", required=True)
    s.add_argument("-o", "--output", required=True)
    s.add_argument("--interpolation", **interp)
    s.set_defaults(func=cmd_track)
    s = sub.add_parser("track-compare")
    s.add_argument("track")
    s.add_argument("-g", "--genomes", required=True)
    s.add_argument("--run", metavar="RUN_DIR", help="the scene options of this run")
    s.set_defaults(func=cmd_track_compare)
    s = sub.add_parser("compare")
    s.add_argument("files", nargs="+")
    s.set_defaults(func=cmd_compare)
    a = ap.parse_args()
    a.func(a)


if __name__ == "__main__":
    main()
