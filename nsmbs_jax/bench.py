"""Throughput of the evaluator and the search, side by side with raw ``mujoco.rollout``.

    nsmbs bench --scenes kuka_iiwa14/cube --backends native --batches 64 256 --json out.json
    python benchmarks/throughput.py ...   (the same)

For each scene x backend x batch: evaluations/s and physics steps/s at the reference episode length
(compile time apart), and - native - the same controls through raw ``mujoco.rollout`` on the plain
scene model (no sensors, nothing of ours) in the same process: ``ratio_to_raw``. That call runs each
thread's share of the batch on one ``MjData``, so an episode starts with the sleep of the one before
(which trees sleep is not part of the state it sets); ``ratio_to_raw_fresh`` is against raw
``mujoco.rollout`` called once per episode on a freshly reset ``MjData``, as ours runs them. Then the search
overhead of one paper-size generation (mu 100, lambda 50) and an end-to-end NSMBS run.
Medians of ``--repeats`` timings; ours and raw are interleaved in rounds of alternating order, and the
ratio is the median of the per-round ratios, so it survives a noisy machine; ``ratio_to_raw_quartiles``
gives their first and third quartiles, the host's noise in that row, and ``ratio_to_raw_best`` the ratio
of the fastest rounds (a busy neighbour only adds time, but one lucky round of either side moves this
figure, so read it with the quartiles).
"""
from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import sys
import time

import numpy as np

from .jsonfile import write_json


def device_label():
    """The machine a row was measured on: JAX's first device, the CPU count and the processor."""
    import jax
    d = jax.devices()[0]
    return f"{d.platform}:{getattr(d, 'device_kind', '')}".strip(":") + f" ({os.cpu_count()} cpus, {platform.processor() or platform.machine()})"


def write_rows(path, rows):
    """Write benchmark ``rows`` (a list of dicts) to ``path`` as indented JSON, whole or not at all
    (:func:`nsmbs_jax.jsonfile.write_json`)."""
    write_json(path, rows)


def alternating(timers, repeats):
    """Seconds of each callable in ``timers``, ``repeats`` times each, the order reversed every other
    round (a b, b a, ...) so that a drift of the host's speed falls on all of them alike."""
    times = [[] for _ in timers]
    for i in range(repeats):
        for k in (range(len(timers)) if i % 2 == 0 else reversed(range(len(timers)))):
            t = time.perf_counter()
            timers[k]()
            times[k].append(time.perf_counter() - t)
    return times


def pair_ratio(a, b):
    """Median over rounds of a[i] / b[i]: a ratio that survives a noisy machine."""
    return statistics.median(x / y for x, y in zip(a, b))


def pair_quartiles(a, b):
    """First and third quartiles over rounds of a[i] / b[i] (the spread behind :func:`pair_ratio`: a
    row whose quartiles straddle a target says more about the host than about the code); ``None``
    with fewer than two rounds."""
    r = [x / y for x, y in zip(a, b)]
    if len(r) < 2:
        return None
    q = statistics.quantiles(r, n=4, method="inclusive")
    return [q[0], q[2]]


def raw_rollout(model, init, ctrl, threads=1, **kw):
    """A callable that runs ``ctrl [B, N, nu]`` from the states ``init [B, nstate]`` through raw
    ``mujoco.rollout`` on ``threads`` threads (its own MjData each), nothing of ours around it;
    ``kw`` go to ``mujoco.rollout.rollout`` (output arrays, a pool's ``rollout`` as ``run=``)."""
    import mujoco
    from mujoco import rollout as mj_rollout
    data = [mujoco.MjData(model) for _ in range(threads)]
    run = kw.pop("run", mj_rollout.rollout)
    warm = np.zeros((ctrl.shape[0], model.nv))
    return lambda: run(model, data, init, ctrl, initial_warmstart=warm, **kw)


def raw_fresh_rollout(model, init, ctrl, threads=1):
    """A callable that runs ``ctrl [B, N, nu]`` through raw ``mujoco.rollout``, each episode its own call
    on an ``MjData`` that ``mj_resetData`` has just reset, on ``threads`` Python threads (the GIL is
    released in the call; ``rollout.native.run_episodes``); it returns the state [B, N, nstate].
    Nothing else of ours is in it: the plain scene model, no sensors, no listed pairs; only the
    episodes are kept apart as ours keeps them."""
    from concurrent.futures import ThreadPoolExecutor

    import mujoco

    from .rollout.native import run_episodes
    ctrl = np.ascontiguousarray(ctrl, np.float64)
    init = np.ascontiguousarray(init, np.float64)
    (B, N, _), S = ctrl.shape, init.shape[1]
    data = [mujoco.MjData(model) for _ in range(threads)]
    pool = ThreadPoolExecutor(threads) if threads > 1 else None

    def call():
        state = np.empty((B, N, S))
        run_episodes(model, data, init, ctrl, dict(state=state, sensordata=np.empty((B, N, model.nsensordata))), pool)
        return state
    return call


