"""Robustness trials: draws within their ranges, no perturbation giving the unperturbed episode bit for
bit, each kind of perturbation reaching the physics, determinism for a seed, the run-directory files,
export's filter and the command line's errors."""
import dataclasses
import json
import math

import jax
import numpy as np
import pytest
from helpers import FIXTURES, evaluator
from hypothesis import given, settings
from hypothesis import strategies as st

from nsmbs_jax import robustness as rb
from nsmbs_jax.errors import InputError
from nsmbs_jax.robustness import PRESETS, Perturbation, TrialRunner, draw


def pair(key):
    return np.array([FIXTURES[key]["good"], FIXTURES[key]["near_miss"]], np.float64)


def test_draws_stay_within_their_ranges():
    p = PRESETS["wide"]
    t = draw(jax.random.PRNGKey(3), p, 400, nu=9, n_dof=7)
    assert (np.linalg.norm(t.dxy, axis=1) <= p.position + 1e-12).all()
    assert np.abs(t.dyaw).max() <= math.radians(p.yaw) + 1e-12
    for col, f in enumerate([p.friction, p.torsional_friction, p.rolling_friction]):
        assert set(np.round(t.friction[:, col], 12)) == {round(1 / f, 12), 1.0, round(f, 12)}
    assert (np.abs(t.mass - 1) <= p.mass).all() and (np.abs(t.actuator - 1) <= p.actuator).all()
    assert t.actuator.shape == (400, 9) and t.target.shape == (400, 7)
    assert 0.005 < t.target.std() < 0.015
    # the disc is covered uniformly: about a quarter of the draws fall within half the radius
    assert 0.18 < (np.linalg.norm(t.dxy, axis=1) < p.position / 2).mean() < 0.32
    same = draw(jax.random.PRNGKey(3), p, 400, nu=9, n_dof=7)
    assert all(np.array_equal(a, b) for a, b in zip(dataclasses.astuple(t), dataclasses.astuple(same)))


def test_no_perturbation_draws_exact_identities():
    t = draw(jax.random.PRNGKey(0), Perturbation.none(), 16, nu=3, n_dof=2)
    assert not t.dxy.any() and not t.dyaw.any() and not t.target.any()
    assert (t.friction == 1).all() and (t.mass == 1).all() and (t.actuator == 1).all()


@settings(max_examples=30, deadline=None)
@given(st.sampled_from([f.name for f in dataclasses.fields(Perturbation)]),
       st.one_of(st.floats(max_value=-1e-9, allow_nan=False), st.just(float("nan")), st.just(float("inf"))))
def test_bad_ranges_are_one_line_errors(name, value):
    with pytest.raises(InputError, match=name):
        dataclasses.replace(Perturbation(), **{name: value})


def test_factors_outside_their_domain_are_errors():
    with pytest.raises(InputError, match="friction"):
        Perturbation(friction=0.5)
    with pytest.raises(InputError, match="mass"):
        Perturbation(mass=1.0)


@pytest.mark.parametrize("key", ["kuka_iiwa14/cube", "baxter/mug"])
def test_no_perturbation_gives_the_unperturbed_outcome_bit_for_bit(key):
    robot, obj = key.split("/")
    ev = evaluator(robot, obj, "native")
    g = pair(key)
    plain = ev(g)
    runner = TrialRunner(ev, draw(jax.random.PRNGKey(1), Perturbation.none(), 3, ev.scene.model.nu, ev.scene.n_dof))
    wins, out = runner.outcomes(g)
    assert wins.tolist() == [[True] * 3, [False] * 3]
    leaves = jax.tree_util.tree_leaves_with_path(plain)
    assert len(leaves) > 8
    for (path, a), b in zip(leaves, jax.tree.leaves(out)):
        np.testing.assert_array_equal(np.repeat(np.asarray(a), 3, axis=0), np.asarray(b), err_msg=str(path))


