"""The maps' neuron models: the kernels against their numpy references, the journal and a
restore, what they learn, the ``maps`` readout from the command line without raw rows, and the
corrective sub-movement."""

import numpy as np
import pytest

from conftest import TINY, TINY_SIMULATOR, as_schema_4, cli, run_and_stop_after, stats_json
from nico_life.gwr import GWR, GWRParams
from nico_life.kernels import neuron_models as K
from nico_life.kernels.nearest import k_nearest
from nico_life.neuron_models import ModelParams, NeuronModels
from nico_life.skills.arm import arm_angles


def _map(dim: int, n: int, seed: int = 0) -> GWR:
    rng = np.random.default_rng(seed)
    g = GWR(dim, GWRParams(0.3, 0.5, epochs=3, max_neurons=n), rng=rng)
    g.fit(rng.uniform(-10, 10, (400, dim)))
    return g


def _stats(n_ids: int, d: int, m: int):
    return dict(anchor=np.zeros((n_ids, d)), mass=np.zeros(n_ids), zz=np.zeros((n_ids, d + 1, d + 1)),
                yz=np.zeros((n_ids, m, d + 1)), touched=np.zeros(n_ids, bool))


def test_weighted_samples_match_the_reference_and_weight_one_is_a_sample():
    """A sample of weight w counts w times a sample's nearness and forgets by forgetting ** w
    (the arm's schema prior after a surprise); weight 1 is exactly the unweighted sample."""
    g = _map(3, 60)
    rng = np.random.default_rng(2)
    X = rng.uniform(-10, 10, (40, 3))
    Y = np.column_stack([np.cos(X[:, 0] / 4), X[:, 1] - X[:, 2]])
    W = rng.uniform(0.05, 2.0, len(X))
    fast, ref, plain, ones = (_stats(g.next_id, 3, 2) for _ in range(4))
    K.learn(g.weights, g.ids, X, Y, k=6, forgetting=0.95, weights=W, **fast)
    K.learn_reference(g.weights, g.ids, X, Y, k=6, forgetting=0.95, weights=W, **ref)
    K.learn(g.weights, g.ids, X, Y, k=6, forgetting=0.95, **plain)
    K.learn(g.weights, g.ids, X, Y, k=6, forgetting=0.95, weights=np.ones(len(X)), **ones)
    for key in fast:
        np.testing.assert_allclose(fast[key], ref[key], rtol=1e-12, atol=1e-12)
        np.testing.assert_array_equal(plain[key], ones[key])
    assert not np.allclose(fast["mass"], plain["mass"])
    half = _stats(g.next_id, 3, 2)  # a sample of weight 0.5 adds half the mass it would
    K.learn(g.weights, g.ids, X[:1], Y[:1], k=6, forgetting=0.95, weights=[0.5], **half)
    one = _stats(g.next_id, 3, 2)
    K.learn(g.weights, g.ids, X[:1], Y[:1], k=6, forgetting=0.95, **one)
    np.testing.assert_allclose(half["mass"], 0.5 * one["mass"])


def test_a_descent_at_a_joint_limit_moves_the_other_joints():
    """A target beyond a joint's limit: the joint stays at its limit and the others take the
    step without it, to the best the limits allow (clipping the whole step left a tool's arm
    5-20 cm from table targets just out of its reach); the numpy reference agrees."""
    g = _map(2, 60)
    A = np.array([[1.0, 0.5], [0.2, 1.0]])
    X = np.random.default_rng(3).uniform(-10, 10, (400, 2))
    models = NeuronModels(g, 2, ModelParams(neighbours=8, blend=4, forgetting=1.0))
    models.learn(X, X @ A.T)
    points, coef, anchor = models.table()
    target = A @ np.array([14.0, 3.0])  # x0 = 14: beyond its limit of 10
    grid = np.linspace(-10, 10, 4001)
    best_x1 = grid[np.argmin(((np.column_stack([np.full_like(grid, 10.0), grid]) @ A.T - target) ** 2).sum(1))]
    kw = dict(fixed=np.zeros(2), free=np.ones(2), starts=2, m=4, iterations=30,
              lower=np.full(2, -10.0), upper=np.full(2, 10.0), at_limits=True)
    outputs = models.outputs_at_neurons()
    fast = K.inverse(points, coef, anchor, outputs, target[None], **kw)[0]
    ref = K.inverse_reference(points, coef, anchor, outputs, target[None], **kw)[0]
    np.testing.assert_allclose(fast, ref, atol=1e-6)
    assert fast[0] == pytest.approx(10.0) and fast[1] == pytest.approx(best_x1, abs=0.05), (fast, best_x1)
    assert abs(best_x1 - 3.0) > 1.0  # what the unconstrained step would leave it at
    clipped = K.inverse(points, coef, anchor, outputs, target[None], **{**kw, "at_limits": False})[0]
    assert abs(clipped[1] - best_x1) > 0.5  # clipped steps (the simulator's protocol) stop short


