"""The ``warp`` backend (MJX's MuJoCo Warp implementation), here on Warp's CPU device: it must give
the native backend's outcomes on the grasp fixtures, share its sensor parser, and flag overflows.

Warp's CPU kernels are slow (about 100 steps/s here), so only a few whole episodes run."""
import os
import subprocess
import sys

import jax
import jax.numpy as jnp
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from helpers import FIXTURES, evaluator, fixture_genomes

pytest.importorskip("warp", reason="the warp backend's tests need warp-lang (in the test extra)")

from nsmbs_jax.rollout import sensors, warp_backend  # noqa: E402

pytestmark = pytest.mark.slow  # MJX / MuJoCo Warp compiles on the CPU: the whole suite, not the fast lane


@pytest.mark.timeout(900)
@pytest.mark.parametrize("key", ["kuka_iiwa14/cube", "baxter/mug"])
def test_warp_fixture_agrees_with_native(key):
    """Same success/failure as native on the known-good grasp, its near miss and six neighbours of the
    grasp (noise 0.01, where outcomes flip most easily), the object's final position within 5 mm on
    the two fixtures, and (mug) the same grasp style. The neighbours hold because box-box pairs go
    through MuJoCo's box-box routine as in C (``scenes.device_model``): with MuJoCo Warp's GJK
    default, one Kuka + cube and two Baxter + mug neighbours flipped (``benchmarks/warp_parity.py``). A fixture
    found on the native backend alone (``mjx_agrees`` false) is skipped, with that reason."""
    if not FIXTURES[key].get("mjx_agrees", True):
        pytest.skip(f"{key}: the fixture's grasp was found on the native backend alone (tests/fixtures/make_fixtures.py --native-only)")
    r, o = key.split("/")
    f = fixture_genomes(key)
    near = np.clip(f[0] + 0.01 * np.random.default_rng(0).normal(size=(6, f.shape[1])), -1, 1)
    g = np.concatenate([f, near]).astype(np.float32)
    nat = evaluator(r, o, "native")(g)
    wp = evaluator(r, o, "warp")(g)
    assert np.asarray(nat.success)[:2].tolist() == [True, False]
    assert np.asarray(wp.success).tolist() == np.asarray(nat.success).tolist()
    assert bool(wp.touched[1]) == FIXTURES[key]["near_miss_touches"]
    np.testing.assert_allclose(np.asarray(wp.components[:2, :3]), np.asarray(nat.components[:2, :3]), atol=0.005)
    np.testing.assert_array_equal(np.asarray(wp.style), np.asarray(nat.style))


def test_box_box_collider_from_the_environment(monkeypatch):
    """Every MuJoCo Warp model here turns native CCD off, so box-box pairs take MuJoCo's box-box
    routine; ``NSMBS_WARP_BOX_BOX=gjk`` keeps MuJoCo Warp's default, anything else is a one-line error."""
    import mujoco
    from nsmbs_jax.errors import InputError
    scene = evaluator("kuka_iiwa14", "cube", "native").scene
    off = int(mujoco.mjtDisableBit.mjDSBL_NATIVECCD)
    monkeypatch.delenv("NSMBS_WARP_BOX_BOX", raising=False)
    assert warp_backend.warp_model(scene.model).opt.disableflags & off
    monkeypatch.setenv("NSMBS_WARP_BOX_BOX", "GJK")
    assert not warp_backend.warp_model(scene.model).opt.disableflags & off
    monkeypatch.setenv("NSMBS_WARP_BOX_BOX", "libccd")
    with pytest.raises(InputError, match="NSMBS_WARP_BOX_BOX=libccd is not one of primitive, gjk"):
        warp_backend.warp_model(scene.model)
    assert not scene.model.opt.disableflags & off  # the scene itself is left as it was


