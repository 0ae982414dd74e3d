"""``run(config, out_dir)``: a search with its run directory, progress bar, checkpoints and exact resume;
``sweep(configs, out)``: several, those of one scene packed into one batch a generation.

Run directory:
  config.json      the RunConfig plus versions, the backend actually used, the NSMBS_* options and the
                   scene digest a resume checks (scenes.facts_digest)
  metrics.jsonl    one line per seed per generation (cumulative values)
  summary.json     per seed and aggregated metrics
  repertoire.npz   every successful evaluation (append-only chunks, see runs.repertoire)
  timing.jsonl     one line per call of run/resume: where its time went, evaluations per second, memory
  checkpoints/     orbax checkpoints every ``checkpoint_every`` generations, at the end, on SIGINT/SIGTERM
"""
from __future__ import annotations

import contextlib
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
from ..scenes import facts_digest, get_robot
from . import checkpoint, repertoire
from ..search.hyper import Hyper
from .config import RunConfig
from ..outcome import COMPONENT_SLICES
from .metrics import N_CELLS, aggregate, quaternion_cell, summarize_seed

B3, B4 = (slice(*COMPONENT_SLICES[2]), slice(*COMPONENT_SLICES[3]))  # the descriptor's gripper position and orientation


def chunk_generations(backend: str) -> int:
    """Generations in one chunk (one dispatch, one record) on ``backend``: 1 on the native backend,
    whose search runs on the host, 10 where a chunk is one jitted ``lax.scan`` (MJX, Warp)."""
    return 1 if backend == "native" else 10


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


def environment() -> dict:
    """The ``NSMBS_*`` environment variables set in this process: the backend options outside the
    config (``NSMBS_WARP_BOX_BOX`` picks the collider, ``NSMBS_WARP_DETERMINISTIC`` MuJoCo Warp's
    determinism; docs/backends.md), recorded in ``config.json`` so that a run says how it ran."""
    return {k: v for k, v in sorted(os.environ.items()) if k.startswith("NSMBS_")}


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


