"""Runs: run directory format, exact resume (interrupt, kill -9, corrupt checkpoint), bad config, report."""
import dataclasses
import json
import os
import shutil

import jax
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from nsmbs_jax.errors import InputError
from nsmbs_jax.runs import RunConfig, checkpoint, run
from nsmbs_jax.runs.repertoire import load_repertoire
from nsmbs_jax.scenes import ROBOTS, SceneOptions, sleeps
from nsmbs_jax.search import SearchConfig


def small(backend="native", **kw):
    base = dict(robot="kuka_iiwa14", object="gamepad", seeds=2, generations=4, checkpoint_every=2, threads=2,
                backend=backend, search=SearchConfig(mu=12, lam=6, k=3, archive_size=50, archive_add=3))
    base.update(kw)
    return RunConfig(**base)


def contents(d):
    """Summary, metrics, repertoire and the newest checkpoint's tree (search state and host counts).
    The state matters: a short run that finds no grasp has an empty repertoire and metrics that
    only count evaluations, which a resume from the wrong state would still match."""
    with open(os.path.join(d, "summary.json")) as fh:
        s = json.load(fh)
    with open(os.path.join(d, "metrics.jsonl")) as fh:
        m = fh.read()
    ck = os.path.join(d, "checkpoints")
    return s, m, load_repertoire(os.path.join(d, "repertoire.npz")), checkpoint.load(ck, checkpoint.available(ck)[-1])


def same(a, b):
    assert a[0] == b[0]
    assert a[1] == b[1]
    for k in a[2]:
        np.testing.assert_array_equal(a[2][k], b[2][k])
    sa, sb = jax.tree_util.tree_leaves_with_path(a[3]), jax.tree_util.tree_leaves_with_path(b[3])
    assert [p for p, _ in sa] == [p for p, _ in sb]
    for (p, x), (_, y) in zip(sa, sb):
        np.testing.assert_array_equal(x, y, err_msg=jax.tree_util.keystr(p))


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    d = str(tmp_path_factory.mktemp("ref") / "run")
    run(small(), d, progress=False)
    return d


def test_run_directory_format(reference):
    for f in ("config.json", "metrics.jsonl", "summary.json", "repertoire.npz", "checkpoints"):
        assert os.path.exists(os.path.join(reference, f)) or f == "repertoire.npz"
    cfg = json.load(open(os.path.join(reference, "config.json")))
    assert cfg["backend"] == "native" and cfg["versions"]["mujoco"] and cfg["search"]["mu"] == 12
    lines = [json.loads(x) for x in open(os.path.join(reference, "metrics.jsonl"))]
    assert len(lines) == 2 * 5  # 2 seeds x generations 0..4
    for k in ("seed", "generation", "evaluations", "successes", "coverage", "sample_efficiency"):
        assert k in lines[0]
    last = [x for x in lines if x["generation"] == 4]
    assert all(x["evaluations"] == 12 + 4 * 6 for x in last)
    s = json.load(open(os.path.join(reference, "summary.json")))
    assert s["complete"] and len(s["seeds"]) == 2 and "successful_run_rate" in s["aggregate"]
    assert all(k in s["seeds"][0] for k in ("successes", "coverage", "sample_efficiency", "first_success_generation"))
    (tm,) = [json.loads(x) for x in open(os.path.join(reference, "timing.jsonl"))]
    assert (tm["from_generation"], tm["to_generation"], tm["runs"], tm["backend"]) == (0, 4, 2, "native")
    assert tm["evaluations"] == 2 * 4 * 6  # generation 0 counts as start-up
    assert tm["startup_s"] > 0 and tm["search_s"] > 0 and tm["evaluations_per_s"] == tm["evaluations"] / tm["search_s"]
    assert 0 < tm["steady_s_per_generation"] < tm["search_s"]  # native: one generation a chunk, 3 after the first
    assert 0 < tm["bookkeeping_s"] < tm["search_s"]
    assert [n for n, _ in tm["chunk_seconds"]] == [1, 1, 1, 1] and sum(t for _, t in tm["chunk_seconds"]) < tm["search_s"]
    cfg = json.load(open(os.path.join(reference, "config.json")))
    assert tm["versions"] == cfg["versions"] and tm["versions"]["mujoco"] == __import__("mujoco").__version__


