"""Runs and sweeps: configuration, run directory, checkpoints, metrics."""
from .config import RunConfig
from .runner import run, sweep

__all__ = ["RunConfig", "run", "sweep"]
