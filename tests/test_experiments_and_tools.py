"""The experiment scripts' quick versions, the benchmark at a tiny size, replay and export."""
import json
import os
import subprocess
import sys

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


@pytest.mark.slow
@pytest.mark.timeout(1200)
@pytest.mark.parametrize("script,n", [("multi_robot.py", 3), ("comparison.py", 7), ("objects.py", 5)])
def test_quick_experiment(script, n, tmp_path):
    out = tmp_path / "out"
    r = subprocess.run([sys.executable, os.path.join(ROOT, "experiments", script), "--quick", "--backend", "native",
                        "--threads", "2", "--out", str(out)], capture_output=True, text=True, cwd=ROOT)
    assert r.returncode == 0, r.stderr[-2000:]
    summaries = json.load(open(out / "summaries.json"))
    assert len(summaries) == n and all(s["complete"] for s in summaries)
    assert (out / "report" / "table.md").exists() and (out / "report" / "figures" / "coverage.png").exists()
    hands = {d.name: (lambda c: (c.get("hand_friction"), c.get("gripper_motors")))(json.load(open(d / "config.json")))
             for d in out.iterdir() if (d / "config.json").exists()}
    assert len(hands) == n
    # §V-A's Pepper has the reference's hand friction and finger motors; every other condition the scene's
    assert all(h == ((0.5, "bullet") if name == "pepper-mug-nsmbs" else (None, "servo")) for name, h in hands.items()), hands


@pytest.mark.slow
def test_benchmark_runs_tiny(tmp_path):
    from nsmbs_jax.bench import main
    js = tmp_path / "b.json"
    assert main(["--scenes", "kuka_iiwa14/cube", "--backends", "native", "warp", "--batches", "2", "--threads", "1",
                 "--repeats", "1", "--steps", "20", "--json", str(js)]) == 0
    rows = json.load(open(js))
    assert [r["backend"] for r in rows] == ["native", "warp"]
    for r in rows:
        for k in ("scene", "backend", "batch", "threads", "device", "evals_per_s", "steps_per_s", "raw_steps_per_s", "ratio_to_raw", "compile_s"):
            assert k in r
        assert r["steps"] == 20 and r["steps_per_s"] > 0 and r["ratio_to_raw"] > 0
    assert rows[0]["sleep"] is True  # native: MuJoCo's sleeping, on for ours and raw alike
    assert rows[0]["ratio_to_raw_fresh"] > 0 and rows[0]["raw_fresh_steps_per_s"] > 0
    assert rows[0]["ratio_to_raw_quartiles"] is None and rows[0]["ratio_to_raw_best"] > 0  # one round: no spread


@settings(max_examples=50, deadline=None)
@given(st.lists(st.tuples(st.floats(0.01, 100), st.floats(0.01, 100)), min_size=2, max_size=12))
def test_pair_quartiles_are_numpys_percentiles_of_the_round_ratios(rounds):
    from nsmbs_jax.bench import pair_quartiles, pair_ratio
    a, b = map(list, zip(*rounds))
    r = np.array(a) / np.array(b)
    np.testing.assert_allclose(pair_quartiles(a, b), np.percentile(r, [25, 75]), rtol=1e-12)
    lo, hi = pair_quartiles(a, b)
    assert lo <= pair_ratio(a, b) <= hi


def test_raw_fresh_keeps_episodes_apart():
    """The benchmark's two raw ceilings on Kuka + sphere's good grasp then its near miss: the per-episode
    one gives each episode's bits as if run alone (a new ``MjData`` each), at 1 and 2 threads, so it
    times the physics ours runs; the plain one (one ``MjData`` a thread) carries the grasp's sleep
    into the near miss."""
    from helpers import evaluator, fixture_genomes, fresh_rollout
    from nsmbs_jax.bench import raw_fresh_rollout, raw_rollout
    ev = evaluator("kuka_iiwa14", "sphere", "native")
    m, init = ev.scene.model, ev._native.initial_state
    ctrl = np.asarray(ev.controls(fixture_genomes("kuka_iiwa14/sphere"))[0], np.float64)
    inits = np.repeat(init[None], 2, 0)
    want = fresh_rollout(m, init, ctrl, state=True)
    for threads in (1, 2):
        np.testing.assert_array_equal(raw_fresh_rollout(m, inits, ctrl, threads)(), want)
    assert not np.array_equal(raw_rollout(m, inits, ctrl, 1)()[0][1], want[1])


