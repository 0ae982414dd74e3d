"""Shared, cached evaluators (MJX compiles are slow on 2 cores: compile each scene once per session)."""
import functools
import json
import os

import numpy as np

from nsmbs_jax.evaluate import make_evaluator

FIXTURES = json.load(open(os.path.join(os.path.dirname(__file__), "fixtures", "grasps.json")))


@functools.lru_cache(maxsize=None)
def evaluator(robot, obj, backend, threads=2, chunk=2):
    return make_evaluator(robot, obj, backend, threads=threads, chunk=chunk)


def fixture_genomes(key):
    f = FIXTURES[key]
    return np.array([f["good"], f["near_miss"]])


def hold_genome(robot, obj):
    """A genome that holds the start pose (approximately) and never closes the gripper within T."""
    ev = evaluator(robot, obj, "native")
    s = ev.scene
    start = 2 * (np.array(s.robot.start_pose) - s.arm_lower) / (s.arm_upper - s.arm_lower) - 1
    return np.concatenate([start, start, start, [1.0]])


def hot_model(model):
    """A copy of a robot scene's model with huge servo gains and negative joint damping, which blows
    most episodes up within a few hundred steps (MuJoCo's instability guard resets them)."""
    import copy
    hot = copy.deepcopy(model)
    hot.actuator_gainprm[:, 0] *= 1e7
    hot.actuator_biasprm[:, 1] *= 1e7
    hot.actuator_forcerange[:] *= 1e7
    hot.dof_armature[:] = 0
    hot.dof_damping[:] = -1e3  # feeds energy in: servo commands that track their targets no longer blow up alone
    return hot


def fresh_rollout(model, initial_state, ctrl, state=False):
    """The slow, obvious reference of a batch: raw ``mujoco.rollout``, each episode alone on a new
    ``MjData`` (so no sleep is carried from one episode into the next). Returns sensordata
    [B, N, nsensordata], or the state [B, N, nstate] with ``state``."""
    import mujoco
    from mujoco import rollout as mj_rollout
    B, N, _ = ctrl.shape
    outs = []
    for b in range(B):
        st, sd = mj_rollout.rollout(model, [mujoco.MjData(model)], initial_state[None], ctrl[b:b + 1],
                                    initial_warmstart=np.zeros((1, model.nv)))
        outs.append(st if state else sd)
    return np.concatenate(outs)


@functools.lru_cache(maxsize=None)
def renderer_missing() -> str:
    """Why no headless picture can be drawn on this machine ('' when one can: OSMesa or EGL is there)."""
    import mujoco

    from nsmbs_jax.errors import InputError
    from nsmbs_jax.report.render import FrameRenderer
    try:
        FrameRenderer(mujoco.MjModel.from_xml_string("<mujoco><worldbody><geom size='.1'/></worldbody></mujoco>"), 8, 8).close()
        return ""
    except InputError as exc:
        return str(exc)


def skip_without_renderer():
    import pytest
    why = renderer_missing()
    if why:
        pytest.skip(why)