@pytest.mark.slow
def test_generation_touched_counts_each_seeds_touching_episodes(tmp_path):
    """``generation_touched`` in metrics.jsonl: at generation 0 (the initial population, which is the
    population in checkpoint 0) it equals the touches counted by evaluating that population's genomes
    again, seed by seed; later generations count at most lam children. Pepper touches the cube in
    about half of its random episodes, so the counts are neither all zero nor all full."""
    from nsmbs_jax.evaluate import make_evaluator
    d = str(tmp_path / "run")
    run(small(robot="pepper", object="cube", generations=2), d, progress=False)
    lines = [json.loads(x) for x in open(os.path.join(d, "metrics.jsonl"))]
    first = {x["seed"]: x["generation_touched"] for x in lines if x["generation"] == 0}
    genomes = np.asarray(checkpoint.load(os.path.join(d, "checkpoints"), 0)["state"]["pop"]["genomes"])
    ev = make_evaluator("pepper", "cube", "native", threads=2)
    again = {seed: int(np.asarray(ev(genomes[seed]).touched).sum()) for seed in (0, 1)}
    assert first == again and all(0 < n < 12 for n in again.values())
    assert all(0 <= x["generation_touched"] <= 6 for x in lines if x["generation"] > 0)
    # nsmbs report's curve of it: each later generation's touches over its 6 children, seed by seed
    from nsmbs_jax.report.figures import load_run, report
    want = {(0, x["seed"]): {} for x in lines}
    for x in lines:
        if x["generation"] > 0:
            want[0, x["seed"]][x["generation"]] = x["generation_touched"] / 6
    assert load_run(d)["touch_curves"] == want
    assert any(p.endswith("touched_per_generation.png") for p in report([d], str(tmp_path / "rep")))
    # nsmbs clauses on the same run: generation 0's population (12 a seed), touched as counted above
    from nsmbs_jax.cli import main
    from nsmbs_jax.report.clauses import population_clauses
    res = population_clauses(d, generation=0, threads=2)
    assert res["generation"] == 0 and list(res["seeds"]) == [0, 1]
    assert {s: round(12 * v["touched"]) for s, v in res["seeds"].items()} == first
    assert all(0 <= v <= 1 for row in res["seeds"].values() for v in row.values())
    js = tmp_path / "clauses.json"
    assert main(["clauses", d, "--json", str(js)]) == 0 and json.load(open(js))["generation"] == 2
    with pytest.raises(InputError, match="has no checkpoint of generation 1 \\(it has 0, 2\\)"):
        population_clauses(d, generation=1)
    with pytest.raises(InputError, match="is not a run directory"):
        population_clauses(str(tmp_path))


def test_interrupt_then_resume_is_exact(reference, tmp_path):
    d = str(tmp_path / "run")
    run(small(), d, progress=False, at_most=1)  # as Ctrl-C after one generation
    assert not json.load(open(os.path.join(d, "summary.json")))["complete"]
    run(None, d, resume=True, progress=False)
    same(contents(reference), contents(d))
    spans = [(x["from_generation"], x["to_generation"], x["evaluations"]) for x in map(json.loads, open(os.path.join(d, "timing.jsonl")))]
    assert spans == [(0, 1, 12), (1, 4, 36)]  # one line per call


def test_kill_between_checkpoints_then_resume_is_exact(reference, tmp_path):
    d = str(tmp_path / "run")
    run(small(), d, progress=False, at_most=3)
    shutil.rmtree(os.path.join(d, "checkpoints", "0000003"))  # as kill -9: gen 3 written, never checkpointed
    s = run(None, d, resume=True, progress=False)
    assert s["complete"] and s["generations"] == 4
    same(contents(reference), contents(d))


def test_killed_before_first_checkpoint_starts_over(reference, tmp_path, capsys):
    """kill -9 during the initial evaluation: config.json and some records exist, no checkpoint."""
    d = str(tmp_path / "run")
    run(small(), d, progress=False, at_most=2)
    shutil.rmtree(os.path.join(d, "checkpoints"))
    with open(os.path.join(d, "metrics.jsonl"), "a") as fh:
        fh.write('{"seed": 0, "genera')  # a torn line as well
    s = run(None, d, resume=True, progress=False)
    assert "starting the run over from generation 0" in capsys.readouterr().err
    assert s["complete"] and s["generations"] == 4
    same(contents(reference), contents(d))


def test_sweep_continues_a_directory_left_with_only_its_config(reference, tmp_path):
    """What experiments/ scripts meet after a kill during a run's first evaluation."""
    from nsmbs_jax import sweep
    d = tmp_path / "sweep" / "kuka_iiwa14-gamepad-nsmbs"
    d.mkdir(parents=True)
    shutil.copy(os.path.join(reference, "config.json"), d / "config.json")
    (s,) = sweep([small()], str(tmp_path / "sweep"), progress=False)
    assert s["complete"]
    same(contents(reference), contents(str(d)))