def test_write_rows_keeps_the_last_whole_file(tmp_path):
    """Rows are rewritten after each measurement; a row that cannot be written leaves the file as it was."""
    from nsmbs_jax.bench import write_rows
    js = tmp_path / "rows.json"
    write_rows(js, [{"a": 1}])
    write_rows(js, [{"a": 1}, {"a": 2.5}])
    assert json.load(open(js)) == [{"a": 1}, {"a": 2.5}]
    with pytest.raises(TypeError):
        write_rows(js, [{"a": 1}, {"a": object()}])
    assert json.load(open(js)) == [{"a": 1}, {"a": 2.5}]
    assert os.listdir(tmp_path) == ["rows.json"]


def test_sleep_gain_runs_tiny(tmp_path):
    sys.path.insert(0, os.path.join(ROOT, "benchmarks"))
    from sleep_gain import main
    js = tmp_path / "s.json"
    assert main(["--scenes", "kuka_iiwa14/cube", "--batch", "3", "--repeats", "1", "--json", str(js)]) == 0
    (row,) = json.load(open(js))
    assert row["uniform_gain"] > 0 and row["near_grasp_gain"] > 0
    assert 0 <= row["near_flips"] <= 3 and row["near_touched"] <= 3


def test_reference_mug_styles_read_as_ours():
    """The side-by-side script names a reference grasp's style from the mug parts it touches with
    the same rule as ``outcome.style_of`` (every bitmask of the four parts)."""
    import jax.numpy as jnp
    sys.path.insert(0, os.path.join(ROOT, "benchmarks"))
    from reference_side_by_side import STYLES, MugParts
    from nsmbs_jax.outcome import STYLES as OURS, style_of
    assert STYLES == OURS
    for bits in range(16):
        assert MugParts.style(bits) == int(style_of(jnp.int32(bits))), bits


def test_native_threads_runs_tiny(tmp_path):
    """The thread-scaling benchmark at a tiny size: a row per variant and thread count, raw the reference."""
    sys.path.insert(0, os.path.join(ROOT, "benchmarks"))
    from native_threads import main
    js = tmp_path / "t.json"
    assert main(["kuka_iiwa14/sphere", "--batch", "2", "--threads", "1", "2", "--repeats", "1",
                 "--variants", "plain-fresh", "evaluation", "--json", str(js)]) == 0
    rows = {(r["variant"], r["threads"]): r for r in json.load(open(js))}
    assert set(rows) == {(v, t) for v in ("plain", "plain-fresh", "evaluation") for t in (1, 2)}
    assert all(r["ratio_to_plain"] == 1.0 for (v, _), r in rows.items() if v == "plain")
    assert all(r["speedup_over_first_threads"] == 1.0 for (_, t), r in rows.items() if t == 1)
    assert all(r["median_s"] > 0 and len(r["round_s"]) == 1 and r["steps"] > 0 for r in rows.values())


def test_sensor_split_runs_tiny(tmp_path):
    """The sensor-cost benchmark at a tiny size on the mug: all ten lean sensors, none, and each of the
    four groups dropped in turn, no sensors the reference."""
    sys.path.insert(0, os.path.join(ROOT, "benchmarks"))
    from sensor_split import main
    js = tmp_path / "s.json"
    assert main(["kuka_iiwa14/mug", "--batch", "2", "--steps", "3", "--repeats", "1", "--json", str(js)]) == 0
    rows = {r["variant"]: r for r in json.load(open(js))}
    assert {k: r["sensors"] for k, r in rows.items()} == {
        "all": 10, "none": 0, "all but frame": 8, "all but hand-object": 6, "all but support": 7, "all but self": 9}
    assert rows["none"]["none_over_variant"] == 1.0 and all(r["steps"] == 3 and len(r["round_s"]) == 1 for r in rows.values())


