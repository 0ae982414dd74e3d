"""The native backend's C rollouts: every episode alone on a freshly reset ``MjData`` (no sleep carried
over from the episode before), and the scene stepped with its contact pairs listed, bit for bit
against raw ``mujoco.rollout`` of the scene as built."""
import mujoco
import numpy as np
import pytest
from mujoco import rollout as mj_rollout

from helpers import FIXTURES, evaluator, fixture_genomes, fresh_rollout
from nsmbs_jax.rollout.native import NativeEvaluator
from nsmbs_jax.scenes import candidate_pairs


def test_no_sleep_is_carried_from_one_episode_into_the_next():
    """Kuka + sphere: its near miss run after its good grasp on the same thread gives the bits of the
    near miss run alone. Raw ``mujoco.rollout`` on one ``MjData`` does carry the first episode's
    sleep into the second (which trees sleep is not in the state it sets), so the test is not vacuous."""
    ev = evaluator("kuka_iiwa14", "sphere", "native")
    nat = NativeEvaluator(ev.scene, threads=1)
    ctrl = np.asarray(ev.controls(fixture_genomes("kuka_iiwa14/sphere"))[0], np.float64)
    both, alone = nat.rollout(ctrl), nat.rollout(ctrl[1:])
    np.testing.assert_array_equal(both[1], alone[0])
    m = nat.model
    _, shared = mj_rollout.rollout(m, [mujoco.MjData(m)], np.repeat(nat.initial_state[None], 2, 0), ctrl,
                                   initial_warmstart=np.zeros((2, m.nv)))
    assert not np.array_equal(shared[1], fresh_rollout(m, nat.initial_state, ctrl[1:])[0]), \
        "MuJoCo no longer carries sleep across mujoco.rollout episodes: the per-episode reset can go"


@pytest.mark.parametrize("key", ["kuka_iiwa14/gamepad", "baxter/sphere"])
def test_listed_contact_pairs_keep_the_bits(key):
    """Kuka and Baxter step their scenes with every contact pair listed and no broadphase: the record of
    a known-good grasp, its near miss and random genomes is bit-identical to all sensors of the scene
    as built (broadphase and contype filter) at 1 and 3 threads."""
    ev = evaluator(*key.split("/"), "native")
    nat = NativeEvaluator(ev.scene, threads=3)
    m, sim = nat.model, nat.sim_model
    assert ev.scene.robot.listed_contacts and not sim.geom_contype.any() and not sim.geom_conaffinity.any()
    assert sim.npair == len(candidate_pairs(m)) > m.npair
    g = np.random.default_rng(2).uniform(-1, 1, (2, ev.genome_size))
    g = np.concatenate([fixture_genomes(key), g]) if key in FIXTURES else g
    ctrl = np.asarray(ev.controls(g)[0], np.float64)
    ref = fresh_rollout(m, nat.initial_state, ctrl)
    np.testing.assert_array_equal(nat.rollout(ctrl), ref)
    np.testing.assert_array_equal(NativeEvaluator(ev.scene, threads=1).rollout(ctrl), ref)
    assert nat.parse(ref).touch.any()


@pytest.mark.parametrize("lean", [True, False])
def test_run_parses_each_episode_as_the_whole_batch_parse_does(lean, monkeypatch):
    """``run`` parses each episode from a row of its worker's own (kept between calls, in pieces of
    ``chunk`` episodes) into the record: the bits of ``parse`` of the whole batch's sensor data, also
    into a kept float32 record and on the second call with another batch size; and with all the record's
    sensors in C (a model whose actuator forces cannot be taken from the state)."""
    from nsmbs_jax.rollout import native, sensors
    ev = evaluator("kuka_iiwa14", "mug", "native")
    if not lean:
        monkeypatch.setattr(sensors, "forces_from_state", lambda m: False)
    nat = NativeEvaluator(ev.scene, threads=2, chunk=2)
    assert nat._lean == lean and (nat.sim_model.nsensordata < nat.model.nsensordata) == lean
    g = np.random.default_rng(3).uniform(-1, 1, (5, ev.genome_size))
    ctrl = np.asarray(ev.controls(g)[0], np.float64)
    whole = nat.parse(nat.rollout(ctrl))
    for c in (ctrl, ctrl[3:], ctrl):
        got = nat.run(c)
        for x, y in zip(got, whole):
            np.testing.assert_array_equal(x, y[5 - len(c):] if c is not ctrl else y)
    kept = native.Record(*(np.zeros((7,) + x.shape[1:], np.float32 if x.dtype == np.float64 else x.dtype) for x in whole))
    nat.run(ctrl, out=kept)
    for x, y in zip(kept, whole):
        np.testing.assert_array_equal(x[:5], y.astype(x.dtype))