def test_contact_overflow_makes_the_episode_unstable():
    """With one contact slot per world the cube's four table contacts overflow MuJoCo Warp's pool as
    soon as the cube rests on the table (it starts exactly on the table top and sinks 0.25 mm into
    contact in its first step): the episode
    must come back not finite from then on (so invalid), never silently wrong."""
    ev = evaluator("kuka_iiwa14", "cube", "native")
    ctrl, _ = ev._controls(jnp.asarray(fixture_genomes("kuka_iiwa14/cube")))
    ctrl = ctrl[:, :20]
    ok = jax.jit(warp_backend.make_batch_rollout(ev.scene, 2))(ctrl)
    assert np.asarray(ok.finite).all() and np.asarray(ok.obj_table)[:, 1:].all()
    starved = jax.jit(warp_backend.make_batch_rollout(ev.scene, 2, contacts=1))(ctrl)
    assert not np.asarray(starved.finite)[:, 1:].any()


def test_step_io_copies_change_no_result(monkeypatch):
    """The step's control and sensor row pass through a computed buffer (``+ 0.0 * time``) so that, on a
    GPU, MuJoCo Warp's FFI call sees the same addresses every step and MJX replays one CUDA graph
    instead of capturing one per step. The copies must not change a value, and
    neither may unrolling the scan (``NSMBS_WARP_UNROLL``); bad unrolls get the one-line error."""
    from nsmbs_jax.errors import InputError
    ev = evaluator("kuka_iiwa14", "cube", "native")
    ctrl, _ = ev._controls(jnp.asarray(fixture_genomes("kuka_iiwa14/cube")))
    ctrl = ctrl[:, :30]
    build = warp_backend.make_batch_rollout  # cached by the options in force: each variant is its own
    monkeypatch.setenv("NSMBS_WARP_ROLLOUT", "step")  # these knobs are the step scan's
    monkeypatch.delenv("NSMBS_WARP_STEP_IO", raising=False)
    copied = jax.jit(build(ev.scene, 2))(ctrl)
    monkeypatch.setenv("NSMBS_WARP_STEP_IO", "none")
    sliced = jax.jit(build(ev.scene, 2))(ctrl)
    assert np.asarray(copied.touch).any() or np.asarray(copied.obj_table)[:, 1:].all()  # a real episode, not zeros
    monkeypatch.delenv("NSMBS_WARP_STEP_IO")
    monkeypatch.setenv("NSMBS_WARP_UNROLL", "4")  # 30 steps: 7 iterations of 4 and a remainder of 2
    unrolled = jax.jit(build(ev.scene, 2))(ctrl)
    for other in (sliced, unrolled):
        for a, b, name in zip(copied, other, copied._fields):
            np.testing.assert_array_equal(np.asarray(a), np.asarray(b), err_msg=name)
    for bad in ("0", "two", "17"):
        monkeypatch.setenv("NSMBS_WARP_UNROLL", bad)
        with pytest.raises(InputError, match=f"NSMBS_WARP_UNROLL={bad} is not a whole number"):
            build(ev.scene, 2)
    monkeypatch.delenv("NSMBS_WARP_UNROLL")
    monkeypatch.setenv("NSMBS_WARP_STEP_IO", "both")
    with pytest.raises(InputError, match="NSMBS_WARP_STEP_IO=both is not one of inout, in, out, none"):
        build(ev.scene, 2)


def test_warp_rollout_rejects_another_batch_size():
    ev = evaluator("kuka_iiwa14", "cube", "native")
    with pytest.raises(ValueError, match="runs 2 worlds, got a batch of 3"):
        warp_backend.make_batch_rollout(ev.scene, 2)(jnp.zeros((3, 5, ev.scene.model.nu)))


def test_sensor_parser_is_the_same_in_numpy_and_jax():
    """The native backend parses sensors in numpy, the warp backend in jax.numpy: same record."""
    ev = evaluator("baxter", "mug", "native")
    m = ev._native.model
    rng = np.random.default_rng(0)
    sd = rng.normal(size=(3, 40, m.nsensordata))
    clock = m.sensor_adr[m.nsensor - 1]
    sd[..., clock] = np.arange(40) * m.opt.timestep
    sd[1, 25:, clock] = 0.0  # a reset in episode 1 at step 25
    sd[2, 10, 0] = np.nan  # a non-finite value in episode 2 at step 10
    sd = sd.astype(np.float32)
    a = sensors.parse(ev.scene, m, sd)
    b = sensors.parse(ev.scene, m, jnp.asarray(sd), jnp)
    for k, x, y in zip(a._fields, a, b):
        np.testing.assert_allclose(np.asarray(y), x, rtol=1e-5, atol=1e-6, err_msg=k)
    assert a.finite[0].all() and a.finite[1, :25].all() and not a.finite[1, 25:].any()
    assert a.finite[2, :10].all() and not a.finite[2, 10:].any()
    assert set(np.unique(a.parts[0])) <= set(range(16))