def test_the_kernels_match_their_numpy_references():
    g = _map(4, 80)
    rng = np.random.default_rng(1)
    X = rng.uniform(-10, 10, (60, 4))
    Y = np.column_stack([np.sin(X[:, 0] / 5), X[:, 1] * X[:, 2] / 50, X.sum(1)])
    fast, ref = _stats(g.next_id, 4, 3), _stats(g.next_id, 4, 3)
    K.learn(g.weights, g.ids, X, Y, k=5, forgetting=0.9, **fast)
    K.learn_reference(g.weights, g.ids, X, Y, k=5, forgetting=0.9, **ref)
    for key in fast:
        np.testing.assert_allclose(fast[key], ref[key], rtol=1e-12, atol=1e-12)
    which = np.flatnonzero(fast["mass"] > 0)
    coef_fast, coef_ref = np.zeros((g.next_id, 3, 5)), np.zeros((g.next_id, 3, 5))
    K.solve(which, ridge=1e-3, mass=fast["mass"], zz=fast["zz"], yz=fast["yz"], coef=coef_fast)
    K.solve_reference(which, ridge=1e-3, mass=ref["mass"], zz=ref["zz"], yz=ref["yz"], coef=coef_ref)
    np.testing.assert_allclose(coef_fast, coef_ref, rtol=1e-9, atol=1e-9)
    points, coef, anchor = g.weights_of(which), coef_fast[which], fast["anchor"][which]
    Q = rng.uniform(-8, 8, (20, 4))
    np.testing.assert_allclose(K.predict(points, coef, anchor, Q, m=4),
                               K.predict_reference(points, coef, anchor, Q, m=4), rtol=1e-9, atol=1e-9)
    outputs = coef[:, :, 0] + np.einsum("nij,nj->ni", coef[:, :, 1:], points - anchor)
    targets = Y[:5] + 0.1
    kw = dict(fixed=np.zeros(4), free=np.array([1.0, 1.0, 0.0, 1.0]), starts=3, m=4, iterations=6,
              lower=np.full(4, -10.0), upper=np.full(4, 10.0))
    np.testing.assert_allclose(K.inverse(points, coef, anchor, outputs, targets, **kw),
                               K.inverse_reference(points, coef, anchor, outputs, targets, **kw),
                               rtol=1e-7, atol=1e-7)
    step = dict(free=kw["free"], m=4, lower=kw["lower"], upper=kw["upper"])
    for q, delta in zip(Q[:5], [[0.5, -0.2, 1.0], [3, 3, 3], [0, 0, 0], [-1, 0, 2], [40, 0, 0]]):
        np.testing.assert_allclose(K.servo(points, coef, anchor, q, delta, **step),
                                   K.servo_reference(points, coef, anchor, q, delta, **step),
                                   rtol=1e-9, atol=1e-9)


def test_the_pooling_kernels_match_their_numpy_references():
    """A data-poor neuron (below the median mass here, so about half) answers with the fit
    pooled over the neurons nearest the query: the compiled blend, descent and servo against
    numpy's, and the rich neurons' answers as without the pool."""
    g = _map(4, 80)
    rng = np.random.default_rng(5)
    X = rng.uniform(-10, 10, (90, 4))
    Y = np.column_stack([np.sin(X[:, 0] / 5), X[:, 1] * X[:, 2] / 50, X.sum(1)])
    st = _stats(g.next_id, 4, 3)
    K.learn(g.weights, g.ids, X, Y, k=5, forgetting=0.95, **st)
    which = np.flatnonzero(st["mass"] > 0)
    coef = np.zeros((g.next_id, 3, 5))
    K.solve(which, ridge=1e-3, mass=st["mass"], zz=st["zz"], yz=st["yz"], coef=coef)
    points, coef, anchor = g.weights_of(which), coef[which], st["anchor"][which]
    mass = st["mass"][which]
    pool = K.Pool(mass, st["zz"][which], st["yz"][which], 1e-3, 8, float(np.median(mass)))
    Q = rng.uniform(-8, 8, (30, 4))
    pooled = K.predict(points, coef, anchor, Q, m=4, pool=pool)
    np.testing.assert_allclose(pooled, K.predict_reference(points, coef, anchor, Q, m=4, pool=pool),
                               rtol=1e-9, atol=1e-9)
    plain = K.predict(points, coef, anchor, Q, m=4)
    rich = (mass[k_nearest(points, Q, 4)[0]] >= pool.poor_mass).all(1)
    assert rich.any() and not rich.all()
    np.testing.assert_array_equal(pooled[rich], plain[rich])
    assert not np.allclose(pooled[~rich], plain[~rich])
    outputs = coef[:, :, 0] + np.einsum("nij,nj->ni", coef[:, :, 1:], points - anchor)
    _descents_match_their_references((points, coef, anchor), outputs, Y[:5] + 0.1, Q[:4],
                                     free=np.array([1.0, 0.0, 1.0, 1.0]), pool=pool)


