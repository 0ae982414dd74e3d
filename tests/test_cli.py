"""The command line: real outputs, and one-line errors with exit code 2 on bad input."""
import os
import re
import subprocess
import sys

import mujoco
import numpy as np
import pytest

from nsmbs_jax.cli import main

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def err_line(capsys):
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("nsmbs: error: "), err
    return err[0]


def test_every_subcommand_prints_its_help(capsys):
    """``nsmbs CMD --help`` formats for every subcommand (a bare ``%`` in a help text breaks argparse)."""
    import argparse
    from nsmbs_jax.cli import build_parser
    sub = next(a for a in build_parser()._actions if isinstance(a, argparse._SubParsersAction))
    for name in sub.choices:
        if name == "bench":  # its arguments belong to benchmarks/throughput.py
            continue
        with pytest.raises(SystemExit) as e:
            main([name, "--help"])
        assert e.value.code == 0, name
        assert "usage: nsmbs" in capsys.readouterr().out, name


def test_scenes_table(capsys):
    assert main(["scenes"]) == 0
    out = capsys.readouterr().out
    for name in ("baxter", "kuka_iiwa14", "pepper", "cube", "mug", "gamepad", "left_s0", "LShoulderPitch"):
        assert name in out


def test_scene_writes_loadable_mjcf(tmp_path, capsys):
    xml = str(tmp_path / "s.xml")
    assert main(["scene", "baxter", "mug", "-o", xml]) == 0
    m = mujoco.MjModel.from_xml_path(xml)
    assert m.body("mug_handle") and m.nu == 9


def test_scene_png(tmp_path, capsys):
    """Needs a system renderer (OSMesa or EGL): skipped, with the reason, where there is none."""
    from helpers import skip_without_renderer
    skip_without_renderer()
    png = str(tmp_path / "s.png")
    assert main(["scene", "baxter", "mug", "--png", png, "--width", "160", "--height", "120"]) == 0
    from PIL import Image
    im = np.asarray(Image.open(png))
    assert im.shape == (120, 160, 3) and im.std() > 5  # a real picture, not a blank frame


@pytest.mark.parametrize("argv,pattern", [
    (["scene", "r2d2", "cube", "-o", "X"], "unknown robot 'r2d2'"),
    (["report", "nowhere", "-o", "X"], "not a finished run directory"),
    (["scene", "baxter", "teapot", "-o", "X"], "unknown object 'teapot'"),
    (["scene", "baxter", "cube", "-o", "/no/such/dir/s.xml"], "output folder does not exist"),
    (["scene", "baxter", "cube", "-o", "X", "--gripper-slot", "5"], "gripper slot must be an integer from 1 to 4 for baxter"),
    (["scene", "kuka_iiwa14", "cube", "-o", "X", "--gripper-slot", "2"], "robot 'kuka_iiwa14' has no finger slots"),
])
def test_scene_bad_input(argv, pattern, capsys, tmp_path):
    argv = [a.replace("X", str(tmp_path / "s.xml")) for a in argv]
    assert main(argv) == 2
    assert re.search(pattern, err_line(capsys))
    assert not os.path.exists(tmp_path / "s.xml")


GOOD_URDF = """<robot name="r"><link name="base"><collision><geometry><box size=".1 .1 .1"/></geometry></collision>
<inertial><mass value="1"/><inertia ixx="1e-3" iyy="1e-3" izz="1e-3" ixy="0" ixz="0" iyz="0"/></inertial></link>
<link name="tip"><collision><geometry><cylinder radius=".02" length=".2"/></geometry></collision>
<inertial><mass value=".5"/><inertia ixx="1e-3" iyy="1e-3" izz="1e-3" ixy="0" ixz="0" iyz="0"/></inertial></link>
<joint name="j" type="revolute"><parent link="base"/><child link="tip"/><origin xyz="0 0 .1"/><axis xyz="0 1 0"/>
<limit lower="-1" upper="1" effort="1" velocity="1"/></joint></robot>"""


def test_import_urdf(tmp_path, capsys):
    src, out = tmp_path / "r.urdf", tmp_path / "r.xml"
    src.write_text(GOOD_URDF)
    assert main(["import-urdf", str(src), "-o", str(out), "--ee-link", "tip", "--finger-link", "tip"]) == 0
    m = mujoco.MjModel.from_xml_path(str(out))
    assert m.njnt == 1 and m.site("ee") and m.geom_type[m.geom_bodyid == m.body("tip").id][0] == mujoco.mjtGeom.mjGEOM_CAPSULE


