"""The robots: every fact about a robot that the rest of the code needs lives in its ``RobotSpec``.

Joint limits are read from the robot's URDF (``models/robots/<name>/<name>.urdf``), the one source of
kinematics; everything else an episode needs (start pose, gripper commands, touch links, allowed
self-contacts, episode length, speed caps, base and table placement) is written here once.
"""
from __future__ import annotations

import math
import os
from dataclasses import dataclass, field

from ..errors import InputError

MODELS_DIR = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", "..", "models"))
if not os.path.isdir(MODELS_DIR):  # installed without the source tree: the data files sit in the package
    MODELS_DIR = os.path.join(os.path.dirname(__file__), "..", "_models")


#: Bullet's sliding friction of a body whose description sets none (the reference's engine)
BULLET_FRICTION = 0.5
#: how fast a position motor of the reference closes on its target (1/s): pybullet's default position
#: gain 0.1 at 240 steps a second (the speed is this times the remaining distance, up to the motor's cap)
BULLET_POSITION_GAIN = 24.0
#: the reference engine's step (s) and its constraint solver's iterations (pybullet's defaults)
BULLET_STEP = 1 / 240
BULLET_SOLVER_ITERATIONS = 50


@dataclass(frozen=True)
class GripperSpec:
    """One gripper command drives every joint listed, linearly from ``open`` (g=0) to ``closed`` (g=1).

    ``gain`` and ``speed`` shape how the command moves from one to the other, as the reference's
    position motors move their joints: towards the target at ``gain`` times the remaining distance a
    second (Bullet's default position gain 0.1 at 240 steps a second: 24/s, a 42 ms time constant),
    at most at ``speed`` (m/s or rad/s). None for both: the command jumps."""

    joints: tuple[str, ...]
    open: tuple[float, ...]
    closed: tuple[float, ...]
    kp: float
    force: float  # actuator force (or torque) limit per joint
    kv: float = 0.0  # servo damping per joint
    armature: float | None = None  # reflected inertia per joint (None: the scene's default)
    gain: float | None = None  # the command's approach rate (1/s), None: no approach (it jumps)
    speed: float | None = None  # cap on the commanded joint speed (None: no cap)
    #: each joint's effective inertia in the reference's engine (kg m^2 or kg; None: not measured), for
    #: ``SceneOptions(gripper_motors="bullet")``
    bullet_inertia: tuple[float, ...] | None = None

    #: fields a scene digest leaves out while at their default (added later: the scenes of the grippers
    #: without them keep their digests)
    DIGEST_OMITS_DEFAULT = ("bullet_inertia",)


@dataclass(frozen=True)
class FingerSlots:
    """Where a parallel gripper's fingers may be mounted: ``count`` slots ``pitch`` apart, numbered
    from 1 (innermost). The URDF mounts them in slot ``urdf_slot``; slot ``s`` moves each finger body
    ``(s - urdf_slot) * pitch`` outward along its joint's axis, so both stroke ends move by that much.

    Attributes:
      fingers: the two finger bodies.
      count, pitch, urdf_slot: as above.
      default: the slot of an object that names none (the reference's default).
    """

    fingers: tuple[str, str]
    count: int
    pitch: float
    urdf_slot: int
    default: int

    def check(self, slot: int, robot: str) -> int:
        """``slot`` if it is one of this gripper's, else a one-line :class:`InputError`."""
        if isinstance(slot, bool) or not isinstance(slot, int) or not 1 <= slot <= self.count:
            raise InputError(f"gripper slot must be an integer from 1 to {self.count} for {robot}, got {slot!r}")
        return slot


