"""Variation operators (pure JAX): two-point crossover, bounded Gaussian mutation, uniform genomes."""
from __future__ import annotations

import jax
import jax.numpy as jnp


def uniform_genomes(key, n: int, size: int):
    """``n`` genomes drawn uniformly in [-1, 1]^size."""
    return jax.random.uniform(key, (n, size), minval=-1.0, maxval=1.0)


def gaussian_mutation(key, x, sigma: float, p_gene: float):
    """Adds N(0, sigma) to each gene with probability ``p_gene``; clips to [-1, 1]."""
    k1, k2 = jax.random.split(key)
    hit = jax.random.bernoulli(k1, p_gene, x.shape)
    return jnp.clip(x + hit * sigma * jax.random.normal(k2, x.shape), -1.0, 1.0)


def two_point_crossover(key, a, b):
    """Child of ``a`` with the genes between two random cut points taken from ``b`` (rows [N, G])."""
    n, g = a.shape
    cuts = jnp.sort(jax.random.randint(key, (n, 2), 0, g + 1), axis=1)
    idx = jnp.arange(g)[None]
    inside = (idx >= cuts[:, :1]) & (idx < cuts[:, 1:])
    return jnp.where(inside, b, a)


def vary(key, parents, p_crossover: float, sigma: float, p_gene: float):
    """SPEC §6 step 2: each child is, with probability ``p_crossover``, the two-point crossover of its
    parent with the next parent, otherwise a Gaussian mutant of it; always within [-1, 1]."""
    k1, k2, k3 = jax.random.split(key, 3)
    mates = jnp.roll(parents, -1, axis=0)
    crossed = two_point_crossover(k1, parents, mates)
    mutated = gaussian_mutation(k2, parents, sigma, p_gene)
    use_cx = jax.random.bernoulli(k3, p_crossover, (parents.shape[0], 1))
    return jnp.clip(jnp.where(use_cx, crossed, mutated), -1.0, 1.0)


def pick_parents(key, genomes, n: int):
    """``n`` parents drawn uniformly without replacement from ``genomes`` [mu, G] (n <= mu)."""
    idx = jax.random.permutation(key, genomes.shape[0])[:n]
    return genomes[idx]
