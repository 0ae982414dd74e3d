"""The record's sensors: actuator forces and the clock taken from the recorded state (native backend)
against MuJoCo's own sensors, bit for bit, and the fallback to sensors where that is not possible."""
import mujoco
import numpy as np
import pytest

from helpers import FIXTURES, evaluator, fixture_genomes, fresh_rollout, hot_model
from nsmbs_jax.rollout import sensors
from nsmbs_jax.rollout.native import NativeEvaluator

#: every case actuator_force handles: gear, control and force clamps active, a velocity term,
#: a motor with no bias, a slide joint, and a free body so that qpos and qvel addresses differ
ARM = """<mujoco><option timestep="0.005"/><worldbody>
  <body name="free" pos="1 0 0"><freejoint/><geom size=".1" mass="1"/></body>
  <body><joint name="h1" type="hinge" axis="0 1 0"/><geom type="capsule" fromto="0 0 0 .3 0 0" size=".03"/>
    <body pos=".3 0 0"><joint name="s1" type="slide" axis="1 0 0" range="-.1 .1"/><geom size=".04"/></body>
    <body pos=".3 0 0"><joint name="h2" type="hinge" axis="0 0 1"/><geom type="box" size=".05 .02 .02"/></body>
  </body></worldbody>
  <actuator>
    <position name="a0" joint="h1" kp="80" kv="3" gear="2" ctrlrange="-1 1" forcerange="-5 5"/>
    <position name="a1" joint="s1" kp="300" ctrlrange="-.05 .05"/>
    <motor name="a2" joint="h2" gear="0.5" ctrlrange="-2 2" forcerange="-0.4 0.4"/>
  </actuator>
  <sensor><actuatorfrc actuator="a0"/><actuatorfrc actuator="a1"/><actuatorfrc actuator="a2"/></sensor></mujoco>"""


def test_actuator_forces_are_mujocos_own_bits():
    """``actuator_force`` against ``mj_fwdActuation`` over 300 steps of controls beyond their
    ranges (both clamps act on some steps, not on others, so the test cannot pass on one branch)."""
    m = mujoco.MjModel.from_xml_string(ARM)
    assert sensors.forces_from_state(m)
    d = mujoco.MjData(m)
    rng = np.random.default_rng(0)
    spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
    init = np.empty(mujoco.mj_stateSize(m, spec))
    mujoco.mj_getState(m, d, init, spec)
    got, want, ctrls, states = [], [], [], []
    for _ in range(300):
        d.ctrl[:] = rng.uniform(-3, 3, m.nu)
        q, v, u = d.qpos.copy(), d.qvel.copy(), d.ctrl.copy()
        mujoco.mj_step(m, d)
        j = m.actuator_trnid[:, 0]
        got.append([sensors.actuator_force(m, i, u[i], q[m.jnt_qposadr[j[i]]], v[m.jnt_dofadr[j[i]]]) for i in range(m.nu)])
        want.append(d.sensordata.copy())  # computed inside mj_step from q, v and u
        ctrls.append(u)
        states.append(np.empty_like(init))
        mujoco.mj_getState(m, d, states[-1], spec)
    got, want, ctrls = np.array(got), np.array(want), np.array(ctrls)
    np.testing.assert_array_equal(got, want)
    # all three actuators at once from the recorded states, as the native backend computes them: three
    # kinds of actuator (clamps, bias), so three row groups
    cols = sensors.StateColumns(m)
    assert len(cols.groups) == 3
    np.testing.assert_array_equal(cols(ctrls[None], np.array(states)[None], init)[0], want)
    assert (np.abs(want[:, 0]) == 5).any() and (np.abs(want[:, 0]) < 5).any()  # force clamp, both ways
    assert (np.abs(ctrls[:, 1]) > 0.05).any() and (np.abs(want[:, 2]) < 0.4).any()


