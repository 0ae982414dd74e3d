"""The warp backend's options as a typed, recorded part of a run's configuration
(``rollout.warp_options.WarpOptions``), with ``NSMBS_WARP_*`` variables as recorded overrides."""
import dataclasses
import json

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from nsmbs_jax.errors import InputError
from nsmbs_jax.rollout import warp_options as wo
from nsmbs_jax.rollout.warp_options import WarpOptions, active, use
from nsmbs_jax.runs import RunConfig


@pytest.fixture(autouse=True)
def _no_env(monkeypatch):
    for f in dataclasses.fields(WarpOptions):
        monkeypatch.delenv(wo.env_name(f.name), raising=False)


def test_values_take_their_normal_form():
    o = WarpOptions(rollout=" STEP", deterministic="constraint,contacts", graph="warp_staged", box_box="GJK",
                    streams="3")
    assert (o.rollout, o.deterministic, o.graph, o.box_box, o.streams) == (
        "step", "contacts+constraint", "WARP_STAGED", "gjk", 3)
    assert WarpOptions(deterministic="contacts+constraint+atomics").deterministic == "all"
    assert WarpOptions(deterministic="none").deterministic == "none"


@pytest.mark.parametrize("field,value,words", [
    ("rollout", "scan", "warp.rollout=scan is not one of step, episode"),
    ("box_box", "libccd", "warp.box_box=libccd is not one of primitive, gjk"),
    ("deterministic", "contacts+sorted", "sorted is not one of none, all"),
    ("graph", "staggered", "warp.graph=staggered is not a graph mode"),
    ("step_io", "both", "warp.step_io=both is not one of inout, in, out, none"),
    ("unroll", 0, "warp.unroll=0 is not a whole number of steps from 1 to 16"),
    ("graph_steps", 2.5, "warp.graph_steps=2.5 is not a whole number"),
    ("streams", True, "warp.streams=True is not a whole number of streams"),
])
def test_a_bad_value_is_one_line_naming_the_field(field, value, words):
    with pytest.raises(InputError, match=words) as e:
        WarpOptions(**{field: value})
    assert "\n" not in str(e.value)


@settings(max_examples=60, deadline=None)
@given(st.sampled_from(sorted(wo.RANGES)), st.integers(-40, 300))
def test_whole_numbers_inside_their_range_and_no_others(field, k):
    most = wo.RANGES[field][0]
    if 1 <= k <= most:
        assert getattr(WarpOptions(**{field: k}), field) == k
        assert getattr(WarpOptions(**{field: str(k)}), field) == k
    else:
        with pytest.raises(InputError):
            WarpOptions(**{field: k})


def test_the_environment_overrides_what_is_used(monkeypatch):
    assert active() == WarpOptions()
    with use(WarpOptions(streams=2, box_box="gjk")):
        assert (active().streams, active().box_box) == (2, "gjk")
        with use(WarpOptions(graph_steps=16)):
            assert (active().streams, active().graph_steps) == (1, 16)
        monkeypatch.setenv("NSMBS_WARP_STREAMS", "4")
        assert (active().streams, active().box_box) == (4, "gjk")  # the variable wins, field by field
        assert wo.world_streams() == 4 and wo.box_box() == "gjk"
        monkeypatch.setenv("NSMBS_WARP_BOX_BOX", "cylinder")
        with pytest.raises(InputError, match="NSMBS_WARP_BOX_BOX=cylinder is not one of primitive, gjk"):
            active()
    monkeypatch.delenv("NSMBS_WARP_BOX_BOX")
    assert active() == WarpOptions(streams=4)


def test_run_config_carries_and_records_the_options(tmp_path):
    c = RunConfig(backend="warp", warp=WarpOptions(deterministic="all", graph_steps=16))
    d = json.loads(json.dumps(c.to_dict()))
    assert d["warp"]["deterministic"] == "all" and RunConfig.from_dict(d) == c
    assert RunConfig.from_dict({k: v for k, v in d.items() if k != "warp"}).warp == WarpOptions()  # older folders
    toml = tmp_path / "c.toml"
    toml.write_text('robot = "kuka"\nbackend = "warp"\n[warp]\nrollout = "step"\nunroll = 4\n')
    f = RunConfig.from_file(str(toml), warp={"unroll": 2, "streams": None})
    assert (f.robot, f.warp.rollout, f.warp.unroll, f.warp.streams) == ("kuka_iiwa14", "step", 2, 1)
    toml.write_text('[warp]\nunrol = 4\n')
    with pytest.raises(InputError, match="unknown warp option keys: unrol"):
        RunConfig.from_file(str(toml))


def test_runs_pack_together_only_with_the_same_warp_options():
    from nsmbs_jax.runs.runner import _pack_key
    a, b = RunConfig(algo="nsmbs"), RunConfig(algo="ns", warp=WarpOptions(streams=2))
    assert _pack_key(a, "warp") != _pack_key(b, "warp")
    assert _pack_key(a, "native") == _pack_key(b, "native")  # no other backend reads them


def test_the_command_line_sets_them_and_refuses_bad_ones(tmp_path, capsys):
    from nsmbs_jax.cli import main
    from nsmbs_jax.cli_search import _run_config
    from nsmbs_jax.cli import build_parser
    args = build_parser().parse_args(["run", "--warp-deterministic", "all", "--warp-streams", "2", "--warp-rollout", "step"])
    assert _run_config(args).warp == WarpOptions(deterministic="all", streams=2, rollout="step")
    assert main(["run", "--warp-unroll", "0", "--generations", "1", "--out", str(tmp_path / "r")]) == 2
    err = capsys.readouterr().err
    assert "warp.unroll=0" in err and len(err.strip().splitlines()) == 1
    assert not (tmp_path / "r").exists()


def test_a_run_builds_its_rollouts_with_its_options(tmp_path, monkeypatch):
    from nsmbs_jax.runs import runner
    seen = []
    monkeypatch.setattr(runner, "_pack_loop", lambda items, **kw: seen.append(active()) or [None] * len(items))
    runner.run(RunConfig(backend="native", generations=1, warp=WarpOptions(streams=3)), str(tmp_path / "r"), progress=False)
    assert seen == [WarpOptions(streams=3)] and active() == WarpOptions()
