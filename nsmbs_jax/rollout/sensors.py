"""The per-step record as MuJoCo sensors: one sensor model and one parser for the backends that read sensors.

The native backend (C rollouts) and the ``warp`` backend (MJX's MuJoCo Warp implementation) both
turn the ``sensordata [..., N, nsensordata]`` of :func:`sensor_model` into a
:class:`~nsmbs_jax.rollout.record.Record` with :func:`parse`, in numpy or in jax.numpy. ``warp`` runs
every sensor in its kernels; the native backend runs the tool point's frame sensors and the contact
sensors in C and fills in the rest from the recorded state (:class:`StateColumns`, the same bits).
The sensors, in this order:

* frame sensors: tool point position and orientation;
* contact sensors on subtrees: finger-object touch and deepest penetration (the robot's ``touch_root``
  subtree; on the mug: the fingers on
  each mug part, with each part's deepest penetration, whose union is the whole mug), object-table,
  object-floor, robot-table, robot self-contact;
* the object's origin (a frame sensor; the state's free-joint position on the native backend);
* actuator forces (the effort/energy term) and the clock (a reset by MuJoCo's instability
  guard shows as a clock jump).
"""
from __future__ import annotations

import functools
import re

import mujoco
import numpy as np

from ..scenes.compose import list_contact_pairs
from ..scenes.objects import MUG_PARTS
from .record import Record


@functools.lru_cache(maxsize=32)
def sensor_model(scene, lean: bool = False, listed: bool = False) -> mujoco.MjModel:
    """The scene's model with the record's sensors appended (same bodies, geoms and state size).

    ``lean``: only the tool point's frame sensors and the contact sensors, which come first in the
    full model's ``sensordata``. The object-origin, actuator-force and clock sensors that follow them
    are left out: the native backend computes them from the recorded state (:class:`StateColumns`),
    since with MuJoCo's sleeping on every sensor costs a sleep check in each of the three sensor
    stages of every step (about 11 % of a step on Kuka + cube, ``benchmarks/sensor_split.py``;
    about 150 instructions a check on Kuka + mug).

    ``listed``: every contact pair listed and MuJoCo's broadphase off
    (:func:`~nsmbs_jax.scenes.compose.list_contact_pairs`; the same contacts in the same order)."""
    return model_with_sensors(scene, sensor_elements(scene, lean), listed)


def sensor_elements(scene, lean: bool = False) -> tuple[str, ...]:
    """The MJCF ``<sensor>`` children of :func:`sensor_model`, in ``sensordata`` order."""
    m = scene.model
    body = lambda i: m.body(i).name
    hand, obj, robot, ee = body(scene.touch_root_body), body(scene.object_body), body(scene.robot_root_body), body(scene.ee_body)
    nearest = 'data="found dist" reduce="mindist" num="1"'
    s = [f'<framepos objtype="xbody" objname="{ee}"/>', f'<framequat objtype="xbody" objname="{ee}"/>']
    if scene.obj.has_parts:  # the parts hold all the mug's geoms: no sensor on the whole mug is needed
        s += [f'<contact subtree1="{hand}" body2="mug_{p}" {nearest}/>' for p in MUG_PARTS]
    else:
        s += [f'<contact subtree1="{hand}" subtree2="{obj}" {nearest}/>']
    s += [f'<contact subtree1="{obj}" geom2="table" data="found" num="1"/>',
          f'<contact subtree1="{obj}" geom2="floor" data="found" num="1"/>',
          f'<contact subtree1="{robot}" geom2="table" data="found" num="1"/>',
          f'<contact subtree1="{robot}" subtree2="{robot}" data="found" num="1"/>']
    if not lean:
        s += [f'<framepos objtype="xbody" objname="{obj}"/>']
        s += [f'<actuatorfrc actuator="{m.actuator(i).name}"/>' for i in range(m.nu)]
        s += ['<clock/>']
    return tuple(s)


def model_with_sensors(scene, elements, listed: bool = False) -> mujoco.MjModel:
    """The scene's model with the MJCF sensor ``elements`` appended (none: the scene's model rebuilt),
    and with every contact pair listed where ``listed`` (see :func:`sensor_model`)."""
    xml = scene.spec.to_xml()
    if elements:
        xml = re.sub(r"</mujoco>\s*$", "<sensor>" + "".join(elements) + "</sensor></mujoco>", xml)
    spec = mujoco.MjSpec.from_string(xml)
    if listed:
        list_contact_pairs(spec, scene.model)
    return spec.compile()