def test_warp_repeats_bit_for_bit_on_the_cpu_device():
    """Two calls with the same controls give the same record (a GPU run is not promised this)."""
    ev = evaluator("baxter", "cube", "native")
    ctrl, _ = ev._controls(jnp.asarray(np.random.default_rng(3).uniform(-1, 1, (2, ev.genome_size))))
    f = jax.jit(warp_backend.make_batch_rollout(ev.scene, 2))
    a, b = f(ctrl[:, :60]), f(ctrl[:, :60])
    for k, x, y in zip(a._fields, a, b):
        np.testing.assert_array_equal(np.asarray(x), np.asarray(y), err_msg=k)


def test_determinism_from_the_environment(monkeypatch):
    """NSMBS_WARP_DETERMINISTIC names MuJoCo Warp's determinism bits; a part that is not one is a one-line error."""
    from mujoco.mjx.third_party.mujoco_warp._src.types import DeterminismType as t

    from nsmbs_jax.errors import InputError
    monkeypatch.delenv("NSMBS_WARP_DETERMINISTIC", raising=False)
    assert warp_backend.determinism() == 0
    for raw, want in [("none", 0), ("ALL", t.ALL), ("contacts", t.CONTACTS), ("contacts+atomics", t.CONTACTS | t.ATOMICS),
                      ("constraint,contacts", t.CONTACTS | t.CONSTRAINT)]:
        monkeypatch.setenv("NSMBS_WARP_DETERMINISTIC", raw)
        assert warp_backend.determinism() == int(want), raw
    monkeypatch.setenv("NSMBS_WARP_DETERMINISTIC", "contacts+sorted")
    with pytest.raises(InputError, match="sorted is not one of none, all"):
        warp_backend.determinism()


def test_deterministic_warp_gives_the_same_episodes(monkeypatch):
    """With every determinism part on, both rollouts' models carry the bits and the episodes are the
    default's (sorting contacts may change the order of float sums, so within float32 noise)."""
    ev = evaluator("kuka_iiwa14", "cube", "native")
    ctrl, _ = ev._controls(jnp.asarray(fixture_genomes("kuka_iiwa14/cube")))
    ctrl = ctrl[:, :80]
    monkeypatch.delenv("NSMBS_WARP_ROLLOUT", raising=False)
    a = jax.jit(warp_backend.make_batch_rollout(ev.scene, 2))(ctrl)
    monkeypatch.setenv("NSMBS_WARP_DETERMINISTIC", "all")
    m = warp_backend.warp_model(sensors.sensor_model(ev.scene))  # as put_scene runs it
    assert int(warp_backend.put_model(m).opt._impl.deterministic) == warp_backend.determinism() == 7
    monkeypatch.setattr(warp_backend, "_episode_rollout", warp_backend._episode_rollout.__wrapped__)  # a new runner
    made = []
    real = warp_backend._episode_rollout
    monkeypatch.setattr(warp_backend, "_episode_rollout", lambda *a: made.append(real(*a)) or made[-1])
    b = jax.block_until_ready(jax.jit(warp_backend.make_batch_rollout(ev.scene, 2))(ctrl))
    ran = [r.runner for r in made if r.runner.ready]  # made when first run
    assert ran and all(int(p.mw.opt.deterministic) == 7 for x in ran for p in x.parts)
    assert np.asarray(b.finite).all()
    for k, x, y in zip(a._fields, a, b):
        np.testing.assert_allclose(np.asarray(y, float), np.asarray(x, float), rtol=1e-4, atol=1e-5, err_msg=k)