def test_solver_fidelity_neighbours(tmp_path):
    """The fidelity benchmark with neighbours of the good grasp: the reference itself as the variant
    keeps every outcome and moves nothing, and a 2/4 solver (which loses this grasp) is reported as
    differing, with the counts in its row adding up."""
    sys.path.insert(0, os.path.join(ROOT, "benchmarks"))
    from solver_fidelity import main
    js = tmp_path / "f.json"
    assert main(["--variant", "20/10", "--variant", "2/4", "--fixtures", "kuka_iiwa14/cube", "--neighbours", "3",
                 "--sigma", "0.01", "--json", str(js)]) == 0
    ref, cheap = json.load(open(js))
    assert ref["same"] and ref["good_kept"] and ref["b1_shift_mm"] == 0 and ref["b1_median_shift_mm"] == 0
    assert ref["neighbours"] == ref["neighbours_same"] == 3 and ref["reference_successes"] == ref["variant_successes"]
    assert not cheap["same"] and not cheap["good_kept"] and cheap["b1_shift_mm"] > 10
    assert cheap["neighbours_same"] <= 3 and cheap["reference_successes"] == ref["reference_successes"]
    with pytest.raises(SystemExit):
        main(["--variant", "6/6", "--fixtures", "kuka_iiwa14/teapot"])


@pytest.mark.slow
@pytest.mark.timeout(600)
def test_mjx_budget_runs_tiny(tmp_path):
    """The MJX contact-budget benchmark at a tiny size: both variants timed at the solver caps asked for,
    the budget's world smaller."""
    sys.path.insert(0, os.path.join(ROOT, "benchmarks"))
    from mjx_budget import main
    js = tmp_path / "b.json"
    assert main(["--scenes", "kuka_iiwa14/sphere", "--batches", "2", "--steps", "3", "--repeats", "1", "--solver", "6", "6",
                 "--json", str(js)]) == 0
    rows = {r["variant"]: r for r in json.load(open(js))}
    assert set(rows) == {"budget", "none"} and {r["solver"] for r in rows.values()} == {"6/6"}
    assert rows["budget"]["contact_slots"] < rows["none"]["contact_slots"]
    assert rows["budget"]["constraint_rows"] < rows["none"]["constraint_rows"]
    assert rows["none"]["speedup_over_none"] == 1.0 and rows["budget"]["steps_per_s"] > 0


@pytest.fixture(scope="module")
def run_with_repertoire(tmp_path_factory):
    """A run directory whose repertoire holds the committed Kuka + cube grasp fixture."""
    from helpers import FIXTURES
    from nsmbs_jax.runs import repertoire
    d = tmp_path_factory.mktemp("rep")
    g = np.array([FIXTURES["kuka_iiwa14/cube"]["good"]], np.float32)
    json.dump({"robot": "kuka_iiwa14", "object": "cube", "interpolation": "cubic", "threads": 2}, open(d / "config.json", "w"))
    repertoire.append_chunk(str(d / "repertoire.npz"), 0, 0, dict(genome=g, b3=np.zeros((1, 3)), b4=np.zeros((1, 4)),
                            seed=np.zeros(1, np.int32), generation=np.zeros(1, np.int32), energy=np.zeros(1), style=np.zeros(1, np.int8),
                            variant=np.zeros(1, np.int16)))
    return d


def test_export(run_with_repertoire, tmp_path):
    from nsmbs_jax.report.replay import export
    out = str(tmp_path / "ds.npz")
    export(str(run_with_repertoire), out, stride=50)
    d = np.load(out)
    n_s = d["t"].shape[0]
    assert d["joint_targets"].shape == (1, n_s, 7) and d["ee_pos"].shape == (1, n_s, 3) and d["ee_quat"].shape == (1, n_s, 4)
    assert d["object_pos"][0, -1, 2] > d["object_pos"][0, 0, 2] + 0.05  # the exported grasp lifts the cube
    assert list(d["joint_names"]) == ["J0", "J1", "J2", "J3", "J4", "J5", "J6"]


def test_replay_png_strip(run_with_repertoire, tmp_path):
    """Needs a system renderer (OSMesa or EGL): skipped, with the reason, where there is none."""
    from helpers import skip_without_renderer
    skip_without_renderer()
    from PIL import Image

    from nsmbs_jax.cli import main
    out = str(tmp_path / "strip.png")
    assert main(["replay", str(run_with_repertoire), "--index", "0", "--fps", "1", "-o", out]) == 0
    im = np.asarray(Image.open(out))
    assert im.shape[0] == 480 and im.shape[1] == 640 * 8 and im.std() > 5
    assert main(["replay", str(run_with_repertoire), "--index", "5", "-o", out]) == 2


