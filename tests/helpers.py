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
    """A copy of a robot scene's model with huge servo gains, which blows most episodes up within a
    few hundred steps (MuJoCo's instability guard resets them)."""
    import copy
    hot = copy.deepcopy(model)
    hot.actuator_gainprm[:, 0] *= 1e7
    hot.actuator_biasprm[:, 1] *= 1e7
    hot.actuator_forcerange[:] *= 1e7
    hot.dof_armature[:] = 0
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