def forces_from_state(model: mujoco.MjModel) -> bool:
    """Whether :func:`actuator_force` is MuJoCo's own actuator force for every actuator of ``model``:
    joint transmissions on hinge or slide joints, no activation dynamics, a fixed gain and an affine
    (or no) bias, actuation on. (The robots of ``models/`` all qualify; anything else keeps the sensors.)"""
    j = model.actuator_trnid[:, 0]
    return bool(model.nu and (model.actuator_trntype == mujoco.mjtTrn.mjTRN_JOINT).all()
                and np.isin(model.jnt_type[j], (mujoco.mjtJoint.mjJNT_HINGE, mujoco.mjtJoint.mjJNT_SLIDE)).all()
                and (model.actuator_dyntype == mujoco.mjtDyn.mjDYN_NONE).all()
                and (model.actuator_gaintype == mujoco.mjtGain.mjGAIN_FIXED).all()
                and np.isin(model.actuator_biastype, (mujoco.mjtBias.mjBIAS_NONE, mujoco.mjtBias.mjBIAS_AFFINE)).all()
                and not model.actuator_actearly.any()
                and not model.opt.disableflags & mujoco.mjtDisableBit.mjDSBL_ACTUATION)


class _Forces:
    """MuJoCo's ``actuator_force`` of some actuators of one kind (the same clamps and bias type), rows
    of ``[k, ...]`` arrays of ``ndim`` dimensions (``ndim`` 0: one actuator, scalars): the model's
    parameters read once, shaped to broadcast against the rows (reading an ``MjModel`` field costs
    microseconds, as much as the arithmetic on a whole episode)."""

    def __init__(self, model: mujoco.MjModel, acts, ndim: int):
        m, acts = model, np.asarray(acts)
        ctrl_limited, biastype, force_limited = _kind(m, int(acts[0]))
        col = lambda x: x[acts].reshape((-1,) + (1,) * (ndim - 1)) if ndim else x[acts][0]
        clamp = ctrl_limited and not m.opt.disableflags & mujoco.mjtDisableBit.mjDSBL_CLAMPCTRL
        self.ctrl_range = (col(m.actuator_ctrlrange[:, 0]), col(m.actuator_ctrlrange[:, 1])) if clamp else None
        self.gain = col(m.actuator_gainprm[:, 0])
        self.gear = col(m.actuator_gear[:, 0])
        affine = biastype == mujoco.mjtBias.mjBIAS_AFFINE
        self.bias = tuple(col(m.actuator_biasprm[:, k]) for k in range(3)) if affine else None
        self.force_range = (col(m.actuator_forcerange[:, 0]), col(m.actuator_forcerange[:, 1])) if force_limited else None

    def __call__(self, ctrl, joint_qpos, joint_qvel):
        # a clamp as maximum then minimum, MuJoCo's mju_clip bit for bit (NaN passes through both), and
        # several times cheaper than np.clip on these small arrays; every operation after the first of a
        # term writes into that term's own new array (three arrays a call instead of nine: the state columns
        # of a Kuka + mug episode took 423 instead of 448 microseconds, Pepper + cube 528 instead of 575)
        shape = np.broadcast_shapes(np.shape(ctrl), np.shape(joint_qpos), np.shape(joint_qvel), np.shape(self.gain))
        own = lambda x: x if isinstance(x, np.ndarray) and x.shape == shape else None
        if self.ctrl_range is not None:
            force = np.maximum(ctrl, self.ctrl_range[0])
            force = np.minimum(force, self.ctrl_range[1], out=own(force))
            force = np.multiply(self.gain, force, out=own(force))
        else:
            force = self.gain * ctrl
        if self.bias is not None:
            b0, b1, b2 = self.bias
            bias = self.gear * joint_qpos
            bias = np.multiply(b1, bias, out=own(bias))
            bias = np.add(bias, b0, out=own(bias))
            vel = self.gear * joint_qvel
            vel = np.multiply(b2, vel, out=own(vel))
            bias = np.add(bias, vel, out=own(bias))
            force = np.add(force, bias, out=own(force))
        if self.force_range is not None:
            force = np.maximum(force, self.force_range[0], out=own(force))
            force = np.minimum(force, self.force_range[1], out=own(force))
        return force


def _kind(model: mujoco.MjModel, a: int) -> tuple:
    """The branches of ``mj_fwdActuation`` that actuator ``a`` takes: control clamp, bias type, force clamp."""
    m = model
    return bool(m.actuator_ctrllimited[a]), int(m.actuator_biastype[a]), bool(m.actuator_forcelimited[a])


