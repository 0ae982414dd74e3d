"""The warp backend's options and the model it runs: :class:`WarpOptions` (a field of
``RunConfig``, recorded in ``config.json``), the ``NSMBS_WARP_*`` environment variables that
override its fields for debugging (each checked with a one-line error, and recorded by a run too),
MuJoCo Warp's option overrides, and the budgets and overflow bits both rollouts
(``rollout.warp_backend``'s step scan and ``rollout.warp_episode``'s episode call) share.

A rollout reads the options when it is built: those of the innermost :func:`use` (the runner puts a
run's ``RunConfig.warp`` there), with any ``NSMBS_WARP_*`` variable set over them (:func:`active`)."""
from __future__ import annotations

import contextlib
import contextvars
import dataclasses
import os
from dataclasses import dataclass

import jax

from ..scenes.compose import BOX_BOX, device_model


#: values of the enumerated options (the numeric ones are whole numbers in :data:`RANGES`)
ROLLOUT_MODES = ("step", "episode")
STEP_IO = ("inout", "in", "out", "none")
GRAPH_MODES = ("default", "WARP", "WARP_STAGED", "WARP_STAGED_EX", "JAX", "NONE")
#: parts of MuJoCo Warp's determinism (``opt.deterministic``, mujoco-mjx >= 4.2) that ``deterministic`` names
DETERMINISM_PARTS = ("contacts", "constraint", "atomics")
RANGES = {"unroll": (16, "steps"), "graph_steps": (256, "steps"), "streams": (16, "streams")}


@dataclass(frozen=True)
class WarpOptions:
    """How the ``warp`` backend computes. ``box_box`` and, on a GPU, ``deterministic`` can change a
    run's numbers; the others only its speed (on the CPU device each gives the default's episodes).

    ``rollout``: ``episode`` (the whole episode in one FFI call, ``rollout.warp_episode``) or ``step``
    (MJX's step in a ``lax.scan``). ``graph_steps``: steps in one captured CUDA graph of the episode
    rollout. ``streams``: parts of a call's worlds, a CUDA stream each. ``box_box``: ``primitive``
    (MuJoCo's box-box routine, as the native backend's C) or ``gjk`` (MuJoCo Warp's default).
    ``deterministic``: ``none``, ``all`` or parts of :data:`DETERMINISM_PARTS` joined by ``+``
    (MuJoCo Warp's sorted contacts, canonical constraint rows, reproducible atomics). The step scan's
    diagnostics: ``graph`` (MJX's graph mode; ``default`` is MJX's), ``step_io`` (which of the step's
    control and sensor row go through a computed buffer), ``unroll`` (steps per scan iteration).
    Bad values are a one-line :class:`~nsmbs_jax.errors.InputError` naming the field."""

    rollout: str = "episode"
    graph_steps: int = 8
    streams: int = 1
    box_box: str = "primitive"
    deterministic: str = "none"
    graph: str = "default"
    step_io: str = "inout"
    unroll: int = 1

    def __post_init__(self):
        for f in dataclasses.fields(self):
            object.__setattr__(self, f.name, _check(f.name, getattr(self, f.name), f"warp.{f.name}"))

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)

    @classmethod
    def from_dict(cls, d) -> "WarpOptions":
        from ..errors import InputError
        if not isinstance(d, dict):
            raise InputError(f"warp must be a table of WarpOptions fields, got {type(d).__name__}")
        unknown = set(d) - {f.name for f in dataclasses.fields(cls)}
        if unknown:
            raise InputError(f"unknown warp option keys: {', '.join(sorted(unknown))} "
                             f"(known: {', '.join(f.name for f in dataclasses.fields(cls))})")
        return cls(**d)


#: one line per :class:`WarpOptions` field, for the command line (``nsmbs run --warp-<field>``)
FIELD_HELP = {
    "rollout": "episode: the whole episode in one FFI call; step: MJX's step in a lax.scan",
    "graph_steps": "steps in one captured CUDA graph of the episode rollout (1-256; speed only)",
    "streams": "cut a call's worlds into k parts, a CUDA stream each (1-16; speed only)",
    "box_box": "box-box collider: primitive (MuJoCo's routine, as the native backend) or gjk (MuJoCo Warp's)",
    "deterministic": "MuJoCo Warp's determinism: none, all, or contacts+constraint+atomics parts",
    "graph": "the step scan's MJX graph mode, a diagnostic (default: MJX's own)",
    "step_io": "the step scan's computed control/sensor buffers (a diagnostic)",
    "unroll": "the step scan's steps per iteration (1-16; speed only)",
}
CHOICES = {"rollout": ROLLOUT_MODES, "box_box": BOX_BOX, "graph": GRAPH_MODES, "step_io": STEP_IO}


