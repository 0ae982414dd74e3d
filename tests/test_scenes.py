"""Scenes: kinematics against the URDFs, SPEC's limits and poses, physics at rest, collision budget."""
import itertools

import mujoco
import numpy as np
import pytest

from nsmbs_jax.errors import InputError
from nsmbs_jax.scenes import OBJECTS, ROBOTS, SceneOptions, awake, build_scene, candidate_pairs, device_model, get_robot, sleeps
from nsmbs_jax.scenes.urdf_import import import_urdf, load_urdf

SCENES = list(itertools.product(ROBOTS, OBJECTS))

# SPEC §2 reference values
SPEC_LIMITS = {
    "baxter": [(-1.70168, 1.70168), (-2.147, 1.047), (-3.05418, 3.05418), (-0.05, 2.618), (-3.059, 3.059),
               (-1.5708, 2.094), (-3.059, 3.059)],
    "kuka_iiwa14": [(-2.96706, 2.96706), (-2.0944, 2.0944)] * 3 + [(-3.05433, 3.05433)],
    # Softbank's published values (qibullet pepper.urdf)
    "pepper": [(-0.514872, 0.514872), (-2.08567, 2.08567), (0.00872665, 1.56207), (-2.08567, 2.08567),
               (-1.56207, -0.00872665), (-1.82387, 1.82387)],
}
SPEC_START = {"baxter": [-0.08, -1.0, -1.19, 1.94, 0.67, 1.03, -0.50], "kuka_iiwa14": [0.0] * 7}
# candidate collision pairs per scene: a budget that fails when someone adds an expensive pair
PAIR_BUDGET = {
    "baxter": {"cube": 185, "sphere": 185, "mug": 365, "pin": 212, "gamepad": 230},
    "kuka_iiwa14": {"cube": 34, "sphere": 34, "mug": 214, "pin": 61, "gamepad": 79},
    "pepper": {"cube": 65, "sphere": 65, "mug": 465, "pin": 125, "gamepad": 165},
}
PRIMITIVES = {mujoco.mjtGeom.mjGEOM_BOX, mujoco.mjtGeom.mjGEOM_SPHERE, mujoco.mjtGeom.mjGEOM_CAPSULE,
              mujoco.mjtGeom.mjGEOM_CYLINDER, mujoco.mjtGeom.mjGEOM_PLANE, mujoco.mjtGeom.mjGEOM_ELLIPSOID}


@pytest.mark.parametrize("robot", list(ROBOTS))
def test_forward_kinematics_match_urdf(robot):
    """yourdfpy (URDF) and MuJoCo (generated MJCF) agree for every link at 100 random configurations."""
    spec = get_robot(robot)
    urdf = load_urdf(spec.urdf_path)
    model = import_urdf(spec.urdf_path).compile()
    data = mujoco.MjData(model)
    rng = np.random.default_rng(0)
    worst_p, worst_r = 0.0, 0.0
    for _ in range(100):
        q = {j: rng.uniform(urdf.joint_map[j].limit.lower, urdf.joint_map[j].limit.upper) for j in urdf.actuated_joint_names}
        urdf.update_cfg(np.array([q[j] for j in urdf.actuated_joint_names]))
        for j, v in q.items():
            data.qpos[model.jnt_qposadr[model.joint(j).id]] = v
        mujoco.mj_kinematics(model, data)
        for link in urdf.link_map:
            T = urdf.get_transform(link, urdf.base_link)
            b = model.body(link).id
            worst_p = max(worst_p, np.abs(T[:3, 3] - data.xpos[b]).max())
            R = T[:3, :3].T @ data.xmat[b].reshape(3, 3)
            worst_r = max(worst_r, np.linalg.norm(R - np.eye(3)))  # ~ rotation angle for small angles
    assert worst_p < 1e-5 and worst_r < 1e-5, (worst_p, worst_r)


@pytest.mark.parametrize("robot", list(ROBOTS))
def test_limits_and_start_pose_equal_spec(robot):
    scene = build_scene(robot, "cube")
    np.testing.assert_allclose(np.stack([scene.arm_lower, scene.arm_upper], 1), SPEC_LIMITS[robot], atol=1e-5)
    if robot in SPEC_START:
        np.testing.assert_allclose(scene.robot.start_pose, SPEC_START[robot])
    assert scene.genome_size == 3 * len(SPEC_LIMITS[robot]) + 1
    start = np.array(scene.robot.start_pose)
    assert np.all(start >= scene.arm_lower) and np.all(start <= scene.arm_upper)