@pytest.mark.parametrize("kind,pattern", [
    ("malformed", "malformed URDF"),
    ("missing_mesh", "missing mesh"),
    ("unknown_link", "unknown link 'nolink'"),
    ("missing_file", "URDF file not found"),
    ("undefined_child", "joint 'j' names child link 'ghost', which no <link> defines"),
])
def test_import_urdf_bad_input(kind, pattern, tmp_path, capsys):
    src, out = tmp_path / "r.urdf", tmp_path / "r.xml"
    out.write_text("previous content")  # must not be clobbered
    argv = ["import-urdf", str(src), "-o", str(out)]
    if kind == "malformed":
        src.write_text(GOOD_URDF[:200])
    elif kind == "missing_mesh":
        src.write_text(GOOD_URDF.replace('<box size=".1 .1 .1"/>', '<mesh filename="package://r/meshes/base.stl"/>'))
    elif kind == "unknown_link":
        src.write_text(GOOD_URDF)
        argv += ["--ee-link", "nolink"]
    elif kind == "undefined_child":
        src.write_text(GOOD_URDF.replace('<child link="tip"/>', '<child link="ghost"/>'))
    assert main(argv) == 2
    assert re.search(pattern, err_line(capsys))
    assert out.read_text() == "previous content"


def test_evaluate_command(tmp_path, capsys):
    from helpers import FIXTURES, fixture_genomes
    key = sorted(FIXTURES)[0]
    r, o = key.split("/")
    g = tmp_path / "g.npy"
    np.save(g, fixture_genomes(key))
    js = tmp_path / "o.json"
    assert main(["evaluate", "--robot", r, "--object", o, "--genomes", str(g), "--backend", "native", "--threads", "2", "--json", str(js)]) == 0
    lines = capsys.readouterr().out.strip().splitlines()
    assert len(lines) == 2 and "success=1" in lines[0] and "success=0" in lines[1]
    import json
    d = json.load(open(js))
    assert d["success"] == [True, False] and len(d["components"][0]) == 14
    np.save(g, np.zeros((2, 7)))
    assert main(["evaluate", "--robot", r, "--object", o, "--genomes", str(g), "--backend", "native"]) == 2
    assert "shape [B, " in err_line(capsys)


def test_run_bad_config_exit_2(tmp_path, capsys):
    d = tmp_path / "run"
    assert main(["run", "--robot", "kuka_iiwa14", "--object", "cube", "--mu", "10", "--k", "10", "--out", str(d)]) == 2
    assert "k (10) must be smaller" in err_line(capsys)
    assert not d.exists()
    assert main(["run", "--algo", "bogus", "--out", str(d)]) == 2
    assert "unknown algorithm" in err_line(capsys)
    assert main(["resume", str(tmp_path / "nothing")]) == 2
    assert "nothing to resume" in err_line(capsys)
    assert main(["run", "--vary", "mu=10,20", "--out", str(d)]) == 2
    assert "cannot vary 'mu'" in err_line(capsys)
    assert main(["run", "--vary", "sigma=0.1,x", "--out", str(d)]) == 2
    assert "NAME=V1,V2" in err_line(capsys)
    assert not d.exists()


def test_vary_flag_builds_the_grid():
    from nsmbs_jax.cli_search import _parse_vary
    from nsmbs_jax.runs import RunConfig
    v = _parse_vary(["sigma=0.01,0.05", "k=5,15"])
    assert v == {"sigma": [0.01, 0.05], "k": [5, 15]}
    cfg = RunConfig(seeds=3, vary=v)
    assert cfg.runs == 12 and cfg.search_config().k == 15
    assert cfg.variants()[1] == {"sigma": 0.01, "k": 15}
    assert RunConfig.from_dict(cfg.to_dict()) == cfg


