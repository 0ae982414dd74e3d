"""MJX kinematics time on the CPU against the depth of a hinge chain, with XLA's CPU fusion
emitters on and off (each in a fresh process). On jaxlib 0.10 the cost with the emitters on grows
about 20x per extra level past 6 bodies; off, it stays about 1-2 ms.

    python benchmarks/mjx_cpu_depth.py [--depths 2 4 6 7 8]
"""
import argparse
import json
import os
import subprocess
import sys

CHILD = r"""
import os, sys, time, json
os.environ["NSMBS_KEEP_XLA_FLAGS"] = "1"
import jax, mujoco
from mujoco import mjx
from mujoco.mjx._src import smooth
n = int(sys.argv[1])
inner = ""
for i in range(n):
    inner = '<body pos="0 0 .1"><joint type="hinge" axis="0 1 0"/><geom type="capsule" size=".02 .05" contype="0" conaffinity="0"/>' + inner + "</body>"
m = mujoco.MjModel.from_xml_string("<mujoco><worldbody>" + inner + "</worldbody></mujoco>")
mx = mjx.put_model(m); d = mjx.make_data(mx)
f = jax.jit(smooth.kinematics)
jax.block_until_ready(f(mx, d))
t = time.perf_counter()
for _ in range(3):
    out = f(mx, d)
jax.block_until_ready(out)
print(json.dumps({"depth": n, "ms": (time.perf_counter() - t) / 3 * 1e3, "jax": jax.__version__}))
"""


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--depths", nargs="+", type=int, default=[2, 4, 6, 7, 8])
    p.add_argument("--timeout", type=float, default=120)
    a = p.parse_args()
    for flag in ("", "--xla_cpu_use_fusion_emitters=false"):
        for n in a.depths:
            env = dict(os.environ, XLA_FLAGS=flag, JAX_PLATFORMS="cpu")
            try:
                r = subprocess.run([sys.executable, "-c", CHILD, str(n)], env=env, capture_output=True, text=True, timeout=a.timeout)
                line = [x for x in r.stdout.splitlines() if x.startswith("{")]
                res = json.loads(line[-1]) if line else {"depth": n, "error": r.stderr.strip().splitlines()[-1:]}
            except subprocess.TimeoutExpired:
                res = {"depth": n, "ms": None, "timeout_s": a.timeout}
            res["xla_flags"] = flag or "(none)"
            print(json.dumps(res), flush=True)


if __name__ == "__main__":
    main()