def test_replay_and_export_use_the_runs_physics_options():
    """A run made with other solver caps or sleeping is replayed and exported with them; a config.json
    from before the caps were stored gets the reference 20/10, and one from before ``sleep`` was
    stored runs without sleeping, as that run did."""
    from nsmbs_jax.report.replay import scene_options as _scene_options
    from nsmbs_jax.scenes import SceneOptions
    assert _scene_options({"iterations": 6, "ls_iterations": 6, "sleep": True}) == SceneOptions(iterations=6, ls_iterations=6)
    assert _scene_options({"sleep": False}) == SceneOptions(sleep=False)
    assert _scene_options({"robot": "baxter"}) == SceneOptions(sleep=False, gripper_slot=3)  # the cube's reference slot


def test_contacts_over_run_tiny(tmp_path):
    """The contacts/solver profile of a run's checkpointed populations: a row per kept checkpoint, one
    episode per seed; the good Kuka + cube grasp touches the object and the start pose does not."""
    sys.path.insert(0, os.path.join(ROOT, "benchmarks"))
    from contacts_over_run import episode_profile, main
    from helpers import FIXTURES
    from nsmbs_jax.errors import InputError
    from nsmbs_jax.evaluate import make_evaluator
    from nsmbs_jax.runs import RunConfig, run
    from nsmbs_jax.scenes import awake
    from nsmbs_jax.search import SearchConfig
    import mujoco

    d = str(tmp_path / "run")
    run(RunConfig(robot="kuka_iiwa14", object="cube", seeds=2, generations=2, checkpoint_every=1, threads=2,
                  search=SearchConfig(mu=4, lam=2, k=2, archive_size=10, archive_add=1)), d, progress=False)
    js = tmp_path / "c.json"
    assert main([d, "--generations", "0", "2", "--per-seed", "1", "--json", str(js)]) == 0
    rows = json.load(open(js))
    assert [r["generation"] for r in rows] == [0, 2] and all(r["episodes"] == 2 for r in rows)
    assert all(r["nefc_mean"] >= r["ncon_mean"] > 0 and r["niter_batch_max_mean"] >= r["niter_mean"] for r in rows)
    with pytest.raises(InputError, match=r"no checkpoint for generation\(s\) \[7\]"):
        main([d, "--generations", "7"])

    ev = make_evaluator("kuka_iiwa14", "cube", "native", threads=1)
    sc = ev.scene
    m = awake(sc.model)
    ctrl, _ = ev.controls(np.array([FIXTURES["kuka_iiwa14/cube"]["good"]], np.float32))
    ncon, nefc, niter, touch = episode_profile(m, mujoco.MjData(m), sc.start_key, np.asarray(ctrl[0], np.float64), sc)
    assert touch.mean() > 0.1 and not touch[0] and (ncon[touch > 0] > 0).all() and (nefc >= ncon).all()


@pytest.mark.slow
def test_contacts_over_run_warp_engine():
    """``--engine warp`` counts with the warp backend's own MuJoCo Warp data on Warp's CPU device: on the
    Kuka + cube fixtures it sees the C replay's contacts (the good grasp touches the cube from the same
    step, for the same share of the episode; the near miss never does) and at least one solver iteration
    wherever there are constraint rows."""
    pytest.importorskip("warp", reason="needs warp-lang (in the test extra)")
    sys.path.insert(0, os.path.join(ROOT, "benchmarks"))
    from contacts_over_run import episode_profile, warp_profile
    from helpers import FIXTURES
    from nsmbs_jax.evaluate import make_evaluator
    from nsmbs_jax.scenes import awake
    import mujoco

    ev = make_evaluator("kuka_iiwa14", "cube", "native", threads=1)
    sc = ev.scene
    m = awake(sc.model)
    f = FIXTURES["kuka_iiwa14/cube"]
    ctrl = np.asarray(ev.controls(np.array([f["good"], f["near_miss"]], np.float32))[0])
    ncon, nefc, niter, touch = warp_profile(sc, ctrl)
    assert ncon.shape == touch.shape == ctrl.shape[:2]
    assert (nefc >= ncon).all() and (niter[nefc > 0] >= 1).all()
    c_touch = episode_profile(m, mujoco.MjData(m), sc.start_key, ctrl[0].astype(np.float64), sc)[3]
    assert touch[0].mean() > 0.1 and abs(touch[0].mean() - c_touch.mean()) < 0.02
    assert abs(int(np.argmax(touch[0] > 0)) - int(np.argmax(c_touch > 0))) <= 5
    assert not touch[1].any()


