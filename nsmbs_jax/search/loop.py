"""Runs of an algorithm with an evaluator, many runs at once (a leading runs axis, vmapped).

Per generation: ``ask`` (vmapped over runs) -> one flat evaluation of runs x lambda children ->
``tell`` (vmapped). With the MJX evaluator the three are one jitted program and a chunk of
generations is one ``lax.scan``; with the native evaluator ask and tell are jitted and the
physics runs on host threads in between.
"""
from __future__ import annotations

from dataclasses import dataclass

import jax
import jax.numpy as jnp
import numpy as np

from .algorithms import ALGORITHMS
from ..errors import InputError
from .config import SearchConfig
from .hyper import Hyper


def _flat(x):
    return x.reshape((-1,) + x.shape[2:])


def _unflat(tree, runs):
    return jax.tree.map(lambda x: x.reshape((runs, -1) + x.shape[1:]), tree)


def _shard_map():
    """shard_map without the replication check: runs are independent, nothing is replicated."""
    import inspect
    try:
        from jax import shard_map
    except ImportError:  # older jax
        from jax.experimental.shard_map import shard_map
    params = inspect.signature(shard_map).parameters
    flag = "check_vma" if "check_vma" in params else "check_rep"
    return lambda f, **kw: shard_map(f, **kw, **{flag: False})


@dataclass
class Search:
    """``devices``: with the MJX evaluator and more than one device, the runs axis is split over a
    1-D ``Mesh`` (``shard_map``): every device runs its share of the runs, ask -> evaluate -> tell,
    with no communication; the number of runs must be a multiple of the device count."""

    cfg: SearchConfig
    evaluate: object  # genomes [B, G] -> Outcome; with ``jittable`` true, also ``pure`` (a JAX function)
    genome_size: int
    devices: tuple = None

    def __post_init__(self):
        self.algo = ALGORITHMS[self.cfg.algo](self.cfg, self.genome_size)
        a = self.algo
        self._init_genomes = jax.jit(jax.vmap(a.init_genomes))
        self._init = jax.jit(jax.vmap(a.init))
        self._ask = jax.jit(jax.vmap(a.ask))
        self._tell = jax.jit(jax.vmap(a.update))  # tell without its metrics: records come from the outcomes
        self.pure = bool(getattr(self.evaluate, "jittable", False))  # evaluated inside the jit
        self.mesh = None
        if self.pure:
            step, scan, init = self._pure_step, self._pure_scan, self._pure_init
            devs = list(self.devices) if self.devices else []
            if len(devs) > 1:
                from jax.sharding import Mesh, PartitionSpec as P
                self.mesh = Mesh(np.array(devs), ("runs",))
                sm = _shard_map()
                step = sm(step, mesh=self.mesh, in_specs=P("runs"), out_specs=P("runs"))
                init = sm(init, mesh=self.mesh, in_specs=(P("runs"), P("runs")), out_specs=P("runs"))
                inner = self._pure_scan
                scan = lambda s, n: sm(lambda x: _swap(inner(x, n)), mesh=self.mesh, in_specs=P("runs"),
                                       out_specs=P("runs"))(s)
                scan = _unswap(scan)
            self._step_pure = jax.jit(step)
            self._scan = jax.jit(scan, static_argnums=1)
            self._init_pure = jax.jit(init)

    # -- evaluation over the flattened runs axis ---------------------------------------------
    def _eval(self, genomes):
        runs = genomes.shape[0]
        out = self.evaluate.pure(_flat(genomes)) if self.pure else self.evaluate(_flat(genomes))
        return _unflat(out, runs)

    def _check_runs(self, n):
        if self.mesh is not None and n % self.mesh.size:
            raise InputError(f"{n} runs do not split evenly over {self.mesh.size} devices")

    def _pure_init(self, keys, hyper):
        skeys, genomes = jax.vmap(self.algo.init_genomes)(keys)
        out = self._eval(genomes)
        return jax.vmap(self.algo.init)(skeys, genomes, out, hyper), genomes, out

    def init(self, keys, hyper: Hyper | None = None):
        """States [runs] after evaluating the initial populations, and that outcome [runs, mu].

        ``hyper``: per-run rates (:class:`~nsmbs_jax.search.hyper.Hyper` with a leading runs axis, e.g.
        ``Hyper.stack(cfg, [{"sigma": 0.01}, {"sigma": 0.05}])``); default: the config's, for every run."""
        R = keys.shape[0]
        self._check_runs(R)
        if hyper is None:
            hyper = Hyper.of(self.cfg, R)
        elif np.shape(hyper.sigma) != (R,):
            raise InputError(f"hyper has {np.shape(hyper.sigma)[:1]} runs, keys have {R}")
        elif int(np.max(np.asarray(hyper.k))) > self.cfg.k or int(np.min(np.asarray(hyper.k))) < 1:
            raise InputError(f"per-run k must be in [1, {self.cfg.k}] (the search's k)")
        if self.pure:
            return self._init_pure(keys, hyper)
        skeys, genomes = self._init_genomes(keys)
        out = self._eval(genomes)
        return self._init(skeys, genomes, out, hyper), genomes, out

    def _pure_step(self, states):
        states, children = jax.vmap(self.algo.ask)(states)
        out = self._eval(children)
        return jax.vmap(self.algo.update)(states, children, out), children, out

    def _pure_scan(self, states, n: int):
        def body(s, _):
            s, ch, out = self._pure_step(s)
            return s, (ch, out)
        return jax.lax.scan(body, states, None, n)

    def step(self, states):
        """One generation of every run: (states, children [runs, lam, G], outcome [runs, lam])."""
        if self.pure:
            return self._step_pure(states)
        states, children = self._ask(states)
        out = self._eval(children)
        return self._tell(states, children, out), children, out

    def steps(self, states, n: int):
        """``n`` generations; children and outcomes stacked [n, runs, lam, ...]."""
        if self.pure:
            states, (ch, out) = self._scan(states, n)
            return states, ch, out
        chs, outs = [], []
        for _ in range(n):
            states, ch, out = self.step(states)
            chs.append(ch)
            outs.append(out)
        return states, jnp.stack(chs), jax.tree.map(lambda *x: jnp.stack(x), *outs)


def _swap(res):
    """scan output (state, (children [n, R, ...], out [n, R, ...])) -> runs axis first, for shard_map."""
    st, (ch, out) = res
    return st, (jnp.swapaxes(ch, 0, 1), jax.tree.map(lambda x: jnp.swapaxes(x, 0, 1), out))


def _unswap(f):
    def g(s, n):
        st, (ch, out) = f(s, n)
        return st, (jnp.swapaxes(ch, 0, 1), jax.tree.map(lambda x: jnp.swapaxes(x, 0, 1), out))
    return g


def make_search(cfg: SearchConfig, evaluate, genome_size: int | None = None, devices=None) -> Search:
    """A :class:`Search`; ``devices`` (e.g. ``jax.devices()``) shards the runs axis over them (MJX only)."""
    return Search(cfg=cfg, evaluate=evaluate, genome_size=genome_size or evaluate.genome_size,
                  devices=tuple(devices) if devices is not None else None)
