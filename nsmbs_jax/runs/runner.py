"""``run(config, out_dir)``: a search with its run directory, progress bar, checkpoints and exact resume.

Run directory:
  config.json      the RunConfig plus versions and the backend actually used
  metrics.jsonl    one line per seed per generation (cumulative values)
  summary.json     per seed and aggregated metrics
  repertoire.npz   every successful evaluation (append-only chunks, see runs.repertoire)
  timing.jsonl     one line per call of run/resume: where its time went and evaluations per second
  checkpoints/     orbax checkpoints every ``checkpoint_every`` generations, at the end, on SIGINT/SIGTERM
"""
from __future__ import annotations

import json
import os
import shutil
import signal
import sys
import time

import jax
import jax.numpy as jnp
import numpy as np

from ..errors import InputError
from ..jsonfile import write_json
from ..scenes import get_robot
from . import checkpoint, repertoire
from ..search.hyper import Hyper
from .config import RunConfig
from .metrics import N_CELLS, aggregate, quaternion_cell, summarize_seed


def _versions():
    """Versions of what a run's numbers depend on, and the device they came from. A package found
    on the path but not installed (no metadata, e.g. wheels unpacked with ``pip --target``) gives its
    module's ``__version__``, if that module is loaded."""
    from importlib.metadata import version
    out = {}
    for dist, mod in (("nsmbs_jax", "nsmbs_jax"), ("jax", "jax"), ("jaxlib", "jaxlib"), ("mujoco", "mujoco"),
                      ("mujoco-mjx", None), ("warp-lang", "warp"), ("numpy", "numpy")):
        try:
            out[dist] = version(dist)
        except Exception:
            v = getattr(sys.modules.get(mod or ""), "__version__", None)
            out[dist] = str(v) if v is not None else None
    out["python"] = sys.version.split()[0]
    out["jax_backend"] = jax.default_backend()
    out["device"] = _device_kind()
    return out


def _device_kind():
    """The first JAX device's kind (e.g. ``NVIDIA H100 80GB HBM3``, ``cpu``)."""
    return getattr(jax.devices()[0], "device_kind", None)


class _Host:
    """Host-side accumulators per seed (checkpointed with the state)."""

    def __init__(self, n):
        self.evaluations = np.zeros(n, np.int64)
        self.successes = np.zeros(n, np.int64)
        self.init_successes = np.zeros(n, np.int64)
        self.init_evaluations = np.zeros(n, np.int64)
        self.cells = np.zeros((n, N_CELLS), bool)
        self.first = -np.ones(n, np.int64)
        self.styles = np.zeros((n, 5), np.int64)

    def tree(self):
        return dict(vars(self))

    def load(self, tree):
        for k, v in tree.items():
            setattr(self, k, np.asarray(v))


class _Stop:
    def __init__(self):
        self.flag = False
        self._old = {}

    def __enter__(self):
        for s in (signal.SIGINT, signal.SIGTERM):
            try:
                self._old[s] = signal.signal(s, self._handler)
            except ValueError:  # not the main thread
                pass
        return self

    def _handler(self, signum, frame):
        self.flag = True

    def __exit__(self, *exc):
        for s, h in self._old.items():
            signal.signal(s, h)


def _prepare_dir(out_dir, resume, overwrite):
    if resume:
        if not os.path.isfile(os.path.join(out_dir, "config.json")):
            raise InputError(f"nothing to resume: {out_dir} has no config.json")
        return
    if os.path.exists(out_dir) and os.listdir(out_dir):
        if not overwrite:
            raise InputError(f"run directory {out_dir} exists and is not empty: use --resume to continue it or --overwrite to replace it")
        shutil.rmtree(out_dir)
    os.makedirs(out_dir, exist_ok=True)