def test_sweep_extends_a_shorter_run_and_refuses_another_config(reference, tmp_path):
    """Re-running an experiment with more generations continues each run to them, as ``nsmbs resume
    --generations`` would; a folder holding another configuration's run is named in a one-line error
    before anything runs, and is left as it was."""
    from nsmbs_jax import sweep
    d = tmp_path / "sweep" / "kuka_iiwa14-gamepad-nsmbs"
    shutil.copytree(reference, d)
    before = contents(str(d))
    for bad, field in ((small(seeds=3), "seeds"), (small(search=SearchConfig(mu=12, lam=6, k=4, archive_size=50,
                                                                                 archive_add=3)), "search")):
        with pytest.raises(InputError, match=f"holds a run of another configuration \\({field} differ"):
            sweep([small(generations=6), bad] if field == "search" else [bad], str(tmp_path / "sweep"), progress=False)
        same(before, contents(str(d)))
    (s,) = sweep([small(generations=6)], str(tmp_path / "sweep"), progress=False)
    assert s["generations"] == 6 and s["complete"]
    e = str(tmp_path / "direct")
    shutil.copytree(reference, e)
    run(None, e, resume=True, generations=6, progress=False)
    same(contents(e), contents(str(d)))
    (s,) = sweep([small(generations=2)], str(tmp_path / "sweep"), progress=False)  # fewer: the run as it is
    assert s["generations"] == 6


def test_corrupt_checkpoint_falls_back(reference, tmp_path, capsys):
    d = str(tmp_path / "run")
    run(small(), d, progress=False, at_most=3)
    ck = os.path.join(d, "checkpoints", "0000003")
    for root, _, files in os.walk(ck):
        for f in files:
            with open(os.path.join(root, f), "wb") as fh:
                fh.write(b"garbage")
    run(None, d, resume=True, progress=False)
    err = capsys.readouterr().err
    assert "corrupt or partial" in err and err.count("\n") >= 1
    same(contents(reference), contents(d))


def test_resume_extends_generations(reference, tmp_path):
    d = str(tmp_path / "run")
    shutil.copytree(reference, d)
    s = run(None, d, resume=True, generations=6, progress=False)
    assert s["generations"] == 6 and s["complete"]


def test_resume_refuses_another_scene(reference, tmp_path, monkeypatch):
    """A folder begun on other scene facts (here the arm's motor gain) does not continue: one clear
    line; a folder that records no digest continues with a note."""
    from nsmbs_jax.scenes import facts_digest, robots
    cfg = json.load(open(os.path.join(reference, "config.json")))
    assert cfg["scene_digest"] == facts_digest(cfg["robot"], cfg["object"], RunConfig.from_stored(cfg).scene_options())
    d = str(tmp_path / "run")
    shutil.copytree(reference, d)
    spec = robots.ROBOTS[cfg["robot"]]
    monkeypatch.setitem(robots.ROBOTS, cfg["robot"], dataclasses.replace(spec, arm_gain=None))
    with pytest.raises(InputError, match="began on another .* scene"):
        run(None, d, resume=True, generations=6, progress=False)
    monkeypatch.setitem(robots.ROBOTS, cfg["robot"], spec)
    del cfg["scene_digest"]
    json.dump(cfg, open(os.path.join(d, "config.json"), "w"))
    assert run(None, d, resume=True, generations=6, progress=False)["complete"]


@pytest.mark.slow
@pytest.mark.timeout(900)
def test_mjx_resume_is_exact(tmp_path):
    """Interrupted after generation 1 and resumed, an MJX run ends as the uninterrupted one does. A
    small population and the sphere (MJX's box-box collision is its costliest) cut this compile-bound
    test from 398 s (cube, mu 12) to 321 s on a 2-core machine with an empty compile cache."""
    a, b = str(tmp_path / "a"), str(tmp_path / "b")
    cfg = small("mjx", seeds=1, generations=2, checkpoint_every=1, object="sphere",
                search=SearchConfig(mu=6, lam=3, k=2, archive_size=20, archive_add=1))
    run(cfg, a, progress=False)
    run(cfg, b, progress=False, at_most=1)
    s = run(None, b, resume=True, progress=False)
    assert s["complete"] and s["backend"] == "mjx"
    same(contents(a), contents(b))


@pytest.mark.slow
@pytest.mark.timeout(900)
def test_mjx_pack_member_is_the_run_alone(tmp_path):
    """On the jitted path a pack is one compiled program a chunk (asks, one evaluation, tells); on
    the CPU its NSMBS member ends with the bytes of the NSMBS run alone (the configuration of
    test_mjx_resume_is_exact, whose compiles the persistent cache shares)."""
    from nsmbs_jax import sweep
    s = SearchConfig(mu=6, lam=3, k=2, archive_size=20, archive_add=1)
    cfg = small("mjx", seeds=1, generations=2, checkpoint_every=1, object="sphere", search=s)
    other = small("mjx", seeds=1, generations=2, checkpoint_every=1, object="sphere", algo="random",
                  search=dataclasses.replace(s, algo="random"))
    a = str(tmp_path / "a")
    run(cfg, a, progress=False)
    sn, sr = sweep([cfg, other], str(tmp_path / "packed"), progress=False)
    same(contents(a), contents(str(tmp_path / "packed" / "kuka_iiwa14-sphere-nsmbs")))
    assert sr["complete"] and sr["algo"] == "random" and sr["seeds"][0]["evaluations"] == 6 + 2 * 3
    (t,) = map(json.loads, open(tmp_path / "packed" / "kuka_iiwa14-sphere-random" / "timing.jsonl"))
    assert t["packed_with"] == ["kuka_iiwa14-sphere-nsmbs"]


