"""The evaluator on both backends: grasp fixtures, agreement, determinism, robustness, bad input."""
import itertools

import jax
import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from helpers import FIXTURES, evaluator, fixture_genomes, hold_genome, hot_model
from nsmbs_jax.errors import InputError
from nsmbs_jax.evaluate import make_evaluator
from nsmbs_jax.scenes import OBJECTS, ROBOTS, SceneOptions

FIX = sorted(FIXTURES)


@pytest.mark.parametrize("key", FIX)
def test_fixture_native(key):
    r, o = key.split("/")
    out = evaluator(r, o, "native")(fixture_genomes(key))
    assert np.asarray(out.success).tolist() == [True, False]
    assert np.asarray(out.masks)[0].all()
    assert bool(out.valid[1]) and bool(out.touched[1]) == FIXTURES[key]["near_miss_touches"]
    if o == "mug":
        assert int(out.style[0]) > 0  # a successful mug grasp has a style


#: a handle grasp of §V-A's Pepper run (the reference's link friction and finger motors), and its
#: options; the near miss is the same motion with the hand never closing
PEPPER_BULLET_OPTIONS = SceneOptions(hand_friction=0.5, gripper_motors="bullet")
PEPPER_BULLET_HANDLE = [-0.987407, 0.209152, 0.645683, -0.119348, 0.32192, -0.512722, 0.0937521, 0.212818, -0.623039, -0.588233, 0.875301, -0.0875491, -0.135851, 0.201624, 0.764619, -0.53506, -0.218843, 0.0540612, 0.403739]


def _pepper_bullet_pair():
    return np.array([PEPPER_BULLET_HANDLE, PEPPER_BULLET_HANDLE[:-1] + [1.0]])


@pytest.mark.parametrize("backend", ["native", pytest.param("mjx", marks=pytest.mark.slow),
                                     pytest.param("warp", marks=pytest.mark.slow)])
def test_pepper_mug_under_bullet_finger_motors_holds_a_handle_grasp_not_its_near_miss(backend):
    from nsmbs_jax.outcome import STYLES
    if backend == "warp":
        pytest.importorskip("warp", reason="the warp backend needs warp-lang (in the test extra)")
    out = make_evaluator("pepper", "mug", backend, threads=1, options=PEPPER_BULLET_OPTIONS)(_pepper_bullet_pair())
    assert np.asarray(out.success).tolist() == [True, False]
    assert bool(out.valid[1]) and bool(out.touched[1])
    assert STYLES[int(out.style[0])] == "handle"


@pytest.mark.parametrize("key", FIX)
def test_fixture_native_same_without_sleep(key):
    """MuJoCo's sleeping (on by default on the CPU) changes no fixture's outcome: success, validity,
    touch, eligibility and style are the same with it off. Sleeping changes the floating-point path of
    every step after a sleeping object wakes, so the object's final place is asked within 3 cm for the
    grasped object (where it settles in the hand, as in the MJX comparison) and 5 mm for an untouched
    one; after a near miss that knocks it the tumble is chaotic (Baxter's gamepad ends 10 cm apart), so
    there only the flags are asked."""
    r, o = key.split("/")
    g = fixture_genomes(key)
    on = evaluator(r, o, "native")(g)
    off = make_evaluator(r, o, "native", threads=2, chunk=2, options=SceneOptions(sleep=False))(g)
    for name in ("success", "valid", "touched", "masks", "style"):
        np.testing.assert_array_equal(np.asarray(getattr(on, name)), np.asarray(getattr(off, name)), err_msg=name)
    b_on, b_off = np.asarray(on.components[:, :3]), np.asarray(off.components[:, :3])
    np.testing.assert_allclose(b_on[0], b_off[0], atol=0.03)
    if not FIXTURES[key]["near_miss_touches"]:
        np.testing.assert_allclose(b_on[1], b_off[1], atol=0.005)


@pytest.mark.slow
@pytest.mark.timeout(600)
@pytest.mark.parametrize("key", FIX)
def test_fixture_mjx_agrees_with_native(key):
    """MJX gives native's outcome on the known-good grasp and its near miss: the same success and
    touch flags, the grasped object's final position within 3 cm (where a held object settles in the
    hand is sensitive: on Pepper + mug native alone moved it 0.5 cm in y between MuJoCo 4.0.1 and 4.1.0,
    and MJX is 1.5 to 2 cm from either; a dropped object ends 10 cm or more away). A near miss that
    knocks the object is chaotic (the tumble differs between float32 MJX and float64 C, between jax
    versions and between CPUs: Pepper + pin's knocked pin ended within 10 cm on one x86 machine and 18 cm
    apart on another with the same software), so there only the flags are asked; an untouched one must
    agree to 1 cm. A fixture found where no candidate agreed (``mjx_agrees`` false: the grasped sphere
    rolls differently in float32 MJX) is skipped, with that reason."""
    if not FIXTURES[key].get("mjx_agrees", True):
        pytest.skip(f"{key}: the fixture's grasp was found on the native backend alone (tests/fixtures/make_fixtures.py --native-only)")
    r, o = key.split("/")
    g = fixture_genomes(key)
    nat = evaluator(r, o, "native")(g)
    mj = evaluator(r, o, "mjx")(g)
    assert np.asarray(mj.success).tolist() == np.asarray(nat.success).tolist() == [True, False]
    assert np.asarray(mj.touched).tolist() == np.asarray(nat.touched).tolist()
    assert bool(nat.touched[1]) == FIXTURES[key]["near_miss_touches"]
    b_mj, b_nat = np.asarray(mj.components[:, :3]), np.asarray(nat.components[:, :3])
    np.testing.assert_allclose(b_mj[0], b_nat[0], atol=0.03)
    if not FIXTURES[key]["near_miss_touches"]:
        np.testing.assert_allclose(b_mj[1], b_nat[1], atol=0.01)