def run(config: RunConfig, out_dir: str, *, resume: bool = False, overwrite: bool = False, progress: bool = True,
        generations: int | None = None, stop_after: int | None = None) -> dict:
    """Runs (or resumes) ``config`` in ``out_dir``; returns the summary (also in summary.json).

    ``generations`` overrides the target when resuming; ``stop_after`` stops (with a checkpoint)
    after that many generations of this call, as an interruption would (for tests).
    """
    from ..evaluate import default_backend, make_evaluator
    from ..search import make_search

    t_call = time.time()
    if not resume and config is None:
        raise InputError("a RunConfig is needed unless resuming")
    _prepare_dir(out_dir, resume, overwrite)
    cfg_path = os.path.join(out_dir, "config.json")
    if resume:
        config = stored_config(out_dir)
        if generations is not None:
            import dataclasses
            if generations < 0:
                raise InputError(f"generations must be >= 0, got {generations}")
            config = dataclasses.replace(config, generations=generations)
    backend = config.backend or default_backend()
    ev = make_evaluator(config.robot, config.object, backend, threads=config.threads, interpolation=config.interpolation,
                        options=config.scene_options())
    devs = jax.devices() if backend == "mjx" else []  # warp: one device (its FFI calls are not sharded here)
    R = config.runs
    scfg = config.search_config()
    search = make_search(scfg, ev, devices=devs if len(devs) > 1 and R % len(devs) == 0 else None)
    variants = config.variants()
    variant = np.arange(R) // config.seeds  # run i: variant i // seeds, seed seed + i % seeds
    seeds = config.seed + np.arange(R) % config.seeds
    keys = jax.vmap(jax.random.PRNGKey)(jnp.asarray(seeds))
    hyper = Hyper.stack(scfg, [variants[v] for v in variant])
    host = _Host(R)
    ck_dir = os.path.join(out_dir, "checkpoints")
    met_path, rep_path = os.path.join(out_dir, "metrics.jsonl"), os.path.join(out_dir, "repertoire.npz")
    is_mug = ev.scene.obj.has_parts

    def record(gen, genomes, out):
        """Bookkeeping of one generation's evaluations (genomes [R, n, G], outcome [R, n])."""
        succ = np.asarray(out.success)
        touched = np.asarray(out.touched).sum(axis=1)  # valid episodes whose hand touched the object
        comps = np.asarray(out.components)
        rows = {f: [] for f in repertoire.FIELDS}
        lines = []
        for i in range(R):
            s = np.flatnonzero(succ[i])
            n = succ.shape[1]
            host.evaluations[i] += n
            host.successes[i] += len(s)
            if gen == 0:
                host.init_evaluations[i] = n
                host.init_successes[i] = len(s)
            if len(s):
                b4 = comps[i, s, 10:14]
                host.cells[i, quaternion_cell(b4)] = True
                if host.first[i] < 0:
                    host.first[i] = gen
                st = np.asarray(out.style)[i, s]
                np.add.at(host.styles[i], st, 1)
                rows["genome"].append(np.asarray(genomes)[i, s].astype(np.float32))
                rows["b3"].append(comps[i, s, 7:10].astype(np.float32))
                rows["b4"].append(b4.astype(np.float32))
                rows["seed"].append(np.full(len(s), seeds[i], np.int32))
                rows["variant"].append(np.full(len(s), variant[i], np.int16))
                rows["generation"].append(np.full(len(s), gen, np.int32))
                rows["energy"].append(np.asarray(out.energy)[i, s].astype(np.float32))
                rows["style"].append(st.astype(np.int8))
            den = host.evaluations[i] - host.init_evaluations[i]
            lines.append({"seed": int(seeds[i]), **({"variant": int(variant[i])} if config.vary else {}), "generation": int(gen), "evaluations": int(host.evaluations[i]),
                          "successes": int(host.successes[i]), "coverage": float(host.cells[i].sum()) / N_CELLS,
                          "sample_efficiency": float(host.successes[i] - host.init_successes[i]) / den if den else 0.0,
                          "generation_successes": int(len(s)), "generation_sample_efficiency": float(len(s)) / n,
                          "generation_touched": int(touched[i])})
        return rows, lines

    def flush(g0, g1, rows_list, lines_list):
        rows = {f: [x for r in rows_list for x in r[f]] for f in repertoire.FIELDS}
        if rows["genome"]:
            repertoire.append_chunk(rep_path, g0, g1, {f: np.concatenate(v) for f, v in rows.items()})
        with open(met_path, "a") as fh:
            for lines in lines_list:
                for ln in lines:
                    fh.write(json.dumps(ln) + "\n")

    def save_ckpt(gen, states):
        checkpoint.save(ck_dir, gen, {"state": states, "host": host.tree()})

    def initial_generation():
        """Generation 0 (its evaluations, records and checkpoint), from the seeds alone."""
        states, genomes0, out0 = search.init(keys, hyper)
        rows, lines = record(0, genomes0, out0)
        flush(0, 0, [rows], [lines])
        save_ckpt(0, states)
        return states

    start_gen = 0
    if resume:
        template_states = _state_template(search, keys, hyper)
        g, tree = checkpoint.restore_latest(ck_dir, {"state": template_states, "host": host.tree()})
        # Records after the checkpoint's generation go; with no usable checkpoint (stopped before the
        # first, or every one unreadable) all of them go, and since a run is a function of its config,
        # it starts over from generation 0.
        _truncate_metrics(met_path, -1 if g is None else g)
        repertoire.truncate(rep_path, -1 if g is None else g)
        if g is None:
            print(f"nsmbs: no usable checkpoint in {ck_dir}; starting the run over from generation 0", file=sys.stderr)
            states = initial_generation()
        else:
            states = jax.tree.map(jnp.asarray, tree["state"])
            host.load(tree["host"])
            start_gen = g
    else:
        meta = config.to_dict()
        meta["backend"] = backend
        meta["versions"] = _versions()
        write_json(cfg_path, meta)
        why = get_robot(config.robot).cannot_grasp.get(config.object)
        if why:
            print(f"nsmbs: note: {config.robot} is declared unable to grasp the {config.object} ({why}); "
                  f"expect no successes", file=sys.stderr)
        states = initial_generation()

    target = config.generations
    bar = None
    if progress and target > start_gen:
        from tqdm.auto import tqdm
        bar = tqdm(total=target, initial=start_gen, desc=f"{config.algo} {config.robot}/{config.object}", unit="gen",
                   dynamic_ncols=True, file=sys.stderr)
    gen = start_gen
    chunk = 1 if backend == "native" else min(10, config.checkpoint_every)
    t0, e0 = time.time(), int(host.evaluations.sum())
    done_here = 0
    chunk_s = []  # seconds of each scanned chunk of generations (the first one compiles it)
    book_s = 0.0  # seconds spent recording and checkpointing

    def plan(stop):
        """Generations in the next chunk: 0 at the target, on a stop signal or at ``stop_after``."""
        if gen >= target or stop.flag or (stop_after is not None and done_here >= stop_after):
            return 0
        n = min(chunk, target - gen, config.checkpoint_every - gen % config.checkpoint_every)
        return n if stop_after is None else min(n, stop_after - done_here)

    def keep(g0, g1, ch, out, states):
        """Records of generations g0 + 1..g1 (one chunk) and the checkpoint that falls on g1."""
        ch, out = jax.device_get((ch, out))  # one transfer of the chunk, not one per field and seed
        rows_l, lines_l = [], []
        for j in range(g1 - g0):
            rows, lines = record(g0 + 1 + j, ch[j], jax.tree.map(lambda x: x[j], out))
            rows_l.append(rows)
            lines_l.append(lines)
        flush(g0 + 1, g1, rows_l, lines_l)
        if g1 % config.checkpoint_every == 0 or g1 == target:
            save_ckpt(g1, states)

    with _Stop() as stop:
        n = plan(stop)
        pending = (n, time.time(), search.steps(states, n)) if n else None
        while pending is not None:
            n, tc, (states, ch, out) = pending
            jax.block_until_ready(out)
            chunk_s.append((n, time.time() - tc))
            g0 = gen
            gen += n
            done_here += n
            # With a jitted search the next chunk is dispatched before this one is recorded, so the
            # device runs it while the host writes records and checkpoints (nothing is donated: the
            # state checkpointed below stays valid as the next chunk's input).
            nxt = plan(stop)
            pending = (nxt, time.time(), search.steps(states, nxt)) if nxt else None
            tb = time.time()
            try:
                keep(g0, gen, ch, out, states)
            except BaseException:
                if pending is not None:  # never left running: jaxlib 0.10's CPU client can hang at exit
                    jax.block_until_ready(pending[2])
                raise
            book_s += time.time() - tb
            if bar is not None:
                el = max(time.time() - t0, 1e-9)
                bar.set_postfix(evals_s=f"{(host.evaluations.sum() - e0) / el:.1f}", successes=int(host.successes.sum()))
                bar.update(n)
        if gen % config.checkpoint_every and gen != target:
            save_ckpt(gen, states)  # interrupted: keep what was done
    if bar is not None:
        bar.close()
    _append_timing(os.path.join(out_dir, "timing.jsonl"), backend, R, start_gen, gen, t_call, t0, chunk_s,
                   int(host.evaluations.sum()) - e0, book_s)
    summary = _summary(config, backend, seeds, variant, host, is_mug, gen)
    write_json(os.path.join(out_dir, "summary.json"), summary)
    return summary