def _descents_match_their_references(models, outputs, targets, starts, *, free, pool) -> None:
    """The compiled inverse and servo against numpy's on ``models`` (points, coef, anchor)."""
    kw = dict(fixed=np.zeros(4), free=free, starts=3, m=4, iterations=6,
              lower=np.full(4, -10.0), upper=np.full(4, 10.0), pool=pool)
    np.testing.assert_allclose(K.inverse(*models, outputs, targets, **kw),
                               K.inverse_reference(*models, outputs, targets, **kw),
                               rtol=1e-7, atol=1e-7)
    step = dict(free=free, m=4, lower=kw["lower"], upper=kw["upper"], pool=pool)
    for q, delta in zip(starts, [[0.5, -0.2, 1.0], [3, 3, 3], [-1, 0, 2], [40, 0, 0]]):
        np.testing.assert_allclose(K.servo(*models, q, delta, **step),
                                   K.servo_reference(*models, q, delta, **step),
                                   rtol=1e-9, atol=1e-9)


def test_pooling_makes_a_data_poor_arm_reach_and_leaves_a_well_sampled_one_as_it_was():
    """A few samples a neuron are too few for a 4-joint affine model: pooled over the 16 neurons
    nearest the query, the forward model (joints -> hand, the arm's kinematics, babbled as the
    arm does: 15 poses along each of 150 motions) is twice as near; with many samples a neuron
    almost none pools and the answers near the others are the same."""
    from dataclasses import replace

    from nico_life.body.kinematics import RIGHT_ARM, forward_cm
    from nico_life.skills.tools.workspace import joint_bounds
    rng = np.random.default_rng(6)
    lo, hi = joint_bounds(RIGHT_ARM)

    def hands(Q):
        return forward_cm(dict(zip(RIGHT_ARM, Q.T)), points=("r_grasp",))["r_grasp"]

    goals = rng.uniform(lo, hi, (151, 4))
    t = np.arange(1, 16)[:, None, None] / 15
    few = (goals[:-1] + t * (goals[1:] - goals[:-1])).transpose(1, 0, 2).reshape(-1, 4)
    g = GWR(4, GWRParams(0.1, 0.3, epochs=10, max_neurons=6000), rng=rng)
    g.fit(few)
    test = rng.uniform(lo + 10, hi - 10, (200, 4))
    truth = hands(test)
    models = NeuronModels(g, 3)
    models.learn(few, hands(few))
    assert np.mean(models.pool().mass < models.params.poor_mass) > 0.5
    unpooled = NeuronModels(g, 3, replace(models.params, pool=0))
    unpooled.learn(few, hands(few))
    err = np.median(np.linalg.norm(models.predict(test) - truth, axis=1))
    err_unpooled = np.median(np.linalg.norm(unpooled.predict(test) - truth, axis=1))
    assert err < err_unpooled / 2, (err, err_unpooled)
    many = rng.uniform(lo, hi, (20_000, 4))
    for m in (models, unpooled):
        m.learn(many, hands(many))
    poor = models.pool().mass < models.params.poor_mass
    assert poor.mean() < 0.05
    rich = ~poor[k_nearest(models.table()[0], test, models.params.blend)[0]].any(1)
    assert rich.mean() > 0.8
    np.testing.assert_array_equal(models.predict(test)[rich], unpooled.predict(test)[rich])


