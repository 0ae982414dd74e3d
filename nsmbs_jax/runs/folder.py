"""Reading a run directory outside its run: its stored configuration, physics options and repertoire,
each with a one-line error where the folder lacks it."""
from __future__ import annotations

import json
import os

from ..errors import InputError
from .config import RunConfig
from .repertoire import load_repertoire


def run_config(run_dir):
    """A run directory's stored ``config.json`` (one-line error where there is none)."""
    try:
        with open(os.path.join(run_dir, "config.json")) as fh:
            return json.load(fh)
    except FileNotFoundError:
        raise InputError(f"{run_dir} is not a run directory (no config.json)") from None


def scene_options(cfg):
    """The run's physics options (solver caps and sleeping, as the run had them)."""
    return RunConfig.from_stored(cfg).scene_options()


def run_repertoire(run_dir):
    """A run directory's repertoire (one-line error where it is empty or missing)."""
    rep = load_repertoire(os.path.join(run_dir, "repertoire.npz"))
    if rep["genome"].size == 0:
        raise InputError(f"{run_dir} has an empty repertoire (no successful evaluation yet)")
    return rep
