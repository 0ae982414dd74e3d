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

from .algorithms import ALGORITHMS
from .config import SearchConfig


def _flat(x):
    return x.reshape((-1,) + x.shape[2:])


def _unflat(tree, runs):
    return jax.tree.map(lambda x: x.reshape((runs, -1) + x.shape[1:]), tree)


@dataclass
class Search:
    cfg: SearchConfig
    evaluate: object  # an nsmbs_jax.evaluate.Evaluator (or any callable genomes -> Outcome with .pure)
    genome_size: int

    def __post_init__(self):
        self.algo = ALGORITHMS[self.cfg.algo](self.cfg, self.genome_size)
        a = self.algo
        self._init_genomes = jax.jit(jax.vmap(a.init_genomes))
        self._init = jax.jit(jax.vmap(a.init))
        self._ask = jax.jit(jax.vmap(a.ask))
        self._tell = jax.jit(jax.vmap(a.tell))
        self.pure = getattr(self.evaluate, "backend", "native") == "mjx"
        if self.pure:
            self._step_pure = jax.jit(self._pure_step)
            self._scan = jax.jit(self._pure_scan, static_argnums=1)

    # -- evaluation over the flattened runs axis ---------------------------------------------
    def _eval(self, genomes):
        runs = genomes.shape[0]
        out = self.evaluate.pure(_flat(genomes)) if self.pure else self.evaluate(_flat(genomes))
        return _unflat(out, runs)

    def init(self, keys):
        """States [runs] after evaluating the initial populations, and that outcome [runs, mu]."""
        skeys, genomes = self._init_genomes(keys)
        out = self._eval(genomes)
        return self._init(skeys, genomes, out), genomes, out

    def _pure_step(self, states):
        states, children = jax.vmap(self.algo.ask)(states)
        out = self._eval(children)
        return jax.vmap(self.algo.tell)(states, children, out), children, out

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


def make_search(cfg: SearchConfig, evaluate, genome_size: int | None = None) -> Search:
    return Search(cfg=cfg, evaluate=evaluate, genome_size=genome_size or evaluate.genome_size)
