"""Scene composition with MjSpec: floor, table, robot (from its URDF), object, actuators, contact filter.

Contact filtering (contype / conaffinity bits) makes MuJoCo test only the pairs that matter:
gripper (hand and fingers) vs object, object vs table and floor, arm and gripper vs table; robot self-collision is
tested only on the explicit ``<pair>`` list of the robot's ``self_collision`` entry.
"""
from __future__ import annotations

import copy
import functools
from dataclasses import dataclass

import mujoco
import numpy as np

from ..errors import InputError
from .objects import MUG_PARTS, ObjectSpec, get_object
from .robots import BULLET_POSITION_GAIN, BULLET_SOLVER_ITERATIONS, BULLET_STEP, RobotSpec, get_robot
from .urdf_import import ImportOptions, import_urdf

# geom classes (also the contype bit of each class)
# (FINGER: the hand's geoms that touch the object, RobotSpec.touch_root's subtree; HAND: the rest of the hand)
TABLE, OBJECT, ARM, HAND, STATIC, FLOOR, FINGER = 1, 2, 4, 8, 16, 32, 64
CLASS_NAMES = {TABLE: "table", OBJECT: "object", ARM: "arm", HAND: "hand", STATIC: "static", FLOOR: "floor", FINGER: "finger"}
# what each class wants to collide with (conaffinity)
AFFINITY = {TABLE: 0, FLOOR: 0, OBJECT: TABLE | FLOOR, ARM: TABLE, HAND: TABLE | OBJECT, STATIC: 0, FINGER: TABLE | OBJECT}


#: the reference's table (and floor): pybullet_data's table.urdf and plane.urdf set 1.0
TABLE_FRICTION = 1.0
#: Sliding friction of a contact is Bullet's product of the two bodies' coefficients in the reference,
#: MuJoCo's maximum here. Every contact of the object is with the hand, the table or the floor, so the
#: scene gives the object's geoms this small coefficient and each partner the product it has with the
#: object: a hand link ``mu_object * mu_link`` (RobotSpec.link_friction), the table and the floor
#: ``mu_object * TABLE_FRICTION``; MuJoCo's maximum then is the product on every object contact.
OBJECT_FRICTION = 1e-3

GRIPPER_MOTORS = ("servo", "bullet")
#: reflected inertia of a gripper joint under Bullet motors: about the least with which Pepper's
#: fingers close without oscillating at a 5 ms step (1e-5 rings where a servo is at its cap, 1e-6
#: diverges); they then follow Bullet's free closing within 0.11 rad (tests/test_scenes.py)
BULLET_GRIPPER_ARMATURE = 3e-5


def bullet_motor(inertia, cap, max_velocity, iterations=BULLET_SOLVER_ITERATIONS, step=BULLET_STEP,
                 rate=BULLET_POSITION_GAIN):
    """(kp, kv, torque cap) of a position servo that presses as a Bullet position motor on a joint of
    effective ``inertia`` (kg m^2, or kg for a slide): Bullet solves the motor as one row of its iterative
    solver, a velocity target ``min(max_velocity, rate * error)`` whose impulse grows, in each of the
    solver's ``iterations``, by at most what brings the joint to that velocity. Against a stop (an object
    in the hand) it presses ``min(cap, iterations * inertia * min(max_velocity, rate * error) / step)``
    (``benchmarks/bullet_motor_stall.py`` measures it): kp = iterations * inertia * rate / step, the torque
    cap at ``max_velocity``, and kv = iterations * inertia / step, so that the joint moves freely at
    ``rate * error`` as Bullet's does."""
    k = iterations * inertia / step
    return k * rate, k, min(cap, k * max_velocity)


INTEGRATORS = {"implicitfast": mujoco.mjtIntegrator.mjINT_IMPLICITFAST, "euler": mujoco.mjtIntegrator.mjINT_EULER}