def test_episode_rollout_gives_the_step_records(monkeypatch):
    """NSMBS_WARP_ROLLOUT=episode (the default: the whole episode in one FFI call) gives the step rollout's records
    on Warp's CPU device to float32 rounding (positions differ by up to 2e-9 m on some genomes),
    itself bit for bit on a second call (its kept buffers are reset), and flags a starved contact pool
    as the step rollout does; a mode that is not one is a one-line error."""
    from nsmbs_jax.errors import InputError
    ev = evaluator("kuka_iiwa14", "cube", "native")
    ctrl, _ = ev._controls(jnp.asarray(fixture_genomes("kuka_iiwa14/cube")))
    ctrl = ctrl[:, :60]
    monkeypatch.delenv("NSMBS_WARP_ROLLOUT", raising=False)
    assert warp_backend.rollout_mode() == "episode"
    monkeypatch.setenv("NSMBS_WARP_ROLLOUT", "step")
    a = jax.jit(warp_backend.make_batch_rollout(ev.scene, 2))(ctrl)
    monkeypatch.setenv("NSMBS_WARP_ROLLOUT", "episode")
    f = jax.jit(warp_backend.make_batch_rollout(ev.scene, 2))
    b, c = f(ctrl), f(ctrl)
    for k, x, y, z in zip(a._fields, a, b, c):
        np.testing.assert_allclose(np.asarray(y), np.asarray(x), rtol=1e-5, atol=1e-5, err_msg=k)
        np.testing.assert_array_equal(np.asarray(z), np.asarray(y), err_msg=k)
    starved = jax.jit(warp_backend.make_batch_rollout(ev.scene, 2, contacts=1))(ctrl[:, :5])
    assert not np.asarray(starved.finite)[:, 1:].any()
    with pytest.raises(ValueError, match="runs 2 worlds"):
        f(jnp.concatenate([ctrl, ctrl]))
    monkeypatch.setenv("NSMBS_WARP_ROLLOUT", "scan")
    with pytest.raises(InputError, match="NSMBS_WARP_ROLLOUT=scan is not one of step, episode"):
        warp_backend.rollout_mode()


def test_steps_per_graph_change_no_value(monkeypatch):
    """The episode rollout runs its steps in chunks of NSMBS_WARP_GRAPH_STEPS (a CUDA graph each on a
    GPU): one step a chunk, chunks with a remainder (60 = 7 x 8 + 4, the default) and one chunk longer
    than the episode give the same records, bit for bit; a count that is not one is a one-line error."""
    from nsmbs_jax.errors import InputError
    from nsmbs_jax.rollout.warp_episode import StepChunks
    ev = evaluator("kuka_iiwa14", "cube", "native")
    ctrl, _ = ev._controls(jnp.asarray(fixture_genomes("kuka_iiwa14/cube")))
    ctrl = ctrl[:, :60]
    monkeypatch.delenv("NSMBS_WARP_ROLLOUT", raising=False)
    monkeypatch.setattr(warp_backend, "_episode_rollout", warp_backend._episode_rollout.__wrapped__)  # a new runner each
    runs = {}
    for k in ("8", "1", "64"):
        monkeypatch.setenv("NSMBS_WARP_GRAPH_STEPS", k)
        runs[k] = jax.jit(warp_backend.make_batch_rollout(ev.scene, 2))(ctrl)
    for k in ("1", "64"):
        for f, x, y in zip(runs["8"]._fields, runs["8"], runs[k]):
            np.testing.assert_array_equal(np.asarray(y), np.asarray(x), err_msg=f"{f} at {k} steps a graph")
    assert StepChunks(None, None, 60, 8).sizes() == [8] * 7 + [4]
    assert StepChunks(None, None, 60, 64).sizes() == [60]
    for bad in ("0", "eight", "257"):
        monkeypatch.setenv("NSMBS_WARP_GRAPH_STEPS", bad)
        with pytest.raises(InputError, match=f"NSMBS_WARP_GRAPH_STEPS={bad} is not a whole number"):
            warp_backend.graph_steps()