@dataclass(frozen=True)
class RobotSpec:
    """Metadata of one robot in its scene.

    Attributes:
      name: registry key.
      urdf: path of the URDF relative to ``models/``.
      arm_joints: controlled joints, in genome order.
      start_pose: arm joint values at t = 0 (rad).
      speed_limits: cap on the commanded joint speed (rad/s), per arm joint.
      arm_gain: how the arm's command closes on its target (1/s), as the reference's position motors
        do: at ``arm_gain`` times the remaining distance a second, up to ``speed_limits``
        (:func:`~nsmbs_jax.policy.motor_approach`). Every robot of the reference drives its arm with
        Bullet's position motors, so the default is theirs (``BULLET_POSITION_GAIN``); None: the command
        moves at its cap until it is there.
      arm_kp: position-servo stiffness per arm joint (N m / rad); damping is ``arm_kv``.
      gripper: the gripper's joints and commands.
      link_friction: sliding friction of the robot's links in the reference, by link (key ``"*"``:
        every other link; without it ``BULLET_FRICTION``, the reference engine's default). A contact of a hand link with the
        object has the product of the two (Bullet's rule; see :func:`~nsmbs_jax.scenes.compose`).
      finger_slots: the gripper's finger mounting slots (:class:`FingerSlots`), or None for a gripper
        of one mounting; an object may name the slot the reference used with it
        (:attr:`~nsmbs_jax.scenes.objects.ObjectSpec.gripper_slot`).
      ee_link: link whose origin is the gripper's tool point (b3) and orientation (b2, b4).
      hand_root: link whose subtree is the gripper (its geoms collide with the object).
      touch_root: link whose subtree touches the object (touch, penetration, mug parts): the
        reference's contact links (Baxter: the gripper base and fingers; Kuka and Pepper: the fingers
        alone); None: ``hand_root``.
      static_links: robot links that never move (torso, pedestal, frozen arms): self-collision partners.
      self_collision: pairs (moving links, partner links) whose contact invalidates an episode.
      allowed_self_contacts: link pairs whose contact is harmless: not tested, also where a
        ``self_collision`` entry would pair them.
      episode_s: reference episode length T (seconds).
      control_steps: the control steps of the reference's episode (its controller sets new joint
        targets this many times in T): the knots of the authors' interpolation sit on them
        (:func:`~nsmbs_jax.policy.quadratic_spline_basis`).
      base_pos: world position of the URDF root link.
      table_center, table_size: table top centre (x, y, z of the top surface) and full size (x, y).
      object_xy: where the object stands on the table (world x, y).
      reference_yaw: the yaw (rad) of the reference's world frame in this scene's frame: the reference
        spawns every object unrotated in its world (so here it stands turned by this much, plus its
        :attr:`~nsmbs_jax.scenes.objects.ObjectSpec.reference_yaw`), and b1's clipping box lies in
        that frame (:func:`~nsmbs_jax.outcome.episode_outcome`).
      cannot_grasp: objects this robot is known not to hold, with the reason.
      listed_contacts: whether the native backend steps the scene with every contact pair listed
        (:func:`~nsmbs_jax.scenes.compose.list_contact_pairs`, the same bits): 11 to 18 % fewer
        instructions a step on 9 of Kuka's and Baxter's 10 scenes (Kuka + mug, 214 pairs: 1 % more),
        whose links come near the table only now and then.
        Pepper's hand works just above the table, where the pairs' bounding spheres pass more
        capsule-table tests to the narrow phase than MuJoCo's oriented boxes do, so it keeps
        the broadphase.
      contact_budget: contacts one world of this robot's scenes may need at once, with room to spare
        (times the object's ``contact_factor``: ``Scene.contact_budget``). MJX's JAX implementation
        keeps that many of each contact dimension, the most penetrating
        (``rollout.mjx_backend.mjx_model``), instead of a slot for every point that every candidate
        pair could make (98 on Kuka + cube, 764 on Kuka + mug), and an episode that fills it is marked
        not finite, never silently wrong; MuJoCo Warp sizes its contact pool and constraint rows with
        it. Peaks of active contacts in an episode (fixtures and random genomes): Kuka and Baxter 12 to
        20 (MJX), and 33 on Kuka + mug (MJX); Pepper, whose fourteen finger links wrap the object, 24 on
        the mug in MJX and 44 in native MuJoCo.
    """

    name: str
    urdf: str
    arm_joints: tuple[str, ...]
    start_pose: tuple[float, ...]
    speed_limits: tuple[float, ...]
    arm_kp: tuple[float, ...]
    arm_kv: tuple[float, ...]
    gripper: GripperSpec
    ee_link: str
    hand_root: str
    static_links: tuple[str, ...]
    self_collision: tuple[tuple[tuple[str, ...], tuple[str, ...]], ...]
    episode_s: float
    control_steps: int
    base_pos: tuple[float, float, float]
    table_center: tuple[float, float, float]
    table_size: tuple[float, float]
    object_xy: tuple[float, float]
    reference_yaw: float
    allowed_self_contacts: tuple[tuple[str, str], ...] = ()
    cannot_grasp: dict = field(default_factory=dict)
    description: str = ""
    listed_contacts: bool = True
    contact_budget: int = 32
    finger_slots: FingerSlots | None = None
    touch_root: str | None = None
    link_friction: dict = field(default_factory=dict)
    arm_gain: float | None = BULLET_POSITION_GAIN

    def friction(self, link: str) -> float:
        """The reference's sliding friction of ``link`` (:attr:`link_friction`)."""
        return float(self.link_friction.get(link, self.link_friction.get("*", BULLET_FRICTION)))

    @property
    def urdf_path(self) -> str:
        return os.path.join(MODELS_DIR, self.urdf)

    @property
    def touch_link(self) -> str:
        return self.touch_root or self.hand_root

    @property
    def n_dof(self) -> int:
        return len(self.arm_joints)

    @property
    def genome_size(self) -> int:
        return 3 * self.n_dof + 1


