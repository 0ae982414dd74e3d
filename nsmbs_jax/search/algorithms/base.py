"""The algorithm interface: ask (make children) and tell (score, archive, select), pure functions."""
from __future__ import annotations

import jax
import jax.numpy as jnp

from ...outcome import DESCRIPTOR_SIZE
from ..archive import Archive
from ..config import SearchConfig
from ..hyper import Hyper
from ..operators import pick_parents, uniform_genomes, vary
from ..state import Population, SearchState


class Algorithm:
    """Subclasses override :meth:`tell` (and :meth:`ask` when children are not parents' variants).

    The loop only calls ``init_genomes``, ``init``, ``ask`` and ``tell``: adding an algorithm means
    adding a module that registers a subclass in ``ALGORITHMS``.
    """

    name = "base"

    def __init__(self, cfg: SearchConfig, genome_size: int):
        self.cfg = cfg
        self.genome_size = genome_size

    # -- initial population -------------------------------------------------------------------
    def init_genomes(self, key):
        """(state key, genomes [mu, G]) of the initial population, to be evaluated by the caller."""
        k1, k2 = jax.random.split(key)
        return k1, uniform_genomes(k2, self.cfg.mu, self.genome_size)

    def init(self, key, genomes, outcome, hyper: Hyper | None = None) -> SearchState:
        """State after evaluating the initial population; ``hyper`` defaults to the config's rates."""
        hyper = Hyper.of(self.cfg) if hyper is None else hyper
        pop = Population(genomes=genomes, desc=outcome.components, masks=outcome.masks, energy=outcome.energy)
        arch = Archive.empty(self.cfg.archive_size, DESCRIPTOR_SIZE, 4)
        return SearchState(key=key, generation=jnp.zeros((), jnp.int32), pop=pop, archive=arch,
                           evaluations=jnp.asarray(genomes.shape[0], jnp.int32),
                           successes=jnp.sum(outcome.success).astype(jnp.int32), hyper=hyper,
                           extra=self.init_extra(key, pop))

    def init_extra(self, key, pop) -> dict:
        return {}

    # -- one generation -------------------------------------------------------------------------
    def ask(self, state: SearchState):
        """(state, children [lam, G]): lam parents drawn without replacement, varied."""
        key, kp, kv = jax.random.split(state.key, 3)
        parents = pick_parents(kp, state.pop.genomes, self.cfg.lam)
        h = state.hyper
        children = vary(kv, parents, h.p_crossover, h.sigma, h.p_gene)
        return state.replace(key=key), children

    def tell(self, state: SearchState, children, outcome) -> SearchState:
        raise NotImplementedError

    def count(self, state: SearchState, outcome) -> SearchState:
        return state.replace(generation=state.generation + 1,
                             evaluations=state.evaluations + outcome.success.shape[0],
                             successes=state.successes + jnp.sum(outcome.success).astype(jnp.int32))


def merged(state: SearchState, children, outcome) -> Population:
    """Population + children as one set (pop first)."""
    p = state.pop
    return Population(genomes=jnp.concatenate([p.genomes, children]), desc=jnp.concatenate([p.desc, outcome.components]),
                      masks=jnp.concatenate([p.masks, outcome.masks]), energy=jnp.concatenate([p.energy, outcome.energy]))


def take(pop: Population, idx) -> Population:
    return jax.tree.map(lambda x: x[idx], pop)
