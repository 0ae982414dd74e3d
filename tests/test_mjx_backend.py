"""The MJX backend's contact budget: it keeps every active contact of a firm grasp, and an episode
that fills it is flagged, never silently wrong."""
import dataclasses

import jax
import jax.numpy as jnp
import mujoco
import numpy as np
import pytest
from hypothesis import given, settings, strategies as st
from mujoco import mjx

from helpers import evaluator, fixture_genomes
from nsmbs_jax.rollout import mjx_backend
from nsmbs_jax.scenes import awake

pytestmark = pytest.mark.slow  # MJX / MuJoCo Warp compiles on the CPU: the whole suite, not the fast lane

KEY = "kuka_iiwa14/cube"


def busiest_state(scene, ctrl):
    """qpos, qvel, ctrl of the step of a native (C, float64) episode of ``ctrl [N, nu]`` with the most
    contacts, and their number."""
    m = awake(scene.model)
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, scene.start_key)
    best = (-1, None)
    for u in ctrl:
        d.ctrl[:] = u
        mujoco.mj_step(m, d)
        if d.ncon > best[0]:
            best = (d.ncon, (d.qpos.copy(), d.qvel.copy(), d.ctrl.copy()))
    return best


def active_contacts(model, state):
    """Sorted (geom1, geom2, dist) of the active contacts MJX finds at ``state``, and ``budget_full``."""
    mx = mjx.put_model(model)
    qpos, qvel, ctrl = (jnp.asarray(x, jnp.float32) for x in state)
    d = jax.jit(mjx.forward)(mx, mjx.make_data(mx).replace(qpos=qpos, qvel=qvel, ctrl=ctrl))
    c = d._impl.contact
    active = np.asarray((c.dist - c.includemargin) <= 0)
    geoms, dist = np.asarray(c.geom)[active], np.asarray(c.dist)[active]
    order = np.lexsort((dist, geoms[:, 1], geoms[:, 0]))
    return geoms[order], dist[order], active


@pytest.mark.timeout(600)
def test_budget_keeps_every_active_contact_of_a_grasp():
    """At the step of the good fixture grasp with the most contacts, MJX with the budget finds the same
    active contacts as MJX without it (the same pairs, distances to float32 rounding), and does not
    call its budget full; native MuJoCo meets no more contacts than the budget there."""
    ev = evaluator(*KEY.split("/"), "native")
    scene = ev.scene
    n, state = busiest_state(scene, np.asarray(ev.controls(fixture_genomes(KEY)[:1])[0][0], np.float64))
    assert 6 <= n <= scene.contact_budget  # a firm grasp: the lifted cube between both fingers' pads
    g_all, d_all, _ = active_contacts(awake(scene.model), state)
    g_cap, d_cap, active = active_contacts(mjx_backend.mjx_model(scene), state)
    assert len(g_all) >= 6
    np.testing.assert_array_equal(g_cap, g_all)
    np.testing.assert_allclose(d_cap, d_all, atol=1e-6)
    assert not bool(mjx_backend.budget_full(jnp.asarray(active), mjx_backend.capped_ends(scene)))


@pytest.mark.timeout(600)
def test_a_full_budget_makes_the_episode_unstable():
    """With a budget of 2 the cube's four resting contacts with the table fill it: the flag is set at a
    resting state, and an episode of the hold-still controls comes back not finite once the cube has
    settled (so invalid), never silently short of contacts."""
    base = evaluator(*KEY.split("/"), "native").scene
    scene = dataclasses.replace(base, robot=dataclasses.replace(base.robot, contact_budget=2))
    ends = mjx_backend.capped_ends(scene)
    assert len(ends) == 2  # both contact dimensions have more candidates than 2
    hold = np.tile(base.ctrl_open, (40, 1))
    n, resting = busiest_state(base, hold)
    assert n >= 4
    _, _, active = active_contacts(mjx_backend.mjx_model(scene), resting)
    assert active.sum() == 2 and bool(mjx_backend.budget_full(jnp.asarray(active), ends))
    rec = jax.jit(jax.vmap(mjx_backend.make_rollout(scene)))(jnp.asarray(hold[None], jnp.float32))
    finite, on_table = np.asarray(rec.finite[0]), np.asarray(rec.obj_table[0])
    assert on_table.any() and not finite[-1]
    assert not finite[np.argmax(on_table):].any()  # from the step the cube rests on the table on


@settings(max_examples=60, deadline=None)
@given(st.lists(st.booleans(), min_size=1, max_size=40).flatmap(
    lambda a: st.tuples(st.just(a), st.sets(st.integers(0, len(a) - 1), max_size=4))))
def test_budget_full_matches_a_loop(case):
    """``budget_full`` against the obvious loop: set iff the last slot of some capped group is active
    (no capped group: never)."""
    active, ends = case
    want = False
    for e in sorted(ends):
        want = want or active[e]
    got = mjx_backend.budget_full(jnp.asarray(active), np.array(sorted(ends), np.int32))
    assert bool(got) == want
