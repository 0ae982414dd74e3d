"""Search configuration (SPEC §6 defaults: mu 100, lambda 50, K 15)."""
from __future__ import annotations

from dataclasses import dataclass, fields

from ..errors import InputError


#: one line per :class:`SearchConfig` field but ``algo``, for the command line (``nsmbs run --<field>``)
FIELD_HELP = {
    "mu": "population size",
    "lam": "children per generation",
    "k": "nearest neighbours of the novelty (smaller than mu)",
    "p_crossover": "probability that a child comes from two-point crossover, else mutation",
    "sigma": "Gaussian mutation step",
    "p_gene": "probability that a mutation changes a gene",
    "archive_size": "novelty archive capacity",
    "archive_add": "children added to the novelty archive each generation (at most lam)",
    "me_cells": "MAP-Elites CVT cells",
}


@dataclass(frozen=True)
class SearchConfig:
    """Sizes and rates of one search; shape-determining fields are static under jit.

    Attributes:
      algo: registered algorithm name (see ``nsmbs_jax.search.ALGORITHMS``).
      mu, lam: population and offspring sizes.
      k: neighbours in the novelty estimate.
      p_crossover: probability that a child comes from two-point crossover (else mutation).
      sigma, p_gene: Gaussian mutation step and per-gene mutation probability.
      archive_size, archive_add: novelty archive capacity and insertions per generation.
      me_cells: MAP-Elites CVT cells.
    """

    algo: str = "nsmbs"
    mu: int = 100
    lam: int = 50
    k: int = 15
    p_crossover: float = 0.2
    sigma: float = 0.02
    p_gene: float = 0.3
    archive_size: int = 10000
    archive_add: int = 10
    me_cells: int = 1000

    def __post_init__(self):
        from . import ALGORITHMS
        if self.algo not in ALGORITHMS:
            raise InputError(f"unknown algorithm '{self.algo}' (known: {', '.join(ALGORITHMS)})")
        for f in ("mu", "lam", "k", "archive_size", "me_cells"):
            if getattr(self, f) < 1:
                raise InputError(f"{f} must be a positive integer, got {getattr(self, f)}")
        if self.k >= self.mu:
            raise InputError(f"k ({self.k}) must be smaller than the population mu ({self.mu})")
        if self.archive_add < 0 or self.archive_add > self.lam:
            raise InputError(f"archive_add (children added to the archive each generation) must be in "
                             f"[0, lam={self.lam}], got {self.archive_add}")
        for f in ("p_crossover", "p_gene"):
            if not 0.0 <= getattr(self, f) <= 1.0:
                raise InputError(f"{f} must be a probability in [0, 1], got {getattr(self, f)}")
        if not self.sigma > 0:
            raise InputError(f"sigma must be > 0, got {self.sigma}")

    def to_dict(self) -> dict:
        return {f.name: getattr(self, f.name) for f in fields(self)}
