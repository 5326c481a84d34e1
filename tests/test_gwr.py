import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from nico_life.kernels.gwr_reference import ReferenceGWR
from nico_life.gwr import GWR, GWRParams


def by_id(m):
    order = np.argsort(m.ids)
    return m.ids[order], m.weights[order], m.habituation[order]


def assert_same_map(a, b, atol=0.0):
    ia, wa, ha = by_id(a)
    ib, wb, hb = by_id(b)
    np.testing.assert_array_equal(ia, ib)
    np.testing.assert_allclose(wa, wb, rtol=0, atol=atol)
    np.testing.assert_allclose(ha, hb, rtol=0, atol=atol)
    np.testing.assert_array_equal(a.edges, b.edges)
    np.testing.assert_array_equal(a.edge_ages, b.edge_ages)


# ------------------------------------------------------------------------ against the reference
@pytest.mark.parametrize("dim,n,params", [
    (2, 120, GWRParams(0.5, 0.7, epochs=4)),
    (3, 150, GWRParams(0.1, 0.5, epochs=3, max_age=3)),
    (4, 100, GWRParams(0.9, 0.3, epochs=3, max_neurons=40)),
    (1, 80, GWRParams(0.7, 0.9, epochs=5, max_age=2)),
])
def test_fast_map_equals_reference(dim, n, params):
    data = np.random.default_rng(3).normal(0, 2.0, (n, dim))
    fast = GWR(dim, params, rng=np.random.default_rng(11)).fit(data)
    ref = ReferenceGWR(dim, params, rng=np.random.default_rng(11))
    ref.fit(data, params.epochs)
    assert fast.n_neurons == len(ref.w)
    assert fast.n_neurons > 2  # the comparison means something only if the map grew
    assert_same_map(fast, ref, atol=1e-9)


def test_reference_equality_holds_past_the_search_grid():
    # enough neurons that the compiled map switches from a scan to its hash grid
    params = GWRParams(0.6, 0.7, epochs=2)
    data = np.random.default_rng(5).uniform(0, 12, (400, 2))
    fast = GWR(2, params, rng=np.random.default_rng(2)).fit(data)
    ref = ReferenceGWR(2, params, rng=np.random.default_rng(2))
    ref.fit(data, params.epochs)
    assert fast.n_neurons > 100
    assert_same_map(fast, ref, atol=1e-9)


def test_bmu_is_exact_nearest_neighbour():
    rng = np.random.default_rng(0)
    m = GWR(3, GWRParams(0.5, 0.7, epochs=3), rng=rng).fit(rng.uniform(0, 20, (3000, 3)))
    assert m.n_neurons > 500
    Q = np.concatenate([rng.uniform(-5, 25, (2000, 3)), rng.uniform(200, 300, (20, 3))])
    ids, dist = m.bmu(Q)
    d2 = ((Q[:, None, :] - m.weights[None]) ** 2).sum(-1)
    np.testing.assert_array_equal(ids, m.ids[d2.argmin(1)])
    np.testing.assert_allclose(dist, np.sqrt(d2.min(1)), rtol=1e-12)


@pytest.mark.parametrize("cells_per_spacing", [3.0, 1.0, 0.5])
def test_best_and_second_best_are_exact_whatever_the_grid(cells_per_spacing):
    """The grid's search table reaches a few cells: a second-best neuron just beyond it must not
    be missed (a map restored from the store has a grid of its own, so any cell size occurs)."""
    from nico_life.kernels import gwr as K

    rng = np.random.default_rng(1)
    m = GWR(3, GWRParams(0.5, 0.7, epochs=2), rng=rng).fit(rng.uniform(0, 40, (1500, 3)))
    m._regrid()
    m._a.par[K.P_HINV] *= 3.0 / cells_per_spacing  # cells of another size than the default
    n = m.n_neurons
    K.grid_rebuild_map(n, m._a)
    qc, cell, frac = np.zeros(3, np.int64), np.zeros(3, np.int64), np.zeros(3)
    W = m._a.W[:n]
    for x in np.concatenate([rng.uniform(-10, 50, (1500, 3)), rng.uniform(-80, 120, (200, 3))]):
        i1, b1, i2, b2 = K._top2(x, m._a.W, m._a.ctr, m._a.par, m._a.gh, m._a.gnext, m._a.gcell, m._a.offs,
                                 m._a.offs_lb, qc, cell, frac)
        d2 = ((W - x) ** 2).sum(1)
        o = np.argsort(d2, kind="stable")
        assert (b1, b2) == (d2[o[0]], d2[o[1]]), (x, i1, i2, o[:2])


