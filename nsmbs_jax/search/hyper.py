"""Per-run search rates that do not change any shape, carried in the state so one vmapped program
can sweep them (``sigma``, ``p_gene``, ``p_crossover``, ``k``).

The static :class:`~nsmbs_jax.search.config.SearchConfig` fixes shapes; ``cfg.k`` is the largest
``k`` a run may use (the width of the neighbour search). Each run's :class:`Hyper` holds its own
values as 0-d arrays; stacked over runs they form the runs axis like the keys do.
"""
from __future__ import annotations

from dataclasses import replace

import flax.struct
import jax.numpy as jnp

from ..errors import InputError

VARIABLE = ("sigma", "p_gene", "p_crossover", "k")


@flax.struct.dataclass
class Hyper:
    sigma: jnp.ndarray  # Gaussian mutation step
    p_gene: jnp.ndarray  # per-gene mutation probability
    p_crossover: jnp.ndarray  # probability that a child is a two-point crossover
    k: jnp.ndarray  # neighbours in the novelty estimate (int32, <= cfg.k)

    @classmethod
    def of(cls, cfg, runs: int | None = None, **values) -> "Hyper":
        """The values of ``cfg`` (overridden by ``values``), validated, one per run when ``runs`` is given."""
        bad = set(values) - set(VARIABLE)
        if bad:
            raise InputError(f"not a per-run search value: {', '.join(sorted(bad))} (per-run: {', '.join(VARIABLE)})")
        c = replace(cfg, **values) if values else cfg  # SearchConfig validates
        if c.k > cfg.k:
            raise InputError(f"per-run k ({c.k}) exceeds the search's k ({cfg.k}), the width it was built for")
        shape = () if runs is None else (runs,)
        f = lambda v, dt: jnp.full(shape, v, dt)
        return cls(sigma=f(c.sigma, jnp.float32), p_gene=f(c.p_gene, jnp.float32),
                   p_crossover=f(c.p_crossover, jnp.float32), k=f(c.k, jnp.int32))

    @classmethod
    def stack(cls, cfg, rows: list[dict]) -> "Hyper":
        """One run per dict of overrides (``[{"sigma": 0.01}, {"sigma": 0.05, "k": 5}]``)."""
        hs = [cls.of(cfg, **r) for r in rows]
        return cls(**{n: jnp.stack([getattr(h, n) for h in hs]) for n in VARIABLE})