class _RunFolder:
    """One run of a pack: its configuration, run directory, per-seed host counts, records and
    checkpoints. The records are those of the run alone whichever pack it runs in."""

    def __init__(self, config: RunConfig, out_dir: str, backend: str):
        self.config, self.dir, self.backend = config, out_dir, backend
        R = self.runs = config.runs
        variants = config.variants()
        self.variant = np.arange(R) // config.seeds  # run i: variant i // seeds, seed seed + i % seeds
        self.seeds = config.seed + np.arange(R) % config.seeds
        self.keys = jax.vmap(jax.random.PRNGKey)(jnp.asarray(self.seeds))
        self.hyper = Hyper.stack(config.search_config(), [variants[v] for v in self.variant])
        self.host = _Host(R)
        self.ck_dir = os.path.join(out_dir, "checkpoints")
        self.met_path, self.rep_path = os.path.join(out_dir, "metrics.jsonl"), os.path.join(out_dir, "repertoire.npz")
        self.target = config.generations
        self.gen = self.start_gen = 0
        self.states = None
        self.saved = None  # generation of the newest checkpoint written or restored
        self.chunk_s = []  # [generations, seconds] of each chunk this run took part in
        self.memory = []  # [generation, host RSS MB, device MB in use] after each chunk
        self.book_s = 0.0
        self.e0 = 0

    def record(self, gen, genomes, out):
        """Bookkeeping of one generation's evaluations (genomes [R, n, G], outcome [R, n])."""
        host, seeds, variant = self.host, self.seeds, self.variant
        succ = np.asarray(out.success)
        touched = np.asarray(out.touched).sum(axis=1)  # valid episodes whose hand touched the object
        comps = np.asarray(out.components)
        rows = {f: [] for f in repertoire.FIELDS}
        lines = []
        for i in range(self.runs):
            s = np.flatnonzero(succ[i])
            n = succ.shape[1]
            host.evaluations[i] += n
            host.successes[i] += len(s)
            if gen == 0:
                host.init_evaluations[i] = n
                host.init_successes[i] = len(s)
            if len(s):
                b4 = comps[i, s, B4]
                host.cells[i, quaternion_cell(b4)] = True
                if host.first[i] < 0:
                    host.first[i] = gen
                st = np.asarray(out.style)[i, s]
                np.add.at(host.styles[i], st, 1)
                rows["genome"].append(np.asarray(genomes)[i, s].astype(np.float32))
                rows["b3"].append(comps[i, s, B3].astype(np.float32))
                rows["b4"].append(b4.astype(np.float32))
                rows["seed"].append(np.full(len(s), seeds[i], np.int32))
                rows["variant"].append(np.full(len(s), variant[i], np.int16))
                rows["generation"].append(np.full(len(s), gen, np.int32))
                rows["energy"].append(np.asarray(out.energy)[i, s].astype(np.float32))
                rows["style"].append(st.astype(np.int8))
            den = host.evaluations[i] - host.init_evaluations[i]
            lines.append({"seed": int(seeds[i]), **({"variant": int(variant[i])} if self.config.vary else {}),
                          "generation": int(gen), "evaluations": int(host.evaluations[i]),
                          "successes": int(host.successes[i]), "coverage": float(host.cells[i].sum()) / N_CELLS,
                          "sample_efficiency": float(host.successes[i] - host.init_successes[i]) / den if den else 0.0,
                          "generation_successes": int(len(s)), "generation_sample_efficiency": float(len(s)) / n,
                          "generation_touched": int(touched[i])})
        return rows, lines

    def flush(self, g0, g1, rows_list, lines_list):
        rows = {f: [x for r in rows_list for x in r[f]] for f in repertoire.FIELDS}
        if rows["genome"]:
            repertoire.append_chunk(self.rep_path, g0, g1, {f: np.concatenate(v) for f, v in rows.items()})
        with open(self.met_path, "a") as fh:
            for lines in lines_list:
                for ln in lines:
                    fh.write(json.dumps(ln) + "\n")

    def save(self):
        checkpoint.save(self.ck_dir, self.gen, {"state": self.states, "host": self.host.tree()})
        self.saved = self.gen

    def _initial_generation(self, pack, i):
        """Generation 0 (its evaluations, records and checkpoint), from the seeds alone."""
        self.states, genomes0, out0 = pack.init(i, self.keys, self.hyper)
        rows, lines = self.record(0, genomes0, out0)
        self.flush(0, 0, [rows], [lines])
        self.gen = 0
        self.save()

    def start(self, pack, i, resume: bool):
        """The state to go on from: the newest checkpoint when resuming, else generation 0 (written)."""
        if resume:
            template = _state_template(pack.searches[i], self.keys, self.hyper)
            g, tree = checkpoint.restore_latest(self.ck_dir, {"state": template, "host": self.host.tree()})
            # Records after the checkpoint's generation go; with no usable checkpoint (stopped before the
            # first, or every one unreadable) all of them go, and since a run is a function of its config,
            # it starts over from generation 0.
            _truncate_metrics(self.met_path, -1 if g is None else g)
            repertoire.truncate(self.rep_path, -1 if g is None else g)
            if g is None:
                print(f"nsmbs: no usable checkpoint in {self.ck_dir}; starting the run over from generation 0", file=sys.stderr)
                self._initial_generation(pack, i)
            else:
                self.states = jax.tree.map(jnp.asarray, tree["state"])
                self.host.load(tree["host"])
                self.gen = self.saved = g
        else:
            c = self.config
            meta = c.to_dict()
            meta["backend"] = self.backend
            meta["versions"] = _versions()
            meta["environment"] = environment()
            meta["scene_digest"] = facts_digest(c.robot, c.object, c.scene_options())
            write_json(os.path.join(self.dir, "config.json"), meta)
            why = get_robot(c.robot).cannot_grasp.get(c.object)
            if why:
                print(f"nsmbs: note: {c.robot} is declared unable to grasp the {c.object} ({why}); "
                      f"expect no successes", file=sys.stderr)
            self._initial_generation(pack, i)
        self.start_gen = self.gen
        self.e0 = int(self.host.evaluations.sum())

    def room(self):
        """Generations this run can take in one chunk: to its target or its next checkpoint."""
        every = self.config.checkpoint_every
        return min(self.target - self.gen, every - self.gen % every)

    def keep(self, g0, g1, ch, out, states, memory):
        """Records of generations g0 + 1..g1 (one chunk), the checkpoint that falls on g1, and
        ``memory`` ([host RSS MB, device MB], read once for the pack) after it."""
        tb = time.time()
        ch, out = jax.device_get((ch, out))  # one transfer of the chunk, not one per field and seed
        rows_l, lines_l = [], []
        for j in range(g1 - g0):
            rows, lines = self.record(g0 + 1 + j, ch[j], jax.tree.map(lambda x: x[j], out))
            rows_l.append(rows)
            lines_l.append(lines)
        self.flush(g0 + 1, g1, rows_l, lines_l)
        if g1 % self.config.checkpoint_every == 0 or g1 == self.target:
            self.save()  # (self.states is this chunk's end: the next chunk's result replaces it only later)
        self.memory.append([int(g1)] + memory)
        self.book_s += time.time() - tb

    def finish(self, t_call, t_loop, is_mug, packed_with):
        if self.gen % self.config.checkpoint_every and self.gen != self.target and self.saved != self.gen:
            self.save()  # interrupted: keep what was done
        _append_timing(os.path.join(self.dir, "timing.jsonl"), self.backend, self.runs, self.start_gen, self.gen,
                       t_call, t_loop, self.chunk_s, int(self.host.evaluations.sum()) - self.e0, self.book_s,
                       memory=self.memory, packed_with=packed_with)
        summary = _summary(self.config, self.backend, self.seeds, self.variant, self.host, is_mug, self.gen)
        write_json(os.path.join(self.dir, "summary.json"), summary)
        return summary