@dataclass(frozen=True)
class SceneOptions:
    """Physics options of a scene (defaults: 5 ms step, Newton solver, pyramidal cones, sleeping on).

    ``iterations`` / ``ls_iterations`` are the constraint solver's caps; on the GPU fewer iterations
    are much faster (see benchmarks/RESULTS.md).

    ``sleep`` turns on MuJoCo's sleeping (``mjENBL_SLEEP``) in the CPU model: the robot's actuated
    trees never sleep, while an object left at rest on the table stops being simulated until
    something touches it, which wakes it. Most episodes never touch the object, and its resting
    contact with the table is a standing cost, so native evaluations run faster: a median 1.2x, up to
    1.6x (mug, gamepad), about nothing on Pepper, whose hand touches the object in most episodes
    (``benchmarks/sleep_gain.py``); the committed fixture grasps keep their outcomes. MJX and MuJoCo
    Warp run the model with it off (:func:`awake`). The flag must be set before any ``MjData`` is
    made from the model: turning it on in a model whose data already existed crashed
    ``mujoco.rollout`` (mujoco 4.1.0).

    ``gripper_slot`` mounts the fingers of a robot with finger slots
    (:class:`~nsmbs_jax.scenes.robots.FingerSlots`, Baxter: 1 to 4) in that slot; ``None`` (the
    default) takes the slot the reference used with the object
    (:attr:`~nsmbs_jax.scenes.objects.ObjectSpec.gripper_slot`), else the robot's default.
    :meth:`Scene.gripper_slot` is the slot a scene was built with.

    ``integrator`` is ``"implicitfast"`` (the default: joint damping and actuator velocity terms
    taken implicitly) or ``"euler"`` (semi-implicit Euler; MuJoCo still takes joint damping
    implicitly). On MuJoCo Warp the implicit stage is 18 % of a 512-world step (H100), but Euler
    changes the physics a search sees: it loses the good grasp on 7 of the 14 fixtures and keeps
    82 % of the outcomes near the grasps
    (``benchmarks/solver_fidelity.py --variant euler``, benchmarks/RESULTS.md), so it
    is there to measure, not to use.

    ``hand_friction`` replaces the reference's sliding coefficient of every hand link
    (:attr:`~nsmbs_jax.scenes.robots.RobotSpec.link_friction`) with one value, so that a hand-object
    contact has ``mu_object * hand_friction`` (Bullet's product; :data:`OBJECT_FRICTION`); ``None``
    (the default) keeps each robot's. Pepper's links are 1.0 here where the reference leaves Bullet's
    default 0.5 (docs/fidelity.md): ``hand_friction=0.5`` is the reference's Pepper-mug contact.

    ``gripper_motors`` is ``"servo"`` (the default: each gripper joint a position servo of the robot's
    gain, at most its torque cap) or ``"bullet"``: each joint presses as a Bullet position motor does
    (:func:`bullet_motor`), far under its cap on light links (Pepper's fingers: docs/fidelity.md).
    Only for a gripper whose command jumps (Pepper's): the servo itself then approaches its target at
    Bullet's rate.
    """

    timestep: float = 0.005
    iterations: int = 20
    ls_iterations: int = 10
    friction: float = 1.0
    extra_hold_s: float = 1.0
    sleep: bool = True
    integrator: str = "implicitfast"
    gripper_slot: int | None = None
    hand_friction: float | None = None
    gripper_motors: str = "servo"

    #: options that a scene digest leaves out while at their default, so that the scenes they do not
    #: change keep the digest they had before the option existed
    DIGEST_OMITS_DEFAULT = ("gripper_motors",)

    def __post_init__(self):
        from ..errors import InputError
        if not (0 < self.timestep <= 0.05):
            raise InputError(f"timestep must be in (0, 0.05] s, got {self.timestep}")
        if self.iterations < 1 or self.ls_iterations < 1:
            raise InputError(f"solver iterations must be >= 1, got {self.iterations} and {self.ls_iterations} (line search)")
        if not isinstance(self.sleep, bool):
            raise InputError(f"sleep must be true or false, got {self.sleep!r}")
        if self.integrator not in INTEGRATORS:
            raise InputError(f"integrator must be one of {', '.join(INTEGRATORS)}, got {self.integrator!r}")
        if self.gripper_slot is not None and (isinstance(self.gripper_slot, bool) or not isinstance(self.gripper_slot, int)):
            raise InputError(f"gripper slot must be an integer or none, got {self.gripper_slot!r}")
        if self.hand_friction is not None and (isinstance(self.hand_friction, bool) or not isinstance(self.hand_friction, (int, float))
                                               or not 0 < self.hand_friction <= 10):
            raise InputError(f"hand friction must be a number in (0, 10] or none, got {self.hand_friction!r}")
        if self.gripper_motors not in GRIPPER_MOTORS:
            raise InputError(f"gripper motors must be one of {', '.join(GRIPPER_MOTORS)}, got {self.gripper_motors!r}")