def test_the_quadratic_kernels_match_their_numpy_references():
    """Quadratic models (15 terms over 4 inputs): learning, solving (the affine part alone below
    ``linear_below``), the blend, descent and servo, with and without a pool, against numpy."""
    g = _map(4, 80)
    rng = np.random.default_rng(7)
    X = rng.uniform(-10, 10, (200, 4))
    Y = np.column_stack([np.sin(X[:, 0] / 5), X[:, 1] * X[:, 2] / 50, X.sum(1)])
    t = K.n_features(4, 2)
    assert t == 15

    def stats():
        return dict(anchor=np.zeros((g.next_id, 4)), mass=np.zeros(g.next_id),
                    zz=np.zeros((g.next_id, t, t)), yz=np.zeros((g.next_id, 3, t)),
                    touched=np.zeros(g.next_id, bool))
    fast, ref = stats(), stats()
    K.learn(g.weights, g.ids, X, Y, k=12, forgetting=0.95, **fast)
    K.learn_reference(g.weights, g.ids, X, Y, k=12, forgetting=0.95, **ref)
    for key in fast:
        np.testing.assert_allclose(fast[key], ref[key], rtol=1e-12, atol=1e-9)
    which = np.flatnonzero(fast["mass"] > 0)
    below = float(np.median(fast["mass"][which]))  # half the models fit their affine part
    coef_fast, coef_ref = np.zeros((g.next_id, 3, t)), np.zeros((g.next_id, 3, t))
    kw = dict(ridge=1e-2, dim=4, linear_below=below)
    K.solve(which, mass=fast["mass"], zz=fast["zz"], yz=fast["yz"], coef=coef_fast, **kw)
    K.solve_reference(which, mass=ref["mass"], zz=ref["zz"], yz=ref["yz"], coef=coef_ref, **kw)
    np.testing.assert_allclose(coef_fast, coef_ref, rtol=1e-8, atol=1e-8)
    affine = fast["mass"][which] < below
    assert affine.any() and not affine.all()
    assert not coef_fast[which][affine][:, :, 5:].any() and coef_fast[which][~affine][:, :, 5:].any()
    points, coef, anchor = g.weights_of(which), coef_fast[which], fast["anchor"][which]
    mass = fast["mass"][which]
    Q = rng.uniform(-8, 8, (20, 4))
    outputs = np.array([K.features_reference(p - a, t) @ c.T for p, a, c in zip(points, anchor, coef)])
    for pool in (None, K.Pool(mass, fast["zz"][which], fast["yz"][which], 1e-2, 8,
                              float(np.percentile(mass, 20)))):
        np.testing.assert_allclose(K.predict(points, coef, anchor, Q, m=4, pool=pool),
                                   K.predict_reference(points, coef, anchor, Q, m=4, pool=pool),
                                   rtol=1e-9, atol=1e-9)
        _descents_match_their_references((points, coef, anchor), outputs, Y[:5] + 0.1, Q[:4],
                                         free=np.array([1.0, 1.0, 0.0, 1.0]), pool=pool)


def test_quadratic_models_learn_a_curved_mapping_exactly_where_affine_ones_cannot():
    g = _map(2, 60)
    rng = np.random.default_rng(8)
    X = rng.uniform(-9, 9, (3000, 2))

    def f(X):
        return np.column_stack([X[:, 0] ** 2 / 9 - X[:, 0] * X[:, 1] / 5, 2 * X[:, 1] + 1])
    quadratic = NeuronModels(g, 2, ModelParams(degree=2, neighbours=12, forgetting=1.0, ridge=0.0,
                                               quadratic_mass=0.0))
    affine = NeuronModels(g, 2, ModelParams(neighbours=12, forgetting=1.0, ridge=0.0))
    for m in (quadratic, affine):
        m.learn(X, f(X))
    Q = rng.uniform(-7, 7, (50, 2))
    np.testing.assert_allclose(quadratic.predict(Q), f(Q), atol=1e-6)
    assert np.abs(affine.predict(Q) - f(Q)).max() > 0.05