def test_bad_configs_write_nothing(tmp_path, reference):
    d = str(tmp_path / "new")
    for bad in (dict(robot="r2d2"), dict(algo="bogus"), dict(backend="tpu9"), dict(seeds=0), dict(generations=-1),
                dict(iterations=0), dict(ls_iterations=-2)):
        with pytest.raises(InputError):
            run(small(**bad), d, progress=False)
    with pytest.raises(InputError):
        RunConfig(search=SearchConfig(mu=10, k=10))
    assert not os.path.exists(d)
    before = sorted(os.listdir(reference))
    with pytest.raises(InputError, match="--resume"):
        run(small(), reference, progress=False)
    assert sorted(os.listdir(reference)) == before


def test_report(reference, tmp_path):
    from nsmbs_jax.report.figures import report
    paths = report([reference], str(tmp_path / "rep"))
    names = {os.path.basename(p) for p in paths}
    assert {"coverage.png", "sample_efficiency.png", "sample_efficiency_per_generation.png", "touched_per_generation.png",
            "table.md", "table.csv", "per_generation.csv"} <= names
    assert all(os.path.getsize(p) > 100 for p in paths if "stats" not in p)
    assert "No pair" in open(tmp_path / "rep" / "stats.md").read()  # one condition: nothing to compare


def test_report_tests_conditions_against_each_other(reference, tmp_path):
    """Two conditions of two seeds each: a Mann-Whitney row per metric (identical runs: p = 1)."""
    from nsmbs_jax.report.figures import report
    other = tmp_path / "other"
    shutil.copytree(reference, other)
    s = json.load(open(other / "summary.json"))
    s["algo"] = "ns"
    json.dump(s, open(other / "summary.json", "w"))
    report([reference, str(other)], str(tmp_path / "rep"))
    rows = json.load(open(tmp_path / "rep" / "stats.json"))
    assert {r["metric"] for r in rows} >= {"successes", "coverage", "sample_efficiency", "final_generation_sample_efficiency"}
    assert all(r["a"] == "nsmbs" and r["b"] == "ns" and r["n_a"] == r["n_b"] == 2 and r["p_holm"] == 1.0 for r in rows)


def test_report_of_mug_and_other_objects_has_one_set_of_columns(reference, tmp_path):
    """A report over a mug run and a cube run: one table, the style columns empty on the cube."""
    import csv
    from nsmbs_jax.report.figures import report
    mug = tmp_path / "mug"
    shutil.copytree(reference, mug)
    s = json.load(open(mug / "summary.json"))
    s["object"], s["aggregate"]["style_shares"] = "mug", {"handle": 0.25, "in-out": 0.75, "out": 0.0, "in": 0.0}
    json.dump(s, open(mug / "summary.json", "w"))
    report([reference, str(mug)], str(tmp_path / "rep"))
    rows = list(csv.DictReader(open(tmp_path / "rep" / "table.csv")))
    assert len(rows) == 2 and [r["style_in-out_pct"] for r in rows] == ["", "75.0"]


def test_report_keeps_runs_of_different_options_apart(reference, tmp_path):
    """Two runs of one algorithm and scene at different hand frictions: two conditions, each labelled
    with the option in which they differ, never pooled; options they share stay out of the label."""
    import csv
    from nsmbs_jax.report.figures import group_labels, load_run, report
    other = tmp_path / "other"
    shutil.copytree(reference, other)
    cfg = json.load(open(other / "config.json"))
    base_friction = cfg.get("hand_friction")
    cfg["hand_friction"], cfg["threads"] = 0.5, 7  # threads do not make a condition
    json.dump(cfg, open(other / "config.json", "w"))
    labels = group_labels([load_run(reference), load_run(str(other))])
    assert labels == [f"nsmbs\nhand_friction={base_friction}", "nsmbs\nhand_friction=0.5"]
    assert group_labels([load_run(reference), load_run(reference)]) == ["nsmbs", "nsmbs"]
    report([reference, str(other)], str(tmp_path / "rep"))
    rows = list(csv.DictReader(open(tmp_path / "rep" / "table.csv")))
    assert [r["group"] for r in rows] == [l.replace("\n", " ") for l in labels]


