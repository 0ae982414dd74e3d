import os

os.environ.setdefault("JAX_PLATFORMS", "cpu")
# MuJoCo picks its GL backend at import: headless tests render through OSMesa
if not os.environ.get("DISPLAY"):
    os.environ.setdefault("MUJOCO_GL", "osmesa")
    os.environ.setdefault("PYOPENGL_PLATFORM", "osmesa")
# MJX compiles are slow on 2 cores: share them between test processes of one CI run.
os.environ.setdefault("JAX_COMPILATION_CACHE_DIR", os.path.join(os.path.dirname(__file__), "..", ".jax_cache"))
os.environ.setdefault("JAX_PERSISTENT_CACHE_MIN_COMPILE_TIME_SECS", "1")

import nsmbs_jax  # noqa: E402,F401  (XLA flags before JAX starts)
# Imported now, not first by Hypothesis's plugin at the terminal summary: on CPython 3.11.7 that late
# import's assertion rewrite hit "SystemError: AST constructor recursion depth mismatch" after the
# warp tests ran without any Hypothesis test (a CPython bug; the full suite imports it early anyway).
import hypothesis  # noqa: E402,F401
