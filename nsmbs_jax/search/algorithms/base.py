"""The algorithm interface: ask (make children) and tell (score, archive, select; returns the new
state and the generation's metrics), pure functions."""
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
    """Subclasses override :meth:`update` (and :meth:`ask` when children are not parents' variants).

    The loop only calls ``init_genomes``, ``init``, ``ask`` and ``update`` (its records come from the
    outcomes): adding an algorithm means adding a module that registers a subclass in ``ALGORITHMS``.
    ``tell`` is ``update`` followed by :meth:`metrics`: ``state, metrics = algo.tell(state, children, outcome)``.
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

    def tell(self, state: SearchState, children, outcome):
        """(state after the generation, its :meth:`metrics`)."""
        state = self.update(state, children, outcome)
        return state, self.metrics(state, outcome)

    def update(self, state: SearchState, children, outcome) -> SearchState:
        """The state after scoring, archiving and selecting among ``children`` with their ``outcome``."""
        raise NotImplementedError

    def metrics(self, state: SearchState, outcome) -> dict:
        """The generation in numbers, a pytree of int32 scalars: ``generation``, ``evaluations`` and
        ``successes`` so far (the initial population's included), this generation's children that
        grasped (``generation_successes``) and that touched the object (``generation_touched``),
        and the novelty archive's insertions so far (``archive_count``)."""
        return {"generation": state.generation, "evaluations": state.evaluations, "successes": state.successes,
                "generation_successes": jnp.sum(outcome.success).astype(jnp.int32),
                "generation_touched": jnp.sum(outcome.touched).astype(jnp.int32),
                "archive_count": state.archive.count}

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
