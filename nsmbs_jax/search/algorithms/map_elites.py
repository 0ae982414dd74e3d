"""MAP-Elites on a CVT of the concatenated descriptor; a cell keeps its lowest-energy individual."""
from __future__ import annotations

import jax
import jax.numpy as jnp

from ...outcome import B1_HIGH, B1_LOW
from ..novelty import squared_distances
from ..operators import gaussian_mutation
from .base import Algorithm
from .ns import concatenated


def descriptor_box():
    """Bounds of the concatenated descriptor: b1's clip box, unit quaternions (w >= 0), b3 within 1 m."""
    lo = jnp.concatenate([jnp.asarray(B1_LOW), jnp.array([0, -1, -1, -1.0]), -jnp.ones(3), jnp.array([0, -1, -1, -1.0])])
    hi = jnp.concatenate([jnp.asarray(B1_HIGH), jnp.ones(4), jnp.ones(3), jnp.ones(4)])
    return lo, hi


def cvt_centroids(key, n_cells: int, dim_lo, dim_hi, n_samples: int = 20000, iters: int = 20):
    """Lloyd's k-means on uniform samples of the box: the CVT cells' centroids [n_cells, D]."""
    k1, k2 = jax.random.split(key)
    x = jax.random.uniform(k1, (n_samples, dim_lo.shape[0]), minval=dim_lo, maxval=dim_hi)
    c = x[jax.random.choice(k2, n_samples, (n_cells,), replace=False)]

    def step(c, _):
        lab = jnp.argmin(squared_distances(x, c), axis=1)
        s = jax.ops.segment_sum(x, lab, n_cells)
        n = jax.ops.segment_sum(jnp.ones(n_samples), lab, n_cells)
        return jnp.where(n[:, None] > 0, s / jnp.maximum(n, 1)[:, None], c), None

    return jax.lax.scan(step, c, None, iters)[0]


class MapElites(Algorithm):
    name = "map-elites"

    def init_extra(self, key, pop):
        lo, hi = descriptor_box()
        cells = cvt_centroids(jax.random.fold_in(key, 7), self.cfg.me_cells, lo, hi)
        grid = {"centroids": cells, "genomes": jnp.zeros((self.cfg.me_cells, self.genome_size)),
                "energy": jnp.full((self.cfg.me_cells,), jnp.inf), "filled": jnp.zeros((self.cfg.me_cells,), bool)}
        return self.insert(grid, pop.genomes, pop.desc, pop.masks, pop.energy)

    def insert(self, grid, genomes, desc, masks, energy):
        d, ok = concatenated(desc, masks)
        n = grid["centroids"].shape[0]
        cell = jnp.argmin(squared_distances(d, grid["centroids"]), axis=1)
        e = jnp.where(ok, energy, jnp.inf)
        best_e = jax.ops.segment_min(e, cell, n)  # per cell, lowest energy among the batch
        better = best_e < grid["energy"]
        # the batch member that holds its cell's minimum (first on ties)
        is_min = ok & (e == best_e[cell])
        first = jax.ops.segment_min(jnp.where(is_min, jnp.arange(e.shape[0]), e.shape[0]), cell, n)
        src = jnp.clip(first, 0, e.shape[0] - 1)
        upd = better & (first < e.shape[0])
        return {"centroids": grid["centroids"],
                "genomes": jnp.where(upd[:, None], genomes[src], grid["genomes"]),
                "energy": jnp.where(upd, best_e, grid["energy"]),
                "filled": grid["filled"] | upd}

    def ask(self, state):
        key, kp, km = jax.random.split(state.key, 3)
        g = state.extra
        p = g["filled"] / jnp.maximum(g["filled"].sum(), 1)
        p = jnp.where(g["filled"].any(), p, jnp.full_like(p, 1.0 / p.shape[0]))
        idx = jax.random.choice(kp, p.shape[0], (self.cfg.lam,), p=p)
        parents = jnp.where(g["filled"].any(), g["genomes"][idx], jax.random.uniform(kp, (self.cfg.lam, self.genome_size), minval=-1, maxval=1))
        return state.replace(key=key), gaussian_mutation(km, parents, state.hyper.sigma, state.hyper.p_gene)

    def update(self, state, children, outcome):
        grid = self.insert(state.extra, children, outcome.components, outcome.masks, outcome.energy)
        return self.count(state.replace(extra=grid), outcome)