def _origins(robot, q=None):
    spec = get_robot(robot)
    model = import_urdf(spec.urdf_path).compile()
    data = mujoco.MjData(model)
    mujoco.mj_kinematics(model, data)
    return model, data


def test_published_dimensions():
    m, d = _origins("kuka_iiwa14")
    z = {n: d.xpos[m.body(f"lbr_iiwa_link_{n}").id][2] for n in range(8)}
    assert z[2] - z[0] == pytest.approx(0.36, abs=1e-6)  # base to shoulder
    assert z[4] - z[2] == pytest.approx(0.42, abs=1e-6)  # shoulder to elbow
    assert z[6] - z[4] == pytest.approx(0.40, abs=1e-6)  # elbow to wrist
    assert z[7] - z[6] == pytest.approx(0.081, abs=1e-6)  # wrist to flange (link 7 frame)
    m, d = _origins("baxter")
    p = lambda n: d.xpos[m.body(n).id]
    assert np.linalg.norm(p("left_lower_shoulder") - p("left_upper_shoulder")) == pytest.approx(np.hypot(0.069, 0.27035), abs=1e-6)
    assert np.linalg.norm(p("left_lower_elbow") - p("left_upper_elbow")) == pytest.approx(np.hypot(0.069, 0.26242), abs=1e-6)
    assert np.linalg.norm(p("left_hand") - p("left_wrist")) == pytest.approx(0.11355, abs=1e-6)
    m, d = _origins("pepper")
    p = lambda n: d.xpos[m.body(n).id]
    assert np.linalg.norm(p("LElbow") - p("LBicep")) == pytest.approx(np.linalg.norm([0.1812, 0.015, 0.00013]), abs=1e-6)
    assert np.linalg.norm(p("l_wrist") - p("LForeArm")) == pytest.approx(0.15, abs=1e-6)
    assert p("torso")[2] == pytest.approx(0.334 + 0.268 + 0.079, abs=1e-6)


@pytest.mark.parametrize("robot,obj", SCENES)
def test_scene_at_rest(robot, obj):
    """Compiles; only primitives collide; object and robot stay put for 2 s; 1000 steps stay finite;
    candidate collision pairs stay within the recorded budget. Sleeping off, so that the object's
    resting contact with the table is simulated at every step (with it on, a resting object sleeps)."""
    scene = build_scene(robot, obj, SceneOptions(sleep=False))
    m = scene.model
    colliding = (m.geom_contype != 0) | (m.geom_conaffinity != 0)
    assert all(mujoco.mjtGeom(t) in PRIMITIVES for t in m.geom_type[colliding])
    n_pairs = len(candidate_pairs(m))
    assert n_pairs <= PAIR_BUDGET[robot][obj], f"{n_pairs} candidate pairs, budget {PAIR_BUDGET[robot][obj]}"
    d = mujoco.MjData(m)
    scene.reset(d)
    mujoco.mj_forward(m, d)
    p0, q0 = d.xpos[scene.object_body].copy(), d.qpos[scene.arm_qpos_adr].copy()
    for k in range(1000):
        mujoco.mj_step(m, d)
        if k == int(2.0 / m.opt.timestep) - 1:
            assert np.linalg.norm(d.xpos[scene.object_body] - p0) < 1e-3
            assert np.abs(d.qpos[scene.arm_qpos_adr] - q0).max() < 1e-3
    assert np.isfinite(d.qpos).all() and np.isfinite(d.qvel).all()
    assert d.warning[mujoco.mjtWarning.mjWARN_BADQACC].number == 0
    # object on the table, robot not touching anything it should not at the start
    assert d.xpos[scene.object_body][2] == pytest.approx(scene.robot.table_center[2], abs=2e-3)