# ------------------------------------------------------------------------------------ invariants
def check_invariants(m: GWR, params: GWRParams):
    ids = m.ids
    assert m.n_neurons <= params.max_neurons
    assert len(np.unique(ids)) == len(ids)
    e = m.edges
    if len(e):
        assert np.all(e[:, 0] < e[:, 1]), "edges are stored smaller id first, no self-loops"
        assert len(np.unique(e, axis=0)) == len(e), "no duplicate edges"
        assert set(e.ravel()) <= set(ids.tolist())
        assert np.all(m.edge_ages <= params.max_age)
        assert np.all(m.edge_ages >= 0)
    if m.n_neurons > 2 or len(e):
        assert set(ids.tolist()) == set(e.ravel().tolist()), "no isolated neuron"
    h = m.habituation
    assert np.all(h <= 1.0) and np.all(h >= 1 - 1 / params.kappa - 1e-12)
    # the internal adjacency is symmetric: every edge is known at both ends
    n = m.n_neurons
    for j in range(n):
        for q in range(m._a.deg[j]):
            other = m._a.nbr[j, q]
            assert j in m._a.nbr[other, : m._a.deg[other]]


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    data=st.integers(0, 2**31 - 1),
    dim=st.integers(1, 4),
    n=st.integers(2, 60),
    a_t=st.floats(0.01, 1.0),
    h_t=st.floats(0.01, 1.0),
    max_age=st.integers(1, 8),
    max_neurons=st.integers(2, 25),
    scale=st.sampled_from([0.1, 1.0, 10.0]),
    duplicates=st.booleans(),
)
def test_invariants_hold_after_every_step(data, dim, n, a_t, h_t, max_age, max_neurons, scale,
                                          duplicates):
    rng = np.random.default_rng(data)
    X = rng.normal(0, scale, (n, dim))
    if duplicates:
        X = np.round(X)  # exact ties and repeated samples
    params = GWRParams(a_t, h_t, max_age=max_age, max_neurons=max_neurons)
    m = GWR(dim, params, rng=np.random.default_rng(data))
    for epoch in range(3):
        for x in X[rng.permutation(n)]:
            m.partial_fit(x)
            if m.n_neurons >= 2 and len(m.edges):
                check_invariants(m, params)


def test_growth_stops_at_the_cap():
    params = GWRParams(0.99, 0.99, max_neurons=30)
    m = GWR(2, params, rng=np.random.default_rng(0))
    m.fit(np.random.default_rng(1).uniform(0, 100, (500, 2)), epochs=5)
    assert m.n_neurons == 30
    m.fit(np.random.default_rng(2).uniform(200, 300, (500, 2)), epochs=2)
    assert m.n_neurons <= 30


def test_partial_fit_starts_from_the_first_two_samples():
    m = GWR(2, GWRParams(0.5, 0.7), rng=np.random.default_rng(0))
    m.partial_fit([1.0, 2.0])
    assert m.n_neurons == 1
    m.partial_fit([3.0, 4.0])
    np.testing.assert_array_equal(m.weights, [[1.0, 2.0], [3.0, 4.0]])
    assert len(m.edges) == 0
    m.partial_fit([2.0, 3.0])
    assert len(m.edges) >= 1


# ---------------------------------------------------------------------------- continual learning
def test_continual_learning_covers_both_regions():
    """Train on region A, then on region B: both stay covered.

    A new neuron grows wherever the BMU's activity exp(-d) falls below a_T, so once trained the
    quantization error is bounded by about -ln(a_T) (0.69 for a_T = 0.5). Training on B never moves
    A's neurons (they are never the BMU nor its neighbours there), so A keeps its bound.
    """
    params = GWRParams(0.5, 0.7, epochs=20)
    rng = np.random.default_rng(0)
    A = rng.uniform(-3, 3, (1500, 2))
    B = rng.uniform(-3, 3, (1500, 2)) + 40.0
    m = GWR(2, params, rng=rng).fit(A)
    qe_a_before = m.bmu(A)[1].mean()
    m.fit(B)
    bound = -math.log(params.activity_threshold)
    qe_a, qe_b = m.bmu(A)[1].mean(), m.bmu(B)[1].mean()
    assert qe_a < bound and qe_b < bound, (qe_a, qe_b, bound)
    assert qe_a < 1.2 * qe_a_before  # nothing forgotten