def env_name(field: str) -> str:
    """The environment variable that overrides ``field`` of :class:`WarpOptions`."""
    return "NSMBS_WARP_" + field.upper()


def _check(field: str, value, name: str):
    """``value`` of ``field`` in its normal form, or a one-line InputError naming ``name`` (the field,
    or the environment variable it came from)."""
    from ..errors import InputError
    if field in RANGES:
        most, what = RANGES[field]
        text = str(value).strip()
        k = int(text) if not isinstance(value, (bool, float)) and text.isdigit() else 0
        if not 1 <= k <= most:
            raise InputError(f"{name}={value} is not a whole number of {what} from 1 to {most}")
        return k
    v = str(value).strip()
    if field == "graph":
        v = "default" if v.lower() in ("", "default") else v.upper()
        if v not in GRAPH_MODES:
            raise InputError(f"{name}={value} is not a graph mode (one of {', '.join(GRAPH_MODES)})")
        return v
    v = v.lower()
    if field == "deterministic":
        parts = set(DETERMINISM_PARTS) if v == "all" else {p.strip() for p in v.replace(",", "+").split("+")} - {"none", ""}
        unknown = sorted(parts - set(DETERMINISM_PARTS))
        if unknown:
            raise InputError(f"{name}={v}: {', '.join(unknown)} is not one of none, all, "
                             f"{', '.join(DETERMINISM_PARTS)} (parts joined by +)")
        return "all" if parts == set(DETERMINISM_PARTS) else "+".join(p for p in DETERMINISM_PARTS if p in parts) or "none"
    allowed = {"rollout": ROLLOUT_MODES, "step_io": STEP_IO, "box_box": BOX_BOX}[field]
    if v not in allowed:
        raise InputError(f"{name}={v} is not one of {', '.join(allowed)}")
    return v


_USED = contextvars.ContextVar("nsmbs_warp_options", default=None)


@contextlib.contextmanager
def use(options: "WarpOptions | None"):
    """Rollouts built inside run with ``options`` (``None``: the defaults), under any ``NSMBS_WARP_*``
    variable set."""
    token = _USED.set(options)
    try:
        yield
    finally:
        _USED.reset(token)


def overrides() -> dict:
    """The fields that ``NSMBS_WARP_*`` variables set in this process override, checked, by field."""
    out = {}
    for f in dataclasses.fields(WarpOptions):
        raw = os.environ.get(env_name(f.name))
        if raw is not None:
            out[f.name] = _check(f.name, raw, env_name(f.name))
    return out


def active() -> WarpOptions:
    """The options a rollout built now runs with: the innermost :func:`use`'s (else the defaults),
    with the environment's :func:`overrides` over them."""
    base = _USED.get() or WarpOptions()
    o = overrides()
    return dataclasses.replace(base, **o) if o else base


def not_an_overflow() -> int:
    """MuJoCo Warp's overflow bits that are not overflows: the constraint solver or its line search
    stopped at its iteration cap (the result is the solver's best so far, as in MuJoCo's C solver)."""
    from mujoco.mjx.third_party.mujoco_warp._src.types import OverflowType as t
    return int(t.ITERATIONS | t.LS_ITERATIONS)


def constraint_budget(model, contacts: int) -> int:
    """Constraint rows per world: 4 pyramidal friction rows per contact plus every joint limit and equality."""
    return 4 * contacts + 2 * int(model.njnt) + 6 * int(model.neq) + 8


def available() -> str | None:
    """``None`` if the warp backend can run here, else a one-line reason."""
    try:
        import warp
    except Exception as exc:  # ImportError, or a broken binary
        return f"the warp backend needs the warp-lang package (pip install 'nsmbs_jax[warp]'): {str(exc).splitlines()[0]}"
    if not os.environ.get("NSMBS_WARP_VERBOSE"):
        warp.config.quiet = True  # no banner and no line per kernel module (NSMBS_WARP_VERBOSE=1 keeps them)
        warp.config.log_level = getattr(warp, "LOG_WARNING", warp.config.log_level)
    return None


def graph_mode():
    """How MJX replays MuJoCo Warp's kernels on a GPU: ``None`` (MJX's default, ``WARP``: one CUDA graph
    per FFI call, cached by its buffers' addresses) or the ``warp.JaxCallableGraphMode`` that
    :class:`WarpOptions`'s ``graph`` names (``WARP_STAGED`` / ``WARP_STAGED_EX`` capture against staging
    buffers, so a buffer that moves from step to step does not force a new capture; ``NONE`` launches
    each kernel). Ignored on the CPU, which runs MJX's CPU mode."""
    name = active().graph
    if name == "default" or jax.default_backend() == "cpu":
        return None
    import warp
    return getattr(warp.JaxCallableGraphMode, name)


