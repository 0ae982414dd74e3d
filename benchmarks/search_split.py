"""Where a generation of a jitted search spends its time (GPU diagnostic for the sweep target).

    python benchmarks/search_split.py --backend warp --seeds 10 [--repeats 3] [--trace DIR]

One process, paper sizes (mu 100, lambda 50; ``--mu`` / ``--lam`` for a smoke run), ``seeds`` runs, so ``50 x seeds`` children a
generation, evaluated as one chunk. Each of these is jitted alone and timed on the same inputs,
in rounds of alternating order (``nsmbs_jax.bench.alternating``), medians printed as one JSON row:

- ``controls``: genomes -> per-step controls (``policy.batch_controls``);
- ``rollout``: controls -> record (the physics, with the sensor parse);
- ``outcome``: record -> outcome (``outcome.batch_outcome``);
- ``pure``: the three in one program, as ``Evaluator.pure`` (``lax.map`` over one chunk);
- ``ask_tell``: the search's ask and tell on a fixed outcome (no physics);
- ``generation``: ``Search.step``, ask -> evaluate -> tell in one program;
- ``scan``: ``Search.steps`` over ``--scan`` generations (one ``lax.scan``), per generation.

``pure - (controls + rollout + outcome)`` is what fusing them costs or saves; ``generation - pure -
ask_tell`` is the rest of a generation (flattening, moving the record, the loop). ``--trace DIR``
also writes a Perfetto trace (``jax.profiler``) of one ``generation`` call there.
"""
from __future__ import annotations

import argparse
import functools
import json
import os
import statistics
import time


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--backend", default="warp", choices=["warp", "mjx"])
    p.add_argument("--scene", default="kuka_iiwa14/cube")
    p.add_argument("--seeds", type=int, default=10)
    p.add_argument("--scan", type=int, default=3, help="generations in the scanned timing")
    p.add_argument("--repeats", type=int, default=3)
    p.add_argument("--mu", type=int, default=100)
    p.add_argument("--lam", type=int, default=50)
    p.add_argument("--chunk", type=int, default=None, help="episodes per compiled program (default: all children, one chunk)")
    p.add_argument("--only", nargs="+", help="time only these parts (e.g. generation)")
    p.add_argument("--trace", help="folder for a Perfetto trace of one generation")
    a = p.parse_args(argv)

    import nsmbs_jax  # noqa: F401  (XLA flags before jax starts)
    import jax
    import jax.numpy as jnp

    from nsmbs_jax.bench import device_label, _warp_graphs, alternating
    from nsmbs_jax.evaluate import make_evaluator
    from nsmbs_jax.search import SearchConfig, make_search

    r, o = a.scene.split("/")
    cfg = SearchConfig(mu=a.mu, lam=a.lam, k=min(15, a.mu - 1), archive_add=min(10, a.lam))
    B = cfg.lam * a.seeds
    ev = make_evaluator(r, o, a.backend, chunk=a.chunk or B)
    s = make_search(cfg, ev)
    keys = jax.vmap(jax.random.PRNGKey)(jnp.arange(a.seeds))
    st, _, _ = s.init(keys)
    _, children = s._ask(st)
    g = children.reshape((B, -1)).astype(jnp.float32)

    controls = jax.jit(ev._controls)
    rollout = jax.jit(ev._rollout)
    pure = jax.jit(ev.pure)
    ctrl, tg = controls(g)

    @functools.cache
    def record():  # the inputs of outcome and ask_tell, made only if one of them is timed
        rec = rollout(ctrl)
        out = jax.tree.map(lambda x: x.reshape((a.seeds, cfg.lam) + x.shape[1:]), ev._outcome(rec, tg))
        return rec, out

    def asktell():
        st_, ch = s._ask(st)
        return s._tell(st_, ch, record()[1])

    timers = {
        "controls": lambda: controls(g),
        "rollout": lambda: rollout(ctrl),
        "outcome": lambda: ev._outcome(record()[0], tg),
        "pure": lambda: pure(g),
        "ask_tell": asktell,
        "generation": lambda: s.step(st),
        "scan": lambda: s.steps(st, a.scan),
    }
    if a.only:
        timers = {k: f for k, f in timers.items() if k in a.only}
    compile_s = {}
    for k, f in timers.items():  # compile and warm each once
        t = time.perf_counter()
        jax.block_until_ready(f())
        compile_s[k] = time.perf_counter() - t
    names = list(timers)
    times = alternating([lambda f=timers[k]: jax.block_until_ready(f()) for k in names], a.repeats)
    med = {k: statistics.median(t) for k, t in zip(names, times)}
    if "scan" in med:
        med["scan"] /= a.scan
    def diff(a, *bs):  # seconds of part a less parts bs; None unless all were timed (--only)
        return med[a] - sum(med[b] for b in bs) if all(k in med for k in (a, *bs)) else None
    N = int(ctrl.shape[1])
    row = {"scene": a.scene, "backend": a.backend, "seeds": a.seeds, "children": B, "steps": N,
           "device": device_label(), **{f"{k}_s": v for k, v in med.items()},
           "chunk": ev.chunk,
           "ms_per_step_rollout": 1e3 * med["rollout"] / N if "rollout" in med else None,
           "pure_minus_parts_s": diff("pure", "controls", "rollout", "outcome"),
           "generation_rest_s": diff("generation", "pure", "ask_tell"),
           "first_call_s": compile_s, "peak_bytes": _peak(),
           "env": {k: v for k, v in sorted(os.environ.items()) if k.startswith("NSMBS_")}} | _warp_graphs(a.backend)
    print(json.dumps(row), flush=True)
    if a.trace:
        jax.profiler.start_trace(a.trace, create_perfetto_trace=True)
        jax.block_until_ready(s.step(st))
        jax.profiler.stop_trace()
    return 0


def _peak():
    """Most bytes the first device held at once so far (None where the backend does not say)."""
    import jax
    try:
        return (jax.devices()[0].memory_stats() or {}).get("peak_bytes_in_use")
    except Exception:
        return None


if __name__ == "__main__":
    raise SystemExit(main())