@pytest.mark.slow
def test_warp_parity_tiny(tmp_path):
    """The warp/native parity benchmark on the Kuka + cube fixtures alone (Warp's CPU device): the good
    grasp and the near miss keep native's outcomes with the object within 5 mm, its row names the
    collider it ran, and an unknown fixture is a one-line error."""
    pytest.importorskip("warp", reason="needs warp-lang (in the test extra)")
    sys.path.insert(0, os.path.join(ROOT, "benchmarks"))
    from warp_parity import main
    from nsmbs_jax.errors import InputError
    js = tmp_path / "p.json"
    assert main(["--fixtures", "kuka_iiwa14/cube", "--neighbours", "0", "--json", str(js)]) == 0
    (row,) = json.load(open(js))
    assert row["box_box"] == "primitive" and row["episodes"] == 2 and row["flips"] == 0
    assert row["native_success"] == [True, False] and max(row["b1_diff_mm"]) < 5
    with pytest.raises(InputError, match="no fixture kuka_iiwa14/teapot"):
        main(["--fixtures", "kuka_iiwa14/teapot"])


def _campaign(*args):
    return subprocess.run([sys.executable, os.path.join(ROOT, "experiments", "campaign.py"), *map(str, args)],
                          capture_output=True, text=True, cwd=os.path.join(ROOT, "experiments"))


def _folder_bytes(d):
    """Every file of a run folder but its timing (and its checkpoints: compared by what they restore)."""
    out = {}
    for f in ("summary.json", "metrics.jsonl", "repertoire.npz", "config.json"):
        p = os.path.join(d, f)
        if os.path.exists(p):
            out[f] = open(p, "rb").read() if f != "config.json" else {k: v for k, v in json.load(open(p)).items() if k != "versions"}
    return out


@pytest.mark.slow
@pytest.mark.timeout(1500)
def test_campaign_window_travels_in_parts_and_continues_exactly(tmp_path):
    """A window cut short after one generation, its runs packed into parts of about 10 KiB, unpacked in
    another folder and continued there by two campaigns of different conditions: every run ends with
    the records of the uninterrupted campaign, and the experiment's report comes with the last one."""
    from nsmbs_jax.runs import checkpoint
    base = ["--experiments", "multi_robot", "--quick", "--backend", "native", "--threads", "2"]
    r = _campaign("run", "--out", tmp_path / "whole", *base)
    assert r.returncode == 0, r.stderr[-2000:]
    r = _campaign("run", "--out", tmp_path / "window", *base, "--at-most", 1)
    assert r.returncode == 0, r.stderr[-2000:]
    st = _campaign("status", "--out", tmp_path / "window").stdout
    assert st.count("multi_robot") == 3 and "done" not in st, st
    r = _campaign("pack", "--out", tmp_path / "window", "--parts", tmp_path / "parts", "--part-mb", 0.01)
    assert r.returncode == 0, r.stderr
    manifest = json.load(open(tmp_path / "parts" / "manifest.json"))
    assert len(manifest["parts"]) >= 2 and all(p["bytes"] <= 0.01 * 2**20 for p in manifest["parts"])
    r = _campaign("unpack", "--parts", tmp_path / "parts", "--out", tmp_path / "later")
    assert r.returncode == 0, r.stderr
    for d in (tmp_path / "later" / "multi_robot").iterdir():
        if (d / "checkpoints").is_dir():
            assert len(checkpoint.available(str(d / "checkpoints"))) == 1  # only the newest travelled
    r = _campaign("run", "--out", tmp_path / "later", *base, "--cells", "baxter-mug-nsmbs")
    assert r.returncode == 0, r.stderr[-2000:]
    st = _campaign("status", "--out", tmp_path / "later").stdout
    assert st.count("done") == 1 and "baxter-mug-nsmbs" in st.split("done")[0], st
    assert not (tmp_path / "later" / "multi_robot" / "report").exists()  # two conditions still unfinished
    r = _campaign("run", "--out", tmp_path / "later", *base, "--cells", "pepper-mug-nsmbs", "kuka_iiwa14-mug-nsmbs")
    assert r.returncode == 0, r.stderr[-2000:]
    assert _campaign("status", "--out", tmp_path / "later").stdout.count("done") == 3
    for d in sorted((tmp_path / "whole" / "multi_robot").iterdir()):
        if (d / "config.json").exists():
            assert _folder_bytes(str(d)) == _folder_bytes(str(tmp_path / "later" / "multi_robot" / d.name)), d.name
    assert (tmp_path / "later" / "multi_robot" / "report" / "table.md").exists()