def _fake_run(curves, algo="nsmbs", robot="baxter", obj="mug", styles=None, generations=None):
    """A loaded run (``load_run``'s shape) with per-seed curves {generation: share}."""
    seeds = [{"successes": 10 * (i + 1), "coverage": 0.01, "sample_efficiency": 0.1, "first_success_generation": 5 + i,
              "seed": i} for i in range(len(curves))]
    agg = {"style_shares": styles} if styles is not None else {}
    return {"summary": {"algo": algo, "robot": robot, "object": obj, "seeds": seeds, "aggregate": agg,
                        "generations": generations or max(max(c) for c in curves)},
            "curves": {(0, i): c for i, c in enumerate(curves)}, "touch_curves": {}, "robustness": None}


def test_window_efficiency_is_the_plain_mean_over_the_window_and_the_last_generations():
    """The report's "successful children 381-400" and "last 20" columns, against plain loops; a run
    that stops before generation 400 has no window value."""
    from nsmbs_jax.report.figures import window_efficiency
    rng = np.random.default_rng(3)
    long = [{g: float(rng.uniform()) for g in range(0, 451)} for _ in range(3)]
    short = [{g: float(rng.uniform()) for g in range(0, 391)}]
    got = window_efficiency([_fake_run(long), _fake_run(short)])
    want_at = np.mean([np.mean([c[g] for g in range(381, 401)]) for c in long])
    want_end = np.mean([np.mean([c[g] for g in range(g_max - 19, g_max + 1)]) for c, g_max in
                        [(c, 450) for c in long] + [(short[0], 390)]])
    assert got["efficiency_381_400_pct"] == pytest.approx(100 * want_at)
    assert got["efficiency_last_20_pct"] == pytest.approx(100 * want_end)
    assert window_efficiency([_fake_run(short)])["efficiency_381_400_pct"] is None


def test_per_generation_csv_holds_each_generation_every_run_reached(tmp_path):
    """Mean and std over runs per generation (generation 0, the initial population, left out); runs of
    different lengths meet at the shorter."""
    import csv
    from nsmbs_jax.report.figures import write_per_generation
    a = {g: 0.1 * g for g in range(0, 6)}
    b = {g: 0.3 for g in range(0, 4)}
    path = write_per_generation({"nsmbs": [_fake_run([a, b])]}, str(tmp_path / "pg.csv"))
    rows = list(csv.DictReader(open(path)))
    assert [int(r["generation"]) for r in rows] == [1, 2, 3]
    for r in rows:
        g = int(r["generation"])
        assert float(r["successful_children_pct_mean"]) == pytest.approx(100 * np.mean([0.1 * g, 0.3]), abs=1e-3)
        assert float(r["successful_children_pct_std"]) == pytest.approx(100 * np.std([0.1 * g, 0.3]), abs=1e-3)


def test_paper_table_sets_the_papers_numbers_beside_ours():
    """A row per condition the paper gives numbers for, none for the others; the mug's styles beside
    those the paper finds the robot can hold."""
    from nsmbs_jax.report.paper import table
    row = {"runs": 10, "generations": 900, "repertoire_mean": 9620.6, "repertoire_std": 4305.5,
           "successful_run_rate_pct": 100.0, "efficiency_381_400_pct": 21.2, "style_handle_pct": 27.0,
           "style_in-out_pct": 62.0, "style_out_pct": 0.7, "style_in_pct": 10.3}
    md = table([row, dict(row, style_handle_pct=None)], [("nsmbs", "baxter", "mug"), ("ns", "baxter", "mug")])
    lines = [x for x in md.splitlines() if x.startswith("| nsmbs") or x.startswith("| ns ")]
    assert len(lines) == 1
    assert "9621 +- 4306 | 13148 +- 4574" in lines[0] and "21.2 % | 25.0 %" in lines[0]
    assert "10 of 10" in lines[0] and "27.0 / 62.0 / 0.7 / 10.3 %" in lines[0] and "handle, in-out, in" in lines[0]
    assert table([row], [("random", "baxter", "mug")]) is None
    # a condition the report labels by an option keeps that label beside the scene
    md = table([dict(row, group="nsmbs hand_friction=0.5")], [("nsmbs", "pepper", "mug")])
    assert "| nsmbs pepper/mug hand_friction=0.5 |" in md
    md = table([dict(row, group="nsmbs pepper/mug backend=native")], [("nsmbs", "pepper", "mug")])
    assert "| nsmbs pepper/mug backend=native |" in md