def test_quadratic_models_journal_exactly_and_an_affine_memory_keeps_its_models(tmp_path):
    """A quadratic model's row holds each of zz's 70 moments once (120 floats, not 170): the
    restored models answer bit for bit. A memory whose models were stored affine (before the
    arm's became quadratic) loads them affine into a quadratic arm's models, which adopt the
    stored parameters, and answers as it did."""
    from nico_life.neuron_models import row_width
    from nico_life.store import MemoryStore

    g = _map(4, 60)
    rng = np.random.default_rng(9)
    X = rng.uniform(-9, 9, (800, 4))
    Y = np.column_stack([X[:, 0] * X[:, 1] / 9, X[:, 2] - X[:, 3], np.cos(X[:, 0] / 4)])
    quad = ModelParams(degree=2, neighbours=20, forgetting=0.99, ridge=1e-2, quadratic_mass=5.0)
    models = NeuronModels(g, 3, quad)
    models.learn(X, Y)
    assert models.row_width == row_width(4, 3, 2) == 4 + 1 + 70 + 45
    restored = NeuronModels(g, 3, quad)
    restored.apply_changes(models.drain_changes())
    Q = rng.uniform(-9, 9, (40, 4))
    np.testing.assert_array_equal(restored.predict(Q), models.predict(Q))
    models.learn(X[:20], Y[:20])
    restored.apply_changes(models.drain_changes())
    np.testing.assert_array_equal(restored.predict(Q), models.predict(Q))
    np.testing.assert_array_equal(restored.snapshot().rows, models.snapshot().rows)

    affine = NeuronModels(g, 3)
    affine.learn(X, Y)
    with MemoryStore.create(tmp_path / "m.db", scenario="name: t", seed=0) as st:
        st.track_map("arm_motor", g)
        st.track_models("arm_motor", affine)
        st.checkpoint(1, state={})
    with MemoryStore.open(tmp_path / "m.db") as st:
        again = GWR(4, g.params, rng=np.random.default_rng(0))
        st.load_map("arm_motor", again)
        loaded = st.load_models("arm_motor", NeuronModels(again, 3, quad))
    assert loaded.params == affine.params and loaded.params.degree == 1
    np.testing.assert_array_equal(loaded.predict(Q), affine.predict(Q))
    with pytest.raises(ValueError, match="adopt the stored parameters"):
        models.adopt(affine.params)


def test_a_descent_over_many_neurons_finds_what_a_search_over_all_finds():
    """The descent searches the neurons gathered around it (:data:`K.CANDIDATES`) and gathers
    again as it travels: over a map many times that size its answers are the reference's."""
    rng = np.random.default_rng(4)
    n = 20 * K.CANDIDATES
    points = rng.uniform(-60, 60, (n, 4))
    anchor = points + rng.normal(0, 0.5, (n, 4))
    slopes = np.array([[1.0, 0.5, 0.0, 0.2], [0.0, 1.0, -0.5, 0.1], [0.3, 0.0, 1.0, -0.4]])
    coef = np.empty((n, 3, 5))
    coef[:, :, 0] = (np.sin(anchor / 20) @ slopes.T) * 20
    coef[:, :, 1:] = slopes + rng.normal(0, 0.05, (n, 3, 4))
    outputs = coef[:, :, 0] + np.einsum("nij,nj->ni", coef[:, :, 1:], points - anchor)
    targets = rng.uniform(-15, 15, (12, 3))
    for free in (np.ones(4), np.array([0.0, 1.0, 1.0, 1.0])):
        kw = dict(fixed=np.full(4, 5.0), free=free, starts=3, m=4, iterations=12,
                  lower=np.full(4, -60.0), upper=np.full(4, 60.0))
        np.testing.assert_allclose(K.inverse(points, coef, anchor, outputs, targets, **kw),
                                   K.inverse_reference(points, coef, anchor, outputs, targets, **kw),
                                   rtol=1e-9, atol=1e-9)


def test_models_learn_an_affine_mapping_exactly_and_a_changed_one_by_forgetting():
    g = _map(2, 60)
    models = NeuronModels(g, 2, ModelParams(forgetting=0.8, ridge=0.0))
    rng = np.random.default_rng(2)
    A, b = np.array([[1.5, -0.5], [0.25, 2.0]]), np.array([3.0, -1.0])
    X = rng.uniform(-9, 9, (3000, 2))
    models.learn(X, X @ A.T + b)
    Q = rng.uniform(-7, 7, (50, 2))
    np.testing.assert_allclose(models.predict(Q), Q @ A.T + b, atol=1e-6)
    models.learn(X, X @ A.T + b + 5.0)  # the world shifted: forgetting follows it
    np.testing.assert_allclose(models.predict(Q), Q @ A.T + b + 5.0, atol=1e-2)


