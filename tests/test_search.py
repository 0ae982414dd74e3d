"""Search pieces against slow NumPy references, properties, determinism, and behaviour shaping."""
import jax
import jax.numpy as jnp
import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from nsmbs_jax.outcome import COMPONENT_SLICES, Outcome
from nsmbs_jax.errors import InputError
from nsmbs_jax.search import Hyper, SearchConfig, make_search
from nsmbs_jax.search.archive import Archive, archive_add
from nsmbs_jax.search.novelty import knn_novelty, squared_distances
from nsmbs_jax.search.operators import gaussian_mutation, two_point_crossover, vary
from nsmbs_jax.search.selection import multi_bc_select_from_draws, top_novelty_select


# ---------------------------------------------------------------- NumPy references
def ref_novelty(q, qok, r, rok, self_idx, k):
    out = np.full(len(q), -np.inf)
    for i in range(len(q)):
        if not qok[i]:
            continue
        d = [np.linalg.norm(q[i] - r[j]) for j in range(len(r)) if rok[j] and j != self_idx[i]]
        d = sorted(d)[:k]
        out[i] = np.mean(d) if d else np.inf
    return out


def ref_multibcsel(nov, elig, mu, u_comp, u_fill):
    S, C = elig.shape
    avail = np.ones(S, bool)
    out = []
    for i in range(mu):
        comps = [c for c in range(C) if (elig[:, c] & avail).any()]
        if comps:
            c = comps[min(int(np.floor(u_comp[i] * len(comps))), len(comps) - 1)]
            cand = [s for s in range(S) if elig[s, c] and avail[s]]
            best = max(cand, key=lambda s: (nov[s, c], -s))
        else:
            cand = [s for s in range(S) if avail[s]]
            best = cand[min(int(np.floor(u_fill[i] * len(cand))), len(cand) - 1)]
        out.append(best)
        avail[best] = False
    return np.array(out)


@settings(max_examples=40, deadline=None)
@given(st.integers(1, 12), st.integers(1, 30), st.integers(1, 20), st.integers(1, 4), st.integers(0, 2**31 - 1), st.booleans())
def test_novelty_matches_reference(nq, nr, k, dim, seed, ties):
    rng = np.random.default_rng(seed)
    nr = max(nr, nq)
    r = rng.normal(size=(nr, dim))
    if ties:
        r = np.round(r)  # many equal distances
    q = r[:nq].copy()
    rok = rng.random(nr) < rng.uniform(0, 1)
    qok = rng.random(nq) < 0.7
    self_idx = np.arange(nq)
    args = (jnp.asarray(q), jnp.asarray(qok), jnp.asarray(r), jnp.asarray(rok), jnp.asarray(self_idx))
    got = np.asarray(knn_novelty(*args, k))
    want = ref_novelty(q, qok, r, rok, self_idx, k)
    np.testing.assert_allclose(got, want, rtol=1e-5, atol=1e-5)
    # k as a traced per-run value under a wider static bound (the runs axis sweeping k)
    traced = jax.jit(lambda kk: knn_novelty(*args, kk, k_max=k + 3))(jnp.int32(k))
    np.testing.assert_allclose(np.asarray(traced), want, rtol=1e-5, atol=1e-5)


@settings(max_examples=40, deadline=None)
@given(st.integers(1, 9), st.integers(1, 40), st.integers(1, 14), st.integers(0, 2**31 - 1))
def test_squared_distances_match_numpy(nx, ny, dim, seed):
    """Every pair's squared distance, at the descriptor widths the searches use (1 to 14), against a
    double loop in float64."""
    rng = np.random.default_rng(seed)
    x, y = rng.normal(size=(nx, dim)).astype(np.float32), rng.normal(size=(ny, dim)).astype(np.float32)
    want = np.array([[np.sum((x[i].astype(np.float64) - y[j]) ** 2) for j in range(ny)] for i in range(nx)])
    np.testing.assert_allclose(np.asarray(jax.jit(squared_distances)(x, y)), want, rtol=1e-5, atol=1e-6)