@pytest.mark.parametrize("robot", list(ROBOTS))
def test_untouched_object_sleeps_and_the_robot_never_does(robot):
    """With sleeping on (the default), the object left on the table is asleep within 1 s and stays where
    it was; the robot's trees stay awake; ``awake`` gives a copy with sleeping off, the scene unchanged."""
    scene = build_scene(robot, "cube")
    m = scene.model
    assert sleeps(m)
    obj_tree = m.body_treeid[scene.object_body]
    robot_trees = {int(m.body_treeid[b]) for b in range(m.nbody) if m.body_treeid[b] >= 0} - {int(obj_tree)}
    d = mujoco.MjData(m)
    scene.reset(d)
    mujoco.mj_forward(m, d)
    p0 = d.xpos[scene.object_body].copy()
    for _ in range(int(1.0 / m.opt.timestep)):
        d.ctrl[:] = scene.ctrl_open
        mujoco.mj_step(m, d)
    assert d.tree_asleep[obj_tree] >= 0, "the resting object did not fall asleep"
    assert all(d.tree_asleep[t] < 0 for t in robot_trees), "a robot tree fell asleep"
    assert np.linalg.norm(d.xpos[scene.object_body] - p0) < 1e-3
    a = awake(m)
    assert not sleeps(a) and sleeps(m)
    assert not sleeps(build_scene(robot, "cube", SceneOptions(sleep=False)).model)


def test_bad_scene_options():
    with pytest.raises(InputError, match="sleep must be true or false"):
        SceneOptions(sleep="yes")
    with pytest.raises(InputError, match="timestep"):
        SceneOptions(timestep=0.0)
    with pytest.raises(InputError, match="integrator must be one of implicitfast, euler, got 'rk4'"):
        SceneOptions(integrator="rk4")


def test_integrator_option():
    """The scene's integrator is implicitfast unless the options ask for Euler."""
    assert build_scene("kuka_iiwa14", "cube").model.opt.integrator == mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    m = build_scene("kuka_iiwa14", "cube", SceneOptions(integrator="euler")).model
    assert m.opt.integrator == mujoco.mjtIntegrator.mjINT_EULER


# two multi-geom bodies that land on a table and on each other: contacts of several geom pairs of one
# body pair, mixed geom types, and unequal friction, solref, solimp, solmix, margin, gap and priority
PILE = """<mujoco><option timestep="0.004"/><worldbody>
  <geom name="floor" type="plane" size="2 2 .1" contype="4" conaffinity="0"/>
  <geom name="table" type="box" size=".4 .4 .02" pos="0 0 .3" contype="1" conaffinity="0" friction=".7 .01 .001"/>
  <body name="a" pos="0 0 .42"><freejoint/>
    <geom name="a_box" type="box" size=".05 .05 .05" contype="2" conaffinity="7" margin=".002"/>
    <geom name="a_cap" type="capsule" fromto="-.06 0 -.05 .06 0 -.05" size=".02" contype="2" conaffinity="7"
          solref=".03 1.2" solimp=".8 .9 .002 .4 3"/>
  </body>
  <body name="b" pos=".02 .01 .58"><freejoint/>
    <geom name="b_sph" type="sphere" size=".04" pos=".03 0 0" contype="2" conaffinity="7" friction="1.3 .02 .0002" gap=".001"/>
    <geom name="b_box" type="box" size=".04 .03 .03" pos="-.03 0 0" contype="2" conaffinity="7" priority="1" condim="4"/>
  </body></worldbody></mujoco>"""


def test_listed_contact_pairs_mix_parameters_and_order_contacts_as_mujoco_does():
    """``list_contact_pairs`` on a pile of multi-geom bodies: one pair for each geom pair the filter lets
    through, and a simulation whose contacts (geoms, order, the compiler's mix of the two geoms'
    condim, friction, solref, solimp, margin and gap) and state keep the bits of the filtered model at
    every step, while several contacts of one body pair coexist."""
    from nsmbs_jax.scenes.compose import list_contact_pairs
    spec = mujoco.MjSpec.from_string(PILE)
    m = spec.compile()
    listed = list_contact_pairs(spec, m).compile()
    assert listed.npair == len(candidate_pairs(m)) == 12 and not listed.geom_contype.any()
    d0, d1 = mujoco.MjData(m), mujoco.MjData(listed)
    most, seen, fields = 0, set(), ("geom", "dim", "friction", "solref", "solimp", "includemargin", "dist", "pos", "frame")
    for _ in range(300):
        mujoco.mj_step(m, d0)
        mujoco.mj_step(listed, d1)
        n = d0.ncon
        assert d1.ncon == n
        for f in fields:
            np.testing.assert_array_equal(getattr(d0.contact, f)[:n], getattr(d1.contact, f)[:n], err_msg=f)
        np.testing.assert_array_equal(d0.qpos, d1.qpos)
        seen |= {frozenset(m.geom(g).name for g in pair) for pair in d0.contact.geom[:n]}
        bodies = np.sort(m.geom_bodyid[d0.contact.geom[:n]], axis=1)
        most = max(most, int((bodies == [1, 2]).all(1).sum()))
    assert most >= 2  # the two bodies touched through more than one contact at once
    # contacts that mix unequal solref and solimp, priorities, friction and gap, and a margin
    assert {frozenset(p) for p in [("a_cap", "table"), ("a_box", "b_box"), ("b_sph", "a_box")]} <= seen