def test_the_journal_rebuilds_the_models_and_they_answer_the_same():
    g = _map(3, 50)
    models = NeuronModels(g, 2)
    rng = np.random.default_rng(3)
    X = rng.uniform(-9, 9, (500, 3))
    models.learn(X, np.column_stack([X[:, 0] * X[:, 1], X[:, 2]]))
    first = models.drain_changes()
    assert set(first.ids.tolist()) == set(models.ids.tolist()) and len(first.ids) > 10
    assert models.drain_changes().is_empty
    models.learn(X[:3], np.zeros((3, 2)))
    second = models.drain_changes()
    assert 0 < len(second.ids) <= 15  # three samples teach at most 5 neurons each
    restored = NeuronModels(g, 2)
    restored.apply_changes(first)
    restored.apply_changes(second)
    Q = rng.uniform(-9, 9, (40, 3))
    np.testing.assert_array_equal(restored.predict(Q), models.predict(Q))
    np.testing.assert_array_equal(restored.snapshot().rows, models.snapshot().rows)


def test_the_models_of_neurons_that_leave_the_map_go():
    g = _map(2, 40)
    models = NeuronModels(g, 1)
    X = np.random.default_rng(4).uniform(-9, 9, (300, 2))
    models.learn(X, X[:, :1])
    models.drain_changes()
    gone = g.ids[:3]
    ch = g.snapshot()
    g.apply_changes(type(ch)(ch.ids[:0], ch.ids[:0], ch.weights[:0], ch.habituation[:0], gone,
                             ch.edges[:0], ch.edge_ages[:0], ch.next_id))
    dropped = models.drain_changes()
    assert set(gone.tolist()) <= set(dropped.removed_ids.tolist())
    assert not np.isin(gone, models.ids).any()


def test_model_params_and_samples_are_checked():
    models = NeuronModels(_map(2, 20), 3)
    with pytest.raises(ValueError, match=r"X must be \(N, 2\) and Y \(N, 3\)"):
        models.learn(np.zeros((4, 2)), np.zeros((4, 2)))
    with pytest.raises(ValueError, match="no neuron has learnt yet"):
        models.predict(np.zeros((1, 2)))
    with pytest.raises(ValueError, match="forgetting"):
        ModelParams(forgetting=0.0)
    with pytest.raises(ValueError, match="neighbours"):
        ModelParams(neighbours=0)
    with pytest.raises(ValueError, match="degree must be 1"):
        ModelParams(degree=3)
    with pytest.raises(ValueError, match="pool must be"):
        ModelParams(pool=-1)


@pytest.fixture(scope="module")
def taught_arm():
    """An arm taught by the paper's 1000 babbling motions (40 epochs) with the maps readout."""
    from nico_life.skills.nico import build_nico
    from nico_life.streams import Streams

    with build_nico(seed=3, workspace="table", method="maps", epochs=40, streams=Streams(3),
                    experience_capacity=0) as nico:
        arm = nico.skills.arm
        arm.learn(arm.collect(nico.world, 1000).rows)
        yield nico, arm


def _inner_poses(seed: int, n: int) -> np.ndarray:
    """``n`` random arm poses within the middle 60 % of each joint's range."""
    from nico_life.body import RIGHT_ARM
    from nico_life.skills.tools.workspace import joint_bounds

    lo, hi = joint_bounds(RIGHT_ARM)
    return np.random.default_rng(seed).uniform(lo + 0.2 * (hi - lo), hi - 0.2 * (hi - lo), (n, 4))


def _hand_at(body, pose) -> np.ndarray:
    """Take the arm pose; where the hand is (a target the arm can reach)."""
    from nico_life.body import RIGHT_ARM

    body.move_to(dict(zip(RIGHT_ARM, pose)))
    return body.hand_position_cm()


def test_the_maps_readout_reaches_from_the_motor_neurons_alone(taught_arm):
    nico, arm = taught_arm
    assert len(arm.memory) == 0 and arm.model.n_models > 0.9 * arm.motor.n_neurons
    body = nico.world.body
    one_shot, corrected = [], []
    for q in _inner_poses(5, 40):
        target = _hand_at(body, q)
        one_shot.append(arm.reach(body, target))
        arm.correct(body, target)
        corrected.append(np.linalg.norm(body.hand_position_cm() - target))
    assert np.median(one_shot) < 0.2  # measured 0.09 cm (the eval's protocol: 0.11; local: 0.41)
    # the correction from the seen error lowers the error at that target (measured 0.057 cm)
    assert np.median(corrected) < 0.75 * np.median(one_shot)