@pytest.mark.parametrize("key", sorted(f"{r}/{o}" for r, o in itertools.product(ROBOTS, OBJECTS)))
def test_every_pair_has_a_fixture_or_is_declared_ungraspable(key):
    """Each robot x object pair has a known-good grasp, or the robot's metadata says why it cannot."""
    r, o = key.split("/")
    declared = o in ROBOTS[r].cannot_grasp
    assert (key in FIXTURES) != declared, f"{key}: fixture {key in FIXTURES}, declared ungraspable {declared}"


@pytest.mark.slow
@pytest.mark.timeout(900)
@pytest.mark.parametrize("robot,obj", list(itertools.product(ROBOTS, OBJECTS)))
def test_mjx_scene_stays_finite_and_at_rest(robot, obj):
    """1000+ MJX steps of every scene (the whole episode of a hold-still genome) stay finite and the
    object stays put; native agrees."""
    g = hold_genome(robot, obj)[None].repeat(2, 0)
    mj = evaluator(robot, obj, "mjx")(g)
    nat = evaluator(robot, obj, "native")(g)
    assert bool(mj.valid[0]) and bool(nat.valid[0])
    assert np.abs(np.asarray(mj.components[0, :2])).max() < 0.002
    np.testing.assert_allclose(np.asarray(mj.components[0, :3]), np.asarray(nat.components[0, :3]), atol=0.002)


def test_native_deterministic_across_threads_and_batch():
    """Records and outcomes are bit-identical at any thread count, order and batch size (controls and
    outcomes are computed in fixed chunks: jaxlib 0.11's CPU compiler rounds a jitted function of a
    batch of 1 differently from one of 7, which made a replayed genome's physics drift from the search's)."""
    key = FIX[0]
    r, o = key.split("/")
    rng = np.random.default_rng(0)
    g = np.concatenate([fixture_genomes(key), rng.uniform(-1, 1, (5, fixture_genomes(key).shape[1]))])
    ev1, ev2 = make_evaluator(r, o, "native", threads=1), make_evaluator(r, o, "native", threads=2)
    a, b, c = ev1(g), ev2(g[::-1]), ev2(g[:1])
    for x, y in zip(jax.tree.leaves(a), jax.tree.leaves(b)):
        np.testing.assert_array_equal(np.asarray(x), np.asarray(y)[::-1])
    for x, y in zip(jax.tree.leaves(a), jax.tree.leaves(c)):
        np.testing.assert_array_equal(np.asarray(x)[:1], np.asarray(y))
    ra, rc = ev1.records(g)[0], ev2.records(g[:1])[0]
    for x, y in zip(ra, rc):
        np.testing.assert_array_equal(np.asarray(x)[:1], np.asarray(y))


@pytest.mark.slow
@pytest.mark.timeout(600)
def test_mjx_deterministic_across_batch_size():
    """A batch of 5 in chunks of 2 (the last one padded) gives each genome the bits of a batch of 4, its
    first two chunks. (A batch of one chunk compiles to another program, whose loop of one trip XLA
    removes, and may round the energy differently in its last bit: ``Evaluator.pure``.)"""
    key = "kuka_iiwa14/cube" if "kuka_iiwa14/cube" in FIXTURES else FIX[0]
    r, o = key.split("/")
    g = fixture_genomes(key)
    ev = evaluator(r, o, "mjx")
    a, b = ev(np.concatenate([g, g])), ev(np.concatenate([g, g, g[:1]]))
    for x, y in zip(jax.tree.leaves(a), jax.tree.leaves(b)):
        np.testing.assert_array_equal(np.asarray(x), np.asarray(y)[:4])
        np.testing.assert_array_equal(np.asarray(x)[:2], np.asarray(x)[2:4])


