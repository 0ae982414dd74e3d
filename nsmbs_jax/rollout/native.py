"""Native backend: MuJoCo's multithreaded C rollouts (``mujoco.rollout``), the fast CPU path.

The record is read from MuJoCo sensors computed in C at every step (``rollout.sensors``).
"""
from __future__ import annotations

import os

import mujoco
import numpy as np
from mujoco import rollout as mj_rollout

from . import sensors
from .record import Record


class NativeEvaluator:
    """Runs open-loop episodes of a scene with ``mujoco.rollout`` on ``threads`` C threads.

    Results are bit-identical whatever the thread count and batch size: every episode starts from
    the same initial state with a zero warm start and runs alone on one thread.
    """

    def __init__(self, scene, threads: int | None = None, chunk: int = 256):
        self.scene = scene
        self.model = sensors.sensor_model(scene)
        self.threads = max(1, threads or (os.cpu_count() or 1))
        self.chunk = chunk
        self._datas = [mujoco.MjData(self.model) for _ in range(self.threads)]
        d = mujoco.MjData(self.model)
        mujoco.mj_resetDataKeyframe(self.model, d, scene.start_key)
        self._spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
        self.initial_state = np.zeros(mujoco.mj_stateSize(self.model, self._spec))
        mujoco.mj_getState(self.model, d, self.initial_state, self._spec)

    def rollout(self, ctrl: np.ndarray) -> np.ndarray:
        """ctrl [B, N, nu] -> sensordata [B, N, nsensordata], written by the C threads straight into
        a fresh array (the record's fields are views of it)."""
        ctrl = np.ascontiguousarray(ctrl, dtype=np.float64)
        B, N, _ = ctrl.shape
        sens = np.empty((B, N, self.model.nsensordata))
        for i in range(0, B, self.chunk):
            c = ctrl[i:i + self.chunk]
            nb = c.shape[0]
            mj_rollout.rollout(self.model, self._datas[: max(1, min(self.threads, nb))],
                               np.repeat(self.initial_state[None], nb, axis=0), c,
                               initial_warmstart=np.zeros((nb, self.model.nv)), sensordata=sens[i:i + nb])
        return sens

    def run(self, ctrl: np.ndarray) -> Record:
        """ctrl [B, N, nu] -> :class:`Record` of numpy arrays [B, N, ...]."""
        return self.parse(self.rollout(ctrl))

    def parse(self, sd: np.ndarray) -> Record:
        return sensors.parse(self.scene, self.model, sd)
