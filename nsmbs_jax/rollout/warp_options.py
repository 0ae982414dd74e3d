"""The warp backend's options and the model it runs: the ``NSMBS_WARP_*`` environment variables, each
read when a rollout is built and checked with a one-line error, MuJoCo Warp's option overrides, and
the budgets and overflow bits both rollouts (``rollout.warp_backend``'s step scan and
``rollout.warp_episode``'s episode call) share."""
from __future__ import annotations

import os

import jax

from ..scenes.compose import BOX_BOX, device_model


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
    per FFI call, cached by its buffers' addresses) or the ``warp.JaxCallableGraphMode`` named by
    ``NSMBS_WARP_GRAPH`` (``WARP_STAGED`` / ``WARP_STAGED_EX`` capture against staging buffers, so a
    buffer that moves from step to step does not force a new capture; ``NONE`` launches each kernel).
    Ignored on the CPU, which runs MJX's CPU mode."""
    name = os.environ.get("NSMBS_WARP_GRAPH")
    if not name or jax.default_backend() == "cpu":
        return None
    import warp
    try:
        return getattr(warp.JaxCallableGraphMode, name.upper())
    except AttributeError:
        from ..errors import InputError
        names = ", ".join(x.name for x in warp.JaxCallableGraphMode)
        raise InputError(f"NSMBS_WARP_GRAPH={name} is not a graph mode (one of {names})") from None


#: values of ``NSMBS_WARP_STEP_IO`` (see :func:`make_batch_rollout`)
STEP_IO = ("inout", "in", "out", "none")


def step_io() -> str:
    """Which of the step's control (``in``) and sensor row (``out``) go through a computed buffer:
    ``NSMBS_WARP_STEP_IO``, default ``inout`` (the others show the per-step recapture described in :func:`make_batch_rollout`)."""
    io = os.environ.get("NSMBS_WARP_STEP_IO", "inout").lower()
    if io not in STEP_IO:
        from ..errors import InputError
        raise InputError(f"NSMBS_WARP_STEP_IO={io} is not one of {', '.join(STEP_IO)}")
    return io


def _steps_from_env(name: str, default: int, most: int, what: str = "steps") -> int:
    """The whole number of ``what``, 1 to ``most``, that the variable ``name`` gives (``default`` if unset)."""
    raw = os.environ.get(name, str(default))
    try:
        k = int(raw)
    except ValueError:
        k = 0
    if not 1 <= k <= most:
        from ..errors import InputError
        raise InputError(f"{name}={raw} is not a whole number of {what} from 1 to {most}")
    return k


def scan_unroll() -> int:
    """Steps per iteration of the rollout's ``lax.scan`` (``NSMBS_WARP_UNROLL``, default 1). Unrolling
    changes no value; on a GPU each iteration of XLA's while loop may cost a host round trip for its
    condition, which ``k`` steps an iteration pay once. The ``k`` steps of an iteration hand MuJoCo
    Warp ``k`` sets of buffers, so MJX's graph cache (32 graphs per FFI callable, keyed by buffer
    addresses) holds ``k`` graphs instead of one: ``k`` is capped at 16 to stay well inside it."""
    return _steps_from_env("NSMBS_WARP_UNROLL", 1, 16)


def graph_steps() -> int:
    """Steps in one captured CUDA graph of the episode rollout (``NSMBS_WARP_GRAPH_STEPS``, default 8;
    ``rollout.warp_episode.StepChunks``). A graph launch costs a few microseconds on the host and on the
    device; ``k`` steps a graph pay it once, and the graphs are captured once per rollout, so a larger
    ``k`` costs only the capture (about 100 kernels a step). No value depends on it."""
    return _steps_from_env("NSMBS_WARP_GRAPH_STEPS", 8, 256)


def world_streams() -> int:
    """Parts, each on a CUDA stream of its own, that the episode rollout cuts a call's worlds into
    (``NSMBS_WARP_STREAMS``, default 1; ``rollout.warp_episode._Streams``). At a few hundred worlds a
    step is latency-bound: a chain of about 100 kernels, each too short to fill the card, so ``k``
    shorter chains side by side might take little longer than one. On an H200 they did not
    overlap: a 10-seed generation of 500 worlds took 0.81 s in one part and 0.89, 1.02 and 1.14 s in
    2, 4 and 8 (``bash benchmarks/gpu_probe.sh streams`` on an H200). No value depends on it."""
    return _steps_from_env("NSMBS_WARP_STREAMS", 1, 16, what="streams")


def box_box() -> str:
    """The box-box collider of every MuJoCo Warp model here (``NSMBS_WARP_BOX_BOX``, default
    ``primitive``: MuJoCo's box-box routine, as the native backend's C uses; ``gjk`` is MuJoCo Warp's
    default, kept to time and compare; :func:`~nsmbs_jax.scenes.compose.device_model`)."""
    v = os.environ.get("NSMBS_WARP_BOX_BOX", "primitive").lower()
    if v not in BOX_BOX:
        from ..errors import InputError
        raise InputError(f"NSMBS_WARP_BOX_BOX={v} is not one of {', '.join(BOX_BOX)}")
    return v


def warp_model(model):
    """The copy of ``model`` that MuJoCo Warp runs, in the backend and in the raw ceiling alike:
    :func:`~nsmbs_jax.scenes.compose.device_model` with :func:`box_box`'s collider."""
    return device_model(model, box_box())


#: parts of MuJoCo Warp's determinism (``opt.deterministic``, mujoco-mjx >= 4.2) that ``NSMBS_WARP_DETERMINISTIC`` names
DETERMINISM_PARTS = ("contacts", "constraint", "atomics")


def determinism() -> int:
    """MuJoCo Warp's ``opt.deterministic`` bitmask from ``NSMBS_WARP_DETERMINISTIC``: ``none`` (the
    default), ``all``, or parts joined by ``+`` (``contacts``: contacts sorted into a stable order;
    ``constraint``: constraint rows in a canonical order; ``atomics``: floating-point atomic sums that
    come out the same from run to run). On a GPU the pool of contacts and some sums are filled by
    atomics, so without these a run need not repeat bit for bit; they add sorting kernels to a step.
    A name that is not a part is a one-line error; a MuJoCo Warp without the option (3.x) is one too
    unless the value is ``none``."""
    from ..errors import InputError
    raw = os.environ.get("NSMBS_WARP_DETERMINISTIC", "none").strip().lower()
    parts = set(DETERMINISM_PARTS) if raw == "all" else {p.strip() for p in raw.replace(",", "+").split("+")} - {"none", ""}
    unknown = sorted(parts - set(DETERMINISM_PARTS))
    if unknown:
        raise InputError(f"NSMBS_WARP_DETERMINISTIC={raw}: {', '.join(unknown)} is not one of none, all, "
                         f"{', '.join(DETERMINISM_PARTS)} (parts joined by +)")
    if not parts:
        return 0
    try:
        from mujoco.mjx.third_party.mujoco_warp._src.types import DeterminismType as t
    except ImportError:
        raise InputError(f"NSMBS_WARP_DETERMINISTIC={raw}: this mujoco-mjx's MuJoCo Warp has no determinism option "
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