@settings(max_examples=3, deadline=None)
@given(st.integers(0, 2**31 - 1))
def test_eligibility_rules_on_random_genomes(seed):
    ev = evaluator("kuka_iiwa14", "mug", "native")
    g = np.random.default_rng(seed).uniform(-1, 1, (16, ev.genome_size))
    o = jax.tree.map(np.asarray, ev(g))
    m = o.masks
    assert (m[:, 0] == o.valid).all()
    assert (m[:, 1] == (o.valid & o.touched)).all()
    assert (m[:, 2] == o.success).all() and (m[:, 3] == o.success).all()
    assert (~o.success | (o.touched & o.valid)).all()
    assert (o.t_touch[o.touched] >= 0).all() and (o.t_touch[~o.touched & o.valid] == -1).all()
    assert np.isfinite(o.components).all()
    q = o.components[:, 3:7]
    assert (q[:, 0] >= 0).all()


def test_unstable_episode_is_invalid_and_leaves_neighbours_alone():
    """Huge servo gains (a test copy of the model) blow one episode up: invalid, no exception, and
    the other episodes of its batch are identical to a clean run of them."""
    import jax.numpy as jnp
    import mujoco
    from mujoco import rollout as mj_rollout

    ev = evaluator("kuka_iiwa14", "cube", "native")
    nat = ev._native
    g = np.random.default_rng(1).uniform(-1, 1, (3, ev.genome_size))
    clean = ev(g)
    hot = hot_model(nat.model)
    ctrl, tg = ev._controls(jnp.asarray(g))
    ctrl = np.asarray(ctrl, np.float64)
    # all sensors in C, each episode on a new MjData (as the evaluator runs them: no sleep carried over)
    sd = np.concatenate([mj_rollout.rollout(m, [mujoco.MjData(m)], nat.initial_state[None], ctrl[k:k + 1],
                                            initial_warmstart=np.zeros((1, m.nv)))[1]
                         for k, m in enumerate([nat.model, hot, nat.model])])
    out = ev._outcome(jax.tree.map(jnp.asarray, nat.parse(sd)), tg)
    assert not bool(out.valid[1]) and not np.asarray(out.masks)[1].any()
    for x, y in zip(jax.tree.leaves(clean), jax.tree.leaves(out)):
        np.testing.assert_array_equal(np.asarray(x)[[0, 2]], np.asarray(y)[[0, 2]])


def test_bad_genomes_and_backend():
    ev = evaluator("kuka_iiwa14", "cube", "native")
    with pytest.raises(InputError, match=r"shape \[B, 22\]"):
        ev(np.zeros((2, 5)))
    with pytest.raises(InputError, match=r"within \[-1, 1\]"):
        ev(np.full((1, 22), 1.5))
    with pytest.raises(InputError, match="unknown backend"):
        make_evaluator("kuka_iiwa14", "cube", "cuda-magic")
    with pytest.raises(InputError, match="unknown robot"):
        make_evaluator("r2d2", "cube", "native")
    with pytest.raises(InputError, match="chunk must be >= 1, got 0"):
        make_evaluator("kuka_iiwa14", "cube", "native", chunk=0)


def test_default_backend_is_native_on_the_cpu_and_warp_on_a_gpu_when_installed(monkeypatch):
    from nsmbs_jax import evaluate
    from nsmbs_jax.rollout import warp_backend
    monkeypatch.setattr(evaluate.jax, "default_backend", lambda: "cpu")
    assert evaluate.default_backend() == "native"
    monkeypatch.setattr(evaluate.jax, "default_backend", lambda: "gpu")
    monkeypatch.setattr(warp_backend, "available", lambda: None)
    assert evaluate.default_backend() == "warp"
    monkeypatch.setattr(warp_backend, "available", lambda: "the warp backend needs the warp-lang package")
    assert evaluate.default_backend() == "mjx"
    monkeypatch.setattr(evaluate.jax, "default_backend", lambda: "tpu")  # MuJoCo Warp is CUDA (or CPU) only
    monkeypatch.setattr(warp_backend, "available", lambda: None)
    assert evaluate.default_backend() == "mjx"


def test_default_chunk_is_small_on_the_cpu_and_large_on_an_accelerator(monkeypatch):
    from nsmbs_jax import evaluate
    assert make_evaluator("kuka_iiwa14", "cube", "native").chunk == evaluate.CPU_CHUNK == 64
    monkeypatch.setattr(evaluate.jax, "default_backend", lambda: "gpu")
    assert evaluate.default_chunk("mjx") == evaluate.default_chunk("warp") == evaluate.ACCELERATOR_CHUNK
    assert evaluate.default_chunk("native") == evaluate.CPU_CHUNK
    monkeypatch.setattr(evaluate.jax, "default_backend", lambda: "cpu")
    assert evaluate.default_chunk("mjx") == evaluate.CPU_CHUNK
    assert make_evaluator("kuka_iiwa14", "cube", "native", chunk=7).chunk == 7


def test_warp_backend_without_warp_lang_says_how_to_get_it(monkeypatch):
    import sys
    monkeypatch.setitem(sys.modules, "warp", None)  # `import warp` now raises ImportError
    with pytest.raises(InputError, match=r"needs the warp-lang package \(pip install 'nsmbs_jax\[warp\]'\)"):
        make_evaluator("kuka_iiwa14", "cube", "warp")