def test_each_perturbation_reaches_the_physics():
    """A large move of the object makes the good Kuka + cube grasp miss; each model-field perturbation,
    taken alone at a size that matters, changes the episode (b1) from the unperturbed one."""
    ev = evaluator("kuka_iiwa14", "cube", "native")
    g = pair("kuka_iiwa14/cube")[:1]
    base = np.asarray(ev(g).components)[:, :3]
    nu, n = ev.scene.model.nu, ev.scene.n_dof
    moved = TrialRunner(ev, draw(jax.random.PRNGKey(0), Perturbation(position=0.0, yaw=0.0, friction=1, torsional_friction=1,
                                                                        rolling_friction=1), 1, nu, n))
    t = moved.t
    far = dataclasses.replace(t, dxy=np.array([[0.08, 0.0]]))
    wins, _ = TrialRunner(ev, far).outcomes(g)
    assert not wins.any()  # the cube is 8 cm from where the grasp closes
    for change in (dict(friction=np.array([[0.25, 1.0, 1.0]])), dict(mass=np.array([3.0])),
                   dict(actuator=np.full((1, nu), 0.3)), dict(target=np.full((1, n), 0.05)), dict(dyaw=np.array([0.5]))):
        _, out = TrialRunner(ev, dataclasses.replace(t, **change)).outcomes(g)
        assert not np.array_equal(np.asarray(out.components)[:, :3], base), change


def test_the_initial_state_moves_and_turns_the_object():
    ev = evaluator("kuka_iiwa14", "cube", "native")
    nat, s = ev._native, ev.scene
    t = draw(jax.random.PRNGKey(0), Perturbation.none(), 1, ev.scene.model.nu, s.n_dof)
    t = dataclasses.replace(t, dxy=np.array([[0.01, -0.02]]), dyaw=np.array([math.pi / 2]))
    r = TrialRunner(ev, t)
    a = 1 + s.object_qpos_adr  # mjSTATE_FULLPHYSICS starts with the time
    np.testing.assert_allclose(r.init[0, a:a + 2] - nat.initial_state[a:a + 2], [0.01, -0.02], atol=1e-12)
    q0, q = nat.initial_state[a + 3:a + 7], r.init[0, a + 3:a + 7]
    assert abs(np.linalg.norm(q) - 1) < 1e-12
    # a quarter turn about z: the angle between the two orientations is pi / 2
    assert abs(2 * math.acos(min(1.0, abs(float(np.dot(q, q0))))) - math.pi / 2) < 1e-9


@pytest.fixture(scope="module")
def scored_run(tmp_path_factory):
    """A run directory whose repertoire holds the Kuka + cube grasp and near miss, scored with 6 trials."""
    from nsmbs_jax.runs import repertoire
    d = tmp_path_factory.mktemp("rob")
    g = pair("kuka_iiwa14/cube").astype(np.float32)
    json.dump({"robot": "kuka_iiwa14", "object": "cube", "interpolation": "cubic", "threads": 2}, open(d / "config.json", "w"))
    repertoire.append_chunk(str(d / "repertoire.npz"), 0, 0, dict(genome=g, b3=np.zeros((2, 3)), b4=np.zeros((2, 4)),
                            seed=np.zeros(2, np.int32), generation=np.array([3, 7], np.int32), energy=np.array([5.0, 6.0]),
                            style=np.zeros(2, np.int8), variant=np.zeros(2, np.int16)))
    from nsmbs_jax.cli import main
    assert main(["robustness", str(d), "--trials", "6", "--seed", "4"]) == 0
    return d


def test_robustness_files_and_determinism(scored_run, tmp_path):
    r = rb.load(str(scored_run))
    assert r["index"].tolist() == [0, 1] and r["trial_success"].shape == (2, 6)
    assert r["successes"].tolist() == r["trial_success"].sum(1).tolist()
    np.testing.assert_array_equal(r["robustness"], (r["successes"] / 6).astype(np.float32))
    assert r["successes"][0] > r["successes"][1]  # the grasp survives more trials than the near miss
    s = json.load(open(scored_run / "robustness.json"))
    assert s["trials"] == 6 and s["seed"] == 4 and s["perturbation"] == dataclasses.asdict(PRESETS["reference"])
    # the same seed again gives the same scores
    again = rb.robustness(str(scored_run), trials=6, seed=4, progress=False)
    assert again["mean"] == s["mean"]
    np.testing.assert_array_equal(rb.load(str(scored_run))["trial_success"], r["trial_success"])