@settings(max_examples=60, deadline=None)
@given(st.lists(st.floats(-1e3, 1e3), min_size=0, max_size=40), st.integers(0, 50))
def test_moving_mean_matches_a_loop(x, w):
    """The curves' smoothing: at each generation the plain mean of the samples of its window that lie in
    the series, so a constant series stays constant up to its last generation (zero padding did not)."""
    from nsmbs_jax.report.figures import moving_mean
    got = moving_mean(x, w)
    n = len(x)
    w = max(1, min(w, n))
    want = [np.mean(x[max(0, i - w // 2):min(n, i + (w - 1) // 2 + 1)]) for i in range(n)]
    assert got.shape == (n,)
    np.testing.assert_allclose(got, want, rtol=1e-9, atol=1e-9)
    if x:
        np.testing.assert_allclose(moving_mean(np.full(n, 7.0), w), 7.0)


@settings(max_examples=60, deadline=None)
@given(st.lists(st.lists(st.floats(0, 100), min_size=6, max_size=6), min_size=1, max_size=5), st.integers(0, 8))
def test_curve_band_is_the_smoothed_mean_and_std_cut_to_a_share(rows, w):
    """The per-generation curve's band: the smoothed mean over seeds +- the smoothed std, cut to 0-100 %,
    against a plain loop; it always holds the mean and never leaves the range a share can take."""
    from nsmbs_jax.report.figures import curve_band, moving_mean
    a = np.array(rows)
    mean, lo, hi = curve_band(a, w)
    m = moving_mean([np.mean(a[:, j]) for j in range(a.shape[1])], w)
    sd = moving_mean([np.std(a[:, j]) for j in range(a.shape[1])], w)
    np.testing.assert_allclose(mean, m, atol=1e-9)
    np.testing.assert_allclose(lo, [max(0.0, x - y) for x, y in zip(m, sd)], atol=1e-9)
    np.testing.assert_allclose(hi, [min(100.0, x + y) for x, y in zip(m, sd)], atol=1e-9)
    assert (lo >= 0).all() and (hi <= 100).all() and (lo <= mean + 1e-9).all() and (mean <= hi + 1e-9).all()


def test_aligned_curves_meet_on_the_generations_every_seed_has():
    """A short run and a long one meet at the short one's end; a field recorded only from generation 3
    (a run continued from older records) is drawn from there, at its own generation numbers."""
    from nsmbs_jax.report.figures import aligned
    x, a = aligned([{0: 9, 1: 0.1, 2: 0.2, 3: 0.3}, {0: 9, 1: 1.0, 2: 2.0}])
    assert x.tolist() == [1, 2] and a.tolist() == [[0.1, 0.2], [1.0, 2.0]]
    x, a = aligned([{3: 0.5, 4: 0.6}, {3: 0.7, 4: 0.8, 5: 0.9}, {}])
    assert x.tolist() == [3, 4] and a.tolist() == [[0.5, 0.6], [0.7, 0.8]]
    x, a = aligned([{0: 1.0}, {}])
    assert x.size == 0 and a.size == 0


TOML = """
robot = "kuka_iiwa14"
object = "gamepad"
seeds = 5
generations = 4
checkpoint_every = 2
threads = 2
backend = "native"

[search]
mu = 12
lam = 6
k = 3
archive_size = 50
archive_add = 3

[vary]
sigma = [0.02, 0.2]
"""


def test_config_file_with_vary_runs_variants_in_one_program(reference, tmp_path, capsys):
    """``nsmbs run --config f.toml`` (command-line values win) with a ``[vary]`` grid: the runs axis is
    variants x seeds; variant 0 (the default sigma) reproduces the plain run of the same seeds."""
    from nsmbs_jax.cli import main
    f = tmp_path / "c.toml"
    f.write_text(TOML)
    d = tmp_path / "v"
    assert main(["run", "--config", str(f), "--seeds", "2", "--out", str(d), "--quiet"]) == 0
    printed = capsys.readouterr().out
    assert "sigma=0.02:" in printed and "sigma=0.2:" in printed
    cfg = json.load(open(d / "config.json"))
    assert cfg["seeds"] == 2 and cfg["vary"] == {"sigma": [0.02, 0.2]} and cfg["search"]["mu"] == 12
    lines = [json.loads(x) for x in open(d / "metrics.jsonl")]
    assert len(lines) == 2 * 2 * 5 and {(x["variant"], x["seed"]) for x in lines} == {(0, 0), (0, 1), (1, 0), (1, 1)}
    ref = [json.loads(x) for x in open(os.path.join(reference, "metrics.jsonl"))]
    assert [{k: v for k, v in x.items() if k != "variant"} for x in lines if x["variant"] == 0] == ref
    s = json.load(open(d / "summary.json"))
    assert [v["values"] for v in s["variants"]] == [{"sigma": 0.02}, {"sigma": 0.2}]
    assert len(s["seeds"]) == 4 and s["variants"][0]["aggregate"]["successes"] == \
        json.load(open(os.path.join(reference, "summary.json")))["aggregate"]["successes"]
    rep = load_repertoire(str(d / "repertoire.npz"))
    assert set(np.unique(rep["variant"]).tolist()) <= {0, 1}


def test_bad_vary_writes_nothing(tmp_path):
    for vary, msg in (({"mu": [10]}, "cannot vary 'mu'"), ({"k": [20]}, "k \\(20\\) must be smaller"),
                      ({"sigma": []}, "no values"), ({"p_gene": [1.5]}, "p_gene must be a probability")):
        with pytest.raises(InputError, match=msg):
            small(vary=vary)


def test_run_of_a_declared_ungraspable_pair_says_so(tmp_path, capsys, monkeypatch):
    """A robot's ``cannot_grasp`` metadata reaches the user of a fresh run (one line on stderr)."""
    spec = ROBOTS["kuka_iiwa14"]
    monkeypatch.setitem(ROBOTS, "kuka_iiwa14", dataclasses.replace(spec, cannot_grasp={"gamepad": "a test says so"}))
    run(small(seeds=1, generations=1), str(tmp_path / "run"), progress=False)
    assert "kuka_iiwa14 is declared unable to grasp the gamepad" in capsys.readouterr().err


def test_physics_options_reach_the_scene_and_the_run_directory(tmp_path, monkeypatch):
    """``iterations`` / ``ls_iterations`` and ``sleep`` build the run's scene and are stored in
    config.json (so a resume keeps them); a config.json written before the solver caps existed loads
    with the reference 20/10, and one written before ``sleep`` was stored goes on without sleeping."""
    import nsmbs_jax.evaluate as evaluate
    seen = []
    real = evaluate.make_evaluator

    def spy(*a, **kw):
        ev = real(*a, **kw)
        m = ev.scene.model
        seen.append((int(m.opt.iterations), int(m.opt.ls_iterations), sleeps(m)))
        return ev
    monkeypatch.setattr(evaluate, "make_evaluator", spy)
    d = str(tmp_path / "run")
    run(small(generations=1, iterations=6, ls_iterations=6, sleep=False), d, progress=False)
    assert seen == [(6, 6, False)]
    with open(os.path.join(d, "config.json")) as fh:
        stored = json.load(fh)
    assert (stored["iterations"], stored["ls_iterations"], stored["sleep"]) == (6, 6, False)
    assert RunConfig.from_stored(stored).scene_options() == SceneOptions(iterations=6, ls_iterations=6, sleep=False)
    run(None, d, resume=True, generations=2, progress=False)
    assert seen[-1] == (6, 6, False)
    old = {k: v for k, v in stored.items() if k not in ("iterations", "ls_iterations", "sleep")}
    assert RunConfig.from_stored(old).scene_options() == SceneOptions(sleep=False)
    assert RunConfig.from_stored({**old, "sleep": True}).scene_options() == RunConfig().scene_options() == SceneOptions()
    with pytest.raises(InputError, match="got 0 and 10"):
        RunConfig(iterations=0)


def test_the_gripper_slot_that_ran_is_recorded():
    """config.json names the finger slot: the object's reference slot unless one is given."""
    assert RunConfig(robot="baxter", object="mug").to_dict()["gripper_slot"] == 2
    assert RunConfig(robot="baxter", object="cube").to_dict()["gripper_slot"] == 3
    cfg = RunConfig(robot="baxter", object="cube", gripper_slot=4)
    assert RunConfig.from_stored(cfg.to_dict()).scene_options().gripper_slot == 4
    assert RunConfig(robot="pepper", object="mug").gripper_slot is None
    with pytest.raises(InputError, match="from 1 to 4"):
        RunConfig(robot="baxter", object="cube", gripper_slot=0)
    with pytest.raises(InputError, match="no finger slots"):
        RunConfig(robot="kuka_iiwa14", object="cube", gripper_slot=3)


def test_versions_fall_back_to_loaded_modules(monkeypatch):
    """Wheels unpacked onto the path (no package metadata, as on the GPU machines) still record versions."""
    import importlib.metadata as md

    import jax
    import mujoco

    from nsmbs_jax.runs import runner

    def missing(name):
        raise md.PackageNotFoundError(name)
    monkeypatch.setattr(md, "version", missing)
    v = runner._versions()
    assert v["mujoco"] == mujoco.__version__ and v["jax"] == jax.__version__ and v["nsmbs_jax"]
    assert v["mujoco-mjx"] is None and v["device"] == jax.devices()[0].device_kind


def _algo(algo, **kw):
    return small(algo=algo, search=SearchConfig(algo=algo, mu=12, lam=6, k=3, archive_size=50, archive_add=3,
                                                me_cells=20), **kw)


@pytest.mark.slow
def test_a_packed_sweep_writes_what_each_run_writes_alone(tmp_path):
    """Three algorithms x two seeds evaluated as one batch a generation (one with more children
    than the others): each run folder holds the bytes of that run alone, and its timing says with
    whom it was packed. One run is then extended beyond the others: it continues alone, and a
    pack whose members start at different generations catches the laggards up first."""
    from nsmbs_jax import sweep
    cfgs = [_algo("nsmbs"), _algo("ns"), small(algo="map-elites", search=SearchConfig(
        algo="map-elites", mu=12, lam=9, k=3, archive_size=50, archive_add=3, me_cells=20))]
    packed = sweep(cfgs, str(tmp_path / "packed"), progress=False)
    alone = [run(c, str(tmp_path / "alone" / c.algo), progress=False) for c in cfgs]
    assert packed == alone
    for c in cfgs:
        p = str(tmp_path / "packed" / f"{c.robot}-{c.object}-{c.algo}")
        same(contents(str(tmp_path / "alone" / c.algo)), contents(p))
        (t,) = map(json.loads, open(os.path.join(p, "timing.jsonl")))
        assert len(t["packed_with"]) == 2 and len(t["memory"]) == c.generations
    longer = [dataclasses.replace(cfgs[0], generations=6)] + cfgs[1:]
    sweep(longer, str(tmp_path / "packed"), progress=False)  # the nsmbs run goes on alone to 6
    run(None, str(tmp_path / "alone" / "nsmbs"), resume=True, generations=6, progress=False)
    same(contents(str(tmp_path / "alone" / "nsmbs")), contents(str(tmp_path / "packed" / "kuka_iiwa14-gamepad-nsmbs")))
    longer = [dataclasses.replace(c, generations=7) for c in cfgs]  # from 6, 4, 4: the two at 4 first
    sweep(longer, str(tmp_path / "packed"), progress=False)
    for c in longer:
        d = str(tmp_path / "alone" / c.algo)
        run(None, d, resume=True, generations=7, progress=False)
        same(contents(d), contents(str(tmp_path / "packed" / f"{c.robot}-{c.object}-{c.algo}")))


def test_sweep_refuses_two_configurations_of_one_folder_before_anything_runs(tmp_path):
    from nsmbs_jax import sweep
    with pytest.raises(InputError, match="would share the run folder"):
        sweep([small(), small(seeds=3)], str(tmp_path / "s"), progress=False)
    assert os.listdir(tmp_path / "s") == []


def test_a_packed_sweep_refuses_a_folder_with_other_contents_before_anything_runs(tmp_path):
    from nsmbs_jax import sweep
    (tmp_path / "s" / "kuka_iiwa14-gamepad-ns").mkdir(parents=True)
    (tmp_path / "s" / "kuka_iiwa14-gamepad-ns" / "notes.txt").write_text("mine")
    with pytest.raises(InputError, match="exists and is not empty"):
        sweep([_algo("nsmbs"), _algo("ns")], str(tmp_path / "s"), progress=False)
    assert sorted(os.listdir(tmp_path / "s")) == ["kuka_iiwa14-gamepad-ns"]
    assert (tmp_path / "s" / "kuka_iiwa14-gamepad-ns" / "notes.txt").read_text() == "mine"


def test_backend_options_from_the_environment_are_recorded_and_restored(reference, tmp_path, monkeypatch, capsys):
    """config.json records the NSMBS_* options; a resume sets the recorded ones this process lacks and
    names those it has with other values (they stay: a debugging override)."""
    cfg = json.load(open(os.path.join(reference, "config.json")))
    assert "environment" in cfg and all(k.startswith("NSMBS_") for k in cfg["environment"])
    d = str(tmp_path / "run")
    shutil.copytree(reference, d)
    cfg["environment"] = {"NSMBS_WARP_GRAPH_STEPS": "4"}
    json.dump(cfg, open(os.path.join(d, "config.json"), "w"))
    monkeypatch.delenv("NSMBS_WARP_GRAPH_STEPS", raising=False)
    monkeypatch.setenv("NSMBS_WARP_BOX_BOX", "gjk")
    run(None, d, resume=True, progress=False)
    assert os.environ["NSMBS_WARP_GRAPH_STEPS"] == "4"
    assert "started with other NSMBS_* options (NSMBS_WARP_BOX_BOX=None now gjk)" in capsys.readouterr().err


def test_a_stop_signal_ends_the_sweep_not_only_the_pack_that_runs(tmp_path, monkeypatch):
    """SIGTERM during the first of two packs (two objects) checkpoints it and starts no other; the next
    sweep continues both to their ends."""
    import signal

    from nsmbs_jax import sweep
    from nsmbs_jax.runs import runner
    keep, sent = runner._RunFolder.keep, []

    def keep_then_stop(self, *a, **kw):
        keep(self, *a, **kw)
        if not sent:
            sent.append(self.dir)
            os.kill(os.getpid(), signal.SIGTERM)
    monkeypatch.setattr(runner._RunFolder, "keep", keep_then_stop)
    configs = [small(), small(object="cube")]
    first, second = sweep(configs, str(tmp_path / "s"), progress=False)
    assert not first["complete"] and 0 < first["generations"] < 4
    assert second is None
    assert not os.path.exists(tmp_path / "s" / "kuka_iiwa14-cube-nsmbs" / "metrics.jsonl")
    monkeypatch.setattr(runner._RunFolder, "keep", keep)
    assert all(s["complete"] for s in sweep(configs, str(tmp_path / "s"), progress=False))
