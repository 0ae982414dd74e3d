"""Robots, objects and their composition into MuJoCo scenes."""
from .compose import Scene, SceneOptions, awake, build_scene, device_model, candidate_pairs, sleeps
from .digest import facts_digest
from .objects import OBJECTS, get_object
from .robots import ROBOTS, RobotSpec, get_robot

__all__ = ["Scene", "SceneOptions", "awake", "build_scene", "device_model", "candidate_pairs", "sleeps", "facts_digest", "OBJECTS", "ROBOTS", "RobotSpec", "get_object", "get_robot"]
