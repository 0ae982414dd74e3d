"""Masked k-nearest-neighbour novelty, per behaviour component (pure JAX, fixed shapes)."""
from __future__ import annotations

import jax
import jax.numpy as jnp

from ..outcome import COMPONENT_SLICES


def squared_distances(x, y):
    """``[X, Y]`` squared Euclidean distances between the rows of ``x [X, D]`` and ``y [Y, D]``.

    A sum of ``D`` broadcast ``[X, Y]`` terms, one per coordinate, added in coordinate order: the
    value of ``((x[:, None] - y[None]) ** 2).sum(-1)`` to its last bit or so (XLA may add that one in
    another order), which XLA's CPU backend runs as a reduction over a minor axis of 3 or 4 and about
    30x slower (15 ms against 0.5 ms for 150 x 10,150 x 3 on the 2-core developer machine).
    """
    d2 = (x[:, 0, None] - y[None, :, 0]) ** 2
    for j in range(1, x.shape[1]):
        d2 = d2 + (x[:, j, None] - y[None, :, j]) ** 2
    return d2


def knn_novelty(query, query_ok, ref, ref_ok, self_index, k, k_max: int | None = None):
    """Mean Euclidean distance of each query to its ``k`` nearest eligible references.

    Args:
      query [Q, D], query_ok [Q]: descriptors and eligibility of the members to score.
      ref [R, D], ref_ok [R]: the reference set (entries with ``ref_ok`` False are ignored).
      self_index [Q]: index of each query inside ``ref`` (excluded from its own neighbours), or -1.
      k: neighbours (an int, or a traced integer when it varies between vmapped runs); fewer are
        used when fewer eligible references exist.
      k_max: static upper bound on ``k`` (the width of the top-k); defaults to ``k`` (then an int).
    Returns:
      [Q] novelty; ``inf`` for an eligible query with no eligible neighbour, ``-inf`` when ineligible.
    """
    bad = ~ref_ok[None, :] | (jnp.arange(ref.shape[0])[None, :] == self_index[:, None])
    d2 = jnp.where(bad, jnp.inf, squared_distances(query, ref))
    kk = min(k if k_max is None else k_max, ref.shape[0])
    # the k smallest squared distances, then their roots: the same values as the k smallest distances
    # (the root is monotone), with kk roots a query instead of one per reference
    nearest = jnp.sqrt(-jax.lax.top_k(-d2, kk)[0])  # [Q, kk] ascending
    finite = jnp.isfinite(nearest) & (jnp.arange(kk)[None, :] < k)
    n = finite.sum(axis=1)
    mean = jnp.where(n > 0, jnp.where(finite, nearest, 0.0).sum(axis=1) / jnp.maximum(n, 1), jnp.inf)
    return jnp.where(query_ok, mean, -jnp.inf)


def component_novelty(desc, masks, ref_desc, ref_masks, self_index, k, components=(0, 1, 2, 3), k_max=None):
    """Novelty [Q, 4] of every component (columns of inactive components are ``-inf``)."""
    out = []
    for c, (a, b) in enumerate(COMPONENT_SLICES):
        if c in components:
            out.append(knn_novelty(desc[:, a:b], masks[:, c], ref_desc[:, a:b], ref_masks[:, c], self_index, k, k_max))
        else:
            out.append(jnp.full(desc.shape[0], -jnp.inf))
    return jnp.stack(out, axis=1)