def actuator_force(model: mujoco.MjModel, i: int, ctrl, joint_qpos, joint_qvel) -> np.ndarray:
    """MuJoCo's ``actuator_force[i]`` for an actuator that :func:`forces_from_state` accepts, as
    ``mj_fwdActuation`` computes it (the same operations in the same order, so the same bits): the
    control clamped to its range, ``gain * ctrl + (b0 + b1 * length + b2 * velocity)`` with
    ``length = gear * qpos`` and ``velocity = gear * qvel`` of the actuator's joint, then clamped to
    the force range. ``ctrl``, ``joint_qpos``, ``joint_qvel``: arrays of one shape, the control of
    actuator ``i`` and the position and velocity of its joint (``qpos[jnt_qposadr[trnid]]``,
    ``qvel[jnt_dofadr[trnid]]``). (:class:`StateColumns` runs the same code on all actuators at once.)"""
    return _Forces(model, [i], np.ndim(ctrl))(ctrl, joint_qpos, joint_qvel)


class StateColumns:
    """The sensor columns :func:`sensor_model` leaves out when ``lean`` (the full model's sensors from
    the object's origin on), from ``mujoco.rollout``'s per-step ``state [B, N, nstate]``
    (``mjSTATE_FULLPHYSICS`` after step k) and the controls ``ctrl [B, N, nu]``. Sensors of step k
    see the state before it (after step k - 1, or ``initial_state`` for k = 0), as in ``mj_step``.

    * The object's origin: the position of its free joint, which ``mj_kinematics`` copies into
      ``xpos`` unchanged for a free body under the world (and which stays put while it sleeps).
    * The actuator forces: MuJoCo's (:func:`actuator_force`), computed one actuator a row over
      ``[actuators, B, N]`` arrays, one call per kind of actuator: numpy is several times slower when
      its innermost loop is only ``nu`` long.
    * The clock: that state's time, or NaN where step k did not end in a finite state one timestep
      later: MuJoCo's instability guard reset the state during the step (a reset shows in the clock
      sensor only from the step after it, if it came after the sensors), so :func:`parse` marks such
      an episode not ``finite`` from step k on, never later than the clock sensor would.

    Built once per model (everything read from the ``MjModel`` is read here); each call is a few numpy
    operations on the episode's arrays, cheap enough to run in the native backend's worker threads,
    one episode at a time. Raises ``ValueError`` where the model's sensors do not end with a run of
    these (with the actuator forces among them)."""

    def __init__(self, model: mujoco.MjModel):
        m = model
        size = lambda bits: mujoco.mj_stateSize(m, bits)
        S = mujoco.mjtState
        t0 = size(S.mjSTATE_TIME)
        q0 = size(S.mjSTATE_TIME | S.mjSTATE_QPOS)
        if t0 != 1 or q0 - t0 != m.nq or size(S.mjSTATE_TIME | S.mjSTATE_QPOS | S.mjSTATE_QVEL) - q0 != m.nv:
            raise ValueError("unexpected mjSTATE_FULLPHYSICS layout")
        types = m.sensor_type.tolist()
        FRC, CLOCK = int(mujoco.mjtSensor.mjSENS_ACTUATORFRC), int(mujoco.mjtSensor.mjSENS_CLOCK)
        origin = [_free_origin(m, k) for k in range(m.nsensor)]  # qpos address, or None
        derived = lambda k: types[k] in (FRC, CLOCK) or origin[k] is not None
        first = m.nsensor  # the trailing sensors that are all derived from the state
        while first and derived(first - 1):
            first -= 1
        if first == m.nsensor or FRC not in types[first:]:
            raise ValueError("the model's last sensors are not actuator forces derived from the state")
        self.ncols = int(m.nsensordata - m.sensor_adr[first])
        col = lambda k: int(m.sensor_adr[k] - m.sensor_adr[first])
        ks = [k for k in range(first, m.nsensor) if types[k] == FRC]
        origins = [k for k in range(first, m.nsensor) if origin[k] is not None]
        self.clock = [col(k) for k in range(first, m.nsensor) if types[k] == CLOCK]
        self.acts = m.sensor_objid[ks].copy()
        jnt = m.actuator_trnid[self.acts, 0]
        # the state's columns read, one a row: each actuator's joint position, then each one's velocity,
        # the time, then the three coordinates of each free-joint origin
        self.index = np.concatenate([t0 + m.jnt_qposadr[jnt], q0 + m.jnt_dofadr[jnt], [0]]
                                    + [t0 + origin[k] + np.arange(3) for k in origins]).astype(np.intp)
        self.cols = np.array([col(k) for k in ks])
        self.origin_cols = np.array([col(k) + i for k in origins for i in range(3)], np.intp)
        kinds = [_kind(m, a) for a in self.acts]
        groups = [np.flatnonzero([k == u for k in kinds]) for u in dict.fromkeys(kinds)]
        # one kind (the robots of models/): whole arrays, no row selection
        self.groups = [(slice(None) if len(groups) == 1 else g, _Forces(m, self.acts[g], 3)) for g in groups]
        self.dt = m.opt.timestep

    def __call__(self, ctrl, state, initial_state, out=None) -> np.ndarray:
        """``out``: an array ``[B, N, columns]`` to write them into (returned)."""
        B, N = state.shape[:2]
        na = len(self.acts)
        x = np.empty((len(self.index), B, N))  # those columns of the state before each step, one a row
        x[:, :, 0] = initial_state[self.index][:, None]
        x[:, :, 1:] = np.moveaxis(state[:, :-1, self.index], -1, 0)
        q, v, time = x[:na], x[na:2 * na], x[2 * na]
        u = np.moveaxis(ctrl[..., self.acts], -1, 0)
        force = np.empty((na, B, N))
        for rows, f in self.groups:
            force[rows] = f(u[rows], q[rows], v[rows])
        if out is None:
            out = np.empty((B, N, self.ncols))
        out[..., self.cols] = np.moveaxis(force, 0, -1)
        out[..., self.origin_cols] = np.moveaxis(x[2 * na + 1:], 0, -1)
        if self.clock:
            stepped = np.abs(state[..., 0] - time - self.dt) < 0.5 * self.dt
            c = np.where(stepped & np.isfinite(state.sum(-1)), time, np.nan)  # a sum: NaN if any is
            for k in self.clock:
                out[..., k] = c
        return out