def test_solver_and_sleep_flags_set_the_physics():
    import argparse

    from nsmbs_jax.cli_search import _run_config, add_commands
    p = argparse.ArgumentParser()
    add_commands(p.add_subparsers())
    cfg = _run_config(p.parse_args(["run", "--robot", "baxter", "--object", "mug", "--solver", "6", "6"]))
    assert (cfg.iterations, cfg.ls_iterations, cfg.robot) == (6, 6, "baxter")
    assert _run_config(p.parse_args(["run"])).iterations == 20
    assert _run_config(p.parse_args(["run", "--no-sleep"])).sleep is False
    assert _run_config(p.parse_args(["run"])).sleep is True
    assert _run_config(p.parse_args(["run", "--interpolation", "quadratic-spline"])).interpolation == "quadratic-spline"
    assert _run_config(p.parse_args(["run"])).interpolation == "cubic"
    cfg = _run_config(p.parse_args(["run", "--robot", "pepper", "--object", "mug", "--hand-friction", "0.5"]))
    assert cfg.hand_friction == 0.5 and cfg.scene_options().hand_friction == 0.5 and cfg.to_dict()["hand_friction"] == 0.5
    assert _run_config(p.parse_args(["run"])).scene_options().hand_friction is None
    cfg = _run_config(p.parse_args(["run", "--robot", "pepper", "--object", "mug", "--gripper-motors", "bullet"]))
    assert cfg.scene_options().gripper_motors == "bullet" and cfg.to_dict()["gripper_motors"] == "bullet"
    assert _run_config(p.parse_args(["run"])).scene_options().gripper_motors == "servo"


def test_every_search_field_is_a_run_flag():
    import argparse
    import dataclasses

    from nsmbs_jax.cli_search import _run_config, add_commands
    from nsmbs_jax.search import SearchConfig
    p = argparse.ArgumentParser()
    add_commands(p.add_subparsers())
    want = dict(mu=40, lam=20, k=7, p_crossover=0.5, sigma=0.05, p_gene=0.1, archive_size=300, archive_add=3, me_cells=64)
    assert set(want) == {f.name for f in dataclasses.fields(SearchConfig)} - {"algo"}
    flags = [x for k, v in want.items() for x in ("--" + k.replace("_", "-"), str(v))]
    got = _run_config(p.parse_args(["run", "--algo", "ns"] + flags)).search
    assert {k: getattr(got, k) for k in want} == want and got.algo == "ns"


def test_search_flags_win_over_a_config_file(tmp_path):
    import argparse

    from nsmbs_jax.cli_search import _run_config, add_commands
    from nsmbs_jax.errors import InputError
    p = argparse.ArgumentParser()
    add_commands(p.add_subparsers())
    f = tmp_path / "c.toml"
    f.write_text('robot = "baxter"\nseeds = 3\n[search]\nmu = 40\nlam = 30\narchive_add = 6\n')
    cfg = _run_config(p.parse_args(["run", "--config", str(f), "--lam", "20", "--archive-add", "4", "--seeds", "2"]))
    assert (cfg.robot, cfg.seeds, cfg.search.mu, cfg.search.lam, cfg.search.archive_add) == ("baxter", 2, 40, 20, 4)
    cfg = _run_config(p.parse_args(["run", "--config", str(f)]))
    assert (cfg.seeds, cfg.search.lam, cfg.search.archive_add) == (3, 30, 6)
    assert _run_config(p.parse_args(["run", "--lam", "5", "--archive-add", "5"])).search.archive_add == 5
    with pytest.raises(InputError, match=r"archive_add .* must be in \[0, lam=5\], got 10"):
        _run_config(p.parse_args(["run", "--lam", "5"]))
    f.write_text('search = 3\n')
    for flags in ([], ["--lam", "20"]):
        with pytest.raises(InputError, match="search must be a table"):
            _run_config(p.parse_args(["run", "--config", str(f)] + flags))


def test_readme_commands_match_ci():
    readme = open(os.path.join(ROOT, "README.md")).read()
    ci = open(os.path.join(ROOT, ".ci", "run")).read()
    blocks = re.findall(r"```(?:bash|sh)\n(.*?)```", readme, re.S)
    setup = [b.strip() for b in blocks if "pip install" in b]
    assert len(setup) == 2, "the README has exactly two set-up commands"
    test_cmd = [b for b in setup if "pytest" in b][0]
    assert test_cmd in ci, "the CI runs the README's test command"
    assert "nsmbs run" in [b for b in setup if "pytest" not in b][0]


def test_console_script_installed():
    out = subprocess.run([sys.executable, "-m", "nsmbs_jax.cli", "--help"], capture_output=True, text=True)
    assert out.returncode == 0 and "evaluate" in out.stdout and "resume" in out.stdout
