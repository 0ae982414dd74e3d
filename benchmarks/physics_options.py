"""What bounds native throughput: raw ``mujoco.rollout`` steps/s of one scene under physics-option
variants, each timed interleaved with the unchanged scene (ratios survive a noisy machine).

    python benchmarks/physics_options.py --scene kuka_iiwa14/cube --batch 16 --repeats 3

Also prints MuJoCo's own per-stage timers (share of mj_step) and contacts / constraint rows /
solver iterations per step for the unchanged scene. Only "no contacts" is not a usable physics
setting; it shows how much of a step the contacts cost.
"""
from __future__ import annotations

import argparse
import copy
import statistics
import time

import numpy as np


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--scene", default="kuka_iiwa14/cube")
    p.add_argument("--batch", type=int, default=16)
    p.add_argument("--repeats", type=int, default=3)
    a = p.parse_args(argv)
    import nsmbs_jax  # noqa: F401
    import jax.numpy as jnp
    import mujoco
    from mujoco import rollout

    from nsmbs_jax.evaluate import make_evaluator
    from nsmbs_jax.scenes.compose import SLEEP_FLAG
    r, o = a.scene.split("/")
    ev = make_evaluator(r, o, "native", threads=1)
    g = np.random.default_rng(0).uniform(-1, 1, (a.batch, ev.genome_size))
    ctrl = np.asarray(ev._controls(jnp.asarray(g))[0], np.float64)
    base = ev.scene.model

    def timed(m):
        d = mujoco.MjData(m)
        ev.scene.reset(d)
        sp = mujoco.mjtState.mjSTATE_FULLPHYSICS
        st = np.zeros(mujoco.mj_stateSize(m, sp))
        mujoco.mj_getState(m, d, st, sp)
        t = time.perf_counter()
        rollout.rollout(m, [mujoco.MjData(m)], np.repeat(st[None], a.batch, 0), ctrl)
        return time.perf_counter() - t

    # per-stage timers and contact counts of the unchanged scene (one episode, stepped here)
    d = mujoco.MjData(base)
    ev.scene.reset(d)
    ncon = nefc = nit = 0
    for k in range(ctrl.shape[1]):
        d.ctrl[:] = ctrl[0, k]
        mujoco.mj_step(base, d)
        ncon, nefc, nit = ncon + d.ncon, nefc + d.nefc, nit + d.solver_niter[0]
    n = ctrl.shape[1]
    tm = {n[8:]: d.timer[int(getattr(mujoco.mjtTimer, n))].duration for n in dir(mujoco.mjtTimer)
          if n.startswith("mjTIMER_") and n != "mjTIMER_NTIMER"}
    step = tm.pop("STEP")
    print(f"{a.scene}: {ncon / n:.1f} contacts, {nefc / n:.1f} constraint rows, {nit / n:.2f} solver iterations per step; "
          f"ngeom {base.ngeom}, nv {base.nv}")
    print("share of mj_step: " + ", ".join(f"{k.lower()} {100 * v / step:.0f}%" for k, v in tm.items() if v > 0.01 * step))

    def set_opt(name, value):
        return lambda m: setattr(m.opt, name, value)

    def disable(bit):
        return lambda m: setattr(m.opt, "disableflags", m.opt.disableflags | int(bit))

    D = mujoco.mjtDisableBit
    variants = {
        "Euler integrator": set_opt("integrator", mujoco.mjtIntegrator.mjINT_EULER),
        "elliptic cones": set_opt("cone", mujoco.mjtCone.mjCONE_ELLIPTIC),
        "CG solver": set_opt("solver", mujoco.mjtSolver.mjSOL_CG),
        "dense Jacobian": set_opt("jacobian", mujoco.mjtJacobian.mjJAC_DENSE),
        "5 iterations / 5 line search": lambda m: (setattr(m.opt, "iterations", 5), setattr(m.opt, "ls_iterations", 5)),
        "no warm start": disable(D.mjDSBL_WARMSTART),
        "no gravity compensation": lambda m: m.body_gravcomp.__setitem__(slice(None), 0),
        "10 ms step (cost per step; an episode has half the steps)": set_opt("timestep", 2 * base.opt.timestep),
        "no contacts (bound only)": disable(D.mjDSBL_CONTACT),
        # the scene sleeps by default (SceneOptions.sleep); a fresh MjData is made for each timing
        "sleeping off": lambda m: setattr(m.opt, "enableflags", m.opt.enableflags & ~SLEEP_FLAG),
    }
    print(f"\n| variant | ratio to the unchanged scene (median of {a.repeats}) |\n|---|---|")
    for name, f in variants.items():
        m = copy.deepcopy(base)
        f(m)
        ratios = []
        for _ in range(a.repeats):
            t0 = timed(base)
            t1 = timed(m)
            ratios.append(t0 / t1)
        print(f"| {name} | {statistics.median(ratios):.2f} |", flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
