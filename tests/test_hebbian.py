import numpy as np
import pytest

from nico_life.gwr import GWR, GWRParams
from nico_life.hebbian import Association

A = np.array([[1.0, 0.5], [-0.3, 1.0]])


def f(M):
    """A smooth invertible sensory response to a 2-D motor command (a mild non-linearity)."""
    lin = M @ A.T
    return np.column_stack([lin, 0.05 * M[:, 0] * M[:, 1]])


def inverse_lipschitz(M):
    """Largest |dM| / |dS| over the domain: the spectral norm of the Jacobian's pseudo-inverse."""
    worst = 0.0
    for m1, m2 in M[:200]:
        J = np.vstack([A, [0.05 * m2, 0.05 * m1]])
        worst = max(worst, 1.0 / np.linalg.svd(J, compute_uv=False).min())
    return worst


@pytest.fixture(scope="module")
def trained():
    rng = np.random.default_rng(0)
    M = rng.uniform(0, 10, (2000, 2))
    S = f(M)
    sensory = GWR(3, GWRParams(0.5, 0.7, epochs=20), rng=rng).fit(S)
    motor = GWR(2, GWRParams(0.5, 0.7, epochs=20), rng=rng).fit(M)
    assoc = Association(sensory, motor)
    assoc.learn(S, M)
    return rng, M, S, sensory, motor, assoc


def test_predict_recovers_the_motor_command(trained):
    """Error bound from the maps' resolution.

    The sensory BMU of S = f(M) lies within q_s of S, and the motor neuron it is linked to most
    strongly was the BMU (within q_m) of a training command M' whose f(M') had the same sensory
    BMU, so |f(M) - f(M')| <= 2 q_s and |M - M'| <= 2 L q_s with L the Lipschitz constant of
    f^-1. Hence |prediction - M| <= q_m + 2 L q_s, which we check at the 90th percentile.
    """
    rng, M, S, sensory, motor, assoc = trained
    q_s = np.percentile(sensory.bmu(S)[1], 90)
    q_m = np.percentile(motor.bmu(M)[1], 90)
    L = inverse_lipschitz(M)
    M_test = rng.uniform(0.5, 9.5, (500, 2))
    err = np.linalg.norm(assoc.predict(f(M_test)) - M_test, axis=1)
    bound = q_m + 2 * L * q_s
    assert np.percentile(err, 90) <= bound, (np.percentile(err, 90), bound)
    # and far better than guessing: a random command is ~4 away on average
    assert np.median(err) < 0.2 * np.linalg.norm(M_test - M_test[::-1], axis=1).mean()
    one = assoc.predict(f(M_test[:1])[0])
    assert one.shape == (2,)


def test_links_are_sparse_and_counted(trained):
    _, _, _, sensory, motor, assoc = trained
    pairs, weights = assoc.links
    assert len(pairs) == assoc.n_links <= 2000
    assert assoc.n_links < 0.05 * sensory.n_neurons * motor.n_neurons
    assert np.all(weights > 0)
    assert assoc.connected("sensory") == len(np.unique(pairs[:, 0])) <= sensory.n_neurons
    assert assoc.connected("motor") == len(np.unique(pairs[:, 1])) <= motor.n_neurons
    with pytest.raises(ValueError, match="side"):
        assoc.connected("visual")


def test_hebbian_rule_is_alpha_times_activities():
    rng = np.random.default_rng(1)
    s_map = GWR(1, GWRParams(0.5, 0.7), rng=rng).partial_fit([[0.0], [10.0]])
    m_map = GWR(1, GWRParams(0.5, 0.7), rng=rng).partial_fit([[0.0], [5.0]])
    assoc = Association(s_map, m_map, alpha=0.5)
    assoc.learn([[1.0], [0.5]], [[0.0], [4.0]])
    pairs, w = assoc.links
    np.testing.assert_array_equal(pairs, [[0, 0], [0, 1]])
    np.testing.assert_allclose(w, [0.5 * np.exp(-1.0) * 1.0, 0.5 * np.exp(-0.5) * np.exp(-1.0)])
    # the strongest link wins: S near 0 -> motor neuron 0 (weight 0.184 > 0.082)
    np.testing.assert_array_equal(assoc.predict([[0.2]]), [[0.0]])
    # sensory neuron 1 (at 10) has no link: it falls back to the nearest linked sensory neuron
    np.testing.assert_array_equal(assoc.predict([[9.0]]), [[0.0]])


