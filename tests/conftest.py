import os

os.environ.setdefault("JAX_PLATFORMS", "cpu")
# MuJoCo picks its GL backend at import: headless tests render through OSMesa
if not os.environ.get("DISPLAY"):
    os.environ.setdefault("MUJOCO_GL", "osmesa")
    os.environ.setdefault("PYOPENGL_PLATFORM", "osmesa")
# MJX compiles are slow on 2 cores: share them between test processes of one CI run.
os.environ.setdefault("JAX_COMPILATION_CACHE_DIR", os.path.join(os.path.dirname(__file__), "..", ".jax_cache"))
os.environ.setdefault("JAX_PERSISTENT_CACHE_MIN_COMPILE_TIME_SECS", "1")


def _jaxlib_version():
    from importlib.metadata import version
    try:
        return tuple(int(x) for x in version("jaxlib").split(".")[:2])
    except Exception:
        return (0, 0)


# jaxlib 0.11's CPU client crashes (SIGSEGV or SIGABRT) serialising an executable into the persistent
# cache after some dozens of MJX compiles in one process (test_mjx_deterministic_across_batch_size in a
# whole run of tests/test_evaluate.py; alone it passes); 0.10 does not, so CI keeps the cache.
if _jaxlib_version() >= (0, 11):
    os.environ.setdefault("JAX_ENABLE_COMPILATION_CACHE", "false")

import nsmbs_jax  # noqa: E402,F401  (XLA flags before JAX starts)
# Imported now, not first by Hypothesis's plugin at the terminal summary: on CPython 3.11.7 that late
# import's assertion rewrite hit "SystemError: AST constructor recursion depth mismatch" after the
# warp tests ran without any Hypothesis test (a CPython bug; the full suite imports it early anyway).
import hypothesis  # noqa: E402,F401