def test_listing_pairs_of_an_unnamed_geom_is_refused():
    from nsmbs_jax.scenes.compose import list_contact_pairs
    spec = mujoco.MjSpec.from_string(PILE.replace('name="b_sph" ', ""))
    with pytest.raises(ValueError, match="has no name"):
        list_contact_pairs(spec, spec.compile())


@pytest.mark.parametrize("key", ["kuka_iiwa14/cube", "baxter/gamepad"])
def test_device_model_changes_nothing_in_c(key):
    """``device_model`` turns sleeping off and native CCD off (MuJoCo Warp then collides box with box
    by MuJoCo's box-box routine). C always uses that routine, and these scenes have no pair that C
    sends to GJK, so in C the good grasp's episode is bit for bit the one with sleeping off alone; the
    scene's own model is left unchanged, and ``gjk`` or an unknown collider behave as documented."""
    import copy
    from mujoco import rollout
    from helpers import evaluator, fixture_genomes
    ev = evaluator(*key.split("/"), "native")
    m = ev.scene.model
    off = int(mujoco.mjtDisableBit.mjDSBL_NATIVECCD)
    dev, plain = device_model(m), awake(m)
    assert dev.opt.disableflags & off and not plain.opt.disableflags & off and not m.opt.disableflags & off
    assert not sleeps(dev) and not device_model(m, "gjk").opt.disableflags & off
    with pytest.raises(InputError, match="box-box collider 'mpr' is not one of primitive, gjk"):
        device_model(m, "mpr")
    ctrl = np.asarray(ev.controls(fixture_genomes(key)[:1])[0], np.float64)
    kind = mujoco.mjtState.mjSTATE_FULLPHYSICS
    states = []
    for model in (plain, dev):
        d = mujoco.MjData(model)
        ev.scene.reset(d)
        mujoco.mj_forward(model, d)
        s0 = np.empty(mujoco.mj_stateSize(model, kind))
        mujoco.mj_getState(model, d, s0, kind)
        states.append(rollout.rollout(copy.copy(model), mujoco.MjData(model), s0[None], ctrl)[0])
    assert np.abs(states[0]).max() > 0 and np.array_equal(states[0], states[1])


def _tip_gap(scene, q):
    """Distance between the inner faces of Baxter's two fingertip pads, fingers at ``q`` (m) each."""
    m = scene.model
    d = mujoco.MjData(m)
    scene.reset(d)
    for j in scene.robot.gripper.joints:
        d.qpos[m.jnt_qposadr[m.joint(j).id]] = q
    mujoco.mj_kinematics(m, d)
    gb = m.body("left_gripper_base").id
    rot, origin = d.xmat[gb].reshape(3, 3), d.xpos[gb]
    faces = []
    for tip, side in (("l_gripper_l_finger_tip", -1), ("l_gripper_r_finger_tip", 1)):
        g = int(np.flatnonzero(m.geom_bodyid == m.body(tip).id)[0])
        faces.append((rot.T @ (d.geom_xpos[g] - origin))[1] + side * m.geom_size[g][1])
    return faces[0] - faces[1]


# the reference's stroke between the tip pads (rethink_electric_gripper.xacro, extended_narrow.xacro,
# basic_soft_tip.xacro: finger mount (slot - 1) * 9.5 mm - 11 mm off the axis, pad face 9.25 mm inside it)
REFERENCE_STROKE = {1: (-0.0035, 0.038166), 2: (0.0155, 0.057166), 3: (0.0345, 0.076166), 4: (0.0535, 0.095166)}


@pytest.mark.parametrize("slot", [1, 2, 3, 4])
def test_baxter_finger_slots_give_the_reference_stroke(slot):
    scene = build_scene("baxter", "cube", SceneOptions(gripper_slot=slot))
    assert scene.gripper_slot == slot
    closed, opened = REFERENCE_STROKE[slot]
    assert _tip_gap(scene, 0.0) == pytest.approx(closed, abs=1e-6)
    assert _tip_gap(scene, 0.020833) == pytest.approx(opened, abs=1e-6)