_BAXTER_ARM = ("left_s0", "left_s1", "left_e0", "left_e1", "left_w0", "left_w1", "left_w2")
_BAXTER_FINGERS = ("l_gripper_l_finger", "l_gripper_l_finger_tip", "l_gripper_r_finger", "l_gripper_r_finger_tip")
_BAXTER_STATIC = ("torso", "pedestal", "collision_head_link_1", "collision_head_link_2", "right_arm_static")
_PEPPER_FINGERS = tuple(f"LFinger{i}{k}" for i in (1, 2, 3, 4) for k in (1, 2, 3)) + ("LThumb1", "LThumb2")

ROBOTS: dict[str, RobotSpec] = {
    "baxter": RobotSpec(
        name="baxter",
        urdf="robots/baxter/baxter.urdf",
        description="Rethink Baxter, left arm (7 DoF) + electric parallel gripper",
        arm_joints=_BAXTER_ARM,
        start_pose=(-0.08, -1.0, -1.19, 1.94, 0.67, 1.03, -0.50),
        speed_limits=(0.195, 0.195, 0.195, 0.195, 0.52, 0.52, 0.52),
        arm_kp=(600, 800, 300, 300, 80, 80, 40),
        arm_kv=(60, 80, 30, 30, 8, 8, 4),
        # 100 N a finger as the reference (effort max(100 * limit_scale, 100)); the servo is stiff enough
        # to squeeze with it: 20 N at 1 cm short of closed (pybullet's position motor pushes up to the limit)
        gripper=GripperSpec(joints=("l_gripper_l_finger_joint", "l_gripper_r_finger_joint"),
                            open=(0.020833, 0.020833), closed=(0.0, 0.0), kp=2000.0, kv=10.0, force=100.0,
                            armature=0.05, gain=BULLET_POSITION_GAIN, speed=0.65),  # 0.65 m/s: the URDF's velocity
        finger_slots=FingerSlots(fingers=("l_gripper_l_finger", "l_gripper_r_finger"), count=4, pitch=0.0095,
                                 urdf_slot=3, default=3),
        link_friction={"l_gripper_l_finger_tip": 1.0, "l_gripper_r_finger_tip": 1.0},  # change_dynamics
        ee_link="left_grasp_point",
        hand_root="left_gripper_base",
        static_links=_BAXTER_STATIC,
        # the reference stops an episode at any robot-robot contact outside its short exclusion list;
        # these are the pairs its random episodes meet (benchmarks/reference_side_by_side.py): the
        # elbow against the head, the forearm, wrist, hand and fingers against the torso, pedestal,
        # head and frozen right arm, the gripper against the shoulder, the elbow against the forearm
        self_collision=(
            (("left_upper_elbow_visual", "left_upper_forearm_visual", "left_lower_forearm", "left_wrist", "left_hand",
              "left_gripper_base") + _BAXTER_FINGERS, _BAXTER_STATIC),
            (("left_gripper_base",) + _BAXTER_FINGERS, ("left_upper_shoulder", "left_lower_shoulder")),
            (("left_upper_elbow_visual",), ("left_upper_forearm_visual",)),
        ),
        # the fingers against each other, and the reference's disabled pairs among those tested here
        # (baxter_grasping.py's disable_collision_pair): the elbow against the torso, a fingertip against
        # the pedestal, the forearm against the head
        allowed_self_contacts=tuple((a, b) for a in _BAXTER_FINGERS[:2] for b in _BAXTER_FINGERS[2:])
        + (("left_upper_elbow_visual", "torso"), ("l_gripper_l_finger_tip", "pedestal"),
           ("left_upper_forearm_visual", "collision_head_link_2")),
        episode_s=8.33,
        control_steps=200,  # 10 Bullet steps of 1/240 s each
        # the reference's scene (baxter_grasping.py, robot_grasping.py): the root 0.925 m above the floor,
        # pybullet_data's 1.5 x 1 m table with its top 0.76 m high and its near edge 0.7 m in front of
        # the root, and the object 0.92 m in front of the root on its centre line
        base_pos=(0.0, 0.0, 0.925),
        table_center=(1.2, 0.0, 0.76),
        table_size=(1.0, 1.5),
        object_xy=(0.92, 0.0),
        reference_yaw=-math.pi / 2,  # the reference's Baxter faces its world's +y
    ),
    "kuka_iiwa14": RobotSpec(
        name="kuka_iiwa14",
        urdf="robots/kuka_iiwa14/kuka_iiwa14.urdf",
        description="KUKA LBR iiwa 14 R820 (7 DoF) + the reference's two-finger gripper (4 joints, one command)",
        arm_joints=("J0", "J1", "J2", "J3", "J4", "J5", "J6"),
        start_pose=(0.0,) * 7,
        speed_limits=(0.5,) * 7,
        arm_kp=(2000, 2000, 1000, 1000, 300, 300, 100),
        arm_kv=(200, 200, 100, 100, 30, 30, 10),
        gripper=GripperSpec(joints=("base_left_finger_joint", "base_right_finger_joint",
                                    "left_base_tip_joint", "right_base_tip_joint"),
                            # the reference's mapping (kuka_grasping.py): open puts every joint at its SDF
                            # limit away from the object, closed at the one towards it; 10 N m; its fingers
                            # move at 0.5 rad/s (measured: benchmarks/reference_side_by_side.py track)
                            open=(-0.5, 0.5, -0.3, 0.3), closed=(-0.05, 0.05, 0.1, -0.1), kp=100.0, kv=1.0,
                            force=10.0, armature=0.005, gain=BULLET_POSITION_GAIN, speed=0.5),
        ee_link="grasp_point",
        hand_root="gripper_base",
        touch_root="gripper_fingers",  # the reference's contact links 8-13: fingers, not the gripper base
        link_friction={"left_finger_tip": 0.8, "right_finger_tip": 0.8},  # kuka_gripper_end_effector.sdf
        static_links=("lbr_iiwa_link_0",),
        self_collision=(
            (("gripper_base", "left_finger_base", "right_finger_base"), ("lbr_iiwa_link_0", "lbr_iiwa_link_1", "lbr_iiwa_link_2")),
            (("lbr_iiwa_link_5", "lbr_iiwa_link_6"), ("lbr_iiwa_link_0",)),
        ),
        allowed_self_contacts=(("left_finger_tip", "right_finger_tip"),),
        episode_s=8.33,
        control_steps=2000,  # one Bullet step of 1/240 s each
        # the reference's scene (kuka_grasping.py): it puts the base's centre of mass, not its link
        # frame, at (-0.1, -0.5, -0.5) (pybullet's resetBasePositionAndOrientation), and link 0's centre of
        # mass sits at (-0.1, 0, 0.07) in its frame: the base link stands 0.43 m above the floor (at -1),
        # the 1.5 x 1 m table's top 0.37 m above it (0.8 m above the floor), the table centre at (0, 0.9)
        # and the object at (0, 0.6) from the base (measured: benchmarks/reference_side_by_side.py track)
        base_pos=(0.0, 0.0, 0.43),
        table_center=(0.0, 0.9, 0.8),
        table_size=(1.5, 1.0),
        object_xy=(0.0, 0.6),
        reference_yaw=0.0,  # the reference's Kuka stands unrotated in its world
    ),
    "pepper": RobotSpec(
        name="pepper",
        urdf="robots/pepper/pepper.urdf",
        description="SoftBank Pepper, HipRoll + left arm (6 DoF) + coupled multi-fingered hand",
        arm_joints=("HipRoll", "LShoulderPitch", "LShoulderRoll", "LElbowYaw", "LElbowRoll", "LWristYaw"),
        start_pose=(0.0, 1.58, 0.12, -1.23, -0.52, 0.0),  # NAOqi StandInit
        # the reference drives the arm with qibullet's setAngles at percentage_speed 1: each joint's
        # position motor capped at the URDF's velocity (and effort, the servos' force range here)
        speed_limits=(2.27032, 7.33998, 9.22756, 7.33998, 9.22756, 17.3835),
        arm_kp=(600, 60, 40, 30, 30, 5),
        arm_kv=(60, 6, 4, 3, 3, 0.5),
        gripper=GripperSpec(joints=_PEPPER_FINGERS, open=(0.872665,) * 14, closed=(0.0,) * 14, kp=0.5, force=0.144,
                            # 1 / (M^-1)_ii of the reference's multibody at its start, fingers 1-4 (proximal,
                            # middle, distal), thumb (measured: benchmarks/reference_side_by_side.py inertia)
                            bullet_inertia=(1.18e-6, 3.01e-7, 1.72e-7) * 4 + (1.20e-6, 1.92e-7)),
        ee_link="l_grasp_point",
        hand_root="l_wrist",
        touch_root="l_fingers",  # the reference's contact links 36-49: the 14 finger links
        # the reference's links have Bullet's 0.5 (none set in qibullet's URDF): a cube or mug contact of
        # 0.25; the scene's fingers have 1.0, so the object's own coefficient is the pair's, and
        # SceneOptions(hand_friction=0.5) gives the reference's (docs/fidelity.md, Pepper)
        link_friction={"*": 1.0},
        static_links=("Tibia", "torso", "Head", "right_arm_static"),
        self_collision=(
            (("LForeArm", "l_wrist"), ("Tibia", "torso", "Head", "right_arm_static")),
        ),
        episode_s=6.25,
        control_steps=1500,  # one Bullet step of 1/240 s each
        listed_contacts=False,
        contact_budget=64,
        # the reference's scene (pepper_grasping.py, qibullet's PepperVirtual): the root on the floor,
        # the 1.5 x 1 m table's top 0.8 m high, its near edge 0.25 m in front of the root, and the
        # object 0.3 m in front of the root and 0.2 m to its left
        base_pos=(0.0, 0.0, 0.0),
        table_center=(0.75, 0.2, 0.8),
        table_size=(1.0, 1.5),
        object_xy=(0.3, 0.2),
        reference_yaw=-math.pi / 2,  # the reference's Pepper faces its world's +y
        # an empirical finding, not a proof: a fixture found later makes test_evaluate fail until this goes
        cannot_grasp={
            "sphere": "no grasp in 40,400 evaluations (NSMBS, 4 seeds x 200 generations), nor in as many "
                      "with the arm's command at its caps, nor in about 84,000 with the joints capped lower (NSMBS, shaped-fitness climbs, scripted approaches by 6-D IK); "
                      "the closed fingertips reach about 2 cm below the palm, less than the ball's 2.75 cm radius, "
                      "and push the rolling ball out",
        },
    ),
}


#: names users type for a robot, each mapped to its registered name
ROBOT_ALIASES = {"kuka": "kuka_iiwa14", "iiwa": "kuka_iiwa14", "iiwa14": "kuka_iiwa14"}


def robot_name(name: str) -> str:
    """The registered name of robot ``name`` (an alias such as ``kuka`` included), or a one-line
    :class:`InputError` naming the known robots."""
    name = ROBOT_ALIASES.get(name.lower(), name) if isinstance(name, str) else name
    if name not in ROBOTS:
        aliases = ", ".join(f"{a} = {n}" for a, n in ROBOT_ALIASES.items())
        raise InputError(f"unknown robot '{name}' (known: {', '.join(ROBOTS)}; aliases: {aliases})")
    return name


def get_robot(name: str) -> RobotSpec:
    """Returns the registered robot ``name`` (or alias) or raises a one-line :class:`InputError`."""
    return ROBOTS[robot_name(name)]
