"""Where a MuJoCo Warp step's time goes: raw MuJoCo Warp (the plain scene, nothing of ours) at a few
world counts, one CUDA graph per stage of ``mujoco_warp.step`` and one per physics-option variant
of the whole step, each replayed on a settled mid-episode state.

For each batch it prints one JSON line per row:
  * ``stage``: ``step`` and its parts (``fwd_kinematics``, ``collision``, ``fwd_position``, which holds
    the two before it, ``fwd_velocity``, ``fwd_actuation``, ``fwd_acceleration``, ``solve``,
    ``implicit``): ms a replay, and the kernels the stage launches (counted by wrapping
    ``warp.launch`` during one uncaptured call), so ms / kernels is the cost of one launch in the chain;
  * ``variant``: the whole step under one option change, ms a step and ratio to the unchanged step
    timed in the same rounds (each variant in rounds of its own with the unchanged step, printed as
    soon as it is timed; ``no contacts`` and ``no constraints`` are bounds, not settings);
  * ``counts``: contacts, constraint rows and solver iterations per world and step, averaged over
    the settle steps.

    python benchmarks/warp_stages.py --scene kuka_iiwa14/cube --batches 512 4096 --replays 200 --rounds 3

A GPU diagnostic for benchmarks/RESULTS.md (``gpu_probe.sh stages``); it runs on Warp's CPU device
too, slowly. No ``from __future__ import annotations``: Warp reads the kernels' annotations.
"""
import argparse
import contextlib
import json
import statistics
import time

import mujoco
import mujoco.mjx.third_party.mujoco_warp as mjw
import numpy as np
import warp as wp

from nsmbs_jax.bench import alternating
from nsmbs_jax.evaluate import make_evaluator
from nsmbs_jax.scenes.compose import SLEEP_FLAG
from nsmbs_jax.rollout.warp_backend import constraint_budget, warp_model


@wp.kernel
def this_step_ctrl(u: wp.array3d(dtype=float), t: wp.array(dtype=int), ctrl: wp.array2d(dtype=float)):
    """ctrl[w] = u[w, t]: this step's controls, the step index read on the device (so a graph can replay it)."""
    w, j = wp.tid()
    ctrl[w, j] = u[w, t[0], j]


@wp.kernel
def tick(t: wp.array(dtype=int), n: int):
    """The step index, wrapping at the episode's end (replays outlast one episode)."""
    t[0] = (t[0] + 1) % n


STAGES = ("fwd_kinematics", "collision", "fwd_position", "fwd_velocity", "fwd_actuation", "fwd_acceleration",
          "solve", "implicit")