def test_the_maps_arm_plans_without_a_joint_its_recent_moves_kept_still(taught_arm):
    """Babbling a locked arm only in poses it can take never commands the locked joint, so it
    never shows as stuck; the ``maps`` arm keeps such a held joint where it is, and reaches what
    the locked arm can reach. Without the held record its descents move the shoulder."""
    from nico_life.body import RIGHT_ARM
    from nico_life.skills.tools.health import HELD_MOVES

    nico, arm = taught_arm
    body = nico.world.body
    poses = _inner_poses(8, HELD_MOVES + 30)
    poses[:, 0] = 0.0  # r_shoulder_z, locked at 0
    saved = arm.health.get_state()
    body.lock_joint("r_shoulder_z", 0.0)
    try:
        for q in poses[:HELD_MOVES]:
            before = body.angles_of(RIGHT_ARM)
            arm.health.observe(before, q, arm.move(body, q))
        assert arm.health.stuck() == {} and list(arm.fixed_joints()) == [0]
        held = arm.health.get_state()
        errors = {}
        for name, state in (("held", held), ("free", {**held, "recent": []})):
            arm.health.set_state(state)
            errors[name] = []
            for q in poses[HELD_MOVES:]:
                target = _hand_at(body, q)
                errors[name].append(arm.reach(body, target))
        assert np.median(errors["held"]) < 0.6, errors["held"]
        # measured: held 0.25 cm, free 10.7 cm
        assert np.median(errors["held"]) < 0.3 * np.median(errors["free"]), errors
    finally:
        body.unlock_joint("r_shoulder_z")
        arm.health.set_state(saved)


def test_maps_without_raw_rows_run_resume_and_show_from_the_cli(tmp_path):
    text = TINY.replace("method: local", "method: maps").replace(
        "experience_capacity: 2000", "experience_capacity: 0").replace(
        "reach_attempts: 3", "reach_attempts: 3\n  corrective: true").replace(
        "sensing: senses ", "sensing: simulator ")
    scenario = tmp_path / "maps.yaml"
    scenario.write_text(text)
    ref = cli("run", scenario, "--db", tmp_path / "ref.db", "--quiet")
    assert ref.returncode == 0, ref.stderr
    ref = stats_json(tmp_path / "ref.db")
    assert set(ref["experience"].values()) == {0}
    assert ref["maps"]["arm_motor"]["models"] > 0 and ref["maps"]["gaze_sensory"]["models"] > 0
    # the maps only links read are not grown, and no links are learnt: nothing reads them
    assert ref["maps"]["arm_sensory"]["neurons"] == ref["maps"]["gaze_motor"]["neurons"] == 0
    assert "models" not in ref["maps"]["arm_sensory"]
    assert set(a["links"] for a in ref["associations"].values()) == {0}
    assert ref["digest"] == ref["stored_digest"]
    # stopped after the checkpoint of step 8, restored from it: the models learn on as if never
    # stopped
    db = tmp_path / "part.db"
    run_and_stop_after(scenario, db, step=8)
    assert stats_json(db)["step"] < 16
    assert cli("resume", db, "--quiet").returncode == 0
    assert stats_json(db)["digest"] == ref["digest"]
    verify = cli("verify", tmp_path / "ref.db")
    assert verify.returncode == 0, verify.stdout + verify.stderr


def test_a_schema_3_memory_upgrades_and_resumes_with_models(tiny, tmp_path):
    import shutil
    import sqlite3

    from nico_life.store import SCHEMA_VERSION, MemoryStore

    _, ref_db, ref, _ = tiny
    db = tmp_path / "three.db"
    shutil.copy(ref_db, db)
    as_schema_4(db)
    conn = sqlite3.connect(db)  # back to what schema 3 wrote: no model tables
    conn.executescript("DROP TABLE neuron_models; DROP TABLE model_sets; "
                       "UPDATE meta SET value = '3' WHERE key = 'schema_version';")
    conn.close()
    with MemoryStore.open(db) as st:
        assert st.upgraded_from == 3
    assert stats_json(db)["schema_version"] == SCHEMA_VERSION == 5
    assert stats_json(db)["digest"] == ref["digest"]  # a local memory holds no models