def test_campaign_bad_input_is_one_line(tmp_path):
    r = _campaign("run", "--out", tmp_path, "--experiments", "nonsense")
    assert r.returncode == 2 and r.stderr.count("\n") == 1 and "unknown experiment nonsense" in r.stderr
    r = _campaign("run", "--out", tmp_path, "--experiments", "multi_robot", "--cells", "baxter-teapot-nsmbs")
    assert r.returncode == 2 and r.stderr.count("\n") == 1 and "no condition baxter-teapot-nsmbs in multi_robot" in r.stderr
    r = _campaign("unpack", "--parts", tmp_path / "none", "--out", tmp_path / "x")
    assert r.returncode == 2 and "has no manifest.json" in r.stderr
    (tmp_path / "p").mkdir()
    (tmp_path / "p" / "campaign.tar.gz.000").write_bytes(b"abc")
    (tmp_path / "p" / "manifest.json").write_text(json.dumps({"parts": [{"name": "campaign.tar.gz.000", "bytes": 3,
                                                                         "sha256": "0" * 64}], "sha256": "0" * 64}))
    r = _campaign("unpack", "--parts", tmp_path / "p", "--out", tmp_path / "x")
    assert r.returncode == 2 and "does not match its SHA-256" in r.stderr and not (tmp_path / "x").exists()


def _styles_friction():
    sys.path.insert(0, os.path.join(ROOT, "experiments"))
    import styles_friction
    return styles_friction


def test_styles_friction_replays_a_mug_grasp_that_a_slippery_hand_drops(tmp_path):
    """Pepper + mug's fixture grasp, in its own style: held as the scene is built, dropped when the hand
    links have a fiftieth of Bullet's default friction; bad input is one line and exit code 2."""
    from helpers import evaluator, fixture_genomes
    from nsmbs_jax.runs import repertoire
    sf = _styles_friction()
    g = fixture_genomes("pepper/mug")[:1].astype(np.float32)
    out = evaluator("pepper", "mug", "native")(g)
    assert bool(out.success[0]) and int(out.style[0]) > 0
    d = tmp_path / "run"
    d.mkdir()
    json.dump({"robot": "pepper", "object": "mug", "interpolation": "cubic", "threads": 2}, open(d / "config.json", "w"))
    repertoire.append_chunk(str(d / "repertoire.npz"), 0, 0, dict(
        genome=g, b3=np.zeros((1, 3)), b4=np.zeros((1, 4)), seed=np.zeros(1, np.int32), generation=np.array([9], np.int32),
        energy=np.ones(1), style=np.array([int(out.style[0])], np.int8), variant=np.zeros(1, np.int16)))
    assert sf.main([str(d), "--link-friction", "0.01", "--threads", "2"]) == 0
    rows = json.load(open(d / "styles_friction.json"))["rows"]
    assert [(r["friction"], r["n"], r["success"], r["same_style"]) for r in rows] == [("as built", 1, 1, 1), ("link 0.01", 1, 0, 0)]
    assert rows[1]["contact_friction"] == pytest.approx(0.5 * 0.01)
    assert "| link 0.01 | 0.005 |" in open(d / "styles_friction.md").read()
    r = subprocess.run([sys.executable, os.path.join(ROOT, "experiments", "styles_friction.py"), str(d), "--per-style", "0"],
                       capture_output=True, text=True)
    assert r.returncode == 2 and r.stderr.count("\n") == 1 and "--per-style must be positive" in r.stderr