def bench_native(scene_key, batch, threads, repeats, steps=None, sleep=True):
    """Native evaluations/s at one batch size and thread count, with raw ``mujoco.rollout`` on the same
    scene model (``sleep``: MuJoCo's sleeping, on both) interleaved, and the ratio."""
    import jax.numpy as jnp

    from nsmbs_jax.evaluate import make_evaluator
    r, o = scene_key.split("/")
    ev = make_evaluator(r, o, "native", threads=threads, options=_options(sleep=sleep))
    rng = np.random.default_rng(0)
    g = rng.uniform(-1, 1, (batch, ev.genome_size))
    ctrl, _ = ev._controls(jnp.asarray(g))
    ctrl = np.asarray(ctrl, np.float64)
    if steps:
        ctrl = ctrl[:, :steps]
    N = ctrl.shape[1]
    init = np.repeat(ev._native.initial_state[None], batch, 0)  # sensors add no state: same start for both
    ev(g[:2])  # warm the jitted control/outcome functions
    # ours in the middle: in every round (a b c, then c b a) it runs next to each ceiling
    raw, ours, fresh = alternating([raw_rollout(ev.scene.model, init, ctrl, threads),  # the plain scene: no sensors
                                    lambda: ev._native.run(ctrl) if steps else ev(g),
                                    raw_fresh_rollout(ev.scene.model, init, ctrl, threads)], repeats)
    t_o, t_r, t_f = (statistics.median(t) for t in (ours, raw, fresh))
    return {"scene": scene_key, "backend": "native", "batch": batch, "threads": threads, "device": device_label(),
            "sleep": sleep, "steps": N, "evals_per_s": batch / t_o, "steps_per_s": batch * N / t_o, "raw_steps_per_s": batch * N / t_r,
            "ratio_to_raw": pair_ratio(raw, ours), "ratio_to_raw_quartiles": pair_quartiles(raw, ours),
            "ratio_to_raw_best": min(raw) / min(ours), "raw_fresh_steps_per_s": batch * N / t_f,
            "ratio_to_raw_fresh": pair_ratio(fresh, ours), "compile_s": 0.0, "evals_per_s_per_thread": batch / t_o / threads}


def _options(iterations=None, ls_iterations=None, timestep=None, sleep=True):
    from nsmbs_jax.scenes import SceneOptions
    kw = {"sleep": sleep}
    if iterations:
        kw.update(iterations=iterations, ls_iterations=ls_iterations)
    if timestep:
        kw.update(timestep=timestep)
    return SceneOptions(**kw)


def bench_mjx(scene_key, batch, repeats, iterations=None, ls_iterations=None, timestep=None, backend="mjx",
              steps=None, raw=True):
    """Evaluations and physics steps per second of a jittable backend (``mjx`` or ``warp``) at one batch
    size; for ``warp`` also raw MuJoCo Warp with the same controls (``rollout.warp_raw``), interleaved,
    and the ratio. ``steps`` cuts the episodes and then times the rollout alone (as the native bench
    does), since the outcome needs whole episodes. ``raw=False`` times ours alone (no raw MuJoCo Warp
    in the process, e.g. to see whether its kernels and graphs slow ours down)."""
    import jax
    import jax.numpy as jnp

    from nsmbs_jax.evaluate import make_evaluator
    r, o = scene_key.split("/")
    opts = _options(iterations, ls_iterations, timestep)
    ev = make_evaluator(r, o, backend, options=opts, chunk=batch)
    g = jnp.asarray(np.random.default_rng(0).uniform(-1, 1, (batch, ev.genome_size)), jnp.float32)
    ctrl, _ = ev._controls(g)
    if steps:
        ctrl = ctrl[:, :steps]
        f, x = jax.jit(ev._rollout), ctrl
    else:
        f, x = jax.jit(ev.pure), g
    t = time.perf_counter()
    jax.block_until_ready(f(x))
    comp = time.perf_counter() - t
    timers = [lambda: jax.block_until_ready(f(x))]
    if backend == "warp" and raw:
        from nsmbs_jax.rollout.warp_raw import raw_warp
        timers.append(raw_warp(ev.scene, np.asarray(ctrl)))
    times = alternating(timers, repeats)
    tm = statistics.median(times[0])
    N = ctrl.shape[1]
    raw = ratio = None
    if len(times) > 1:
        raw, ratio = batch * N / statistics.median(times[1]), pair_ratio(times[1], times[0])
    row = {"scene": scene_key, "backend": backend, "batch": batch, "threads": None, "device": device_label(), "steps": N,
           "solver": f"{opts.iterations}/{opts.ls_iterations}", "timestep": opts.timestep, "evals_per_s": batch / tm, "steps_per_s": batch * N / tm,
           "raw_steps_per_s": raw, "ratio_to_raw": ratio, "compile_s": comp - tm}
    return row | _warp_graphs(backend)