def test_the_arm_motor_activity_threshold_is_the_papers_and_a_scenario_sets_it(tiny_simulator,
                                                                               tmp_path):
    from nico_life.scenario import parse_scenario
    from nico_life.skills.arm import MOTOR_PARAMS

    assert parse_scenario(TINY).maps.arm_motor_activity_threshold == MOTOR_PARAMS.activity_threshold
    _, _, ref, _ = tiny_simulator
    text = TINY_SIMULATOR.replace("steps: 16", "steps: 2").split("events:")[0] + \
        "maps: {arm_motor_activity_threshold: 0.005}\n"
    (tmp_path / "coarse.yaml").write_text(text)
    out = cli("run", tmp_path / "coarse.yaml", "--db", tmp_path / "coarse.db", "--quiet")
    assert out.returncode == 0, out.stderr
    coarse = stats_json(tmp_path / "coarse.db")
    assert coarse["maps"]["arm_motor"]["neurons"] < 0.5 * ref["maps"]["arm_motor"]["neurons"]
    assert coarse["maps"]["arm_sensory"]["neurons"] > 0
    assert coarse["moves"]["bootstrap"] > 0 and coarse["moves"]["total"] > coarse["moves"]["bootstrap"]
    # the motions among them: babbling's stops on the way of a motion are one
    motions = coarse["motions"]
    assert 0 < motions["bootstrap"] < coarse["moves"]["bootstrap"] / 3
    assert motions["bootstrap"] < motions["total"] < coarse["moves"]["total"]


def test_a_reach_that_teaches_the_map_lowers_the_next_error_at_its_target():
    """A reach's outcome (the joints reached, where the hand landed) is a sample for the motor
    neurons that planned it, as in the lifelong loop: the next reach at that target lands nearer.
    An arm that has babbled little (150 motions), whose reaches miss by half a centimetre: the
    paper's 1000 leave 0.07-0.09 cm, near what the servos repeat, with little left to learn."""
    from nico_life.skills.nico import build_nico
    from nico_life.streams import Streams

    with build_nico(seed=3, workspace="table", method="maps", epochs=10, streams=Streams(3),
                    experience_capacity=0) as nico:
        arm, body = nico.skills.arm, nico.world.body
        arm.learn(arm.collect(nico.world, 150).rows)
        first, again = [], []
        for q in _inner_poses(11, 30):
            target = _hand_at(body, q)
            first.append(arm.reach(body, target))
            arm.learn(arm.layout.join(hand_cm=body.hand_position_cm(), arm_deg=arm_angles(body)),
                      epochs=1)  # as the lifelong loop learns a step's rows
            again.append(arm.reach(body, target))
    # measured: median 0.54 -> 0.37 cm, nearer at 27 of the 30 targets
    assert np.median(again) < 0.85 * np.median(first), (first, again)
    assert np.mean(np.array(again) < np.array(first)) >= 0.7, (first, again)


def test_a_maps_skill_learns_no_links_and_answers_before_any_model():
    """A readout that reads no links grows neither links nor the map only links read; before its
    first sample it answers what knows nothing (no head change; the middle of the joints' range,
    a stuck joint where it is stuck), and after one it answers from its models."""
    from nico_life.body import RIGHT_ARM
    from nico_life.skills.arm import ArmSkill
    from nico_life.skills.tools.model_fits import ModelInverse
    from nico_life.skills.tools.workspace import joint_bounds
    from nico_life.skills.gaze import GazeSkill
    from nico_life.skills.tools.readouts import MapsReadout, PaperReadout

    rng = np.random.default_rng(0)
    gaze = GazeSkill(rng=rng, readout=MapsReadout(), epochs=2)
    np.testing.assert_array_equal(gaze.command(np.array([3.0, -2.0])), [0.0, 0.0])
    arm = ArmSkill(rng=rng, readout=MapsReadout(), epochs=2)
    lower, upper = (np.asarray(b, np.float64) for b in joint_bounds(RIGHT_ARM))
    np.testing.assert_allclose(arm.command(np.array([20.0, -10.0, 5.0])), (lower + upper) / 2)
    stuck = ModelInverse(arm.assoc, arm.model, lower, upper)(np.zeros((2, 3)), fixed={0: 12.0})
    np.testing.assert_allclose(stuck, [[12.0, *((lower + upper) / 2)[1:]]] * 2)
    q = rng.uniform(lower / 2, upper / 2, (40, 4))
    hands = rng.normal(size=(40, 3)) * 10
    arm.learn(arm.layout.join(hand_cm=hands, arm_deg=q))
    assert arm.sensory.n_neurons == 0 and arm.assoc.n_links == 0 and arm.motor.n_neurons > 0
    assert not np.allclose(arm.command(hands[0]), (lower + upper) / 2)
    paper = ArmSkill(rng=np.random.default_rng(0), readout=PaperReadout(), epochs=2)
    paper.learn(paper.layout.join(hand_cm=hands, arm_deg=q))
    assert paper.sensory.n_neurons > 0 and paper.assoc.n_links > 0
