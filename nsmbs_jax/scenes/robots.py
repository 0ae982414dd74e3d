"""The robots: every fact about a robot that the rest of the code needs lives in its ``RobotSpec``.

Joint limits are read from the robot's URDF (``models/robots/<name>/<name>.urdf``), the one source of
kinematics; everything else an episode needs (start pose, gripper commands, touch links, allowed
self-contacts, episode length, speed caps, base and table placement) is written here once.
"""
from __future__ import annotations

import os
from dataclasses import dataclass, field

from ..errors import InputError

MODELS_DIR = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", "..", "models"))
if not os.path.isdir(MODELS_DIR):  # installed without the source tree: the data files sit in the package
    MODELS_DIR = os.path.join(os.path.dirname(__file__), "..", "_models")


@dataclass(frozen=True)
class GripperSpec:
    """One gripper command drives every joint listed, linearly from ``open`` (g=0) to ``closed`` (g=1)."""

    joints: tuple[str, ...]
    open: tuple[float, ...]
    closed: tuple[float, ...]
    kp: float
    force: float  # actuator force (or torque) limit per joint


@dataclass(frozen=True)
class RobotSpec:
    """Metadata of one robot in its scene.

    Attributes:
      name: registry key.
      urdf: path of the URDF relative to ``models/``.
      arm_joints: controlled joints, in genome order.
      start_pose: arm joint values at t = 0 (rad).
      speed_limits: cap on the commanded joint speed (rad/s), per arm joint.
      arm_kp: position-servo stiffness per arm joint (N m / rad); damping is ``arm_kv``.
      gripper: the gripper's joints and commands.
      ee_link: link whose origin is the gripper's tool point (b3) and orientation (b2, b4).
      hand_root: link whose subtree counts as "the gripper" for touching.
      static_links: robot links that never move (torso, pedestal, frozen arms): self-collision partners.
      self_collision: pairs (moving links, partner links) whose contact invalidates an episode.
      allowed_self_contacts: link pairs whose contact is harmless (not tested at all).
      episode_s: reference episode length T (seconds).
      base_pos: world position of the URDF root link.
      table_center, table_size: table top centre (x, y, z of the top surface) and full size (x, y).
      object_xy: where the object stands on the table (world x, y).
      cannot_grasp: objects this robot is known not to hold, with the reason.
      listed_contacts: whether the native backend steps the scene with every contact pair listed
        (:func:`~nsmbs_jax.scenes.compose.list_contact_pairs`, the same bits): 11 to 18 % fewer
        instructions a step on 9 of Kuka's and Baxter's 10 scenes (Kuka + mug, 214 pairs: 1 % more),
        whose links come near the table only now and then.
        Pepper's hand works just above the table, where the pairs' bounding spheres pass more
        capsule-table tests to the narrow phase than MuJoCo's oriented boxes do (benchmarks/RESULTS.md,
        session 17), so it keeps the broadphase.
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
    base_pos: tuple[float, float, float]
    table_center: tuple[float, float, float]
    table_size: tuple[float, float]
    object_xy: tuple[float, float]
    allowed_self_contacts: tuple[tuple[str, str], ...] = ()
    cannot_grasp: dict = field(default_factory=dict)
    description: str = ""
    listed_contacts: bool = True
    contact_budget: int = 32

    @property
    def urdf_path(self) -> str:
        return os.path.join(MODELS_DIR, self.urdf)

    @property
    def n_dof(self) -> int:
        return len(self.arm_joints)

    @property
    def genome_size(self) -> int:
        return 3 * self.n_dof + 1


_BAXTER_ARM = ("left_s0", "left_s1", "left_e0", "left_e1", "left_w0", "left_w1", "left_w2")
_BAXTER_HAND = ("left_hand", "left_gripper_base", "l_gripper_l_finger", "l_gripper_r_finger")
_KUKA_HAND = ("gripper_base", "left_finger", "left_finger_base", "left_finger_tip",
              "right_finger", "right_finger_base", "right_finger_tip")
_PEPPER_FINGERS = tuple(f"LFinger{i}{k}" for i in (1, 2, 3, 4) for k in (1, 2, 3)) + ("LThumb1", "LThumb2")
_PEPPER_HAND = ("l_wrist",) + tuple(f"{j}_link" for j in _PEPPER_FINGERS)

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
        gripper=GripperSpec(joints=("l_gripper_l_finger_joint", "l_gripper_r_finger_joint"),
                            open=(0.020833, 0.020833), closed=(0.0, 0.0), kp=400.0, force=20.0),
        ee_link="left_grasp_point",
        hand_root="left_gripper_base",
        static_links=("torso", "pedestal", "collision_head_link_1", "collision_head_link_2", "right_arm_static"),
        self_collision=(
            (("left_upper_forearm_visual", "left_wrist", "left_gripper_base"),
             ("torso", "pedestal", "collision_head_link_1", "collision_head_link_2", "right_arm_static")),
            (("left_gripper_base",), ("left_upper_shoulder", "left_lower_shoulder")),
        ),
        allowed_self_contacts=(("l_gripper_l_finger", "l_gripper_r_finger"),),
        episode_s=8.33,
        base_pos=(0.0, 0.0, 0.93),
        table_center=(0.85, 0.2, 0.76),
        table_size=(0.6, 1.2),
        object_xy=(0.75, 0.3),
    ),
    "kuka_iiwa14": RobotSpec(
        name="kuka_iiwa14",
        urdf="robots/kuka_iiwa14/kuka_iiwa14.urdf",
        description="KUKA LBR iiwa 14 R820 (7 DoF) + pybullet-style two-finger gripper",
        arm_joints=("J0", "J1", "J2", "J3", "J4", "J5", "J6"),
        start_pose=(0.0,) * 7,
        speed_limits=(0.5,) * 7,
        arm_kp=(2000, 2000, 1000, 1000, 300, 300, 100),
        arm_kv=(200, 200, 100, 100, 30, 30, 10),
        gripper=GripperSpec(joints=("base_left_finger_joint", "base_right_finger_joint",
                                    "left_base_tip_joint", "right_base_tip_joint"),
                            open=(-0.3, 0.3, 0.0, 0.0), closed=(0.05, -0.05, 0.0, 0.0), kp=20.0, force=5.0),
        ee_link="grasp_point",
        hand_root="gripper_base",
        static_links=("lbr_iiwa_link_0",),
        self_collision=(
            (("gripper_base", "left_finger_base", "right_finger_base"), ("lbr_iiwa_link_0", "lbr_iiwa_link_1", "lbr_iiwa_link_2")),
            (("lbr_iiwa_link_5", "lbr_iiwa_link_6"), ("lbr_iiwa_link_0",)),
        ),
        allowed_self_contacts=(("left_finger_tip", "right_finger_tip"),),
        episode_s=8.33,
        base_pos=(0.0, 0.0, 0.70),
        table_center=(0.75, 0.0, 0.70),
        table_size=(0.8, 1.2),
        object_xy=(0.6, 0.0),
    ),
    "pepper": RobotSpec(
        name="pepper",
        urdf="robots/pepper/pepper.urdf",
        description="SoftBank Pepper, HipRoll + left arm (6 DoF) + coupled multi-fingered hand",
        arm_joints=("HipRoll", "LShoulderPitch", "LShoulderRoll", "LElbowYaw", "LElbowRoll", "LWristYaw"),
        start_pose=(0.0, 1.58, 0.12, -1.23, -0.52, 0.0),  # NAOqi StandInit
        speed_limits=(0.3, 0.5, 0.5, 0.5, 0.5, 0.5),
        arm_kp=(600, 60, 40, 30, 30, 5),
        arm_kv=(60, 6, 4, 3, 3, 0.5),
        gripper=GripperSpec(joints=_PEPPER_FINGERS, open=(0.872665,) * 14, closed=(0.0,) * 14, kp=0.5, force=0.144),
        ee_link="l_grasp_point",
        hand_root="l_wrist",
        static_links=("Tibia", "torso", "Head", "right_arm_static"),
        self_collision=(
            (("LForeArm", "l_wrist"), ("Tibia", "torso", "Head", "right_arm_static")),
        ),
        episode_s=6.25,
        listed_contacts=False,
        contact_budget=64,
        base_pos=(0.0, 0.0, 0.0),
        table_center=(0.37, 0.15, 0.60),
        table_size=(0.4, 0.8),
        object_xy=(0.22, 0.17),
        # an empirical finding, not a proof: a fixture found later makes test_evaluate fail until this goes
        cannot_grasp={
            "sphere": "no grasp in about 84,000 evaluations (NSMBS, 8 seeds x 80 to 250 generations; shaped-"
                      "fitness climbs; scripted approaches by 6-D IK); the closed fingertips reach about 2 cm "
                      "below the palm, less than the ball's 2.75 cm radius, and push the rolling ball out",
        },
    ),
}


def get_robot(name: str) -> RobotSpec:
    """Returns the registered robot ``name`` or raises a one-line :class:`InputError`."""
    try:
        return ROBOTS[name]
    except KeyError:
        raise InputError(f"unknown robot '{name}' (known: {', '.join(ROBOTS)})") from None