def gripper_slot(robot: RobotSpec, obj: ObjectSpec, options: SceneOptions) -> int | None:
    """The finger slot a scene of ``robot`` and ``obj`` mounts (None for a robot without slots): the
    options' slot, else the object's reference slot for the robot, else the robot's default; a slot the
    robot lacks is a one-line :class:`InputError`."""
    slots = robot.finger_slots
    if slots is None:
        if options.gripper_slot is not None:
            raise InputError(f"robot '{robot.name}' has no finger slots (gripper slot {options.gripper_slot} asked)")
        return None
    slot = options.gripper_slot if options.gripper_slot is not None else obj.gripper_slot.get(robot.name, slots.default)
    return slots.check(slot, robot.name)


@dataclass(frozen=True, eq=False)
class Scene:
    """A compiled robot + object scene and the indices an episode needs (host-side, numpy)."""

    robot: RobotSpec
    obj: ObjectSpec
    options: SceneOptions
    spec: mujoco.MjSpec
    model: mujoco.MjModel
    arm_qpos_adr: np.ndarray
    arm_dof_adr: np.ndarray
    arm_act: np.ndarray
    grip_act: np.ndarray
    arm_lower: np.ndarray
    arm_upper: np.ndarray
    ctrl_open: np.ndarray  # full ctrl vector with the gripper open, arm at the start pose
    ctrl_closed_grip: np.ndarray  # gripper actuator commands when closed
    object_body: int
    object_qpos_adr: int
    ee_body: int
    hand_root_body: int
    touch_root_body: int
    robot_root_body: int
    table_geom: int
    floor_geom: int
    geom_class: np.ndarray  # [ngeom] class bit of every geom
    geom_part: np.ndarray  # [ngeom] mug part index (0..3) or -1
    allowed_pairs: frozenset
    n_steps: int  # steps of the episode T
    n_hold: int  # steps of the extra hold second

    @property
    def name(self) -> str:
        return f"{self.robot.name}-{self.obj.name}"

    @property
    def n_dof(self) -> int:
        return self.robot.n_dof

    @property
    def genome_size(self) -> int:
        return self.robot.genome_size

    @property
    def contact_budget(self) -> int:
        """Contacts one world may need at once (the robot's ``contact_budget`` times the object's
        ``contact_factor``): MJX keeps that many of each contact dimension, MuJoCo Warp's pool that
        many a world."""
        return self.robot.contact_budget * self.obj.contact_factor

    @property
    def gripper_slot(self) -> int | None:
        """The finger slot the gripper is mounted in (None: the robot has one mounting)."""
        return gripper_slot(self.robot, self.obj, self.options)

    @property
    def start_key(self) -> int:
        return self.model.key("start").id

    def initial_qpos(self) -> np.ndarray:
        return self.model.key_qpos[self.start_key].copy()

    def reset(self, data) -> None:
        """Puts ``data`` at the start of an episode (key frame "start")."""
        import mujoco
        mujoco.mj_resetDataKeyframe(self.model, data, self.start_key)


SLEEP_FLAG = int(mujoco.mjtEnableBit.mjENBL_SLEEP)


def sleeps(model: mujoco.MjModel) -> bool:
    """Whether MuJoCo's sleeping is on in ``model`` (:attr:`SceneOptions.sleep`)."""
    return bool(model.opt.enableflags & SLEEP_FLAG)


def awake(model: mujoco.MjModel) -> mujoco.MjModel:
    """A copy of ``model`` with MuJoCo's sleeping off: the model the MJX and Warp backends put on the
    device. MJX's JAX implementation has no sleeping; MuJoCo Warp has, but it adds island and sleep
    kernels to a step whose latency bounds the GPU search, and it has not been timed there."""
    m = copy.copy(model)
    m.opt.enableflags &= ~SLEEP_FLAG
    return m