def test_objects_name_the_reference_slot_and_bad_slots_are_refused():
    assert {o: build_scene("baxter", o).gripper_slot for o in OBJECTS} == {
        "cube": 3, "sphere": 3, "mug": 2, "pin": 2, "gamepad": 3}
    assert build_scene("kuka_iiwa14", "mug").gripper_slot is None
    with pytest.raises(InputError, match="from 1 to 4"):
        build_scene("baxter", "cube", SceneOptions(gripper_slot=5))
    with pytest.raises(InputError, match="has no finger slots"):
        build_scene("pepper", "cube", SceneOptions(gripper_slot=2))
    with pytest.raises(InputError, match="integer"):
        SceneOptions(gripper_slot=2.5)


@pytest.mark.parametrize("robot,obj", SCENES)
def test_every_object_contact_has_the_reference_product_of_frictions(robot, obj):
    """Bullet multiplies the two bodies' coefficients; MuJoCo takes the larger: each pair the object can
    make (hand links, table, floor) has the product of the reference's coefficients."""
    from nsmbs_jax.scenes.compose import FINGER, HAND, OBJECT, TABLE_FRICTION
    scene = build_scene(robot, obj)
    m, r, o = scene.model, scene.robot, scene.obj
    mu_obj = o.friction_for(robot)
    obj_geoms = np.flatnonzero(scene.geom_class == OBJECT)
    for a, b in candidate_pairs(m):
        if (a in obj_geoms) == (b in obj_geoms):
            continue
        other = b if a in obj_geoms else a
        mixed = max(m.geom_friction[a][0], m.geom_friction[b][0])
        if scene.geom_class[other] & (HAND | FINGER):
            want = mu_obj * r.friction(m.body(int(m.geom_bodyid[other])).name)
        else:
            want = mu_obj * TABLE_FRICTION
        assert mixed == pytest.approx(want), (m.geom(a).name, m.geom(b).name)


@pytest.mark.parametrize("robot", ["kuka_iiwa14", "pepper"])
def test_hand_friction_gives_every_hand_contact_one_link_coefficient(robot):
    """``SceneOptions.hand_friction``: each hand-object contact has mu_object x F, in the geoms (Pepper,
    MuJoCo's broadphase) and in the listed pairs the native backend steps (Kuka); the table's contacts
    keep theirs; a bad value is one line."""
    from nsmbs_jax.rollout.native import NativeEvaluator
    from nsmbs_jax.scenes.compose import FINGER, HAND, OBJECT, TABLE_FRICTION
    scene = build_scene(robot, "mug", SceneOptions(hand_friction=0.3))
    m, mu = scene.model, scene.obj.friction_for(robot)
    hand = np.flatnonzero(scene.geom_class & (HAND | FINGER))
    np.testing.assert_allclose(m.geom_friction[hand, 0], mu * 0.3)
    obj = np.flatnonzero(scene.geom_class == OBJECT)
    for a, b in candidate_pairs(m):
        if (a in obj) != (b in obj):
            other = b if a in obj else a
            want = mu * 0.3 if other in hand else mu * TABLE_FRICTION
            assert max(m.geom_friction[a][0], m.geom_friction[b][0]) == pytest.approx(want)
    sim = NativeEvaluator(scene, threads=1).sim_model
    if scene.robot.listed_contacts:
        in_hand = np.isin(sim.pair_geom1, hand) | np.isin(sim.pair_geom2, hand)
        with_obj = np.isin(sim.pair_geom1, obj) | np.isin(sim.pair_geom2, obj)
        np.testing.assert_allclose(sim.pair_friction[in_hand & with_obj, 0], mu * 0.3)
        assert (in_hand & with_obj).any()
    assert build_scene(robot, "mug").model.geom_friction[hand, 0].tolist() != m.geom_friction[hand, 0].tolist()
    with pytest.raises(InputError, match="hand friction must be a number in"):
        SceneOptions(hand_friction=-1.0)


def _bullet_stall_reference(inertia, cap, vmax, error, iterations=50, step=1 / 240, gain=0.1):
    """A Bullet position motor against a stop after its solver's iterations (benchmarks/bullet_motor_stall.py)."""
    return min(cap, iterations * inertia * min(vmax, gain * error / step) / step)


