"""Classic Novelty Search on one descriptor: b1..b4 concatenated, ineligible parts set to zero."""
from __future__ import annotations

import jax
import jax.numpy as jnp

from ...outcome import COMPONENT_SLICES
from ..archive import archive_add
from ..novelty import knn_novelty
from ..selection import top_novelty_select
from .base import Algorithm, merged, take


def concatenated(desc, masks):
    """[B, 14] descriptor with every ineligible component's values zeroed; eligible iff b1 is (valid)."""
    parts = [jnp.where(masks[:, c:c + 1], desc[:, a:b], 0.0) for c, (a, b) in enumerate(COMPONENT_SLICES)]
    return jnp.concatenate(parts, axis=1), masks[:, 0]


class NS(Algorithm):
    name = "ns"

    def update(self, state, children, outcome):
        key, ka, ks = jax.random.split(state.key, 3)
        group = merged(state, children, outcome)
        d, ok = concatenated(group.desc, group.masks)
        a = state.archive
        ad, aok = concatenated(a.desc, a.masks)
        aok = aok & a.filled()
        nov = knn_novelty(d, ok, jnp.concatenate([d, ad]), jnp.concatenate([ok, aok]), jnp.arange(d.shape[0]),
                          state.hyper.k, k_max=self.cfg.k)
        mu = self.cfg.mu
        child_nov = nov[mu:]
        best = jnp.argsort(-jnp.where(ok[mu:], child_nov, -jnp.inf), stable=True)[: self.cfg.archive_add]
        arch = archive_add(ka, a, outcome.components[best], outcome.masks[best])
        idx = top_novelty_select(ks, nov, ok, mu)
        state = state.replace(key=key, pop=take(group, idx), archive=arch)
        return self.count(state, outcome)