#: the colliders :func:`device_model` can give box-box pairs on MuJoCo Warp (see there)
BOX_BOX = ("primitive", "gjk")
NATIVECCD_OFF = int(mujoco.mjtDisableBit.mjDSBL_NATIVECCD)


def device_model(model: mujoco.MjModel, box_box: str = "primitive") -> mujoco.MjModel:
    """The copy of ``model`` that the MJX and Warp backends (and raw MuJoCo Warp) put on the device:
    sleeping off (:func:`awake`) and, with ``box_box="primitive"`` (the default), box-box pairs
    collided by the box-box routine that MuJoCo's C collision table always uses for them.

    MuJoCo Warp collides a box with a box by GJK/EPA with multi-contact unless native CCD is
    disabled (``mjDSBL_NATIVECCD``), when it takes its own port of that box-box routine. The flag
    changes nothing in C on these scenes, whose geoms are all planes, spheres, capsules and boxes
    (every fixture's episodes are bit-identical with and without it; it would switch C's
    GJK pairs, such as meshes and cylinders, to libccd, and no model made here runs in C), and MJX's
    JAX implementation does not read it. With it, Warp's episodes on its CPU device meet the native
    backend's outcomes where GJK's contacts flipped 3 of 24 near-grasp episodes and moved the object
    up to 14 cm (``benchmarks/warp_parity.py``). ``"gjk"`` keeps MuJoCo Warp's default, to
    compare."""
    if box_box not in BOX_BOX:
        from ..errors import InputError
        raise InputError(f"box-box collider {box_box!r} is not one of {', '.join(BOX_BOX)}")
    m = awake(model)
    if box_box == "primitive":
        m.opt.disableflags |= NATIVECCD_OFF
    else:
        m.opt.disableflags &= ~NATIVECCD_OFF
    return m


def _body_subtree(model, root):
    ids = [b for b in range(model.nbody) if _is_ancestor(model, root, b)]
    return np.array(ids)


def _is_ancestor(model, a, b):
    while True:
        if b == a:
            return True
        if b == 0:
            return False
        b = model.body_parentid[b]


