import os

os.environ.setdefault("JAX_PLATFORMS", "cpu")
# MJX compiles are slow on 2 cores: share them between test processes and runs.
os.environ.setdefault("JAX_COMPILATION_CACHE_DIR", os.path.join(os.path.dirname(__file__), "..", ".jax_cache"))
os.environ.setdefault("JAX_PERSISTENT_CACHE_MIN_COMPILE_TIME_SECS", "1")