def step_io() -> str:
    """Which of the step's control (``in``) and sensor row (``out``) go through a computed buffer:
    :class:`WarpOptions`'s ``step_io``, default ``inout`` (the others show the per-step recapture
    described in :func:`~nsmbs_jax.rollout.warp_backend.make_batch_rollout`)."""
    return active().step_io


def scan_unroll() -> int:
    """Steps per iteration of the rollout's ``lax.scan`` (``WarpOptions.unroll``, default 1). Unrolling
    changes no value; on a GPU each iteration of XLA's while loop may cost a host round trip for its
    condition, which ``k`` steps an iteration pay once. The ``k`` steps of an iteration hand MuJoCo
    Warp ``k`` sets of buffers, so MJX's graph cache (32 graphs per FFI callable, keyed by buffer
    addresses) holds ``k`` graphs instead of one: ``k`` is capped at 16 to stay well inside it."""
    return active().unroll


def graph_steps() -> int:
    """Steps in one captured CUDA graph of the episode rollout (``WarpOptions.graph_steps``, default 8;
    ``rollout.warp_episode.StepChunks``). A graph launch costs a few microseconds on the host and on the
    device; ``k`` steps a graph pay it once, and the graphs are captured once per rollout, so a larger
    ``k`` costs only the capture (about 100 kernels a step). No value depends on it."""
    return active().graph_steps


def world_streams() -> int:
    """Parts, each on a CUDA stream of its own, that the episode rollout cuts a call's worlds into
    (``WarpOptions.streams``, default 1; ``rollout.warp_episode._Streams``). At a few hundred worlds a
    step is latency-bound: a chain of about 100 kernels, each too short to fill the card, so ``k``
    shorter chains side by side might take little longer than one. On an H200 they did not
    overlap: a 10-seed generation of 500 worlds took 0.81 s in one part and 0.89, 1.02 and 1.14 s in
    2, 4 and 8 (``bash benchmarks/gpu_probe.sh streams`` on an H200). No value depends on it."""
    return active().streams


def box_box() -> str:
    """The box-box collider of every MuJoCo Warp model here (``WarpOptions.box_box``, default
    ``primitive``: MuJoCo's box-box routine, as the native backend's C uses; ``gjk`` is MuJoCo Warp's
    default, kept to time and compare; :func:`~nsmbs_jax.scenes.compose.device_model`)."""
    return active().box_box


def warp_model(model):
    """The copy of ``model`` that MuJoCo Warp runs, in the backend and in the raw ceiling alike:
    :func:`~nsmbs_jax.scenes.compose.device_model` with :func:`box_box`'s collider."""
    return device_model(model, box_box())


def determinism() -> int:
    """MuJoCo Warp's ``opt.deterministic`` bitmask from ``WarpOptions.deterministic``: ``none`` (the
    default), ``all``, or parts joined by ``+`` (``contacts``: contacts sorted into a stable order;
    ``constraint``: constraint rows in a canonical order; ``atomics``: floating-point atomic sums that
    come out the same from run to run). On a GPU the pool of contacts and some sums are filled by
    atomics, so without these a run need not repeat bit for bit; they add sorting kernels to a step.
    A name that is not a part is a one-line error; a MuJoCo Warp without the option (3.x) is one too
    unless the value is ``none``."""
    from ..errors import InputError
    raw = active().deterministic
    if raw == "none":
        return 0
    parts = set(DETERMINISM_PARTS) if raw == "all" else set(raw.split("+"))
    try:
        from mujoco.mjx.third_party.mujoco_warp._src.types import DeterminismType as t
    except ImportError:
        raise InputError(f"deterministic={raw}: this mujoco-mjx's MuJoCo Warp has no determinism option "
                         "(needs mujoco-mjx 4.2 or later)") from None
    return int(sum(int(getattr(t, p.upper())) for p in parts))


def opt_overrides() -> dict:
    """MuJoCo Warp option fields both rollouts set: its in-kernel overflow prints off (unless
    ``NSMBS_WARP_VERBOSE``) and :func:`determinism` where it is not ``none``."""
    o = {} if os.environ.get("NSMBS_WARP_VERBOSE") else {"warn_overflow": 0}
    det = determinism()
    if det:
        o["deterministic"] = det
    return o