@settings(max_examples=60, deadline=None)
@given(st.integers(1, 25), st.integers(1, 4), st.integers(0, 2**31 - 1), st.floats(0, 1), st.booleans())
def test_multibcsel_matches_reference_and_properties(S, C, seed, p_elig, ties):
    rng = np.random.default_rng(seed)
    mu = int(rng.integers(1, S + 1))
    elig = rng.random((S, C)) < p_elig
    nov = np.round(rng.random((S, C)) * (3 if ties else 1000)) / 3
    nov[rng.random((S, C)) < 0.1] = np.inf  # lone members
    u1, u2 = rng.random(mu), rng.random(mu)
    idx, comp = multi_bc_select_from_draws(jnp.asarray(nov), jnp.asarray(elig), mu, jnp.asarray(u1), jnp.asarray(u2))
    idx, comp = np.asarray(idx), np.asarray(comp)
    np.testing.assert_array_equal(idx, ref_multibcsel(nov, elig, mu, u1, u2))
    assert len(set(idx.tolist())) == mu  # never repeats a member
    for i, c in zip(idx, comp):
        assert c == -1 or elig[i, c]  # eligible for the component it was chosen under


def test_multibcsel_all_ineligible_fills_randomly():
    elig = np.zeros((10, 4), bool)
    idx, comp = multi_bc_select_from_draws(jnp.zeros((10, 4)), jnp.asarray(elig), 10, jnp.zeros(10), jnp.linspace(0, 0.99, 10))
    assert sorted(np.asarray(idx).tolist()) == list(range(10)) and (np.asarray(comp) == -1).all()


def test_top_novelty_select():
    nov = jnp.array([3.0, 1.0, 5.0, 2.0, 4.0])
    ok = jnp.array([True, True, True, False, True])
    idx = np.asarray(top_novelty_select(jax.random.PRNGKey(0), nov, ok, 3))
    assert idx.tolist() == [2, 4, 0]


@settings(max_examples=30, deadline=None)
@given(st.integers(1, 40), st.integers(1, 12), st.integers(0, 1000))
def test_archive_never_exceeds_capacity(cap, n_add, seed):
    a = Archive.empty(cap, 3, 4)
    key = jax.random.PRNGKey(seed)
    rows = 0
    for i in range(5):
        key, k = jax.random.split(key)
        d = jnp.full((n_add, 3), i + 1.0)
        a = archive_add(k, a, d, jnp.ones((n_add, 4), bool))
        rows += n_add
        assert int(a.count) == rows and a.desc.shape[0] == cap
        filled = np.asarray(a.filled())
        assert filled.sum() == min(rows, cap)
        # the newest insertions are all present (into free slots or random replacement)
        assert (np.asarray(a.desc)[filled][:, 0] == i + 1).sum() >= min(n_add, cap) - (n_add - len(set(range(n_add)))) - (n_add if rows > cap else 0)


# Shapes come from a few sizes, edges included: every new shape recompiles the operators op by op,
# which made 30 free-shaped examples take 90 s on CI's 2 cores.
@settings(max_examples=30, deadline=None)
@given(st.integers(0, 2**31 - 1), st.sampled_from([2, 3, 8, 30]), st.sampled_from([1, 2, 3, 25]))
def test_operators_stay_in_bounds(seed, n, g):
    key = jax.random.PRNGKey(seed)
    x = jax.random.uniform(key, (n, g), minval=-1, maxval=1)
    for y in (gaussian_mutation(key, x, 5.0, 1.0), two_point_crossover(key, x, -x), vary(key, x, 0.5, 3.0, 0.5)):
        y = np.asarray(y)
        assert y.shape == (n, g) and (np.abs(y) <= 1).all()
    c = np.asarray(two_point_crossover(key, x, -x))
    x = np.asarray(x)
    for i in range(n):  # every gene comes from one parent, the swapped genes form one block
        sw = np.flatnonzero(np.isclose(c[i], -x[i]) & ~np.isclose(x[i], 0))
        assert np.allclose(np.where(np.isin(np.arange(g), sw), -x[i], x[i]), c[i])
        if len(sw):
            assert sw[-1] - sw[0] + 1 == len(sw)


