"""Search state pytrees."""
from __future__ import annotations

import flax.struct
import jax.numpy as jnp

from .archive import Archive
from .hyper import Hyper


@flax.struct.dataclass
class Population:
    genomes: jnp.ndarray  # [mu, G]
    desc: jnp.ndarray  # [mu, 14]
    masks: jnp.ndarray  # [mu, 4]
    energy: jnp.ndarray  # [mu]


@flax.struct.dataclass
class SearchState:
    """One run's state. ``hyper`` holds the run's own rates (they may differ between runs of one
    vmapped program). ``extra`` holds what an algorithm needs beyond population and archive
    (MAP-Elites' grid); it is an empty dict for the novelty searches."""

    key: jnp.ndarray
    generation: jnp.ndarray  # [] generations completed (0 = initial population evaluated)
    pop: Population
    archive: Archive
    evaluations: jnp.ndarray  # [] cumulative evaluations
    successes: jnp.ndarray  # [] cumulative successful evaluations
    hyper: Hyper  # this run's rates (sigma, p_gene, p_crossover, k)
    extra: dict = flax.struct.field(default_factory=dict)