def _rss_mb():
    """This process's resident memory in MB (Linux ``/proc``; None elsewhere)."""
    try:
        with open("/proc/self/statm") as fh:
            return int(fh.read().split()[1]) * os.sysconf("SC_PAGE_SIZE") / 2**20
    except (OSError, ValueError, IndexError):
        return None


def _device_mb():
    """Memory in use on the first JAX device in MB, where the device reports it (GPUs; None on the CPU)."""
    try:
        stats = jax.devices()[0].memory_stats()
    except Exception:
        return None
    return stats["bytes_in_use"] / 2**20 if stats and "bytes_in_use" in stats else None


def restore_environment(out_dir: str) -> None:
    """Before a run directory goes on: the ``NSMBS_*`` options it started with (``config.json``'s
    ``environment``) set again where this process has none, so that a resume needs nothing but the
    folder. One set here to another value, or set here and not there, stays (a debugging override) and
    is named in a note."""
    from .folder import run_config
    then = run_config(out_dir).get("environment")
    if then is None:
        return
    now = environment()
    for k, v in then.items():
        if k not in now:
            os.environ[k] = v
    other = sorted(k for k in now if then.get(k) != now[k])
    if other:
        print(f"nsmbs: note: {out_dir} started with other NSMBS_* options "
              f"({', '.join(f'{k}={then.get(k)} now {now[k]}' for k in other)}); the run goes on with the current ones",
              file=sys.stderr)


def _open(config, out_dir, resume, overwrite, generations):
    """(config, resume) of a run directory about to run: prepared, with the stored config when resuming."""
    if not resume and config is None:
        raise InputError("a RunConfig is needed unless resuming")
    _prepare_dir(out_dir, resume, overwrite)
    if resume:
        config = stored_config(out_dir)
        _check_scene(out_dir, config)
        restore_environment(out_dir)
        if generations is not None:
            import dataclasses
            if generations < 0:
                raise InputError(f"generations must be >= 0, got {generations}")
            config = dataclasses.replace(config, generations=generations)
    return config


def _check_scene(out_dir, config):
    """A run continues only on the scene it began on: its folder's ``scene_digest`` (the specs' facts,
    :func:`~nsmbs_jax.scenes.facts_digest`) must be this package's for its robot, object and options."""
    with open(os.path.join(out_dir, "config.json")) as fh:
        stored = json.load(fh).get("scene_digest")
    now = facts_digest(config.robot, config.object, config.scene_options())
    if stored is None:
        print(f"nsmbs: note: {out_dir} records no scene digest; whether its scene is this version's "
              f"cannot be checked", file=sys.stderr)
    elif stored != now:
        raise InputError(f"{out_dir} began on another {config.robot} + {config.object} scene (scene digest {stored}, "
                         f"this version's {now}): its generations cannot continue here; start a new run folder")


def _pack_key(config: RunConfig, backend: str):
    """Runs with equal keys share one evaluator: same scene, physics options, backend, threads and,
    on warp, warp options."""
    return (config.robot, config.object, backend, config.threads, config.interpolation, config.scene_options(),
            config.warp if backend == "warp" else None)


def run(config: RunConfig, out_dir: str, *, resume: bool = False, overwrite: bool = False, progress: bool = True,
        generations: int | None = None, at_most: int | None = None) -> dict:
    """Runs (or resumes) ``config`` in ``out_dir``; returns the summary (also in summary.json).

    ``generations`` overrides the target when resuming; ``at_most`` runs at most that many
    generations in this call and stops with a checkpoint, as an interruption would: a slice of a
    longer run, which ``resume`` continues exactly.
    """
    t_call = time.time()
    config = _open(config, out_dir, resume, overwrite, generations)
    return _run_pack([(config, out_dir, resume)], progress=progress, at_most=at_most, t_call=t_call)[0]


