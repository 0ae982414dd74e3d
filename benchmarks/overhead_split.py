"""Where ours loses to raw ``mujoco.rollout`` on the native backend: the per-step sensors (in C) and
everything else of ours (controls, parsing, outcome). Alternating pairs, medians of per-pair ratios.

    python benchmarks/overhead_split.py kuka_iiwa14/cube kuka_iiwa14/mug baxter/pin [--batch=8]
"""
import time, numpy as np, mujoco, jax.numpy as jnp, statistics, sys
from mujoco import rollout as mj_rollout
from nsmbs_jax.evaluate import make_evaluator
args = [a for a in sys.argv[1:] if not a.startswith('--')]
B = int(next((a.split('=')[1] for a in sys.argv[1:] if a.startswith('--batch=')), 8))
for key in args:
    r, o = key.split("/")
    ev = make_evaluator(r, o, "native", threads=1)
    g = np.random.default_rng(0).uniform(-1, 1, (B, ev.genome_size))
    ctrl = np.ascontiguousarray(np.asarray(ev._controls(jnp.asarray(g))[0]), dtype=np.float64)
    nat = ev._native
    init = np.repeat(nat.initial_state[None], B, 0)
    ms = {"plain": ev.scene.model, "sensors": nat.model}
    ds = {k: [mujoco.MjData(m)] for k, m in ms.items()}
    t = {k: [] for k in ms}
    full = []
    for i in range(6 if B > 16 else 8):
        for k in (("plain", "sensors") if i % 2 else ("sensors", "plain")):
            t0 = time.perf_counter(); mj_rollout.rollout(ms[k], ds[k], init, ctrl, initial_warmstart=np.zeros((B, ms[k].nv))); t[k].append(time.perf_counter() - t0)
        t0 = time.perf_counter(); ev(g); full.append(time.perf_counter() - t0)
    r1 = statistics.median(p / s for p, s in zip(t["plain"], t["sensors"]))
    r2 = statistics.median(p / s for p, s in zip(t["plain"], full))
    print(f"{key}: raw/sensor-rollout {r1:.3f}  raw/full-evaluator {r2:.3f}", flush=True)
