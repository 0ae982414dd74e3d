"""``warp`` backend: MuJoCo Warp's CUDA (or CPU) kernels called from JAX through XLA's FFI, jittable.

By default (:func:`rollout_mode`) a batch of episodes is one FFI call that runs every step
(``rollout.warp_episode``); ``WarpOptions(rollout="step")`` runs MJX's MuJoCo Warp implementation
(``mjx.put_model(..., impl="warp")``) in the ``mjx`` backend's ``jax.lax.scan`` over steps and
``vmap`` over episodes, one FFI call a step. Both give the same records. It runs the
scene with the record's sensors (``rollout.sensors.sensor_model``), so its record comes from the
same contact, frame and actuator-force sensors as the native backend's, parsed by the same code.

MuJoCo Warp keeps one contact pool for all worlds of a call and a fixed constraint budget per
world: ``Scene.contact_budget`` and :func:`constraint_budget` size them. An
episode whose world overflows a budget (MuJoCo Warp's ``overflow`` bits, less the two that only
say the solver or its line search used all its iterations, :func:`not_an_overflow`, as MuJoCo's C
solver may do on any step) is marked not ``finite`` from that step on, so it counts as unstable,
never as a silently wrong result. MuJoCo Warp's in-kernel overflow prints are off unless
``NSMBS_WARP_VERBOSE`` is set.

The worlds of one call share the contact pool, and on a GPU MuJoCo Warp fills it with atomics,
so contacts may come in a different order from run to run: unlike ``native`` (bit-identical at any
thread count), a ``warp`` run is not promised to repeat bit for bit on a GPU (on Warp's CPU device it
does, ``tests/test_warp_backend.py``). ``WarpOptions(deterministic="all")`` turns on MuJoCo Warp's
determinism (:func:`determinism`: sorted contacts, canonical constraint rows, run-to-run atomics). Needs the optional ``warp-lang`` package (``pip install 'nsmbs_jax[warp]'``).
"""
from __future__ import annotations

import functools

import jax
import jax.numpy as jnp

from . import sensors
from .record import Record
from .warp_options import (  # noqa: F401  (the backend's options and model, re-exported)
    DETERMINISM_PARTS, ROLLOUT_MODES, STEP_IO, WarpOptions, active, available, box_box, constraint_budget,
    determinism, graph_mode, graph_steps, not_an_overflow, opt_overrides, scan_unroll, step_io, use, warp_model,
    world_streams)


def graph_cache_sizes() -> list[int]:
    """CUDA graphs cached by each of MJX's MuJoCo Warp FFI calls made so far in this process (all 0 on
    the CPU). In the ``WARP`` graph mode a call keeps at most 32, keyed by its buffers' addresses, so a
    call at that limit has been capturing a new graph instead of replaying one: a diagnostic for
    ``nsmbs bench``, read from MJX's private registry (``[]`` where that is not there)."""
    try:
        from mujoco.mjx.warp import ffi
        return [int(getattr(c, "graph_cache_size", 0)) for c in ffi._JAX_CALLABLE_VARIADIC_TUPLE_REGISTRY.values()]
    except Exception:
        return []


def put_model(m):
    """MJX Warp model of an ``MjModel``, with MuJoCo Warp's in-kernel overflow prints off (unless
    ``NSMBS_WARP_VERBOSE``): a printf per world and step ("linesearch iterations limit reached")
    floods the log and costs GPU time, while the overflow bits themselves are still set and read.
    The graph mode is :func:`graph_mode`'s, the determinism :func:`determinism`'s, and the sensor-type masks are cut to what MJX's FFI
    call can take (:func:`fit_sensor_type_masks`)."""
    from mujoco import mjx
    with jax.ensure_compile_time_eval():
        mx = mjx.put_model(m, impl="warp", graph_mode=graph_mode())
    mx = mx.replace(opt=mx.opt.replace(_impl=mx.opt._impl.replace(**opt_overrides())))
    import mujoco
    sleeping = bool(m.opt.enableflags & mujoco.mjtEnableBit.mjENBL_SLEEP)
    return mx.replace(_impl=fit_sensor_type_masks(mx._impl, sleeping=sleeping))


#: sensor types (``mjtSensor`` values) whose bit in MuJoCo Warp's ``sensor_plain_types`` mask a step
#: reads with sleeping off: energies, subtree velocities and the RNE post-constraint group (mujoco-mjx 4.2)
PLAIN_TYPE_BITS_READ = (1, 4, 5, 33, 34, 36, 37, 43, 44)


def fit_sensor_type_masks(impl, *, sleeping: bool):
    """MuJoCo Warp's model with its two sensor-type bitmasks cut to the 31 bits that fit its FFI call.

    mujoco-mjx 4.2 keeps ``sensor_plain_types`` and ``sensor_maybe_plain_types`` (one bit per
    ``mjtSensor`` value present) as Python ints and hands them to XLA's FFI as int32 scalars, so a
    scene with a contact sensor (``mjSENS_CONTACT`` is 42) fails with "Python int ... too large to
    convert to int32". A step reads only the bits in :data:`PLAIN_TYPE_BITS_READ` of the first mask
    and, with sleeping on, the second mask: dropping the high bits changes nothing when none of the
    dropped ones is read, which is checked here (a one-line error otherwise). Masks that fit, or
    an MJX without these fields (3.x), pass through unchanged.
    """
    from ..errors import InputError
    names = ("sensor_plain_types", "sensor_maybe_plain_types")
    if not all(hasattr(impl, n) for n in names):
        return impl
    low = (1 << 31) - 1
    read = {"sensor_plain_types": sum(1 << b for b in PLAIN_TYPE_BITS_READ),
            "sensor_maybe_plain_types": ~0 if sleeping else 0}
    fitted = {}
    for n in names:
        v = int(getattr(impl, n))
        lost = v & ~low & read[n]
        if lost:
            bits = [b for b in range(64) if lost >> b & 1]
            raise InputError(f"MuJoCo Warp (this mujoco-mjx) cannot pass sensor types {bits} of {n} to its kernels; "
                             "drop those sensors or turn sleeping off")
        fitted[n] = v & low
    return impl.replace(**fitted)