def test_mutation_rate_and_scale():
    x = jnp.zeros((2000, 20))
    y = np.asarray(gaussian_mutation(jax.random.PRNGKey(1), x, 0.02, 0.3))
    changed = y != 0
    assert abs(changed.mean() - 0.3) < 0.01
    assert abs(y[changed].std() - 0.02) < 0.001


# ---------------------------------------------------------------- a cheap synthetic evaluator
class Synthetic:
    """No physics. Genes 0-1 place a "hand"; touching needs it inside a ring band; success needs a
    touch plus genes 2-3 inside a small box: a sparse success region reached by stepping stones."""

    jittable = True  # pure: runs inside the search's jit
    genome_size = 8

    def pure(self, g):
        # as in grasping, the object only moves (b1 changes) once it is touched, and the touch
        # region is small; b1 varies widely, so a single concatenated descriptor is dominated by it
        touched = jnp.linalg.norm(g[:, :2] - 0.5, axis=1) < 0.15
        success = touched & (jnp.abs(g[:, 2] - 0.6) < 0.1) & (jnp.abs(g[:, 3] + 0.6) < 0.1)
        b1 = jnp.where(touched[:, None], 10.0 * jnp.stack([g[:, 0] - 0.5, g[:, 1] - 0.5, g[:, 4]], 1), 0.0)
        q = jnp.concatenate([jnp.ones((g.shape[0], 1)), g[:, 2:4], g[:, 5:6]], 1)
        q = q / jnp.linalg.norm(q, axis=1, keepdims=True)
        comps = jnp.concatenate([b1, q, g[:, 2:5], q], 1)
        masks = jnp.stack([jnp.ones_like(touched), touched, success, success], 1)
        z = jnp.zeros(g.shape[0], jnp.int32)
        return Outcome(components=comps, masks=masks, success=success, valid=jnp.ones_like(touched),
                       energy=jnp.sum(g**2, 1), t_touch=z, t_grasp=z, style=z, touched=touched)

    __call__ = pure


def _run(algo, seeds=20, gens=150, seed0=0, hyper_rows=None, **over):
    cfg = SearchConfig(**{**dict(algo=algo, mu=30, lam=15, k=5, archive_size=300, archive_add=5, me_cells=100, sigma=0.04),
                          **over})
    s = make_search(cfg, Synthetic())
    hyper = Hyper.stack(cfg, hyper_rows) if hyper_rows else None
    st, _, _ = s.init(jax.vmap(jax.random.PRNGKey)(jnp.arange(seed0, seed0 + seeds)), hyper)
    st, ch, out = s.steps(st, gens)
    succ = np.asarray(out.success)  # [gens, runs, lam]
    first = np.array([np.argmax(succ[:, r].any(1)) if succ[:, r].any() else gens for r in range(seeds)])
    return st, succ, first


@pytest.mark.slow
def test_behaviour_shaping_beats_ns_and_random():
    """NSMBS finds the sparse success region in more runs and earlier than NS and random (20 seeds)."""
    res = {a: _run(a) for a in ("nsmbs", "ns", "random")}
    runs = {a: int(r[1].any(axis=(0, 2)).sum()) for a, r in res.items()}
    first = {a: float(r[2].mean()) for a, r in res.items()}
    assert runs["nsmbs"] > runs["ns"] and runs["nsmbs"] > runs["random"], runs
    assert first["nsmbs"] < first["ns"] and first["nsmbs"] < first["random"], first


