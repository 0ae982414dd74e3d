"""Survivor selection: multiBCSel (paper Algorithm 2), top-mu by novelty, uniform random."""
from __future__ import annotations

import jax
import jax.numpy as jnp


def multi_bc_select_from_draws(nov, elig, mu: int, u_comp, u_fill):
    """multiBCSel with its random draws given (``u_comp``, ``u_fill`` [mu] uniform in [0, 1)).

    Repeat ``mu`` times: among the components that still have an eligible unselected member, pick
    one uniformly (``u_comp``); take the unselected member with the highest novelty in it (ties: the
    lowest index). When no component has one, take a uniformly random unselected member (``u_fill``).

    Args: nov [S, C] novelty, elig [S, C] eligibility. Returns: (indices [mu], component [mu], -1 = fill).
    """
    S, C = elig.shape

    def body(i, carry):
        avail, out, comp = carry
        ok = elig & avail[:, None]  # [S, C]
        has = ok.any(axis=0)  # [C]
        n_has = has.sum()
        pick = jnp.minimum(jnp.floor(u_comp[i] * n_has).astype(jnp.int32), jnp.maximum(n_has - 1, 0))
        c = jnp.argmax(jnp.cumsum(has) > pick)  # the pick-th component with an eligible member
        best = jnp.where(ok[:, c].any(), _argmax_masked(nov[:, c], ok[:, c]), 0)
        n_av = avail.sum()
        fpick = jnp.minimum(jnp.floor(u_fill[i] * n_av).astype(jnp.int32), jnp.maximum(n_av - 1, 0))
        fill = jnp.argmax(jnp.cumsum(avail) > fpick)
        chosen = jnp.where(n_has > 0, best, fill)
        out = out.at[i].set(chosen)
        comp = comp.at[i].set(jnp.where(n_has > 0, c, -1))
        return avail.at[chosen].set(False), out, comp

    init = (jnp.ones(S, bool), jnp.zeros(mu, jnp.int32), jnp.zeros(mu, jnp.int32))
    _, out, comp = jax.lax.fori_loop(0, mu, body, init)
    return out, comp


def _argmax_masked(score, mask):
    """Index of the largest ``score`` among ``mask`` entries (first on ties), +inf counting as largest."""
    s = jnp.where(mask, score, -jnp.inf)
    top = jnp.max(s)
    return jnp.argmax(mask & (s == top))


def multi_bc_select(key, nov, elig, mu: int):
    """multiBCSel with fresh random draws from ``key``."""
    k1, k2 = jax.random.split(key)
    return multi_bc_select_from_draws(nov, elig, mu, jax.random.uniform(k1, (mu,)), jax.random.uniform(k2, (mu,)))


def top_novelty_select(key, nov, elig, mu: int):
    """The ``mu`` most novel eligible members (ties: lowest index); ineligible ones fill at random."""
    noise = jax.random.uniform(key, nov.shape)  # random order among the ineligible fill
    score = jnp.where(elig, nov, -1e30 - noise)
    score = jnp.where(jnp.isposinf(score), 1e30, score)
    order = jnp.lexsort((jnp.arange(nov.shape[0]), -score))
    return order[:mu]


def random_select(key, n: int, mu: int):
    """``mu`` distinct members drawn uniformly among ``n``."""
    return jax.random.permutation(key, n)[:mu]