def test_free_body_origin_is_taken_from_the_state():
    """A free body's ``framepos`` (the object's origin in the record) is its free joint's position in
    the state before the step, bit for bit, while the body falls, lands and comes to rest (asleep);
    a frame sensor of a body on a hinge is not taken from the state."""
    xml = ARM.replace('<option timestep="0.005"/>', '<option timestep="0.005"><flag sleep="enable"/></option>').replace(
        '<worldbody>', '<worldbody><geom type="plane" size="5 5 .1"/>').replace(
        '<actuatorfrc actuator="a0"/>', '<actuatorfrc actuator="a0"/><framepos objtype="xbody" objname="free"/>')
    m = mujoco.MjModel.from_xml_string(xml)
    d = mujoco.MjData(m)
    spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
    init = np.empty(mujoco.mj_stateSize(m, spec))
    mujoco.mj_getState(m, d, init, spec)
    want, ctrls, states, slept = [], [], [], False
    for _ in range(600):
        mujoco.mj_step(m, d)
        want.append(d.sensordata.copy())
        ctrls.append(d.ctrl.copy())
        states.append(np.empty_like(init))
        mujoco.mj_getState(m, d, states[-1], spec)
        slept |= d.body_awake[m.body("free").id] == mujoco.mjtSleepState.mjS_ASLEEP
    cols = sensors.StateColumns(m)
    assert len(cols.origin_cols) == 3 and slept  # the body fell asleep on the plane: the test covers it
    np.testing.assert_array_equal(cols(np.array(ctrls)[None], np.array(states)[None], init)[0], np.array(want))
    with pytest.raises(ValueError, match="not actuator forces"):
        sensors.StateColumns(mujoco.MjModel.from_xml_string(ARM.replace(
            '<actuatorfrc actuator="a2"/>', '<actuatorfrc actuator="a2"/><framepos objtype="xbody" objname="s1b"/>').replace(
            '<body pos=".3 0 0"><joint name="s1"', '<body name="s1b" pos=".3 0 0"><joint name="s1"')))


@pytest.mark.parametrize("actuator", ['<motor site="s" gear="1 0 0 0 0 0"/>',
                                      '<general joint="h1" dyntype="filter" dynprm="0.1"/>',
                                      '<general joint="h1" gaintype="affine" gainprm="1 1"/>'])
def test_other_actuators_are_not_taken_from_the_state(actuator):
    xml = ARM.replace('<body><joint name="h1"', '<body><site name="s"/><joint name="h1"').replace(
        '<motor name="a2"', actuator + '<motor name="a2"')
    assert not sensors.forces_from_state(mujoco.MjModel.from_xml_string(xml))


@pytest.mark.parametrize("robot", ["kuka_iiwa14", "baxter", "pepper"])
def test_lean_rollout_gives_the_bits_of_all_sensors_in_c(robot):
    """The native evaluator steps the lean sensor model and fills in the actuator forces and the clock
    from the state: its sensordata is bit-identical to running every sensor in C, on the mug (the
    most sensors: hand on each part) with a known-good grasp where there is one and random genomes."""
    ev = evaluator(robot, "mug", "native")
    nat = ev._native
    assert nat.sim_model is not nat.model and nat.sim_model.nsensordata < nat.model.nsensordata
    key = f"{robot}/mug"
    g = np.random.default_rng(4).uniform(-1, 1, (3, ev.genome_size))
    if key in FIXTURES:
        g = np.concatenate([fixture_genomes(key), g])
    ctrl = np.asarray(ev.controls(g)[0], np.float64)
    ref = fresh_rollout(nat.model, nat.initial_state, ctrl)
    np.testing.assert_array_equal(nat.rollout(ctrl), ref)
    assert nat.parse(ref).touch.any()  # the hand reaches the mug in some episode


def test_a_blow_up_is_flagged_no_later_than_by_the_clock_sensor():
    """Unstable episodes (MuJoCo resets their state): the record taken partly from the state marks
    each one not finite from the same step as the sensors in C, or earlier (a reset inside a step
    shows in the state at once), and agrees bit for bit up to there."""
    ev = evaluator("kuka_iiwa14", "cube", "native")
    nat = NativeEvaluator(ev.scene, threads=2)
    nat.model, nat.sim_model = hot_model(nat.model), hot_model(nat.sim_model)
    nat._columns = sensors.StateColumns(nat.model)  # built from the model's actuator parameters
    g = np.random.default_rng(1).uniform(-1, 1, (4, ev.genome_size))
    ctrl = np.asarray(ev.controls(g)[0], np.float64)[:, :400]
    ref = fresh_rollout(nat.model, nat.initial_state, ctrl)
    new = nat.rollout(ctrl)
    a, b = nat.parse(ref).finite, nat.parse(new).finite
    assert not a[:, -1].all()  # something blew up, so the test is not vacuous
    assert (a[:, -1] == b[:, -1]).all() and (b <= a).all()
    np.testing.assert_array_equal(np.where(b[..., None], new, 0), np.where(b[..., None], ref, 0))


def test_without_state_forces_the_evaluator_runs_every_sensor_in_c(monkeypatch):
    monkeypatch.setattr(sensors, "forces_from_state", lambda m: False)
    ev = evaluator("baxter", "cube", "native")
    nat = NativeEvaluator(ev.scene, threads=2)
    assert nat.sim_model.nsensordata == nat.model.nsensordata  # every sensor runs in C
    ctrl = np.asarray(ev.controls(fixture_genomes("baxter/cube") if "baxter/cube" in FIXTURES else
                                  np.zeros((2, ev.genome_size)))[0], np.float64)
    np.testing.assert_array_equal(nat.rollout(ctrl), ev._native.rollout(ctrl))