def _run_pack(items, **kw):
    """Runs ``items`` ([(config, out_dir, resume)], all of one :func:`_pack_key`) as one pack: every
    generation the children of all of them are evaluated as one batch. Returns their summaries.
    ``deadline`` (a ``time.time()``): no chunk starts after it; the runs stop with a checkpoint, as
    on a stop signal. The warp backend's rollouts are built with the runs' ``warp`` options."""
    from ..rollout.warp_options import use
    with use(items[0][0].warp):
        return _pack_loop(items, **kw)


def _pack_loop(items, *, progress=True, at_most=None, t_call=None, deadline=None, stop=None):
    from ..evaluate import default_backend, make_evaluator
    from ..search import make_search
    from ..search.pack import Pack

    t_call = t_call or time.time()
    c0 = items[0][0]
    backend = c0.backend or default_backend()
    ev = make_evaluator(c0.robot, c0.object, backend, threads=c0.threads, interpolation=c0.interpolation,
                        options=c0.scene_options())
    devs = jax.devices() if backend == "mjx" else []  # warp: one device (its FFI calls are not sharded here)
    searches, folders = [], []
    for config, d, _ in items:
        R = config.runs
        shard = len(items) == 1 and len(devs) > 1 and R % len(devs) == 0
        searches.append(make_search(config.search_config(), ev, devices=devs if shard else None))
        folders.append(_RunFolder(config, d, backend))
    pack = Pack(searches)
    for i, (f, (_, _, resume)) in enumerate(zip(folders, items)):
        f.start(pack, i, resume)

    bar = None
    total, initial = sum(f.target for f in folders), sum(min(f.gen, f.target) for f in folders)
    if progress and total > initial:
        from tqdm.auto import tqdm
        desc = (f"{c0.algo} {c0.robot}/{c0.object}" if len(items) == 1 else
                f"{len(items)} runs {c0.robot}/{c0.object}")
        bar = tqdm(total=total, initial=initial, desc=desc, unit="gen", dynamic_ncols=True, file=sys.stderr)
    chunk = chunk_generations(backend)
    t0 = time.time()
    done_here = 0

    def plan(stop):
        """(members, generations) of the next chunk: the unfinished runs furthest behind, as far as each
        may go (its target, its next checkpoint); None at the end, on a stop signal or at ``at_most``."""
        live = [i for i, f in enumerate(folders) if f.gen < f.target]
        if not live or stop.flag or (at_most is not None and done_here >= at_most):
            return None
        if deadline is not None and time.time() >= deadline:
            return None
        g = min(folders[i].gen for i in live)
        idx = tuple(i for i in live if folders[i].gen == g)
        n = min([chunk] + [folders[i].room() for i in idx])
        return idx, (n if at_most is None else min(n, at_most - done_here))

    def dispatch(p):
        if p is None:
            return None
        idx, n = p
        return idx, n, time.time(), pack.steps(idx, [folders[i].states for i in idx], n)

    with contextlib.nullcontext(stop) if stop is not None else _Stop() as stop:
        pending = dispatch(plan(stop))
        while pending is not None:
            idx, n, tc, res = pending
            jax.block_until_ready([r[2] for r in res])
            dt = time.time() - tc
            starts = {}
            for i, (states, _, _) in zip(idx, res):
                f = folders[i]
                f.chunk_s.append((n, dt))
                starts[i] = f.gen
                f.states, f.gen = states, f.gen + n
            done_here += n
            # With a jitted search the next chunk is dispatched before this one is recorded, so the
            # device runs it while the host writes records and checkpoints (nothing is donated: the
            # state checkpointed below stays valid as the next chunk's input).
            pending = dispatch(plan(stop))
            try:
                memory = [_rss_mb(), _device_mb()]
                for i, (states, ch, out) in zip(idx, res):
                    folders[i].keep(starts[i], folders[i].gen, ch, out, states, memory)
            except BaseException:
                if pending is not None:  # never left running: jaxlib 0.10's CPU client can hang at exit
                    jax.block_until_ready(pending[3])
                raise
            if bar is not None:
                el = max(time.time() - t0, 1e-9)
                evals = sum(int(f.host.evaluations.sum()) - f.e0 for f in folders)
                bar.set_postfix(evals_s=f"{evals / el:.1f}", successes=sum(int(f.host.successes.sum()) for f in folders))
                bar.update(n * len(idx))
    if bar is not None:
        bar.close()
    is_mug = ev.scene.obj.has_parts
    names = [os.path.basename(os.path.normpath(f.dir)) for f in folders]
    return [f.finish(t_call, t0, is_mug, [m for m in names if m != names[i]] if len(folders) > 1 else None)
            for i, f in enumerate(folders)]