def bench_search(scene_key, backend, generations, seeds, threads=None, iterations=None, ls_iterations=None,
                 timestep=None, sleep=True):
    """Wall time of ``generations`` NSMBS generations at paper sizes and the share outside physics."""
    import jax

    from nsmbs_jax.evaluate import JITTABLE, make_evaluator
    from nsmbs_jax.search import SearchConfig, make_search
    r, o = scene_key.split("/")
    opts = _options(iterations, ls_iterations, timestep, sleep)
    ev = make_evaluator(r, o, backend, threads=threads, options=opts, chunk=50 * seeds if backend in JITTABLE else 64)
    s = make_search(SearchConfig(), ev)
    keys = jax.vmap(jax.random.PRNGKey)(jax.numpy.arange(seeds))
    t = time.perf_counter()
    st, _, _ = s.init(keys)
    jax.block_until_ready(st)
    st, _, _ = s.steps(st, generations)  # compile (the scan length is static) and warm
    jax.block_until_ready(st)
    t_first = time.perf_counter() - t
    t = time.perf_counter()
    st, _, out = s.steps(st, generations)
    jax.block_until_ready(out)
    wall = time.perf_counter() - t
    # search-only cost: ask + tell on the same state with a fixed outcome (no physics)
    one = jax.tree.map(lambda x: x[-1], out)
    ask, tell = s._ask, s._tell
    st2, ch = ask(st)
    jax.block_until_ready(tell(st2, ch, one))
    reps = 20
    t = time.perf_counter()
    for _ in range(reps):
        st2, ch = ask(st)
        st3 = tell(st2, ch, one)
    jax.block_until_ready(st3)
    overhead = (time.perf_counter() - t) / reps
    per_gen = wall / generations
    row = {"scene": scene_key, "backend": backend, "seeds": seeds, "generations": generations, "device": device_label(),
           "solver": f"{opts.iterations}/{opts.ls_iterations}", "timestep": opts.timestep,
           **({"sleep": sleep} if backend == "native" else {}), "wall_s": wall, "per_generation_s": per_gen, "search_overhead_s": overhead,
           "search_overhead_share": overhead / per_gen, "projected_1000_s": per_gen * 1000, "startup_s": t_first,
           "evals_per_s": 50 * seeds / per_gen}
    return row | _warp_graphs(backend)


def _warp_graphs(backend):
    """For ``warp``: the rollout mode, the episode rollout's steps a graph and its parts (CUDA streams; raw
    MuJoCo Warp is cut alike), MJX's graph mode, the rollout scan's unroll, the determinism bits, and the
    most CUDA graphs one FFI call cached (32: it kept recapturing)."""
    if backend != "warp":
        return {}
    from nsmbs_jax.rollout.warp_backend import (determinism, graph_cache_sizes, graph_mode, graph_steps, rollout_mode,
                                                scan_unroll, world_streams)
    return {"warp_rollout": rollout_mode(), "warp_graph_steps": graph_steps(), "warp_streams": world_streams(), "warp_graph": getattr(graph_mode(), "name", "default"), "warp_unroll": scan_unroll(),
            "warp_deterministic": determinism(),
            "warp_graphs_max": max(graph_cache_sizes(), default=None)}


def markdown(rows):
    keys = ["scene", "backend", "batch", "threads", "solver", "timestep", "sleep", "evals_per_s", "steps_per_s", "raw_steps_per_s", "ratio_to_raw",
            "ratio_to_raw_quartiles", "ratio_to_raw_best", "ratio_to_raw_fresh", "compile_s"]
    out = ["| " + " | ".join(keys) + " |", "|" + "---|" * len(keys)]
    for r in rows:
        if "batch" not in r:
            continue
        out.append("| " + " | ".join(_f(r.get(k)) for k in keys) + " |")
    srows = [r for r in rows if "wall_s" in r]
    if srows:
        k2 = ["scene", "backend", "seeds", "generations", "solver", "timestep", "sleep", "per_generation_s", "search_overhead_share", "projected_1000_s", "evals_per_s"]
        out += ["", "| " + " | ".join(k2) + " |", "|" + "---|" * len(k2)]
        out += ["| " + " | ".join(_f(r.get(k)) for k in k2) + " |" for r in srows]
    return "\n".join(out)


