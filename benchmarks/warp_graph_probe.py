"""Why did the ``warp`` rollout recapture CUDA graphs when called on its own? (GPU diagnostic)

    NSMBS_WARP_STEP_IO=none python benchmarks/warp_graph_probe.py --variant plain --batch 512 --steps 200

MJX's default ``WARP`` graph mode keeps up to 32 CUDA graphs per FFI call, keyed by its buffers'
addresses. Called on its own (``jax.jit(rollout)``), the rollout filled that cache and cost about
19.7 ms a step (H100, 512 worlds), while inside the search's jitted generation loop it cost about
0.9 ms. This script times one way of calling the rollout per process (the graph cache is per
process) and prints one JSON row: milliseconds a step and the most graphs one FFI call cached.
Variants: ``plain`` (``jax.jit(rollout)(ctrl)``, as ``nsmbs bench --steps`` does), ``map1`` (under
``lax.map`` over one chunk, as ``Evaluator.pure`` runs one chunk) and ``loop2`` (twice inside a
``fori_loop`` with a traced trip count, as a generation loop wraps it).

Session 10 (H100, rows in ``benchmarks/gpu_h100_2026-12-16.json``): all three recaptured (32
graphs, ~19 ms a step), also without XLA's command buffers or while-loop double buffering;
``XLA_FLAGS=--xla_gpu_enable_dynamic_slice_fusion=false`` replayed one graph at 0.73 ms a step. So
XLA's dynamic-slice fusion handed the FFI call a slice of the stacked controls and outputs at a new
address every step. The rollout now routes the step's control and sensor row through a computed
buffer (``NSMBS_WARP_STEP_IO``, default ``inout``: 0.68 ms a step, one graph; ``in`` alone 1.5 ms,
``out`` alone 17 ms; ``none`` is the old way).
"""
from __future__ import annotations

import argparse
import json
import os
import statistics
import time


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--variant", choices=["plain", "map1", "loop2"], default="plain")
    p.add_argument("--scene", default="kuka_iiwa14/cube")
    p.add_argument("--batch", type=int, default=512)
    p.add_argument("--steps", type=int, default=200)
    p.add_argument("--repeats", type=int, default=3)
    a = p.parse_args(argv)

    import jax
    import jax.numpy as jnp
    import numpy as np

    from nsmbs_jax.bench import alternating
    from nsmbs_jax.evaluate import make_evaluator
    from nsmbs_jax.rollout.warp_backend import graph_cache_sizes, graph_mode

    r, o = a.scene.split("/")
    ev = make_evaluator(r, o, "warp", chunk=a.batch)
    g = jnp.asarray(np.random.default_rng(0).uniform(-1, 1, (a.batch, ev.genome_size)), jnp.float32)
    ctrl = ev._controls(g)[0][:, :a.steps]
    roll = ev._rollout

    def total(rec):  # a scalar of every episode's record, so nothing is dead code
        return jnp.sum(rec.obj_pos[:, -1]) + jnp.sum(rec.finite)

    passes = 1
    if a.variant == "plain":
        f = jax.jit(lambda c: total(roll(c)))
        args = (ctrl,)
    elif a.variant == "map1":
        f = jax.jit(lambda c: jnp.sum(jax.lax.map(lambda x: total(roll(x)), c[None])))
        args = (ctrl,)
    else:
        passes = 2
        f = jax.jit(lambda c, n: jax.lax.fori_loop(0, n, lambda i, acc: acc + total(roll(c + 0.0 * acc)), 0.0))
        args = (ctrl, jnp.int32(passes))
    t = time.perf_counter()
    jax.block_until_ready(f(*args))
    first = time.perf_counter() - t
    tm = statistics.median(alternating([lambda: jax.block_until_ready(f(*args))], a.repeats)[0])
    row = {"variant": a.variant, "scene": a.scene, "batch": a.batch, "steps": a.steps, "passes": passes,
           "ms_per_step": 1e3 * tm / (a.steps * passes), "steps_per_s": a.batch * a.steps * passes / tm,
           "compile_s": first - tm, "warp_graph": getattr(graph_mode(), "name", "default"),
           "warp_graphs_max": max(graph_cache_sizes(), default=None), "xla_flags": os.environ.get("XLA_FLAGS", ""),
           "device": jax.devices()[0].device_kind}
    print(json.dumps(row), flush=True)


if __name__ == "__main__":
    main()
