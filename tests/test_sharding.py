"""Sweeps sharded over several devices give the same results as on one (4 fake CPU devices)."""
import os
import subprocess
import sys

import pytest

pytestmark = pytest.mark.slow  # runs on several simulated devices: the whole suite, not the fast lane

CHILD = r"""
import os, sys
sys.path.insert(0, os.path.join(os.getcwd(), "tests"))
import jax, jax.numpy as jnp, numpy as np
from nsmbs_jax.search import SearchConfig, make_search
from test_search import Synthetic

assert len(jax.devices()) == 4, jax.devices()
cfg = SearchConfig(algo=sys.argv[1], mu=20, lam=10, k=5, archive_size=100, archive_add=5, me_cells=50, sigma=0.05)
keys = jax.vmap(jax.random.PRNGKey)(jnp.arange(8))
res = []
for devs in (None, jax.devices()):
    s = make_search(cfg, Synthetic(), devices=devs)
    st, _, _ = s.init(keys)
    st, ch, out = s.steps(st, 4)
    st, ch1, out1 = s.step(st)
    res.append((st, ch, out, ch1))
    if devs:
        assert len(st.pop.genomes.sharding.device_set) == 4
for a, b in zip(jax.tree.leaves(res[0]), jax.tree.leaves(res[1])):
    np.testing.assert_allclose(np.asarray(a), np.asarray(b), rtol=1e-6, atol=1e-6)
try:
    make_search(cfg, Synthetic(), devices=jax.devices()).init(keys[:6])
    raise SystemExit("uneven split accepted")
except Exception as e:
    assert "split evenly" in str(e), e
print("OK")
"""


@pytest.mark.parametrize("algo", ["nsmbs", "map-elites"])
def test_sharded_runs_equal_single_device(algo):
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    env = dict(os.environ, XLA_FLAGS=(os.environ.get("XLA_FLAGS", "") + " --xla_force_host_platform_device_count=4").strip(),
               JAX_PLATFORMS="cpu")
    r = subprocess.run([sys.executable, "-c", CHILD, algo], env=env, cwd=root, capture_output=True, text=True, timeout=900)
    assert r.returncode == 0 and "OK" in r.stdout, r.stderr[-3000:]
