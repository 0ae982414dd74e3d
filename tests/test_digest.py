"""Scene digest: the same in every process, different for every change of a spec's facts."""
import dataclasses
import subprocess
import sys

import pytest

from nsmbs_jax.scenes import OBJECTS, ROBOTS, SceneOptions, facts_digest, robots
from nsmbs_jax.scenes.digest import _canonical


def test_the_same_in_another_process():
    code = ("from nsmbs_jax.scenes import facts_digest, SceneOptions; "
            "print(facts_digest('baxter', 'mug', SceneOptions(hand_friction=0.5)))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.strip()
    assert out == facts_digest("baxter", "mug", SceneOptions(hand_friction=0.5))


def test_functions_by_name_not_by_address():
    text = repr(_canonical(OBJECTS["mug"]))
    assert " at 0x" not in text and "build_mug" in text


def test_every_pair_has_its_own():
    digests = {facts_digest(r, o, SceneOptions()) for r in ROBOTS for o in OBJECTS}
    assert len(digests) == len(ROBOTS) * len(OBJECTS)


@pytest.mark.parametrize("change", [
    lambda r: dataclasses.replace(r, arm_gain=None),
    lambda r: dataclasses.replace(r, speed_limits=tuple(v * 1.01 for v in r.speed_limits)),
    lambda r: dataclasses.replace(r, gripper=dataclasses.replace(r.gripper, gain=12.0)),
    lambda r: dataclasses.replace(r, link_friction={**r.link_friction, "*": 0.7}),
])
def test_a_changed_fact_changes_it(monkeypatch, change):
    before = facts_digest("kuka_iiwa14", "cube", SceneOptions())
    monkeypatch.setitem(robots.ROBOTS, "kuka_iiwa14", change(ROBOTS["kuka_iiwa14"]))
    assert facts_digest("kuka_iiwa14", "cube", SceneOptions()) != before


def test_options_change_it():
    assert facts_digest("pepper", "mug", SceneOptions()) != facts_digest("pepper", "mug", SceneOptions(hand_friction=0.5))
    assert facts_digest("pepper", "mug", SceneOptions()) != facts_digest("pepper", "mug", SceneOptions(gripper_motors="bullet"))


def test_a_later_field_at_its_default_is_left_out_so_the_scenes_it_does_not_change_keep_their_digest():
    from nsmbs_jax.scenes.digest import _canonical
    assert "gripper_motors" not in _canonical(SceneOptions())
    assert _canonical(SceneOptions(gripper_motors="bullet"))["gripper_motors"] == "bullet"
    assert "bullet_inertia" not in _canonical(ROBOTS["kuka_iiwa14"].gripper)
    assert len(_canonical(ROBOTS["pepper"].gripper)["bullet_inertia"]) == 14


def test_a_changed_model_file_changes_it(monkeypatch, tmp_path):
    """A collision shape edited in the robot's URDF is another scene, though no spec field moved."""
    before = facts_digest("pepper", "mug", SceneOptions())
    text = open(ROBOTS["pepper"].urdf_path).read()
    assert '<box size="0.42 0.46 0.26"/>' in text
    edited = tmp_path / "robots" / "pepper" / "pepper.urdf"
    edited.parent.mkdir(parents=True)
    edited.write_text(text.replace('<box size="0.42 0.46 0.26"/>', '<box size="0.42 0.46 0.27"/>', 1))
    monkeypatch.setattr(robots, "MODELS_DIR", str(tmp_path))
    assert facts_digest("pepper", "mug", SceneOptions()) != before
    edited.write_text(text)
    assert facts_digest("pepper", "mug", SceneOptions()) == before