def test_collision_hulls_finds_our_own_primitives_in_a_mesh_of_them(tmp_path):
    """A reference URDF whose l_wrist mesh is our palm's boxes (one .obj group each, as V-HACD writes
    its parts) and whose LForeArm mesh is an .stl of a box inside our capsule: the palm overlaps ours
    all but completely, the forearm by the box's share of the capsule, and the volumes are the boxes'."""
    import mujoco
    sys.path.insert(0, os.path.join(ROOT, "benchmarks"))
    from collision_hulls import compare
    from nsmbs_jax.scenes import build_scene
    m = build_scene("pepper", "cube").model
    body = m.body("l_wrist").id
    corners = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)], float)
    lines, volume = [], 0.0
    for k, g in enumerate(np.flatnonzero(m.geom_bodyid == body)):
        assert m.geom_type[g] == mujoco.mjtGeom.mjGEOM_BOX and np.allclose(m.geom_quat[g], [1, 0, 0, 0])
        lines.append(f"o part_{k}")
        lines += [f"v {x:.6f} {y:.6f} {z:.6f}" for x, y, z in m.geom_pos[g] + corners * m.geom_size[g]]
        volume += 8 * np.prod(m.geom_size[g]) * 1e6
    (tmp_path / "palm.obj").write_text("\n".join(lines) + "\n")
    fore = np.flatnonzero(m.geom_bodyid == m.body("LForeArm").id)[0]
    r, h = m.geom_size[fore][:2]
    R = np.zeros(9)
    mujoco.mju_quat2Mat(R, m.geom_quat[fore])
    half = np.array([r / np.sqrt(2), r / np.sqrt(2), h])  # a box inside the capsule, in its frame
    tri = np.array([m.geom_pos[fore] + R.reshape(3, 3) @ (c * half) for c in corners])
    rec = np.zeros(12, dtype=[("n", "<3f4"), ("v", "<9f4"), ("a", "<u2")])
    rec["v"][:, :] = np.resize(tri, (36, 3)).reshape(12, 9)  # the hull of these points is the box
    (tmp_path / "fore.stl").write_bytes(b"\0" * 80 + np.uint32(12).tobytes() + rec.tobytes())
    (tmp_path / "ref.urdf").write_text(
        '<robot name="r"><link name="l_wrist"><collision><geometry><mesh filename="palm.obj"/></geometry>'
        '</collision></link><link name="LForeArm"><collision><origin xyz="0 0 0" rpy="0 0 0"/><geometry>'
        '<mesh filename="fore.stl" scale="1 1 1"/></geometry></collision></link></robot>')
    rows = {r["link"]: r for r in compare("pepper", str(tmp_path / "ref.urdf"), n=60_000)}
    palm, arm = rows["l_wrist"], rows["LForeArm"]
    assert palm["parts"] == len(lines) // 9 and palm["iou"] > 0.97 and palm["covered"] > 0.98
    assert palm["theirs_cm3"] == pytest.approx(volume, rel=0.05)
    capsule = (np.pi * r * r * 2 * h + 4 / 3 * np.pi * r ** 3) * 1e6
    assert arm["covered"] > 0.98 and arm["iou"] == pytest.approx(8 * np.prod(half) * 1e6 / capsule, abs=0.05)


def test_reference_states_of_a_known_grasp_and_its_near_miss(tmp_path):
    """`states` ends Pepper's known cube grasp with the cube in the hand, pressed by it and lifted off
    its rest, and the near miss (the hand never closes) with no grasp; joints and poses as the run has them."""
    fx = json.load(open(os.path.join(ROOT, "tests", "fixtures", "grasps.json")))["pepper/cube"]
    np.save(tmp_path / "g.npy", np.array([fx["good"], fx["near_miss"]]))
    out = tmp_path / "st.json"
    subprocess.run([sys.executable, os.path.join(ROOT, "benchmarks", "reference_side_by_side.py"), "states", "--robot",
                    "pepper", "--object", "cube", "-g", str(tmp_path / "g.npy"), "--interpolation", "cubic", "-o", str(out)],
                   check=True, cwd=ROOT)
    st = json.load(open(out))
    good, miss = st["rows"]
    assert (good["success"], miss["success"]) == (True, False) and st["hand_link"] == "l_wrist"
    assert good["hand_object_normal_n"] > 1.0
    assert good["object"][0][2] > st["object_rest"][0][2] + 0.01
    assert {"HipRoll", "LWristYaw", "LFinger11", "LThumb2"} <= set(good["q"])