def _f(v):
    if v is None:
        return "-"
    if isinstance(v, list):
        return " to ".join(_f(x) for x in v)
    if isinstance(v, float):
        return f"{v:,.3g}" if abs(v) < 100 else f"{v:,.0f}"
    return str(v)


def main(argv=None):
    from .evaluate import BACKENDS
    from .scenes.objects import OBJECTS
    from .scenes.robots import ROBOT_ALIASES, ROBOTS
    p = argparse.ArgumentParser(prog="nsmbs bench", description=__doc__.split("\n")[0])
    p.add_argument("--robot", nargs="+", default=None, metavar="R",
                   help=f"robots to time (with --object: every pair; {', '.join(ROBOTS)}; aliases {', '.join(ROBOT_ALIASES)})")
    p.add_argument("--object", nargs="+", default=None, metavar="O", help=f"objects to time ({', '.join(OBJECTS)})")
    p.add_argument("--scenes", nargs="+", default=None, metavar="ROBOT/OBJECT",
                   help="scenes as robot/object pairs, instead of --robot and --object (default kuka_iiwa14/cube)")
    p.add_argument("--backend", "--backends", dest="backends", nargs="+", default=["native"], choices=BACKENDS,
                   help="backends to time (default native)")
    p.add_argument("--batches", nargs="*", type=int, default=[64], help="batch sizes (none: search timing only)")
    p.add_argument("--threads", nargs="+", type=int, default=[1, 2], help="native: thread counts to time (default 1 2)")
    p.add_argument("--repeats", type=int, default=3, help="timed rounds per row (default 3)")
    p.add_argument("--steps", type=int, default=None, help="cut episodes to this many steps (tiny runs)")
    p.add_argument("--solver", nargs=2, type=int, action="append", metavar=("ITER", "LS"),
                   help="mjx/warp: solver iterations / line-search pair (repeatable; default: the scene's)")
    p.add_argument("--timestep", type=float, default=None, help="physics step in seconds (default: the scene's 0.005)")
    p.add_argument("--no-sleep", action="store_true", help="native: MuJoCo's sleeping off (ours and raw alike)")
    p.add_argument("--search", type=int, default=0, help="also time this many NSMBS generations (paper sizes)")
    p.add_argument("--search-seeds", type=int, default=1, help="seeds of the timed search (default 1)")
    p.add_argument("--no-raw", action="store_true", help="warp: time ours alone, without raw MuJoCo Warp alongside")
    p.add_argument("--json", help="write the rows to this JSON file (rewritten after every row)")
    p.add_argument("--markdown", help="write the tables to this Markdown file")
    a = p.parse_args(argv)
    if a.scenes and (a.robot or a.object):
        p.error("give --scenes or --robot/--object, not both")
    if a.robot or a.object:
        from .scenes.robots import robot_name
        from .errors import InputError
        try:
            robots = [robot_name(r) for r in (a.robot or ["kuka_iiwa14"])]
        except InputError as exc:
            p.error(str(exc))
        for o in a.object or []:
            if o not in OBJECTS:
                p.error(f"unknown object '{o}' (known: {', '.join(OBJECTS)})")
        a.scenes = [f"{r}/{o}" for r in robots for o in (a.object or ["cube"])]
    a.scenes = a.scenes or ["kuka_iiwa14/cube"]
    import nsmbs_jax  # noqa: F401  (XLA flags before jax starts)
    from nsmbs_jax.evaluate import JITTABLE
    rows = []
    solvers = [tuple(x) for x in a.solver] if a.solver else [(None, None)]

    def add(row):  # the JSON file is rewritten after every row, so a run cut short keeps what it measured
        rows.append(row)
        print(json.dumps(row), flush=True)
        if a.json:
            write_rows(a.json, rows)
    for sc in a.scenes:
        for be in a.backends:
            for b in a.batches:
                if be == "native":
                    for th in a.threads:
                        add(bench_native(sc, b, th, a.repeats, a.steps, sleep=not a.no_sleep))
                else:
                    for it in solvers:
                        add(bench_mjx(sc, b, a.repeats, *it, timestep=a.timestep, backend=be, steps=a.steps,
                                          raw=not a.no_raw))
            if a.search:
                for it in (solvers if be in JITTABLE else [(None, None)]):
                    add(bench_search(sc, be, a.search, a.search_seeds, threads=max(a.threads), iterations=it[0],
                                     ls_iterations=it[1], timestep=a.timestep, sleep=not a.no_sleep))
    md = markdown(rows)
    print(md)
    if a.markdown:
        with open(a.markdown, "w") as fh:
            fh.write(md + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