def test_world_streams_change_no_value(monkeypatch):
    """NSMBS_WARP_STREAMS=k cuts a call's worlds into k parts (a CUDA stream each on a GPU; on Warp's
    CPU device their chunks of steps run in turn, here 40 steps as 5 chunks of 8): 3 worlds in 2 parts
    (2 + 1) and in 3 give each world the records of one part, bit for bit, again on a second call; more
    parts than worlds is one part a world; a count that is not one is a one-line error."""
    from nsmbs_jax.errors import InputError
    ev = evaluator("kuka_iiwa14", "cube", "native")
    ctrl, _ = ev._controls(jnp.asarray(fixture_genomes("kuka_iiwa14/cube")))
    still = jnp.broadcast_to(jnp.asarray(ev.scene.ctrl_open, ctrl.dtype), ctrl.shape[1:])[None]
    ctrl = jnp.concatenate([ctrl, still])[:, :40]  # the good grasp, its near miss, an arm kept at the start
    monkeypatch.delenv("NSMBS_WARP_ROLLOUT", raising=False)
    monkeypatch.setattr(warp_backend, "_episode_rollout", warp_backend._episode_rollout.__wrapped__)  # a new runner each
    runs = {}
    for k in ("1", "2", "3", "5"):
        monkeypatch.setenv("NSMBS_WARP_STREAMS", k)
        f = jax.jit(warp_backend.make_batch_rollout(ev.scene, 3))
        runs[k] = (f(ctrl), f(ctrl))
    one = runs["1"][0]
    assert any(not np.array_equal(np.asarray(x)[0], np.asarray(x)[2]) for x in one)  # the worlds differ: a mix-up shows
    for k in ("2", "3", "5"):
        for call in runs[k]:
            for f, x, y in zip(one._fields, one, call):
                np.testing.assert_array_equal(np.asarray(y), np.asarray(x), err_msg=f"{f} in {k} streams")
    from nsmbs_jax.rollout.warp_episode import _Streams
    assert [p.B for p in _Streams(ev.scene, 500, 2, 4, 3).parts] == [167, 167, 166]
    assert [p.B for p in _Streams(ev.scene, 2, 2, 4, 5).parts] == [1, 1]
    for bad in ("0", "two", "17"):
        monkeypatch.setenv("NSMBS_WARP_STREAMS", bad)
        with pytest.raises(InputError, match=f"NSMBS_WARP_STREAMS={bad} is not a whole number of streams from 1 to 16"):
            warp_backend.world_streams()


def test_episode_step_adds_one_kernel_to_mujoco_warp(monkeypatch):
    """A step of the episode rollout is ``mujoco_warp.step`` and one kernel of ours (the sensor row, the
    overflow flag and the next step's controls), and a chunk of k steps adds only the counter's move:
    on a latency-bound GPU each launch costs a few microseconds of every step."""
    import mujoco.mjx.third_party.mujoco_warp as mjw
    import warp as wp

    from nsmbs_jax.rollout.warp_episode import _Episodes
    ev = evaluator("kuka_iiwa14", "cube", "native")
    ctrl, _ = ev._controls(jnp.asarray(fixture_genomes("kuka_iiwa14/cube")))
    r = _Episodes(ev.scene, 2, 20, ev.scene.contact_budget)
    r.start(wp.array(np.asarray(ctrl, np.float32)[:, :20]))  # also loads the kernels
    n = [0]
    for name in ("launch", "launch_tiled"):
        real = getattr(wp, name)
        monkeypatch.setattr(wp, name, lambda *a, _f=real, **k: n.__setitem__(0, n[0] + 1) or _f(*a, **k))

    def launches(fn):
        n[0] = 0
        fn()
        return n[0]
    physics = launches(lambda: mjw.step(r.mw, r.d))
    assert physics > 50  # the counter sees MuJoCo Warp's kernels
    assert launches(lambda: r._step(0)) == physics + 1
    assert launches(lambda: r.chunks.chunk(8)) == 8 * (physics + 1) + 1


