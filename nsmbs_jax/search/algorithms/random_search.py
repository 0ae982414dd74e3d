"""Baselines without novelty: uniform random genomes (paper) and a random-selection EA (authors' code)."""
from __future__ import annotations

import jax

from ..operators import uniform_genomes
from ..selection import random_select
from .base import Algorithm, merged, take


class RandomSearch(Algorithm):
    """lambda uniform genomes per generation; the population is not used."""

    name = "random"

    def ask(self, state):
        key, k = jax.random.split(state.key)
        return state.replace(key=key), uniform_genomes(k, self.cfg.lam, self.genome_size)

    def update(self, state, children, outcome):
        return self.count(state, outcome)


class RandomEA(Algorithm):
    """Same operators as NSMBS, survivors drawn uniformly from population + children."""

    name = "random-ea"

    def update(self, state, children, outcome):
        key, ks = jax.random.split(state.key)
        group = merged(state, children, outcome)
        idx = random_select(ks, group.genomes.shape[0], self.cfg.mu)
        return self.count(state.replace(key=key, pop=take(group, idx)), outcome)
