"""Native backend: MuJoCo's multithreaded C rollouts (``mujoco.rollout``), the fast CPU path.

The record is read from MuJoCo sensors computed in C at every step: contact sensors on subtrees
(touch, penetration, table/floor contact, self-contact, mug parts), frame sensors for poses,
actuator forces, and the clock (a reset by MuJoCo's instability guard shows as a clock jump).
"""
from __future__ import annotations

import functools
import os
import re

import mujoco
import numpy as np
from mujoco import rollout as mj_rollout

from ..scenes.objects import MUG_PARTS
from .record import Record


@functools.lru_cache(maxsize=16)
def _native_model(scene):
    m = scene.model
    body = lambda i: m.body(i).name
    hand, obj, robot, ee = body(scene.hand_root_body), body(scene.object_body), body(scene.robot_root_body), body(scene.ee_body)
    s = [f'<framepos objtype="xbody" objname="{obj}"/>', f'<framepos objtype="xbody" objname="{ee}"/>',
         f'<framequat objtype="xbody" objname="{ee}"/>',
         f'<contact subtree1="{hand}" subtree2="{obj}" data="found dist" reduce="mindist" num="1"/>',
         f'<contact subtree1="{obj}" geom2="table" data="found" num="1"/>',
         f'<contact subtree1="{obj}" geom2="floor" data="found" num="1"/>',
         f'<contact subtree1="{robot}" geom2="table" data="found" num="1"/>',
         f'<contact subtree1="{robot}" subtree2="{robot}" data="found" num="1"/>']
    if scene.obj.has_parts:
        s += [f'<contact subtree1="{hand}" body2="mug_{p}" data="found" num="1"/>' for p in MUG_PARTS]
    s += [f'<actuatorfrc actuator="{m.actuator(i).name}"/>' for i in range(m.nu)]
    s += ['<clock/>']
    xml = scene.spec.to_xml()
    xml = re.sub(r"</mujoco>\s*$", "<sensor>" + "".join(s) + "</sensor></mujoco>", xml)
    spec = mujoco.MjSpec.from_string(xml)
    return spec.compile()


class NativeEvaluator:
    """Runs open-loop episodes of a scene with ``mujoco.rollout`` on ``threads`` C threads.

    Results are bit-identical whatever the thread count and batch size: every episode starts from
    the same initial state with a zero warm start and runs alone on one thread.
    """

    def __init__(self, scene, threads: int | None = None, chunk: int = 256):
        self.scene = scene
        self.model = _native_model(scene)
        self.threads = max(1, threads or (os.cpu_count() or 1))
        self.chunk = chunk
        self._datas = [mujoco.MjData(self.model) for _ in range(self.threads)]
        d = mujoco.MjData(self.model)
        mujoco.mj_resetDataKeyframe(self.model, d, scene.start_key)
        self._spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
        self.initial_state = np.zeros(mujoco.mj_stateSize(self.model, self._spec))
        mujoco.mj_getState(self.model, d, self.initial_state, self._spec)

    def run(self, ctrl: np.ndarray) -> Record:
        """ctrl [B, N, nu] -> :class:`Record` of numpy arrays [B, N, ...]."""
        ctrl = np.ascontiguousarray(ctrl, dtype=np.float64)
        B, N, _ = ctrl.shape
        sens = np.empty((B, N, self.model.nsensordata))
        for i in range(0, B, self.chunk):
            c = ctrl[i:i + self.chunk]
            nb = c.shape[0]
            init = np.repeat(self.initial_state[None], nb, axis=0)
            _, sd = mj_rollout.rollout(self.model, self._datas[: max(1, min(self.threads, nb))], init, c,
                                       initial_warmstart=np.zeros((nb, self.model.nv)))
            sens[i:i + nb] = sd
        return self.parse(sens)

    def parse(self, sd: np.ndarray) -> Record:
        m = self.model
        cols = []
        for k in range(m.nsensor):
            cols.append(sd[..., m.sensor_adr[k]: m.sensor_adr[k] + m.sensor_dim[k]])
        obj_pos, ee_pos, ee_quat = cols[0], cols[1], cols[2]
        hand = cols[3]
        touch = hand[..., 0] > 0
        pen = np.where(touch, np.maximum(-hand[..., 1], 0.0), 0.0)
        obj_table, obj_floor, robot_table, self_c = (cols[k][..., 0] > 0 for k in (4, 5, 6, 7))
        i = 8
        parts = np.zeros(sd.shape[:2], np.int32)
        if self.scene.obj.has_parts:
            for k in range(4):
                parts |= np.where(cols[i + k][..., 0] > 0, 1 << k, 0).astype(np.int32)
            i += 4
        effort = np.cumsum(np.abs(np.concatenate(cols[i:i + m.nu], axis=-1)).sum(-1), axis=1)
        clock = cols[i + m.nu][..., 0]
        N = sd.shape[1]
        expect = np.arange(N) * m.opt.timestep
        finite = np.isfinite(sd).all(-1) & (np.abs(clock - expect) < 0.5 * m.opt.timestep)
        finite = np.logical_and.accumulate(finite, axis=1)
        return Record(obj_pos=obj_pos, ee_pos=ee_pos, ee_quat=ee_quat, touch=touch, pen=pen, obj_table=obj_table,
                      obj_floor=obj_floor, robot_table=robot_table, self_contact=self_c, parts=parts,
                      effort=effort, finite=finite)