def _build_spec(robot: RobotSpec, obj: ObjectSpec, options: SceneOptions) -> mujoco.MjSpec:
    spec = import_urdf(robot.urdf_path, ImportOptions(ee_link=robot.ee_link))
    spec.modelname = f"{robot.name}_{obj.name}"
    spec.option.timestep = options.timestep
    spec.option.iterations = options.iterations
    spec.option.ls_iterations = options.ls_iterations
    spec.option.integrator = INTEGRATORS[options.integrator]
    if options.sleep:
        spec.option.enableflags |= SLEEP_FLAG
    spec.compiler.autolimits = True
    spec.visual.global_.offwidth = 1280
    spec.visual.global_.offheight = 960
    spec.stat.center = [robot.table_center[0] * 0.5, robot.table_center[1] * 0.5, robot.table_center[2]]
    spec.stat.extent = 1.6
    # robot: base placement, gravity compensation, classes of geoms
    root = spec.worldbody.bodies[0]
    root.pos = list(robot.base_pos)
    hand_links = set(_subtree_names(spec.body(robot.hand_root)))
    touch_links = set(_subtree_names(spec.body(robot.touch_link)))
    mu_obj = obj.friction_for(robot.name) * options.friction
    for body in spec.bodies:
        if body.name == "world":
            continue
        body.gravcomp = 1.0
        for g in body.geoms:
            cls = (FINGER if body.name in touch_links else HAND if body.name in hand_links
                   else STATIC if body.name in robot.static_links else ARM)
            _set_class(g, cls)
            g.rgba = [0.55, 0.57, 0.62, 1] if cls not in (HAND, FINGER) else [0.25, 0.25, 0.28, 1]
            if cls in (HAND, FINGER):  # see OBJECT_FRICTION
                link = robot.friction(body.name) if options.hand_friction is None else options.hand_friction
                g.friction = [mu_obj * link, 0.005, 0.0001]
            else:
                g.friction = [robot.friction(body.name), 0.005, 0.0001]
    # joints: armature and damping so position servos are stiff and stable at a 5 ms step
    arm, grip = set(robot.arm_joints), set(robot.gripper.joints)
    for j in spec.joints:
        if j.name in arm:
            j.armature = 0.1 if robot.name != "pepper" else 0.01
            j.damping = [1.0 if robot.name != "pepper" else 0.1, 0, 0]
        elif j.name in grip:
            default = 0.001 if robot.name != "pepper" else 1e-4
            j.armature = robot.gripper.armature if robot.gripper.armature is not None else default
            j.damping = [0.1 if robot.name != "pepper" else 0.002, 0, 0]
            if options.gripper_motors == "bullet":  # the servo's own damping moves the joint (Bullet has neither)
                j.armature, j.damping = BULLET_GRIPPER_ARMATURE, [0.0, 0, 0]
    slot = gripper_slot(robot, obj, options)
    if slot is not None:  # move each finger's mount outward along its joint axis
        fs = robot.finger_slots
        for name in fs.fingers:
            b = spec.body(name)
            j = b.joints[0]
            k = robot.gripper.joints.index(j.name)
            opening = np.sign(robot.gripper.open[k] - robot.gripper.closed[k])
            axis = opening * np.asarray(j.axis, float)
            b.pos = (np.asarray(b.pos, float) + (slot - fs.urdf_slot) * fs.pitch * axis / np.linalg.norm(axis)).tolist()
    # world: floor, table, lights
    w = spec.worldbody
    spec.add_texture(name="grid", type=mujoco.mjtTexture.mjTEXTURE_2D, builtin=mujoco.mjtBuiltin.mjBUILTIN_CHECKER,
                     rgb1=[0.85, 0.87, 0.9], rgb2=[0.75, 0.77, 0.8], width=256, height=256)
    spec.add_material(name="grid", textures=["", "grid"], texrepeat=[8, 8], reflectance=0.05)
    floor = w.add_geom(name="floor", type=mujoco.mjtGeom.mjGEOM_PLANE, size=[4, 4, 0.05], material="grid")
    floor.friction = [mu_obj * TABLE_FRICTION, 0.005, 0.0001]
    _set_class(floor, FLOOR)
    cx, cy, top = robot.table_center
    sx, sy = robot.table_size
    table = w.add_geom(name="table", type=mujoco.mjtGeom.mjGEOM_BOX, size=[sx / 2, sy / 2, 0.02],
                       pos=[cx, cy, top - 0.02], rgba=[0.6, 0.45, 0.3, 1])
    table.friction = [mu_obj * TABLE_FRICTION, 0.005, 0.0001]  # see OBJECT_FRICTION
    _set_class(table, TABLE)
    for dx in (-1, 1):  # legs: visual only
        for dy in (-1, 1):
            leg = w.add_geom(type=mujoco.mjtGeom.mjGEOM_BOX, size=[0.02, 0.02, (top - 0.04) / 2],
                             pos=[cx + dx * (sx / 2 - 0.04), cy + dy * (sy / 2 - 0.04), (top - 0.04) / 2], rgba=[0.45, 0.33, 0.22, 1])
            leg.contype = leg.conaffinity = 0
    if robot.base_pos[2] > 0.05:  # a stand under the robot base: visual only
        stand = w.add_geom(type=mujoco.mjtGeom.mjGEOM_BOX, size=[0.15, 0.15, robot.base_pos[2] / 2 - 0.001],
                           pos=[robot.base_pos[0] - 0.05, robot.base_pos[1], robot.base_pos[2] / 2], rgba=[0.3, 0.3, 0.33, 1])
        stand.contype = stand.conaffinity = 0
    w.add_light(pos=[0.5, -0.5, 2.5], dir=[-0.2, 0.2, -1], diffuse=[0.7, 0.7, 0.7], castshadow=False)
    w.add_light(pos=[1.5, 1.0, 2.0], dir=[-0.5, -0.3, -1], diffuse=[0.4, 0.4, 0.4], castshadow=False)
    # object on the table, free
    yaw = robot.reference_yaw + obj.reference_yaw
    body = w.add_body(name="object", pos=[robot.object_xy[0], robot.object_xy[1], top],
                      quat=[np.cos(yaw / 2), 0, 0, np.sin(yaw / 2)])
    body.add_freejoint(name="object_free")
    obj.build(body)
    for b in _subtree_bodies(body):
        for g in b.geoms:
            _set_class(g, OBJECT)
            g.friction = [OBJECT_FRICTION, 0.005, 0.0001]
    # camera looking at the workspace between the robot base and the object
    ox, oy = robot.object_xy
    bx, by, _ = robot.base_pos
    u = np.array([ox - bx, oy - by]) / np.hypot(ox - bx, oy - by)  # from the robot to the object
    right = np.array([u[1], -u[0]])
    tgt = w.add_body(name="camera_target", pos=[(bx + 2 * ox) / 3, (by + 2 * oy) / 3, top + 0.25])
    cam = np.array([ox, oy]) + 0.6 * u + 1.5 * right  # beside the robot's right, a little beyond the object
    w.add_camera(name="overview", mode=mujoco.mjtCamLight.mjCAMLIGHT_TARGETBODY, targetbody="camera_target",
                 pos=[cam[0], cam[1], top + 0.9])
    del tgt
    # actuators: position servos on arm joints, and on every gripper joint (one command drives all)
    for name, kp, kv in zip(robot.arm_joints, robot.arm_kp, robot.arm_kv):
        j = spec.joint(name)
        lo, hi = j.range
        eff = _urdf_effort(robot, name)
        a = spec.add_actuator(name=f"act_{name}", target=name, trntype=mujoco.mjtTrn.mjTRN_JOINT)
        a.set_to_position(kp=kp, kv=kv)
        a.ctrlrange = [lo, hi]
        a.forcerange = [-eff, eff]
    for name, o, c in zip(robot.gripper.joints, robot.gripper.open, robot.gripper.closed):
        a = spec.add_actuator(name=f"act_{name}", target=name, trntype=mujoco.mjtTrn.mjTRN_JOINT)
        a.set_to_position(kp=robot.gripper.kp, kv=robot.gripper.kv)
        j = spec.joint(name)
        a.ctrlrange = [min(j.range), max(j.range)]
        a.forcerange = [-robot.gripper.force, robot.gripper.force]
    # explicit self-collision pairs, but those the robot allows
    allowed = {frozenset(pair) for pair in robot.allowed_self_contacts}
    for moving, partners in robot.self_collision:
        for mb in moving:
            for pb in partners:
                if frozenset((mb, pb)) in allowed:
                    continue
                for g1 in spec.body(mb).geoms:
                    for g2 in spec.body(pb).geoms:
                        spec.add_pair(geomname1=g1.name, geomname2=g2.name, condim=1)
    return spec