def put_scene(scene):
    """``(sensor MjModel, MJX Warp model)`` of a scene, as :func:`warp_model` makes it with the
    :func:`active` options; raises a one-line error if MuJoCo Warp cannot run it."""
    return _put_scene(scene, active())


@functools.lru_cache(maxsize=16)
def _put_scene(scene, options):
    from ..errors import InputError
    why = available()
    if why:
        raise InputError(why)
    m = warp_model(sensors.sensor_model(scene))
    try:
        return m, put_model(m)
    except Exception as exc:
        raise InputError(f"MuJoCo Warp cannot run scene {scene.name}: {str(exc).splitlines()[0]}") from None


def rollout_mode() -> str:
    """How a batch of episodes reaches MuJoCo Warp: ``episode`` (the default, ``rollout.warp_episode``:
    the whole episode in one FFI call, captured graphs of ``graph_steps`` steps replayed) or ``step``
    (``mjx.step`` in a ``jax.lax.scan``, one FFI call a step): :class:`WarpOptions`'s ``rollout``. Both
    give the same records; on an H200 the 10-seed generation's 500 episodes took 0.781 s by episode
    and 0.829 s by step (``bash benchmarks/gpu_probe.sh episode`` on an H200)."""
    return active().rollout


@functools.lru_cache(maxsize=64)
def _episode_rollout(scene, nworld: int, nstep: int, contacts: int, options):
    from .warp_episode import make_episode_rollout
    with use(options):
        return make_episode_rollout(scene, nworld, nstep, contacts, options.streams)


def make_batch_rollout(scene, nworld: int, contacts: int | None = None):
    """Returns ``rollout(ctrl [nworld, N, nu]) -> Record [nworld, N, ...]`` (pure and jittable), built
    with the :func:`active` options (:class:`WarpOptions`).

    ``nworld`` is fixed because MuJoCo Warp sizes its contact pool for all worlds of the call:
    ``contacts`` (default ``Scene.contact_budget``) a world. :func:`rollout_mode` picks how the steps
    are run; both give the same records.
    """
    return _batch_rollout(scene, nworld, contacts, active())


@functools.lru_cache(maxsize=64)
def _batch_rollout(scene, nworld: int, contacts: int | None, options):
    with use(options):
        return _build_batch_rollout(scene, nworld, contacts, options)


def _build_batch_rollout(scene, nworld, contacts, options):
    if contacts is None:
        contacts = scene.contact_budget
    if rollout_mode() == "episode":
        why = available()
        if why:
            from ..errors import InputError
            raise InputError(why)

        def by_episode(ctrl) -> Record:
            if ctrl.shape[0] != nworld:
                raise ValueError(f"this rollout runs {nworld} worlds, got a batch of {ctrl.shape[0]}")
            return _episode_rollout(scene, nworld, int(ctrl.shape[1]), contacts, options)(ctrl)
        return by_episode
    from mujoco import mjx
    m, mx = put_scene(scene)
    real = ~not_an_overflow()
    with jax.ensure_compile_time_eval():  # concrete arrays, even when first called inside a jit trace
        d0 = mjx.make_data(m, impl="warp", naconmax=contacts * nworld, njmax=constraint_budget(m, contacts))
        d0 = d0.replace(qpos=jnp.asarray(scene.initial_qpos(), jnp.float32),
                        ctrl=jnp.asarray(scene.ctrl_open, jnp.float32))

    # The step's control goes in, and its sensor row comes out, through a small computed buffer
    # (``+ 0.0 * d.time``, which XLA may not fold for floats) rather than as a slice of the scan's
    # stacked controls or outputs. Otherwise XLA's dynamic-slice fusion hands MuJoCo Warp's FFI call a
    # pointer into the stacked array, at a new address every step; MJX's WARP graph mode keys its
    # CUDA graphs by buffer address, so it captured a new graph at every step: 19.7 ms a step against
    # 0.68 ms at 512 worlds on an H100.
    # step_io in|out|none keeps only one side or neither (to see that recapture); unroll sets the
    # scan's unroll (scan_unroll).
    io, unroll = step_io(), scan_unroll()

    def one(ctrl):
        def step(d, u):
            if "in" in io:
                u = u + 0.0 * d.time
            d = mjx.step(mx, d.replace(ctrl=u))
            sd = d.sensordata
            if "out" in io:
                sd = sd + 0.0 * d.time
            return d, (sd, (d._impl.overflow & real) != 0)
        _, out = jax.lax.scan(step, d0, ctrl, unroll=unroll)
        return out

    def rollout(ctrl) -> Record:
        if ctrl.shape[0] != nworld:
            raise ValueError(f"this rollout runs {nworld} worlds, got a batch of {ctrl.shape[0]}")
        sd, overflow = jax.vmap(one)(ctrl)
        rec = sensors.parse(scene, m, sd, jnp)
        ok = jnp.cumprod((~overflow).astype(jnp.int32), axis=1).astype(bool)
        return rec._replace(finite=rec.finite & ok)

    return rollout