def _append_timing(path, backend, runs, g0, g1, t_call, t_loop, chunk_s, evaluations, bookkeeping_s):
    """One line of timing.jsonl: ``startup_s`` (evaluator, compiles, generation 0 or the restore),
    ``search_s`` (generations g0..g1, checkpoints and records included), ``steady_s_per_generation``
    (the scanned chunks after the first, which compiled the scan; None with a single chunk; from a
    chunk's dispatch to its end, so with a jitted search it includes any wait for the host's
    bookkeeping of the chunk before), ``bookkeeping_s`` (records and checkpoints, which a jitted
    search overlaps with the next chunk), ``chunk_seconds`` ([generations, seconds] of each chunk, to
    show whether a generation's cost changes as the run goes on)."""
    now = time.time()
    later = chunk_s[1:]
    steady = sum(s for _, s in later) / sum(n for n, _ in later) if later else None
    line = {"from_generation": int(g0), "to_generation": int(g1), "runs": int(runs), "backend": backend,
            "device": _device_kind(), "startup_s": t_loop - t_call,
            "search_s": now - t_loop, "evaluations": int(evaluations),
            "evaluations_per_s": evaluations / (now - t_loop) if now > t_loop and evaluations else None,
            "steady_s_per_generation": steady, "bookkeeping_s": bookkeeping_s,
            "chunk_seconds": [[int(n), s] for n, s in chunk_s]}
    with open(path, "a") as fh:
        fh.write(json.dumps(line) + "\n")