def _bullet_gripper_motors(spec, robot):
    """Each gripper joint's servo as :func:`bullet_motor`, from the joint's effective inertia in the
    reference (:attr:`~nsmbs_jax.scenes.robots.GripperSpec.bullet_inertia`), its URDF velocity and the
    gripper's torque cap."""
    g = robot.gripper
    if g.gain is not None or g.bullet_inertia is None:
        raise InputError(f"robot '{robot.name}' has no Bullet gripper motors (they need a gripper command that jumps "
                         "and the reference's joint inertias: pepper)")
    for name, inertia in zip(g.joints, g.bullet_inertia):
        kp, kv, cap = bullet_motor(inertia, g.force, _urdf_limits(robot.urdf_path)[name][1])
        a = spec.actuator(f"act_{name}")
        a.set_to_position(kp=kp, kv=kv)
        a.forcerange = [-cap, cap]


def _urdf_effort(robot, joint):
    return _urdf_limits(robot.urdf_path)[joint][0]


@functools.lru_cache(maxsize=8)
def _urdf_limits(path):
    """(effort, velocity) limits of every limited joint of a URDF (parsed once per file)."""
    import xml.etree.ElementTree as ET
    return {j.get("name"): (float(j.find("limit").get("effort")), float(j.find("limit").get("velocity", "nan")))
            for j in ET.parse(path).getroot().findall("joint") if j.find("limit") is not None}


