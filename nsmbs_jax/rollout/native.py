"""Native backend: MuJoCo's multithreaded C rollouts (``mujoco.rollout``), the fast CPU path.

The record is read from MuJoCo sensors computed in C at every step (``rollout.sensors``), except the
actuator forces and the clock, which come from the per-step state that the C rollout also records
(``sensors.state_columns``, the same bits): with MuJoCo's sleeping on, each sensor costs a sleep
check per stage and step, and these are most of the record's sensors.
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
        #: the record's sensor model: the layout of the ``sensordata`` that :meth:`rollout` returns
        self.model = sensors.sensor_model(scene)
        #: the model the C threads step: the lean sensor model where the actuator forces can be taken
        #: from the state (``sensors.forces_from_state``), else the record's model itself
        self.sim_model = sensors.sensor_model(scene, lean=True) if sensors.forces_from_state(self.model) else self.model
        self.threads = max(1, threads or (os.cpu_count() or 1))
        self.chunk = chunk
        self._datas = [mujoco.MjData(self.sim_model) for _ in range(self.threads)]
        d = mujoco.MjData(self.model)
        mujoco.mj_resetDataKeyframe(self.model, d, scene.start_key)
        self._spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
        self.initial_state = np.zeros(mujoco.mj_stateSize(self.model, self._spec))
        mujoco.mj_getState(self.model, d, self.initial_state, self._spec)

    def rollout(self, ctrl: np.ndarray) -> np.ndarray:
        """ctrl [B, N, nu] -> sensordata [B, N, nsensordata] of the record's model (:attr:`model`), as if
        its sensors had all run in C (the C threads write the sensors they run straight into the array
        when :attr:`sim_model` is the record's model)."""
        ctrl = np.ascontiguousarray(ctrl, dtype=np.float64)
        B, N, _ = ctrl.shape
        sens = np.empty((B, N, self.model.nsensordata))
        m, lean = self.sim_model, self.sim_model is not self.model
        if lean:
            c0 = min(self.chunk, B)
            part = np.empty((c0, N, m.nsensordata))
            state = np.empty((c0, N, self.initial_state.size))
        for i in range(0, B, self.chunk):
            c = ctrl[i:i + self.chunk]
            nb = c.shape[0]
            out = dict(sensordata=part[:nb], state=state[:nb]) if lean else dict(sensordata=sens[i:i + nb])
            mj_rollout.rollout(m, self._datas[: max(1, min(self.threads, nb))],
                               np.repeat(self.initial_state[None], nb, axis=0), c,
                               initial_warmstart=np.zeros((nb, m.nv)), **out)
            if lean:
                k = m.nsensordata
                sens[i:i + nb, :, :k] = part[:nb]
                sensors.state_columns(self.model, c, state[:nb], self.initial_state, out=sens[i:i + nb, :, k:])
        return sens

    def run(self, ctrl: np.ndarray) -> Record:
        """ctrl [B, N, nu] -> :class:`Record` of numpy arrays [B, N, ...]."""
        return self.parse(self.rollout(ctrl))

    def parse(self, sd: np.ndarray) -> Record:
        return sensors.parse(self.scene, self.model, sd)