def test_links_of_removed_neurons_are_dropped():
    """Links of neurons that left a map are dropped. ``has_links``, which the readouts ask
    before each answer, agrees with ``n_links`` throughout."""
    rng = np.random.default_rng(2)
    params = GWRParams(0.5, 0.7, max_age=2, epochs=3)
    S0 = rng.normal(0, 1, (400, 2))
    sensory = GWR(2, params, rng=rng).fit(S0)
    motor = GWR(2, params, rng=rng).fit(S0 * 2)
    assoc = Association(sensory, motor)
    replica = Association(sensory, motor)
    assert not assoc.has_links and assoc.n_links == 0
    assoc.learn(S0, S0 * 2)
    assert assoc.has_links and assoc.n_links > 0
    replica.apply_changes(assoc.drain_changes())
    before = set(map(tuple, assoc.links[0].tolist()))
    # the data moves away: old neurons lose their edges and die
    for shift in range(1, 8):
        S = rng.normal(shift * 1.5, 1, (400, 2))
        sensory.fit(S)
        motor.fit(S * 2)
        assert assoc.has_links == (assoc.n_links > 0)
        assoc.learn(S, S * 2)
        assert assoc.has_links == (assoc.n_links > 0)
    pairs, _ = assoc.links
    assert sensory.contains(pairs[:, 0]).all() and motor.contains(pairs[:, 1]).all()
    assert before - set(map(tuple, pairs.tolist())), "some links should have been dropped"
    changes = assoc.drain_changes()
    assert len(changes.removed_pairs) > 0
    replica.apply_changes(changes)
    np.testing.assert_array_equal(replica.links[0], assoc.links[0])
    np.testing.assert_array_equal(replica.links[1], assoc.links[1])
    assert assoc.drain_changes().is_empty


def test_bad_input():
    rng = np.random.default_rng(0)
    s = GWR(2, GWRParams(0.5, 0.7), rng=rng).partial_fit([[0, 0], [1, 1]])
    m = GWR(1, GWRParams(0.5, 0.7), rng=rng).partial_fit([[0], [1]])
    with pytest.raises(ValueError, match="alpha"):
        Association(s, m, alpha=0)
    assoc = Association(s, m)
    with pytest.raises(ValueError, match="no links"):
        assoc.predict([[0, 0]])
    with pytest.raises(ValueError, match="rows"):
        assoc.learn([[0, 0], [1, 1]], [[0]])
    with pytest.raises(ValueError, match="dimension 2"):
        assoc.learn([[0, 0, 0]], [[0]])


def test_the_links_of_some_neurons_are_those_of_all_in_the_same_order(trained):
    *_, assoc = trained
    pairs, weights = assoc.links
    ids = assoc.linked_sensory_ids()
    assert np.array_equal(ids, np.unique(pairs[:, 0]))
    some = ids[::7]
    got_pairs, got_weights = assoc.links_of(some)
    keep = np.isin(pairs[:, 0], some)
    assert np.array_equal(got_pairs, pairs[keep]) and np.array_equal(got_weights, weights[keep])


def test_a_blend_over_links_reads_the_means_it_needs_to_the_bit(trained):
    """The gaze's local readout computes a linked neuron's mean when a query needs it: the same
    answer, bit for bit, as the blend over every neuron's mean."""
    from nico_life.kernels.local_fit import blend
    from nico_life.skills.tools.local_fits import Blend

    rng, M, S, sensory, motor, assoc = trained
    # the reference: every linked sensory neuron's link-weighted motor mean, flattened at once
    s_ids, m_ids, w = assoc.table()
    ids, inverse = np.unique(s_ids, return_inverse=True)
    total = np.zeros((len(ids), motor.dim))
    np.add.at(total, inverse, w[:, None] * motor.weights_of(m_ids))
    means = total / np.bincount(inverse, weights=w, minlength=len(ids))[:, None]
    X = S[rng.choice(len(S), 50)] + rng.normal(0, 0.1, (50, S.shape[1]))
    want = blend(sensory.weights_of(ids), means, X, 12)
    readout = Blend(assoc, k=12)
    got = np.vstack([readout(x) for x in X])  # one query at a time, as the gaze asks
    assert np.array_equal(got, want)

