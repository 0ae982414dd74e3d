"""The repertoire file: an append-only ``.npz`` (zip) of chunks, one chunk per flush.

Entry names are ``<field>.<first generation>-<last generation>``; :func:`load_repertoire` returns
each field concatenated over chunks in generation order. Schema (one row per success):
``genome`` [n, G] float32, ``b3`` [n, 3], ``b4`` [n, 4], ``seed`` [n] int32, ``generation`` [n] int32,
``energy`` [n] float32, ``style`` [n] int8 (index into ``nsmbs_jax.outcome.STYLES``), ``variant`` [n]
int16 (index into the run's ``vary`` grid; 0 without one).
"""
from __future__ import annotations

import io
import os
import re
import zipfile

import numpy as np

FIELDS = ("genome", "b3", "b4", "seed", "generation", "energy", "style", "variant")
_NAME = re.compile(r"^(\w+)\.(\d+)-(\d+)\.npy$")


def append_chunk(path: str, g0: int, g1: int, rows: dict) -> None:
    """Appends one chunk (generations g0..g1) to the repertoire at ``path`` (created if missing)."""
    missing = [f for f in FIELDS if f not in rows]
    if missing:
        raise ValueError(f"repertoire chunk lacks fields: {', '.join(missing)} (schema: {', '.join(FIELDS)})")
    with zipfile.ZipFile(path, "a", compression=zipfile.ZIP_STORED) as z:
        for f in FIELDS:
            buf = io.BytesIO()
            np.save(buf, np.asarray(rows[f]))
            z.writestr(f"{f}.{g0:07d}-{g1:07d}.npy", buf.getvalue())


def load_repertoire(path: str) -> dict:
    """All fields of the repertoire, concatenated in generation order (empty arrays if none)."""
    out = {f: [] for f in FIELDS}
    if os.path.exists(path):
        with zipfile.ZipFile(path) as z:
            names = sorted(z.namelist(), key=lambda n: (_NAME.match(n).group(2), n) if _NAME.match(n) else ("", n))
            for n in names:
                m = _NAME.match(n)
                if m and m.group(1) in out:
                    out[m.group(1)].append(np.load(io.BytesIO(z.read(n))))
    return {f: (np.concatenate(v) if v else np.zeros((0,))) for f, v in out.items()}


def truncate(path: str, last_generation: int) -> None:
    """Drops every chunk that starts after ``last_generation`` (rewrite to a temp file, then replace)."""
    if not os.path.exists(path):
        return
    tmp = path + ".tmp"
    with zipfile.ZipFile(path) as src, zipfile.ZipFile(tmp, "w", compression=zipfile.ZIP_STORED) as dst:
        for n in src.namelist():
            m = _NAME.match(n)
            if m and int(m.group(2)) > last_generation:
                continue
            dst.writestr(n, src.read(n))
    os.replace(tmp, path)
