"""nsmbs_jax: repertoires of diverse grasping trajectories with Novelty Search with Multiple Behavior Spaces."""
import os as _os

# Headless rendering: MuJoCo picks its GL backend when it is first imported, so choose before that.
if "MUJOCO_GL" not in _os.environ and not _os.environ.get("DISPLAY"):
    _os.environ["MUJOCO_GL"] = "osmesa"
if _os.environ.get("MUJOCO_GL") == "osmesa":
    _os.environ.setdefault("PYOPENGL_PLATFORM", "osmesa")

__version__ = "0.1.0"