def test_grasp_levers_keep_a_known_grasp_as_it_is_and_lose_it_without_finger_torque(tmp_path):
    """Pepper's known cube grasp survives the baseline replay and no replay with the hand's torque caps
    at zero, alone or joined to another lever; a lever leaves the shared scene model as it found it, and
    an unknown one is one line, exit 2."""
    from nsmbs_jax.errors import InputError
    sys.path.insert(0, os.path.join(ROOT, "benchmarks"))
    import grasp_levers
    from nsmbs_jax.evaluate import make_evaluator
    fx = json.load(open(os.path.join(ROOT, "tests", "fixtures", "grasps.json")))["pepper/cube"]
    g = np.array([fx["good"]])
    caps = make_evaluator("pepper", "cube", "native", threads=1)._native.sim_model.actuator_forcerange.copy()
    kept = grasp_levers.replay("pepper", "cube", [g], ["baseline", "finger torque x0", "baseline",
                                                        "elliptic cone + finger torque x0"], threads=1)
    assert kept == {"baseline": [1], "finger torque x0": [0], "elliptic cone + finger torque x0": [0]}
    np.testing.assert_array_equal(make_evaluator("pepper", "cube", "native", threads=1)._native.sim_model.actuator_forcerange, caps)
    np.save(tmp_path / "g.npy", g)
    r = subprocess.run([sys.executable, os.path.join(ROOT, "benchmarks", "grasp_levers.py"), "--robot", "pepper",
                        "--object", "cube", "-g", str(tmp_path / "g.npy"), "--levers", "no such lever"],
                       capture_output=True, text=True, cwd=ROOT)
    assert r.returncode == 2 and r.stderr.count("\n") == 1 and "unknown lever 'no such lever'" in r.stderr
    with pytest.raises(InputError, match="unknown lever 'stiffer'"):
        grasp_levers.replay("pepper", "cube", [g], ["baseline + stiffer"], threads=1)


def test_grasp_levers_fingertip_caps_and_the_reference_split(tmp_path):
    """The fingertip lever caps only Kuka's two tip joints, at Bullet's stall torque; with --reference each
    lever's grasps split into both / ours only / the reference's only, and a reference of another length
    is one line, exit 2."""
    import mujoco
    sys.path.insert(0, os.path.join(ROOT, "benchmarks"))
    import grasp_levers
    from nsmbs_jax.evaluate import make_evaluator
    ev = make_evaluator("kuka_iiwa14", "mug", "native", threads=1)
    m = ev._native.sim_model
    before = m.actuator_forcerange.copy()
    grasp_levers.LEVERS["fingertip torque as the reference's stall"](m, ev.scene)
    names = [mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_JOINT, m.actuator_trnid[i, 0]) for i in range(m.nu)]
    for i, n in enumerate(names):
        want = (-0.636, 0.636) if n in ("left_base_tip_joint", "right_base_tip_joint") else tuple(before[i])
        np.testing.assert_allclose(m.actuator_forcerange[i], want, rtol=1e-9)
    m.actuator_forcerange[:] = before
    fx = json.load(open(os.path.join(ROOT, "tests", "fixtures", "grasps.json")))["kuka_iiwa14/mug"]
    np.save(tmp_path / "g.npy", np.array([fx["good"], fx["near_miss"]]))
    got = grasp_levers.outcomes("kuka_iiwa14", "mug", [np.load(tmp_path / "g.npy")], ["baseline"], threads=1)
    np.testing.assert_array_equal(got["baseline"][0], [True, False])
    json.dump({"episodes": [{"grasped": False}, {"grasped": True}]}, open(tmp_path / "ref.json", "w"))
    cmd = [sys.executable, os.path.join(ROOT, "benchmarks", "grasp_levers.py"), "--robot", "kuka_iiwa14", "--object", "mug",
           "-g", str(tmp_path / "g.npy"), "--levers", "baseline", "--threads", "1", "-o", str(tmp_path / "lev.json")]
    r = subprocess.run(cmd + ["--reference", str(tmp_path / "ref.json")], capture_output=True, text=True, cwd=ROOT)
    assert r.returncode == 0, r.stderr
    assert "| baseline | 1 (0/1/1) |" in r.stdout
    doc = json.load(open(tmp_path / "lev.json"))
    assert doc["both_ours_only_reference_only"] == {"baseline": [[0, 1, 1]]} and doc["reference"] == [1]
    json.dump({"episodes": [{"grasped": False}]}, open(tmp_path / "short.json", "w"))
    r = subprocess.run(cmd + ["--reference", str(tmp_path / "short.json")], capture_output=True, text=True, cwd=ROOT)
    assert r.returncode == 2 and r.stderr.count("\n") == 1 and "another number of episodes" in r.stderr