def test_bullet_gripper_motors_press_as_bullet_solver_does():
    """``SceneOptions(gripper_motors="bullet")``: each Pepper finger servo's stalled torque at any error is
    the Bullet motor's (a NumPy reference of its solver iterations), far under the 0.144 N m cap on the
    light distal links; the free fingers close at Bullet's rate (24/s, at most the URDF's 12.56 rad/s);
    a robot whose gripper has no such motors, and a bad value, are one line each."""
    bullet = build_scene("pepper", "mug", SceneOptions(gripper_motors="bullet", sleep=False))
    m, g = bullet.model, bullet.robot.gripper
    for act, inertia in zip(bullet.grip_act, g.bullet_inertia):
        for error in (0.05, 0.2, 0.5, 0.8):
            servo = np.clip(m.actuator_gainprm[act, 0] * error, *m.actuator_forcerange[act])
            assert servo == pytest.approx(_bullet_stall_reference(inertia, 0.144, 12.56, error), rel=1e-9)
    distal = [a for a, n in zip(bullet.grip_act, g.joints) if n.endswith("3")]
    assert m.actuator_forcerange[distal, 1].max() < 0.2 * 0.144
    # closing freely from open: Bullet's first-order approach, integrated finely
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, m.key("start").id)
    d.ctrl[bullet.grip_act] = 0.0
    qadr = m.jnt_qposadr[m.actuator_trnid[bullet.grip_act, 0]]
    dofs = m.jnt_dofadr[m.actuator_trnid[bullet.grip_act, 0]]
    q, before = 0.872665, np.zeros(14)
    for k in range(1, 41):
        mujoco.mj_step(m, d)
        for _ in range(50):
            q -= min(12.56, 24.0 * q) * m.opt.timestep / 50
        if k in (5, 10, 20, 40):
            np.testing.assert_allclose(d.qpos[qadr], q, atol=0.12 if k < 40 else 0.02)
        assert not ((d.qvel[dofs] * before < 0) & (np.abs(d.qvel[dofs]) > 0.5)).any(), f"a finger rings at step {k}"
        before = d.qvel[dofs].copy()
    servo = build_scene("pepper", "mug", SceneOptions(sleep=False)).model
    assert servo.actuator_forcerange[bullet.grip_act, 1].tolist() == [0.144] * 14
    with pytest.raises(InputError, match="has no Bullet gripper motors"):
        build_scene("kuka_iiwa14", "cube", SceneOptions(gripper_motors="bullet"))
    with pytest.raises(InputError, match="gripper motors must be one of servo, bullet"):
        SceneOptions(gripper_motors="stiff")


@pytest.mark.parametrize("robot,links", [("baxter", {"left_gripper_base", "l_gripper_l_finger", "l_gripper_l_finger_tip",
                                                      "l_gripper_r_finger", "l_gripper_r_finger_tip"}),
                                         ("kuka_iiwa14", {"left_finger", "left_finger_base", "left_finger_tip", "right_finger",
                                                          "right_finger_base", "right_finger_tip"}),
                                         ("pepper", {f"LFinger{i}{k}_link" for i in (1, 2, 3, 4) for k in (1, 2, 3)}
                                          | {"LThumb1_link", "LThumb2_link"})])
def test_touch_counts_the_reference_contact_links(robot, links):
    """The geoms whose contact with the object is a touch are those of the reference's contact links
    (Baxter 47-52, Kuka 8-13, Pepper 36-49): Kuka's gripper base and Pepper's palm collide but do not touch."""
    from nsmbs_jax.scenes.compose import FINGER, HAND
    scene = build_scene(robot, "cube")
    m = scene.model
    body = lambda cls: {m.body(int(m.geom_bodyid[g])).name for g in np.flatnonzero(scene.geom_class == cls)}
    assert body(FINGER) == links
    assert body(HAND) == {"baxter": set(), "kuka_iiwa14": {"gripper_base"}, "pepper": {"l_wrist"}}[robot]


@pytest.mark.parametrize("robot,where", [("baxter", (0.92, 0.0, 0.76)), ("kuka_iiwa14", (0.0, 0.6, 0.8)),
                                         ("pepper", (0.3, 0.2, 0.8))])