def test_solver_iteration_cap_is_not_an_overflow(monkeypatch):
    """A solver capped at one iteration with zero tolerance sets MuJoCo Warp's ITERATIONS bit on
    every step with contacts; MuJoCo's C solver just stops there too, so the episode must stay
    finite. The raw bits are checked to be set, so the test cannot pass vacuously."""
    from mujoco import mjx

    from nsmbs_jax.scenes import SceneOptions, build_scene
    scene = build_scene("kuka_iiwa14", "cube", SceneOptions(iterations=1, ls_iterations=1))
    m = warp_backend.warp_model(sensors.sensor_model(scene))  # as put_scene runs it
    m.opt.tolerance = 0.0
    mx = warp_backend.put_model(m)
    monkeypatch.setattr(warp_backend, "put_scene", lambda s: (m, mx))
    monkeypatch.setenv("NSMBS_WARP_ROLLOUT", "step")  # the step scan reads put_scene's model (the episode rollout shares not_an_overflow)
    k = scene.contact_budget
    d = mjx.make_data(m, impl="warp", naconmax=2 * k, njmax=warp_backend.constraint_budget(m, k))
    d = d.replace(qpos=jnp.asarray(scene.initial_qpos(), jnp.float32))
    bits = int(jax.jit(lambda d: jax.lax.fori_loop(0, 5, lambda i, d: mjx.step(mx, d), d)._impl.overflow)(d))
    assert bits & warp_backend.not_an_overflow(), "the capped solver set no iteration bit"
    assert not bits & ~warp_backend.not_an_overflow()
    ctrl = jnp.tile(jnp.asarray(scene.ctrl_open, jnp.float32), (2, 5, 1))
    rec = jax.jit(warp_backend.make_batch_rollout(scene, 2))(ctrl)
    assert np.asarray(rec.finite).all()


def test_raw_warp_ceiling_runs_the_same_episodes():
    """The benchmark's raw MuJoCo Warp ceiling must simulate what the backend simulates: the same
    controls from the same start give the C rollout's final state (float32 on Warp, so within 1e-3),
    in one part and with its worlds in two (NSMBS_WARP_STREAMS's parts), bit for bit alike."""
    import mujoco
    from mujoco import rollout as mj_rollout

    from nsmbs_jax.rollout.warp_raw import raw_warp
    ev = evaluator("kuka_iiwa14", "cube", "native")
    ctrl, _ = ev._controls(jnp.asarray(fixture_genomes("kuka_iiwa14/cube")))
    ctrl = np.asarray(ctrl, np.float64)[:, :60]
    run = raw_warp(ev.scene, ctrl, streams=1)
    run()  # a second run starts again from the start state
    m = ev.scene.model  # plain, as the ceiling runs it; sensors add no state
    init = np.repeat(ev._native.initial_state[None], 2, 0)
    state, _ = mj_rollout.rollout(m, mujoco.MjData(m), init, ctrl)
    qpos_c = state[:, -1, 1:1 + m.nq]  # full-physics state: time, then qpos
    (d,) = run.data
    np.testing.assert_allclose(d.qpos.numpy(), qpos_c, atol=1e-3)
    two = raw_warp(ev.scene, ctrl, streams=2)
    assert [x.nworld for x in two.data] == [1, 1]
    np.testing.assert_array_equal(np.concatenate([x.qpos.numpy() for x in two.data]), d.qpos.numpy())


def test_graph_mode_from_the_environment(monkeypatch):
    """NSMBS_WARP_GRAPH picks MJX's CUDA graph mode on a GPU, is ignored on the CPU (MJX's CPU mode),
    and a name that is not a mode is a one-line error naming it."""
    import warp

    from nsmbs_jax.errors import InputError
    monkeypatch.delenv("NSMBS_WARP_GRAPH", raising=False)
    assert warp_backend.graph_mode() is None
    monkeypatch.setenv("NSMBS_WARP_GRAPH", "warp_staged")
    assert warp_backend.graph_mode() is None  # this process runs on the CPU
    monkeypatch.setattr(jax, "default_backend", lambda: "gpu")
    assert warp_backend.graph_mode() == warp.JaxCallableGraphMode.WARP_STAGED
    monkeypatch.setenv("NSMBS_WARP_GRAPH", "STAGGERED")
    with pytest.raises(InputError, match="NSMBS_WARP_GRAPH=STAGGERED is not a graph mode"):
        warp_backend.graph_mode()