# ----------------------------------------------------------------------------------- determinism
def test_same_seed_same_map():
    X = np.random.default_rng(4).normal(0, 3, (800, 3))
    a = GWR(3, GWRParams(0.5, 0.7, epochs=5), rng=np.random.default_rng(9)).fit(X)
    b = GWR(3, GWRParams(0.5, 0.7, epochs=5), rng=np.random.default_rng(9)).fit(X)
    np.testing.assert_array_equal(a.ids, b.ids)
    np.testing.assert_array_equal(a.weights, b.weights)
    np.testing.assert_array_equal(a.habituation, b.habituation)
    np.testing.assert_array_equal(a.edges, b.edges)
    c = GWR(3, GWRParams(0.5, 0.7, epochs=5), rng=np.random.default_rng(10)).fit(X)
    assert not np.array_equal(np.sort(a.weights, axis=0), np.sort(c.weights, axis=0))


def test_journal_replays_to_the_same_map():
    rng = np.random.default_rng(1)
    params = GWRParams(0.4, 0.6, max_age=3)
    m = GWR(3, params, rng=np.random.default_rng(2))
    replica = GWR(3, params, rng=np.random.default_rng(99))
    total = 0
    for chunk in range(12):
        # moving data makes neurons die and be born between drains
        X = rng.normal(chunk * 0.8, 1.5, (300, 3))
        m.fit(X, epochs=2) if chunk % 2 else [m.partial_fit(x) for x in X]
        changes = m.drain_changes()
        total += len(changes.removed_ids)
        replica.apply_changes(changes)
        assert_same_map(m, replica)
    assert total > 0, "the test should exercise removals"
    assert m.drain_changes().is_empty
    fresh = GWR(3, params, rng=np.random.default_rng(5))
    fresh.apply_changes(m.snapshot())
    assert_same_map(m, fresh)
    assert fresh.next_id == m.next_id


def test_journal_cost_follows_the_change():
    rng = np.random.default_rng(0)
    m = GWR(3, GWRParams(0.5, 0.7, epochs=5), rng=rng).fit(rng.uniform(0, 30, (5000, 3)))
    m.drain_changes()
    m.partial_fit(rng.uniform(0, 30, (3, 3)))
    changes = m.drain_changes()
    assert 0 < len(changes.ids) <= 3 * 12, "a few samples touch a few neurons, not the map"


# ------------------------------------------------------------------------------------- bad input
@pytest.mark.parametrize("kwargs,name", [
    (dict(activity_threshold=0.0, habituation_threshold=0.5), "activity_threshold"),
    (dict(activity_threshold=1.5, habituation_threshold=0.5), "activity_threshold"),
    (dict(activity_threshold=0.5, habituation_threshold=0.0), "habituation_threshold"),
    (dict(activity_threshold=0.5, habituation_threshold=float("nan")), "habituation_threshold"),
    (dict(activity_threshold=0.5, habituation_threshold=0.5, eps_n=0.6), "eps_n"),
    (dict(activity_threshold=0.5, habituation_threshold=0.5, eps_b=0.0), "eps_b"),
    (dict(activity_threshold=0.5, habituation_threshold=0.5, max_neurons=1), "max_neurons"),
    (dict(activity_threshold=0.5, habituation_threshold=0.5, max_age=0), "max_age"),
    (dict(activity_threshold=0.5, habituation_threshold=0.5, epochs=0), "epochs"),
    (dict(activity_threshold=0.5, habituation_threshold=0.5, tau_b=1.0), "tau_b"),
    (dict(activity_threshold=0.5, habituation_threshold=0.5, tau_n=0.4), "tau_n"),
    (dict(activity_threshold=0.5, habituation_threshold=0.5, kappa=1.0), "kappa"),
])
def test_bad_parameters_name_the_parameter(kwargs, name):
    with pytest.raises(ValueError, match=name):
        GWRParams(**kwargs)


def test_bad_samples_are_refused():
    m = GWR(3, GWRParams(0.5, 0.7), rng=np.random.default_rng(0))
    with pytest.raises(ValueError, match="dimension 3"):
        m.fit(np.zeros((10, 2)))
    with pytest.raises(ValueError, match="NaN or infinite"):
        m.fit(np.array([[0, 0, 0], [1, np.nan, 0]]))
    with pytest.raises(ValueError, match="NaN or infinite"):
        m.partial_fit([np.inf, 0, 0])
    with pytest.raises(ValueError, match="at least 2 samples"):
        m.fit(np.zeros((1, 3)))
    with pytest.raises(ValueError, match="empty"):
        m.bmu([0, 0, 0])
    with pytest.raises(ValueError, match="rng"):
        GWR(3, GWRParams(0.5, 0.7), rng=np.random.RandomState(0))
    with pytest.raises(ValueError, match="dim"):
        GWR(0, GWRParams(0.5, 0.7), rng=np.random.default_rng(0))
    assert m.n_neurons == 0, "refused input leaves the map untouched"