def _subtree_bodies(body):
    out = [body]
    for b in body.bodies:
        out.extend(_subtree_bodies(b))
    return out


def _subtree_names(body):
    return [b.name for b in _subtree_bodies(body)]


def _set_class(geom, cls):
    geom.contype = cls
    geom.conaffinity = AFFINITY[cls]


@functools.lru_cache(maxsize=32)
def build_scene(robot: str, obj: str, options: SceneOptions = SceneOptions()) -> Scene:
    """Composes and compiles the scene of ``robot`` (its registered name or an alias) with ``obj``
    (cached per process)."""
    rspec, ospec = get_robot(robot), get_object(obj)
    spec = _build_spec(rspec, ospec, options)
    model = spec.compile()
    jid = [model.joint(n).id for n in rspec.arm_joints]
    arm_act = np.array([model.actuator(f"act_{n}").id for n in rspec.arm_joints])
    grip_act = np.array([model.actuator(f"act_{n}").id for n in rspec.gripper.joints])
    # start pose as the "start" key frame (qpos0 stays the kinematic reference of the joints)
    qpos = model.qpos0.copy()
    for j, q in zip(jid, rspec.start_pose):
        qpos[model.jnt_qposadr[j]] = q
    for name, o in zip(rspec.gripper.joints, rspec.gripper.open):
        qpos[model.jnt_qposadr[model.joint(name).id]] = o
    ctrl = np.zeros(model.nu)
    ctrl[arm_act] = rspec.start_pose
    ctrl[grip_act] = rspec.gripper.open
    if options.gripper_motors == "bullet":
        _bullet_gripper_motors(spec, rspec)
    spec.add_key(name="start", qpos=qpos.tolist(), ctrl=ctrl.tolist())
    model = spec.compile()
    geom_class = model.geom_contype.copy().astype(np.int32)
    geom_part = -np.ones(model.ngeom, np.int32)
    if ospec.has_parts:
        for k, part in enumerate(MUG_PARTS):
            b = model.body(f"mug_{part}").id
            geom_part[model.geom_bodyid == b] = k
    allowed = frozenset(frozenset((model.body(a).id, model.body(b).id)) for a, b in rspec.allowed_self_contacts)
    obj_body = model.body("object").id
    return Scene(
        robot=rspec, obj=ospec, options=options, spec=spec, model=model,
        arm_qpos_adr=model.jnt_qposadr[jid].copy(), arm_dof_adr=model.jnt_dofadr[jid].copy(),
        arm_act=arm_act, grip_act=grip_act,
        arm_lower=model.jnt_range[jid, 0].copy(), arm_upper=model.jnt_range[jid, 1].copy(),
        ctrl_open=ctrl, ctrl_closed_grip=np.array(rspec.gripper.closed, float),
        object_body=obj_body, object_qpos_adr=int(model.jnt_qposadr[model.joint("object_free").id]),
        ee_body=model.body(rspec.ee_link).id, hand_root_body=model.body(rspec.hand_root).id,
        touch_root_body=model.body(rspec.touch_link).id,
        robot_root_body=int(model.body_rootid[model.body(rspec.hand_root).id]),
        table_geom=model.geom("table").id, floor_geom=model.geom("floor").id,
        geom_class=geom_class, geom_part=geom_part, allowed_pairs=allowed,
        n_steps=int(round(rspec.episode_s / options.timestep)),
        n_hold=int(round(options.extra_hold_s / options.timestep)),
    )


def candidate_pairs(model: mujoco.MjModel) -> list[tuple[int, int]]:
    """Geom pairs the collision pipeline may test: contype/conaffinity filter, parent-child and
    same-body exclusion, plus explicit pairs. The scene tests keep this count under a budget."""
    out = set()
    parent = model.body_parentid
    weld = model.body_weldid
    for i in range(model.ngeom):
        for j in range(i + 1, model.ngeom):
            bi, bj = model.geom_bodyid[i], model.geom_bodyid[j]
            if weld[bi] == weld[bj]:
                continue
            if not ((model.geom_contype[i] & model.geom_conaffinity[j]) or (model.geom_contype[j] & model.geom_conaffinity[i])):
                continue
            wi, wj = weld[bi], weld[bj]
            if wi != 0 and wj != 0 and (weld[parent[wi]] == wj or weld[parent[wj]] == wi):
                continue
            out.add((i, j))
    for k in range(model.npair):
        a, b = sorted((int(model.pair_geom1[k]), int(model.pair_geom2[k])))
        out.add((a, b))
    return sorted(out)