def test_graph_cache_sizes_reads_mjx_registry(monkeypatch):
    """The benchmark's recapture diagnostic finds MJX's FFI calls of the step scan (so it is not silently
    empty) and, on the CPU, no captured graphs."""
    monkeypatch.setenv("NSMBS_WARP_ROLLOUT", "step")
    ev = evaluator("kuka_iiwa14", "cube", "native")
    ctrl, _ = ev._controls(jnp.asarray(fixture_genomes("kuka_iiwa14/cube")))
    rec = jax.jit(warp_backend.make_batch_rollout(ev.scene, 2))(ctrl[:, :20])
    assert np.asarray(rec.finite).all()
    sizes = warp_backend.graph_cache_sizes()
    assert sizes and all(s == 0 for s in sizes)


CHILD = ("import sys; sys.path.insert(0, 'tests'); import helpers; "
         "helpers.evaluator('kuka_iiwa14', 'cube', 'warp')(helpers.fixture_genomes('kuka_iiwa14/cube'))")


@pytest.mark.timeout(600)
def test_a_script_that_drops_a_result_exits():
    """An evaluator call returns a computed outcome, so a script that never reads it still exits:
    jaxlib 0.10's CPU client deadlocks at exit while a dispatched rollout is running (this hung a CI
    run after its last test passed)."""
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    try:
        r = subprocess.run([sys.executable, "-c", CHILD], cwd=root, capture_output=True, text=True, timeout=400)
    except subprocess.TimeoutExpired:
        pytest.fail("the script did not exit within 400 s after its evaluation")
    assert r.returncode == 0, r.stderr[-2000:]


class _Impl:
    """Stand-in for MJX's warp model fields: the two masks and ``replace``."""
    def __init__(self, **kw):
        self.__dict__.update(kw)

    def replace(self, **kw):
        return _Impl(**{**self.__dict__, **kw})


@settings(max_examples=200, deadline=None)
@given(st.sets(st.integers(0, 49)), st.sets(st.integers(0, 49)), st.booleans())
def test_sensor_type_masks_fit_int32_or_say_why(plain, maybe, sleeping):
    """The masks come back within 31 bits with every low bit kept, and a dropped high bit is only ever
    one a step does not read (else a one-line InputError names it); a model whose masks fit, or an MJX
    without them, is unchanged."""
    from nsmbs_jax.errors import InputError
    p, q = sum(1 << b for b in plain), sum(1 << b for b in maybe)
    read_dropped = {b for b in plain if b >= 31 and b in warp_backend.PLAIN_TYPE_BITS_READ} | \
        ({b for b in maybe if b >= 31} if sleeping else set())
    impl = _Impl(sensor_plain_types=p, sensor_maybe_plain_types=q)
    if read_dropped:
        with pytest.raises(InputError, match="cannot pass sensor types"):
            warp_backend.fit_sensor_type_masks(impl, sleeping=sleeping)
        return
    out = warp_backend.fit_sensor_type_masks(impl, sleeping=sleeping)
    assert out.sensor_plain_types == p % (1 << 31) and out.sensor_maybe_plain_types == q % (1 << 31)
    assert out.sensor_plain_types < 2 ** 31 and out.sensor_maybe_plain_types < 2 ** 31
    bare = object()
    assert warp_backend.fit_sensor_type_masks(bare, sleeping=sleeping) is bare


def test_scene_sensor_masks_fit_the_ffi():
    """Kuka + cube's record has a contact sensor (mjSENS_CONTACT, 42): its warp model's masks fit int32,
    where mujoco-mjx 4.2 would otherwise fail the step's FFI call."""
    from nsmbs_jax.scenes import build_scene
    _, mx = warp_backend.put_scene(build_scene("kuka_iiwa14", "cube"))
    for n in ("sensor_plain_types", "sensor_maybe_plain_types"):
        if hasattr(mx._impl, n):
            assert 0 <= int(getattr(mx._impl, n)) < 2 ** 31
