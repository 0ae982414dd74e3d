"""Novelty Search with Multiple Behavior Spaces (paper Algorithms 1 and 2) and its ablations."""
from __future__ import annotations

import jax
import jax.numpy as jnp

from ..archive import archive_add
from ..novelty import component_novelty
from ..selection import multi_bc_select
from .base import Algorithm, merged, take


class NSMBS(Algorithm):
    """Novelty per component against pop + children + archive; 10 random children to the archive;
    survivors by multiBCSel over the active components."""

    name = "nsmbs"
    components = (0, 1, 2, 3)

    def novelty(self, state, group):
        a = state.archive
        ref_desc = jnp.concatenate([group.desc, a.desc])
        ref_masks = jnp.concatenate([group.masks, a.masks & a.filled()[:, None]])
        idx = jnp.arange(group.desc.shape[0])
        return component_novelty(group.desc, group.masks, ref_desc, ref_masks, idx, state.hyper.k, self.components,
                                 k_max=self.cfg.k)

    def active_masks(self, masks):
        keep = jnp.array([c in self.components for c in range(4)])
        return masks & keep[None]

    def update(self, state, children, outcome):
        key, ka, ks = jax.random.split(state.key, 3)
        group = merged(state, children, outcome)
        nov = self.novelty(state, group)
        pick = jax.random.permutation(ka, children.shape[0])[: self.cfg.archive_add]
        arch = archive_add(ka, state.archive, outcome.components[pick], outcome.masks[pick])
        idx, _ = multi_bc_select(ks, nov, self.active_masks(group.masks), self.cfg.mu)
        state = state.replace(key=key, pop=take(group, idx), archive=arch)
        return self.count(state, outcome)


class NSMBSNoB2(NSMBS):
    name = "nsmbs-no-b2"
    components = (0, 2, 3)


class NSMBSNoB3(NSMBS):
    name = "nsmbs-no-b3"
    components = (0, 1, 3)