def list_contact_pairs(spec: mujoco.MjSpec, model: mujoco.MjModel) -> mujoco.MjSpec:
    """Turns ``spec``'s contact filter into explicit ``<pair>`` elements, in place, and returns it.

    Every geom pair that the contype / conaffinity filter lets through (:func:`candidate_pairs`,
    less the pairs already listed) gets a ``<pair>`` with the contact parameters MuJoCo mixes from
    the two geoms for a filtered contact (:func:`mixed_contact`), and every geom's contype and
    conaffinity become 0. MuJoCo then skips its broadphase, which pairs the world body (floor and
    table) with every body at every step and tests each such body pair in its midphase, and tests the
    listed pairs by bounding spheres alone. The pairs are added in the order MuJoCo's collision pass
    would have produced their contacts (by body pair, then by geom pair with the lower geom type
    first), so the contacts, and so the simulation, keep the same bits. ``model``: ``spec``
    compiled, for the geom ids (its geoms must be named)."""
    listed = {tuple(sorted((int(a), int(b)))) for a, b in zip(model.pair_geom1, model.pair_geom2)}
    body, gtype = model.geom_bodyid, model.geom_type
    order = []
    for i, j in candidate_pairs(model):
        if (i, j) in listed:
            continue
        a, b = (j, i) if gtype[j] < gtype[i] else (i, j)  # mj_collideGeoms puts the lower type first
        order.append(((min(body[i], body[j]), max(body[i], body[j])), (a, b)))
    for _, (a, b) in sorted(order):
        n1, n2 = model.geom(a).name, model.geom(b).name
        if not (n1 and n2):
            raise ValueError(f"list_contact_pairs: geom {a if not n1 else b} has no name")
        spec.add_pair(geomname1=n1, geomname2=n2, **mixed_contact(model, a, b))
    for g in spec.geoms:
        g.contype = g.conaffinity = 0
    return spec


def mixed_contact(model: mujoco.MjModel, g1: int, g2: int) -> dict:
    """The contact parameters MuJoCo gives a filtered (not listed) contact of geoms ``g1`` and ``g2``,
    as ``<pair>`` attributes: the geom of higher priority gives condim, friction, solref and solimp;
    at equal priority condim and friction are the larger, solref and solimp the mean (or the smaller
    solref where one is a direct one); margin and gap are the larger. Geoms with adhesion or a
    surface velocity are refused (not mixed here)."""
    m = model
    for g in (g1, g2):
        if m.geom_adhesion[g] != 0 or m.geom_surfacevel[g].any():
            raise ValueError(f"mixed_contact: geom {m.geom(g).name or g} has adhesion or a surface velocity")
    p1, p2 = m.geom_priority[g1], m.geom_priority[g2]
    if p1 != p2:
        g = g1 if p1 > p2 else g2
        condim, fri, ref, imp = int(m.geom_condim[g]), m.geom_friction[g], m.geom_solref[g], m.geom_solimp[g]
    else:
        r1, r2 = m.geom_solref[g1], m.geom_solref[g2]
        condim = int(max(m.geom_condim[g1], m.geom_condim[g2]))
        fri = np.maximum(m.geom_friction[g1], m.geom_friction[g2])
        ref = 0.5 * r1 + 0.5 * r2 if r1[0] > 0 and r2[0] > 0 else np.minimum(r1, r2)
        imp = 0.5 * m.geom_solimp[g1] + 0.5 * m.geom_solimp[g2]
    return dict(condim=condim, friction=[fri[0], fri[0], fri[1], fri[2], fri[2]], solref=list(ref), solimp=list(imp),
                margin=float(max(m.geom_margin[g1], m.geom_margin[g2])), gap=float(max(m.geom_gap[g1], m.geom_gap[g2])))