def test_export_keeps_the_robust_entries(scored_run, tmp_path):
    from nsmbs_jax.report.replay import export
    r = rb.load(str(scored_run))
    out = str(tmp_path / "all.npz")
    export(str(scored_run), out, stride=200)
    d = np.load(out)
    np.testing.assert_array_equal(d["robustness"], r["robustness"])
    thr = float(r["robustness"][0])
    export(str(scored_run), out, stride=200, min_robustness=thr)
    d = np.load(out)
    assert d["genome"].shape[0] == int((r["robustness"] >= thr).sum()) and (d["robustness"] >= thr).all()


def test_command_line_errors_are_one_line(tmp_path, capsys):
    from nsmbs_jax.cli import main
    json.dump({"robot": "kuka_iiwa14", "object": "cube"}, open(tmp_path / "config.json", "w"))
    assert main(["robustness", str(tmp_path)]) == 2
    assert "empty repertoire" in capsys.readouterr().err
    assert main(["robustness", str(tmp_path / "nowhere")]) == 2
    assert "not a run directory" in capsys.readouterr().err
    assert main(["robustness", str(tmp_path), "--trials", "0"]) == 2
    assert "--trials" in capsys.readouterr().err
    assert main(["robustness", str(tmp_path), "--batch", "0"]) == 2
    assert "--batch" in capsys.readouterr().err
    assert main(["robustness", str(tmp_path), "--position", "-0.01"]) == 2
    err = capsys.readouterr().err
    assert "position" in err and len(err.strip().splitlines()) == 1
    assert main(["export", str(tmp_path), "-o", str(tmp_path / "x.npz"), "--min-robustness", "1.5"]) == 2
    assert "--min-robustness" in capsys.readouterr().err


def test_report_draws_the_robustness(scored_run, tmp_path):
    from nsmbs_jax.report.figures import report
    seeds = [dict(successes=2, coverage=0.001, sample_efficiency=0.1, first_success_generation=3, evaluations=20)]
    json.dump(dict(robot="kuka_iiwa14", object="cube", algo="nsmbs", generations=10, seeds=seeds,
                   aggregate={"successful_run_rate": 1.0}), open(scored_run / "summary.json", "w"))
    paths = report([str(scored_run)], str(tmp_path / "rep"))
    assert any(p.endswith("robustness.png") for p in paths)
    table = open(tmp_path / "rep" / "table.md").read()
    assert "robustness_mean" in table


def test_transfer_comparison_ranks_the_objects(tmp_path):
    import os
    import sys
    sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "experiments"))
    from robustness import TRANSFER_RANK, compare, main
    agree = {o: 1.0 / r for o, r in TRANSFER_RANK.items()}
    assert compare(agree)["rho"] == pytest.approx(1.0)
    assert compare({o: -v for o, v in agree.items()})["rho"] == pytest.approx(-1.0)
    assert compare({"mug": 0.5, "pin": 0.1})["rho"] is None
    assert main([str(tmp_path)]) == 0  # no run folders: a table saying so, no rho
    assert "not computed" in open(tmp_path / "robustness_vs_transfer.md").read()


def _trials(ev, **rows):
    """Hand-made trials: the identity, with the given rows (each a list, one entry a trial)."""
    T = len(next(iter(rows.values())))
    t = draw(jax.random.PRNGKey(0), Perturbation.none(), T, ev.scene.model.nu, ev.scene.n_dof)
    return dataclasses.replace(t, **{k: np.asarray(v, np.float64) for k, v in rows.items()})


def _plain_batch_rollout(backend, scene, n):
    """The backend's own rollout of ``n`` episodes, jitted: what a world of no perturbation must give."""
    if backend == "warp":
        from nsmbs_jax.rollout import warp_backend
        return jax.jit(warp_backend.make_batch_rollout(scene, n))
    from nsmbs_jax.rollout import mjx_backend
    return jax.jit(jax.vmap(mjx_backend.make_rollout(scene)))