@pytest.mark.parametrize("algo", ["nsmbs", "nsmbs-no-b2", "nsmbs-no-b3", "ns", "map-elites", "random", "random-ea"])
def test_same_key_same_state_and_vmap_equals_single(algo):
    a1 = _run(algo, seeds=3, gens=5)[0]
    a2 = _run(algo, seeds=3, gens=5)[0]
    for x, y in zip(jax.tree.leaves(a1), jax.tree.leaves(a2)):
        np.testing.assert_array_equal(np.asarray(x), np.asarray(y))
    for r in range(3):
        single = _run(algo, seeds=1, gens=5, seed0=r)[0]
        for x, y in zip(jax.tree.leaves(a1), jax.tree.leaves(single)):
            np.testing.assert_allclose(np.asarray(x)[r], np.asarray(y)[0], rtol=1e-6, atol=1e-6)
    assert (np.abs(np.asarray(a1.pop.genomes)) <= 1).all()
    assert int(np.asarray(a1.archive.count)[0]) <= 5 * 5 or algo in ("map-elites", "random", "random-ea")


def test_config_errors():
    from nsmbs_jax.errors import InputError
    for bad in (dict(algo="bogus"), dict(mu=0), dict(k=100, mu=100), dict(p_crossover=1.5), dict(sigma=0), dict(archive_add=60)):
        with pytest.raises(InputError):
            SearchConfig(**bad)


ROWS = [{"sigma": 0.01, "k": 2}, {"sigma": 0.1, "p_gene": 0.6, "k": 5}, {"p_crossover": 0.9, "k": 4}]


@pytest.mark.slow
@pytest.mark.parametrize("algo", ["nsmbs", "ns", "map-elites"])
def test_per_run_rates_in_one_program_equal_separate_programs(algo):
    """sigma, p_gene, p_crossover and k differ between the vmapped runs of one program; each run equals
    the same seed run alone with those values as its static config."""
    together = _run(algo, seeds=3, gens=6, hyper_rows=ROWS)[0]
    for r, row in enumerate(ROWS):
        alone = _run(algo, seeds=1, gens=6, seed0=r, **row)[0]
        for x, y in zip(jax.tree.leaves(together), jax.tree.leaves(alone)):
            np.testing.assert_allclose(np.asarray(x)[r], np.asarray(y)[0], rtol=1e-6, atol=1e-6)
    assert np.asarray(together.hyper.k).tolist() == [2, 5, 4]


def test_per_run_rates_are_validated():
    cfg = SearchConfig(mu=30, lam=15, k=5)
    for bad in ({"k": 6}, {"k": 0}, {"sigma": -1.0}, {"p_gene": 2.0}, {"mu": 10}):
        with pytest.raises(InputError):
            Hyper.stack(cfg, [bad])
    s = make_search(cfg, Synthetic())
    with pytest.raises(InputError, match="runs"):
        s.init(jax.vmap(jax.random.PRNGKey)(jnp.arange(3)), Hyper.stack(cfg, [{}, {}]))


@pytest.mark.parametrize("algo", ["nsmbs", "ns", "map-elites", "random", "random-ea"])
def test_tell_returns_the_state_and_the_generations_metrics(algo):
    """``state, metrics = algo.tell(state, children, outcome)``: the state the search loop keeps, and
    the generation in numbers, counted here again from the outcomes with NumPy."""
    from nsmbs_jax.search import ALGORITHMS
    cfg = SearchConfig(algo=algo, mu=30, lam=15, k=5, archive_size=300, archive_add=5, me_cells=100, sigma=0.04)
    a, ev = ALGORITHMS[algo](cfg, Synthetic.genome_size), Synthetic()
    key, g0 = a.init_genomes(jax.random.PRNGKey(3))
    o0 = ev(g0)
    state = a.init(key, g0, o0)
    evals, succ = cfg.mu, int(np.asarray(o0.success).sum())
    tell = jax.jit(a.tell)
    for gen in range(1, 9):
        state, children = a.ask(state)
        out = ev(children)
        new, m = tell(state, children, out)
        assert new.generation == gen and jax.tree.structure(new) == jax.tree.structure(state)
        evals, succ = evals + cfg.lam, succ + int(np.asarray(out.success).sum())
        want = dict(generation=gen, evaluations=evals, successes=succ,
                    generation_successes=int(np.asarray(out.success).sum()),
                    generation_touched=int(np.asarray(out.touched).sum()), archive_count=int(new.archive.count))
        assert {k: int(v) for k, v in m.items()} == want and all(v.dtype == jnp.int32 for v in m.values())
        state = new