def _summary(config, backend, seeds, variant, host, is_mug, gen):
    per = []
    variants = config.variants()
    for i, s in enumerate(seeds):
        d = summarize_seed(host.successes[i], host.init_successes[i], host.evaluations[i], host.init_evaluations[i],
                           host.cells[i].sum(), int(host.first[i]) if host.first[i] >= 0 else None)
        d["seed"] = int(s)
        if config.vary:
            d["variant"] = int(variant[i])
            d["values"] = variants[variant[i]]
        d["evaluations"] = int(host.evaluations[i])
        per.append(d)

    def styles(rows):
        return {k: int(host.styles[rows, k].sum()) for k in range(1, 5)} if is_mug else None

    out = {"robot": config.robot, "object": config.object, "algo": config.algo, "backend": backend,
           "generations": int(gen), "target_generations": config.generations, "complete": gen >= config.generations,
           "seeds": per, "aggregate": aggregate(per, styles(slice(None)))}
    if config.vary:
        out["variants"] = [{"variant": v, "values": vals,
                            "aggregate": aggregate([p for p in per if p["variant"] == v], styles(variant == v))}
                           for v, vals in enumerate(variants)]
    return out


def _truncate_metrics(path, last_gen):
    if not os.path.exists(path):
        return
    keep = []
    with open(path) as fh:
        for line in fh:
            try:
                d = json.loads(line)
            except json.JSONDecodeError:
                break  # a torn last line
            if d["generation"] <= last_gen:
                keep.append(line if line.endswith("\n") else line + "\n")
    tmp = path + ".tmp"
    with open(tmp, "w") as fh:
        fh.writelines(keep)
    os.replace(tmp, path)