def _free_origin(model: mujoco.MjModel, k: int) -> int | None:
    """The ``qpos`` address of the free joint whose position sensor ``k`` reads unchanged, or None:
    a ``framepos`` of an ``xbody`` (no reference frame, no cutoff) that is a child of the world with
    one joint, a free one (``mj_kinematics`` copies that joint's position into ``xpos``)."""
    m = model
    if (m.sensor_type[k] != mujoco.mjtSensor.mjSENS_FRAMEPOS or m.sensor_objtype[k] != mujoco.mjtObj.mjOBJ_XBODY
            or m.sensor_refid[k] != -1 or m.sensor_cutoff[k] != 0):
        return None
    b = m.sensor_objid[k]
    if m.body_parentid[b] != 0 or m.body_jntnum[b] != 1 or m.jnt_type[m.body_jntadr[b]] != mujoco.mjtJoint.mjJNT_FREE:
        return None
    return int(m.jnt_qposadr[m.body_jntadr[b]])


def parse(scene, model: mujoco.MjModel, sd, xp=np) -> Record:
    """``sensordata [B, N, nsensordata]`` of :func:`sensor_model` -> :class:`Record` (``xp``: numpy or jax.numpy).

    An episode stays ``finite`` up to its first step with a non-finite sensor value or a clock that
    is off the expected ``k * dt`` (MuJoCo reset the state).
    """
    m = model
    cols = [sd[..., m.sensor_adr[k]: m.sensor_adr[k] + m.sensor_dim[k]] for k in range(m.nsensor)]
    ee_pos, ee_quat = cols[0], cols[1]
    found = lambda c: c[..., 0] > 0
    nearest = lambda c, f: xp.where(f, xp.maximum(-c[..., 1], 0.0), 0.0)  # penetration (>= 0) where found
    parts = xp.zeros(sd.shape[:2], np.int32)
    if scene.obj.has_parts:  # the hand on each part, one sensor each, and no sensor on the whole mug
        on = cols[2:6]
        f = [found(c) for c in on]
        touch = (f[0] | f[1]) | (f[2] | f[3])
        pen = xp.maximum(xp.maximum(nearest(on[0], f[0]), nearest(on[1], f[1])),
                         xp.maximum(nearest(on[2], f[2]), nearest(on[3], f[3])))
        for k in range(4):
            parts = parts | xp.where(f[k], 1 << k, 0).astype(np.int32)
        i = 6
    else:
        touch = found(cols[2])
        pen, i = nearest(cols[2], touch), 3
    obj_table, obj_floor, robot_table, self_c = (found(cols[k]) for k in range(i, i + 4))
    obj_pos = cols[i + 4]
    a = m.sensor_adr[i + 5]
    forces = sd[..., a:a + m.nu]  # sensor_model puts them side by side, one column each: a slice, not a copy
    effort = xp.cumsum(xp.abs(forces).sum(-1), axis=1)
    clock = cols[i + 5 + m.nu][..., 0]
    N = sd.shape[1]
    expect = xp.arange(N) * m.opt.timestep
    # a sum is not finite where a value is not (sensor values are far too small to overflow one)
    finite = xp.isfinite(sd.sum(-1)) & (xp.abs(clock - expect) < 0.5 * m.opt.timestep)
    finite = xp.cumprod(finite.astype(np.int32), axis=1).astype(bool)
    return Record(obj_pos=obj_pos, ee_pos=ee_pos, ee_quat=ee_quat, touch=touch, pen=pen, obj_table=obj_table,
                  obj_floor=obj_floor, robot_table=robot_table, self_contact=self_c, parts=parts,
                  effort=effort, finite=finite)