@pytest.mark.slow
@pytest.mark.timeout(900)
@pytest.mark.parametrize("backend", ["warp", "mjx"])
def test_device_trials_are_per_world_and_agree_with_native(backend):
    """On the CPU (Warp's CPU device, MJX's JAX): with no perturbation a world's record is the plain
    rollout's of that backend, bit for bit; worlds of one batch each take their own trial (the identity
    grasps, a slippery object and a moved object do not), as the native trials do."""
    if backend == "warp":
        pytest.importorskip("warp", reason="the warp backend needs warp-lang (in the test extra)")
    from nsmbs_jax.robustness import RUNNERS
    ev = evaluator("kuka_iiwa14", "cube", backend)
    g = pair("kuka_iiwa14/cube")
    none = draw(jax.random.PRNGKey(1), Perturbation.none(), 2, ev.scene.model.nu, ev.scene.n_dof)
    runner = RUNNERS[backend](ev, none, entries=2)
    wins, out = runner.outcomes(g)
    assert wins.tolist() == [[True] * 2, [False] * 2]
    ctrl, _ = ev.controls(np.repeat(g, 2, axis=0))
    a = runner.rollout(jax.numpy.asarray(ctrl))
    b = _plain_batch_rollout(backend, ev.scene, 4)(jax.numpy.asarray(ctrl))
    for (path, x), y in zip(jax.tree_util.tree_leaves_with_path(a), jax.tree.leaves(b)):
        np.testing.assert_array_equal(np.asarray(x), np.asarray(y), err_msg=str(path))
    t = _trials(ev, friction=[[1, 1, 1], [0.01, 1, 1], [1, 1, 1]], dxy=[[0, 0], [0, 0], [0.08, 0]])
    w_dev, _ = RUNNERS[backend](ev, t, entries=1).outcomes(g[:1])
    w_nat, _ = TrialRunner(evaluator("kuka_iiwa14", "cube", "native"), t).outcomes(g[:1])
    assert w_nat.tolist() == [[True, False, False]]
    assert w_dev.tolist() == w_nat.tolist()


def test_mjx_world_rollout_refuses_other_fields():
    from nsmbs_jax.rollout import mjx_backend
    from nsmbs_jax.scenes import build_scene
    s = build_scene("kuka_iiwa14", "cube")
    roll = mjx_backend.make_world_rollout(s)
    with pytest.raises(ValueError, match="not a per-world field: body_mass"):
        roll(np.zeros((2, s.model.nu), np.float32), s.initial_qpos(), {"body_mass": s.model.body_mass})


def test_device_trials_refuse_a_mass_range(tmp_path):
    for backend in ("warp", "mjx"):
        with pytest.raises(InputError, match="mass perturbation runs on the native backend"):
            rb.robustness(str(tmp_path), perturbation=PRESETS["wide"], backend=backend, progress=False)
    with pytest.raises(InputError, match="native, mjx or warp backend, not 'jaxsim'"):
        rb.robustness(str(tmp_path), backend="jaxsim", progress=False)


def test_trials_run_with_the_runs_warp_options(scored_run, tmp_path, monkeypatch, capsys):
    """The run's recorded ``warp`` options hold while the trials' rollouts are built; a malformed
    entry there is one line and exit 2."""
    import shutil

    from nsmbs_jax import robustness as rb
    from nsmbs_jax.cli import main
    from nsmbs_jax.rollout.warp_options import WarpOptions, active
    d = tmp_path / "r"
    shutil.copytree(scored_run, d)
    cfg = json.load(open(d / "config.json"))
    json.dump({**cfg, "warp": {"streams": 3, "box_box": "gjk"}}, open(d / "config.json", "w"))
    seen = []

    class Spy(rb.TrialRunner):
        def __init__(self, *a, **k):
            seen.append(active())
            super().__init__(*a, **k)
    monkeypatch.setattr(rb, "TrialRunner", Spy)
    rb.robustness(str(d), trials=2, progress=False, backend="native")
    assert seen == [WarpOptions(streams=3, box_box="gjk")] and active() == WarpOptions()
    json.dump({**cfg, "warp": {"stream": 3}}, open(d / "config.json", "w"))
    assert main(["robustness", str(d), "--trials", "2", "--backend", "native"]) == 2
    err = capsys.readouterr().err
    assert "unknown warp option keys: stream" in err and len(err.strip().splitlines()) == 1