def _append_timing(path, backend, runs, g0, g1, t_call, t_loop, chunk_s, evaluations, bookkeeping_s, memory=None,
                   packed_with=None):
    """One line of timing.jsonl: ``startup_s`` (evaluator, compiles, generation 0 or the restore),
    ``search_s`` (generations g0..g1, checkpoints and records included), ``steady_s_per_generation``
    (the scanned chunks after the first, which compiled the scan; None with a single chunk; from a
    chunk's dispatch to its end, so with a jitted search it includes any wait for the host's
    bookkeeping of the chunk before), ``bookkeeping_s`` (records and checkpoints, which a jitted
    search overlaps with the next chunk), ``chunk_seconds`` ([generations, seconds] of each chunk, to
    show whether a generation's cost changes as the run goes on), ``memory`` ([generation, host RSS
    MB, device MB in use or None] after each chunk: a long run's soak record), ``packed_with`` (the
    run folders whose children were evaluated in the same batches, or None for a run alone),
    ``versions`` (the software and device this call ran on, :func:`_versions`: a run continued
    elsewhere records where each of its stretches ran; ``config.json`` keeps the first's)."""
    now = time.time()
    later = chunk_s[1:]
    steady = sum(s for _, s in later) / sum(n for n, _ in later) if later else None
    line = {"from_generation": int(g0), "to_generation": int(g1), "runs": int(runs), "backend": backend,
            "device": _device_kind(), "startup_s": t_loop - t_call,
            "search_s": now - t_loop, "evaluations": int(evaluations),
            "evaluations_per_s": evaluations / (now - t_loop) if now > t_loop and evaluations else None,
            "steady_s_per_generation": steady, "bookkeeping_s": bookkeeping_s,
            "chunk_seconds": [[int(n), s] for n, s in chunk_s], "memory": memory or [],
            "packed_with": packed_with, "versions": _versions()}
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


def sweep(configs, out_dir: str, *, overwrite: bool = False, progress: bool = True, pack: bool = True,
          deadline: float | None = None, at_most: int | None = None) -> list[dict]:
    """Runs several configurations, each in ``out_dir/<robot>-<object>-<algo>``; returns the summaries
    in the order of ``configs``.

    ``pack``: configurations that share a scene, physics options, backend and threads run as one pack
    (:mod:`nsmbs_jax.search.pack`): every generation the children of all of them are evaluated as one
    batch, each keeping its own algorithm, state and run directory, with the records it has when run
    alone. Without it they run one after another.

    A directory that already holds the configuration's run is continued, up to the configuration's
    generations if that is more than the run's (the stored backend and threads are kept); one that
    holds a run of another configuration, or anything else, is an error before anything runs, unless
    ``overwrite``.

    ``deadline`` (a ``time.time()``): no chunk of generations starts after it; every run stops with a
    checkpoint (its summary says ``complete: false``) and a later sweep continues it; a pack that had
    not started by then is not started, and its runs' summaries are None. ``at_most`` runs each
    pack at most that many generations in this call (:func:`run`'s)."""
    from ..evaluate import default_backend
    os.makedirs(out_dir, exist_ok=True)
    plans, seen = [], set()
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
        elif os.path.exists(d) and os.listdir(d) and not overwrite:
            raise InputError(f"run directory {d} exists and is not empty: use --resume to continue it or --overwrite to replace it")
        if d in seen:
            raise InputError(f"two configurations would share the run folder {d}: give them different robots, "
                             f"objects or algorithms, or sweep them into different output folders")
        seen.add(d)
        plans.append((c, d, resume, more))
    t_call = time.time()
    items = [(_open(c, d, resume, overwrite, more), d, resume) for c, d, resume, more in plans]
    groups = {}
    for j, (c, d, resume) in enumerate(items):
        key = _pack_key(c, c.backend or default_backend()) if pack else j
        groups.setdefault(key, []).append(j)
    summaries = [None] * len(items)
    with _Stop() as stop:  # a stop signal ends the pack that runs and starts no other
        for members in groups.values():
            if stop.flag or (deadline is not None and time.time() >= deadline):
                break  # a pack not started before the deadline or a stop signal has no summary (None)
            for j, s in zip(members, _run_pack([items[j] for j in members], progress=progress, t_call=t_call,
                                               deadline=deadline, at_most=at_most, stop=stop)):
                summaries[j] = s
            t_call = time.time()
    return summaries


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