def _variants(base):
    """name -> (change to the MjModel before ``put_model``, change to MuJoCo Warp's model after)."""
    D = mujoco.mjtDisableBit

    def mj(**kw):
        return lambda m: [setattr(m.opt, k, v) for k, v in kw.items()]

    def off(bit):
        return lambda m: setattr(m.opt, "disableflags", m.opt.disableflags | int(bit))

    def w(**kw):
        def change(mw):
            for k, v in kw.items():
                if not hasattr(mw.opt, k):
                    raise AttributeError(f"this MuJoCo Warp has no opt.{k}")
                setattr(mw.opt, k, v)
        return change

    v = {
        "unchanged": (None, None),
        "no contacts (bound)": (off(D.mjDSBL_CONTACT), None),
        # the step runs box-box pairs through MuJoCo's box-box routine, as C does (native CCD off,
        # scenes.device_model); MuJoCo Warp's own default collides them by GJK/EPA
        "box-box by GJK (MuJoCo Warp's default)": (
            lambda m: setattr(m.opt, "disableflags", m.opt.disableflags & ~int(D.mjDSBL_NATIVECCD)), None),
        "no constraints (bound)": (off(D.mjDSBL_CONSTRAINT), None),
        "solver 1/1": (mj(iterations=1, ls_iterations=1), None),
        "solver 6/6": (mj(iterations=6, ls_iterations=6), None),
        f"ccd iterations {base.opt.ccd_iterations // 4}": (mj(ccd_iterations=max(1, base.opt.ccd_iterations // 4)), None),
        "Euler integrator": (mj(integrator=mujoco.mjtIntegrator.mjINT_EULER), None),
        "sleeping on (as on the CPU)": (mj(enableflags=base.opt.enableflags | SLEEP_FLAG), None),
        "no graph conditionals": (None, w(graph_conditional=False)),
        "SAP broadphase": (None, w(broadphase=mjw.BroadphaseType.SAP_TILE)),
        "no qacc_smooth (experimental)": (None, w(run_qacc_smooth=False)),
        "with our sensors": "sensors",
    }
    return v


@contextlib.contextmanager
def counting_launches():
    n = [0]
    real = {k: getattr(wp, k) for k in ("launch", "launch_tiled") if hasattr(wp, k)}

    def wrap(f):
        def g(*a, **k):
            n[0] += 1
            return f(*a, **k)
        return g
    for k, f in real.items():
        setattr(wp, k, wrap(f))
    try:
        yield n
    finally:
        for k, f in real.items():
            setattr(wp, k, f)


class World:
    """B worlds of one model variant, stepped ``settle`` steps into the episode."""

    def __init__(self, scene, ctrl, before=None, after=None, settle=300, model=None):
        m = warp_model(model or scene.model)  # a copy, as the warp backend makes it
        if before:
            before(m)
        B, N, nu = ctrl.shape
        self.mw = mjw.put_model(m)
        self.mw.opt.warn_overflow = 0
        if after:
            after(self.mw)
        k = scene.contact_budget
        self.d = mjw.make_data(m, nworld=B, naconmax=k * B, njmax=constraint_budget(m, k))
        self.u = wp.array(np.asarray(ctrl, np.float32))
        self.t = wp.zeros(1, dtype=int)
        self.B, self.N, self.nu = B, N, nu
        mjw.reset_data(self.mw, self.d)
        wp.copy(self.d.qpos, wp.array(np.tile(scene.initial_qpos(), (B, 1)).astype(np.float32)))
        self.step()  # compiles
        con = efc = it = 0.0
        for _ in range(settle):
            self.step()
            con += self.d.nacon.numpy()[0] / B
            efc += self.d.nefc.numpy().mean()
            it += self.d.solver_niter.numpy().mean()
        self.counts = {"contacts": con / settle, "constraint_rows": efc / settle, "solver_iterations": it / settle}

    def step(self):
        wp.launch(this_step_ctrl, dim=(self.B, self.nu), inputs=[self.u, self.t], outputs=[self.d.ctrl])
        mjw.step(self.mw, self.d)
        wp.launch(tick, dim=1, inputs=[self.t, self.N])

    def graph(self, fn):
        """(replay, kernels): a callable that replays ``fn`` once, and how many kernels one call launches."""
        with counting_launches() as n:
            fn()
        wp.synchronize()
        if not wp.get_device().is_cuda:
            return fn, n[0]
        with wp.ScopedCapture() as cap:
            fn()
        return (lambda g=cap.graph: wp.capture_launch(g)), n[0]


def timer(replay, replays):
    def run():
        for _ in range(replays):
            replay()
        wp.synchronize()
    return run


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--scene", default="kuka_iiwa14/cube")
    p.add_argument("--batches", type=int, nargs="+", default=[512])
    p.add_argument("--settle", type=int, default=300)
    p.add_argument("--replays", type=int, default=200)
    p.add_argument("--rounds", type=int, default=3)
    p.add_argument("--only", nargs="*", help="time only the variants whose names hold one of these words (default: all)")
    a = p.parse_args()
    ev = make_evaluator(*a.scene.split("/"), "native", threads=1)
    dev = str(wp.get_device())
    for B in a.batches:
        g = np.random.default_rng(0).uniform(-1, 1, (B, ev.genome_size))
        ctrl = np.asarray(ev.controls(g)[0])
        t0 = time.perf_counter()
        base = World(ev.scene, ctrl, settle=a.settle)
        print(json.dumps({"batch": B, "device": dev, "counts": base.counts, "setup_s": time.perf_counter() - t0}), flush=True)
        stages = {"step": base.graph(base.step)}
        for s in STAGES:
            fn = getattr(mjw, s, None)
            if fn is not None:
                stages[s] = base.graph(lambda fn=fn: fn(base.mw, base.d))
        names = list(stages)
        times = alternating([timer(stages[s][0], a.replays) for s in names], a.rounds)
        for s, t in zip(names, times):
            ms = 1e3 * statistics.median(t) / a.replays
            k = stages[s][1]
            print(json.dumps({"batch": B, "stage": s, "ms": ms, "kernels": k, "us_per_kernel": 1e3 * ms / max(k, 1)}),
                  flush=True)
        # each variant is timed against the unchanged step in rounds of its own and printed at once, so
        # a call cut short (a variant's first build compiles MuJoCo Warp's kernels anew, tens of seconds
        # on a card) keeps the rows it reached
        ref_graph = stages["step"]
        print(json.dumps({"batch": B, "variant": "unchanged", "kernels": ref_graph[1], "counts": base.counts}), flush=True)
        for name, change in _variants(ev.scene.model).items():
            if name == "unchanged" or (a.only and not any(w.lower() in name.lower() for w in a.only)):
                continue
            before, after = (None, None) if change == "sensors" else change
            try:
                t0 = time.perf_counter()
                world = World(ev.scene, ctrl, before, after, settle=a.settle,
                              model=ev._native.model if change == "sensors" else None)
                setup_s = time.perf_counter() - t0
            except Exception as exc:  # an option this MuJoCo Warp does not take: say so, go on
                print(json.dumps({"batch": B, "variant": name, "error": str(exc).splitlines()[0][:200]}), flush=True)
                continue
            gr = world.graph(world.step)
            # against a fresh unchanged world settled alike: the first one's state has moved on by every
            # replay timed so far, and a later point of the episode costs more (on an H200, six variants
            # that change nothing a step runs all read about 1.18x faster than that world)
            same = World(ev.scene, ctrl, settle=a.settle)
            ref_graph = same.graph(same.step)
            ref, t = alternating([timer(ref_graph[0], a.replays), timer(gr[0], a.replays)], a.rounds)
            print(json.dumps({"batch": B, "variant": name, "ms": 1e3 * statistics.median(t) / a.replays,
                              "unchanged_ms": 1e3 * statistics.median(ref) / a.replays, "kernels": gr[1],
                              "ratio_to_unchanged": statistics.median(r / x for r, x in zip(ref, t)),
                              "counts": world.counts, "setup_s": setup_s}), flush=True)
            del world, gr, same, ref_graph


if __name__ == "__main__":
    main()