def test_objects_stand_where_the_reference_spawns_them(robot, where):
    """Relative to the robot's root, as in the reference's environments (its object spawn and table;
    Kuka's from its base link's frame, which pybullet places by the base's centre of mass)."""
    scene = build_scene(robot, "mug")
    d = mujoco.MjData(scene.model)
    scene.reset(d)
    mujoco.mj_kinematics(scene.model, d)
    rel = d.xpos[scene.object_body] - d.xpos[scene.robot_root_body] + np.array([0, 0, scene.robot.base_pos[2]])
    np.testing.assert_allclose(rel, where, atol=1e-9)
    # the mug's handle points along the reference world's -x
    h = d.geom_xpos[scene.model.geom("mug_handle_grip").id] - d.xpos[scene.object_body]
    yaw = scene.robot.reference_yaw
    np.testing.assert_allclose([np.cos(yaw) * h[0] + np.sin(yaw) * h[1], -np.sin(yaw) * h[0] + np.cos(yaw) * h[1]],
                               [-np.hypot(h[0], h[1]), 0.0], atol=1e-9)


def _aabb(m, d, geoms):
    """World-aligned bounds of boxes and capsules (corners, or segment ends padded by the radius)."""
    pts = []
    for g in geoms:
        R, c, s = d.geom_xmat[g].reshape(3, 3), d.geom_xpos[g], m.geom_size[g]
        if m.geom_type[g] == mujoco.mjtGeom.mjGEOM_BOX:
            pts += [c + R @ ((2 * np.array(k) - 1) * s) for k in np.ndindex(2, 2, 2)]
        else:  # capsule: its axis ends, every direction padded by the radius
            for e in (-1, 1):
                pts += [c + e * s[1] * R[:, 2] + s[0] * np.array(u) for u in np.vstack([np.eye(3), -np.eye(3)])]
    pts = np.array(pts)
    return pts.min(0), pts.max(0)


def test_mug_has_the_reference_meshs_measures_as_bullet_collides_them():
    """The reference's mug.obj at scale 0.0038 (its 40 convex parts, measured): body 9.0 cm across,
    10.8 cm tall, handle 15.2 mm thick reaching 8.1 cm from the axis; Bullet grows each face by its
    0.9 mm mesh margin."""
    from nsmbs_jax.scenes.objects import BULLET_MESH_MARGIN as e
    scene = build_scene("kuka_iiwa14", "mug")  # handle along the world's -x
    m, d = scene.model, mujoco.MjData(scene.model)
    scene.reset(d)
    mujoco.mj_kinematics(m, d)
    part = lambda name: [g for g in range(m.ngeom) if m.body(int(m.geom_bodyid[g])).name == f"mug_{name}"]
    axis = d.xpos[scene.object_body]
    lo, hi = _aabb(m, d, part("outer") + part("handle") + part("bottom"))
    assert hi[2] - lo[2] == pytest.approx(0.108 + 2 * e, abs=1e-4)
    assert axis[0] - lo[0] == pytest.approx(0.081 + e, abs=2e-4)  # the handle's reach from the axis
    blo, bhi = _aabb(m, d, part("outer"))
    across = np.array([bhi[0] - blo[0], bhi[1] - blo[1]])  # an octagon: between its apothem and circumradius
    r = 0.045 + e
    assert np.all(across >= 2 * r * np.cos(np.pi / 8) - 1e-4) and np.all(across <= 2 * r / np.cos(np.pi / 8) + 4e-3)
    hlo, hhi = _aabb(m, d, part("handle"))
    assert hhi[1] - hlo[1] == pytest.approx(0.0152 + 2 * e, abs=1e-4)  # the handle's thickness
    assert float(m.body_subtreemass[scene.object_body]) == pytest.approx(0.2)


@pytest.mark.parametrize("robot", ["baxter", "kuka_iiwa14", "pepper"])
def test_self_collision_pairs_leave_out_the_allowed_contacts(robot):
    """Baxter's reference disables the elbow-torso, fingertip-pedestal and forearm-head pairs
    (baxter_grasping.py); a self-collision entry that would pair such links tests them not."""
    scene = build_scene(robot, "cube")
    m = scene.model
    body = lambda g: m.body(int(m.geom_bodyid[g])).name
    tested = {frozenset((body(m.pair_geom1[i]), body(m.pair_geom2[i]))) for i in range(m.npair)}
    allowed = {frozenset(p) for p in scene.robot.allowed_self_contacts}
    assert tested and not tested & allowed
    if robot == "baxter":
        assert {frozenset(("left_upper_elbow_visual", "torso")), frozenset(("l_gripper_l_finger_tip", "pedestal"))} <= allowed
        assert frozenset(("left_wrist", "right_arm_static")) in tested  # the rest of the entry stays