def _state_template(search, keys, hyper):
    """Shapes/dtypes of the vmapped search state, without evaluating anything."""
    from ..outcome import DESCRIPTOR_SIZE, Outcome
    R, mu, G = keys.shape[0], search.cfg.mu, search.genome_size
    f, b, i = jnp.float32, jnp.bool_, jnp.int32
    S = jax.ShapeDtypeStruct
    out = Outcome(components=S((R, mu, DESCRIPTOR_SIZE), f), masks=S((R, mu, 4), b), success=S((R, mu), b),
                  valid=S((R, mu), b), energy=S((R, mu), f), t_touch=S((R, mu), i), t_grasp=S((R, mu), i),
                  style=S((R, mu), i), touched=S((R, mu), b))
    return jax.eval_shape(jax.vmap(search.algo.init), keys, S((R, mu, G), f), out, hyper)


def sweep(configs, out_dir: str, *, overwrite: bool = False, progress: bool = True) -> list[dict]:
    """Runs several configurations, each in ``out_dir/<robot>-<object>-<algo>``; returns the summaries.

    Seeds of one configuration already run together (the runs axis of the search). A directory that
    already holds the configuration's run is continued, up to the configuration's generations if
    that is more than the run's (the stored backend and threads are kept); one that holds a run of
    another configuration is an error, before anything runs, unless ``overwrite``."""
    os.makedirs(out_dir, exist_ok=True)
    plans = []
    for c in configs:
        d = os.path.join(out_dir, f"{c.robot}-{c.object}-{c.algo}")
        resume = os.path.isfile(os.path.join(d, "config.json")) and not overwrite
        more = None
        if resume:
            stored = stored_config(d)
            differ = _differences(stored, c)
            if differ:
                raise InputError(f"{d} holds a run of another configuration ({', '.join(differ)} differ): "
                                 f"pass overwrite (--overwrite) to replace it, or use another output folder")
            more = c.generations if c.generations > stored.generations else None
        plans.append((c, d, resume, more))
    return [run(c, d, resume=resume, overwrite=overwrite, progress=progress, generations=more)
            for c, d, resume, more in plans]


def stored_config(d: str) -> RunConfig:
    """The configuration a run directory holds (its ``config.json``)."""
    try:
        with open(os.path.join(d, "config.json")) as fh:
            return RunConfig.from_stored(json.load(fh))
    except FileNotFoundError:
        raise InputError(f"{d} is not a run directory (no config.json)") from None
    except json.JSONDecodeError as exc:
        raise InputError(f"{d}/config.json is corrupt: {exc}") from None


def _differences(stored: RunConfig, wanted: RunConfig) -> list[str]:
    """Fields in which a wanted configuration differs from a directory's stored one, other than those a
    continued run may change or keeps from the directory (generations, backend, threads)."""
    a, b = stored.to_dict(), wanted.to_dict()
    return [k for k in a if k not in ("generations", "backend", "threads") and a[k] != b.get(k)]
