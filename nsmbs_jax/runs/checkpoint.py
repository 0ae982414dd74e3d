"""Orbax checkpoints of the search state plus the host-side run accumulators.

Layout: ``checkpoints/<generation>/`` (orbax) — the newest that restores is used; a corrupt or
partial one is reported in one line and skipped.
"""
from __future__ import annotations

import os
import shutil
import sys

import jax
import numpy as np

KEEP = 3


def _ckpt():
    import orbax.checkpoint as ocp
    return ocp.StandardCheckpointer()


def path(folder: str, generation: int) -> str:
    """The folder of ``generation``'s checkpoint (absolute: orbax wants it so)."""
    return os.path.abspath(os.path.join(folder, f"{generation:07d}"))


def save(folder: str, generation: int, tree) -> None:
    final = path(folder, generation)
    tmp = final + ".partial"
    shutil.rmtree(tmp, ignore_errors=True)
    c = _ckpt()
    c.save(tmp, jax.tree.map(np.asarray, tree))
    c.wait_until_finished()
    shutil.rmtree(final, ignore_errors=True)
    os.replace(tmp, final)
    gens = sorted(available(folder))
    for g in gens[:-KEEP]:
        shutil.rmtree(path(folder, g), ignore_errors=True)


def available(folder: str) -> list[int]:
    if not os.path.isdir(folder):
        return []
    return sorted(int(n) for n in os.listdir(folder) if n.isdigit())


def restore_latest(folder: str, template):
    """(generation, tree) of the newest checkpoint that restores against ``template``; (None, None) if none."""
    for g in reversed(available(folder)):
        p = path(folder, g)
        try:
            tree = _ckpt().restore(p, target=jax.tree.map(lambda x: np.zeros(x.shape, x.dtype), template))
            return g, tree
        except Exception as exc:
            msg = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
            print(f"nsmbs: checkpoint {p} is corrupt or partial ({msg[:120]}); falling back to the previous one",
                  file=sys.stderr)
    return None, None


def load(folder: str, generation: int):
    """``generation``'s checkpoint as saved (nested dicts of NumPy arrays), with no template: for
    reading a run's state outside a resume."""
    return _ckpt().restore(path(folder, generation))
