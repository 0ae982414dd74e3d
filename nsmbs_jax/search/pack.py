"""Several searches of one scene evaluated as one batch: a pack.

Each member is a :class:`~nsmbs_jax.search.loop.Search` with its own algorithm, configuration and
runs; all share one evaluator. Per generation every member asks (its own vmapped ``ask``), the
children of all members are concatenated into one flat batch and evaluated once, the outcome is cut
back into the members' shares and every member tells. With a jittable evaluator (MJX, Warp) the
whole generation, and a chunk of generations (``lax.scan``), is one compiled program; with the
native backend ask and tell are the members' own jitted functions and the physics of the whole
batch runs once on the host threads.

An episode's outcome does not depend on the batch it is evaluated in (the evaluator cuts every
batch into programs of one shape, :class:`~nsmbs_jax.evaluate.Evaluator`), so on the CPU a member
of a pack computes the same bits as the same search run alone.
"""
from __future__ import annotations

import jax
import jax.numpy as jnp
import numpy as np

from ..errors import InputError
from .loop import _flat


class Pack:
    """``Pack(searches)``: members that share one evaluator (the same object).

    ``init(i, keys, hyper)`` initialises member ``i`` (its own evaluation, as alone). ``steps(idx,
    states, n)`` runs ``n`` generations of the members ``idx`` (a tuple of indexes) from their
    ``states`` (a tuple, one per member of ``idx``) and returns one ``(states, children [n, runs,
    lam, G], outcome [n, runs, lam])`` per member. A pack of one member is that search's own
    ``steps`` (with its device sharding, if any)."""

    def __init__(self, searches):
        searches = tuple(searches)
        if not searches:
            raise InputError("a pack needs at least one search")
        ev = searches[0].evaluate
        if any(s.evaluate is not ev for s in searches):
            raise InputError("the searches of a pack must share one evaluator")
        if len(searches) > 1 and any(s.mesh is not None for s in searches):
            raise InputError("searches sharded over devices run alone, not in a pack")
        self.searches = searches
        self.evaluate = ev
        self.pure = searches[0].pure
        self._compiled = {}

    def init(self, i: int, keys, hyper=None):
        """Member ``i``'s :meth:`Search.init`."""
        return self.searches[i].init(keys, hyper)

    # -- one generation of several members ---------------------------------------------------
    def _evaluate(self, children):
        """One evaluation of every member's children [runs_i, lam_i, G]: outcomes cut back per member."""
        flat = [_flat(c) for c in children]
        batch = jnp.concatenate(flat) if len(flat) > 1 else flat[0]
        out = self.evaluate.pure(batch) if self.pure else self.evaluate(batch)
        ends = np.cumsum([f.shape[0] for f in flat]).tolist()
        return [jax.tree.map(lambda x, a=a, b=b, c=c: x[a:b].reshape(c.shape[:2] + x.shape[1:]), out)
                for a, b, c in zip([0] + ends[:-1], ends, children)]

    def _step(self, idx, states):
        """One generation of the members ``idx``: inside a jit (MJX, Warp) with the algorithms' own
        vmapped ask and tell, else with each member's jitted ones around one host evaluation."""
        if self.pure:
            ask = [jax.vmap(self.searches[i].algo.ask) for i in idx]
            tell = [jax.vmap(self.searches[i].algo.update) for i in idx]
        else:
            ask = [self.searches[i]._ask for i in idx]
            tell = [self.searches[i]._tell for i in idx]
        asked = [f(s) for f, s in zip(ask, states)]
        children = [c for _, c in asked]
        outs = self._evaluate(children)
        new = tuple(f(s, c, o) for f, (s, c), o in zip(tell, asked, outs))
        return new, tuple(children), tuple(outs)

    def _pure_scan(self, idx, states, n):
        def body(s, _):
            s, ch, out = self._step(idx, s)
            return s, (ch, out)
        return jax.lax.scan(body, states, None, n)

    def steps(self, idx, states, n: int):
        """``n`` generations of the members ``idx`` from ``states``: one (states, children, outcome) each."""
        idx, states = tuple(idx), tuple(states)
        if len(idx) != len(states):
            raise InputError(f"{len(idx)} members but {len(states)} states")
        if len(idx) == 1:
            return [self.searches[idx[0]].steps(states[0], n)]
        if self.pure:
            f = self._compiled.get(idx)
            if f is None:
                f = self._compiled[idx] = jax.jit(lambda s, m, _i=idx: self._pure_scan(_i, s, m), static_argnums=1)
            states, (ch, out) = f(states, n)
            return list(zip(states, ch, out))
        hist = []
        for _ in range(n):
            states, ch, out = self._step(idx, states)
            hist.append((ch, out))
        res = []
        for j in range(len(idx)):
            chs = jnp.stack([h[0][j] for h in hist])
            outs = jax.tree.map(lambda *x: jnp.stack(x), *[h[1][j] for h in hist])
            res.append((states[j], chs, outs))
        return res


__all__ = ["Pack"]
