"""nsmbs_jax: repertoires of diverse grasping trajectories with Novelty Search with Multiple Behavior Spaces."""
import os as _os

# Headless rendering: MuJoCo picks its GL backend when it is first imported, so choose before that.
if "MUJOCO_GL" not in _os.environ and not _os.environ.get("DISPLAY"):
    _os.environ["MUJOCO_GL"] = "osmesa"
if _os.environ.get("MUJOCO_GL") == "osmesa":
    _os.environ.setdefault("PYOPENGL_PLATFORM", "osmesa")


def _xla_cpu_workaround():
    """XLA's CPU fusion emitters (jaxlib 0.10) recompute producers of nested gathers, which makes
    MJX kinematics exponential in the depth of the body tree (a 9-body chain: 1 ms -> minutes per
    step). Turning the emitters off restores linear cost (Kuka + cube step: 6.5 s -> 3 ms). The flag
    only touches the CPU backend; set NSMBS_KEEP_XLA_FLAGS=1 to leave XLA_FLAGS alone."""
    if _os.environ.get("NSMBS_KEEP_XLA_FLAGS"):
        return
    try:
        from importlib.metadata import version
        v = tuple(int(x) for x in version("jaxlib").split(".")[:2])
    except Exception:
        return
    flag = "--xla_cpu_use_fusion_emitters=false"
    flags = _os.environ.get("XLA_FLAGS", "")
    if v[:2] in ((0, 10),) and "xla_cpu_use_fusion_emitters" not in flags:
        _os.environ["XLA_FLAGS"] = (flags + " " + flag).strip()


_xla_cpu_workaround()

__version__ = "0.1.0"

__all__ = ["RunConfig", "run", "sweep", "SearchConfig", "make_evaluator"]
_LAZY = {"RunConfig": "runs", "run": "runs", "sweep": "runs", "SearchConfig": "search", "make_evaluator": "evaluate"}


def __getattr__(name):
    """The public API (``nsmbs_jax.run``, ``nsmbs_jax.RunConfig`` ...), imported on first use so that
    ``import nsmbs_jax`` stays cheap and the settings above come before MuJoCo and JAX load."""
    if name in _LAZY:
        import importlib
        return getattr(importlib.import_module(f".{_LAZY[name]}", __name__), name)
    raise AttributeError(f"module 'nsmbs_jax' has no attribute {name!r}")
