"""The compiled local fits of the interpolating readouts against their numpy references."""

import numpy as np
import pytest

from nico_life.kernels.local_fit import (blend, blend_reference, inverse_steps,
                                         inverse_steps_reference)


def _smooth(x: np.ndarray) -> np.ndarray:
    """A smooth nonlinear map for the fits to interpolate."""
    return np.column_stack([np.sin(x[:, 0] / 9) * 20 + x[:, 1], x[:, 0] * x[:, 1] / 40])


@pytest.mark.parametrize("dim,k", [(2, 2), (2, 12), (3, 12), (2, 400)])
def test_blend_matches_the_reference(dim, k):
    rng = np.random.default_rng(dim * 10 + k)
    rows = rng.uniform(-30, 30, (2000, dim + 2))
    points = rows[:, 1:dim + 1]  # a strided view, as a readout passes a field of its rows
    means = _smooth(points) + rng.normal(0, 0.1, (len(points), 2))
    X = rng.uniform(-25, 25, (9, dim))
    got, want = blend(points, means, X, k), blend_reference(points, means, X, k)
    np.testing.assert_allclose(got, want, rtol=1e-9, atol=1e-9)
    if (dim, k) == (2, 12):  # a local linear fit on dense samples interpolates the map
        assert np.abs(got - _smooth(X)).max() < 1.0


def _arm(q: np.ndarray) -> np.ndarray:
    """A planar 3-link arm with a twist: joints (degrees) -> hand (cm)."""
    a = np.radians(q)
    c = np.cumsum(a[:, :3], axis=1)
    x = 20 * np.cos(c[:, 0]) + 15 * np.cos(c[:, 1]) + 8 * np.cos(c[:, 2])
    y = 20 * np.sin(c[:, 0]) + 15 * np.sin(c[:, 1]) + 8 * np.sin(c[:, 2])
    return np.column_stack([x * np.cos(a[:, 3]), y, x * np.sin(a[:, 3])])


@pytest.mark.parametrize("free", [(True, True, True, True), (True, False, True, True)])
def test_inverse_steps_match_the_reference_and_reach(free):
    rng = np.random.default_rng(7)
    lo, hi = np.array([-10.0, 0, 0, -30]), np.array([90.0, 100, 100, 30])
    Q = rng.uniform(lo, hi, (20000, 4))
    H = _arm(Q)
    goal_q = rng.uniform(lo + 10, hi - 10, (6, 4))
    start = goal_q + rng.uniform(-6, 6, goal_q.shape)
    start[:, 1] = np.where(free[1], start[:, 1], goal_q[:, 1])  # a stuck joint is where it is
    kw = dict(k=12, iterations=5, lower=lo, upper=hi)
    for g, s in zip(goal_q, start):
        target = _arm(g[None])[0]
        got = inverse_steps(Q, H, target, s, np.array(free), **kw)
        want = inverse_steps_reference(Q, H, target, s, np.array(free), **kw)
        np.testing.assert_allclose(got, want, rtol=1e-9, atol=1e-9)
        assert got[1] == s[1] or free[1]  # a joint not free never moves
        assert np.linalg.norm(_arm(got[None])[0] - target) < \
            0.5 * np.linalg.norm(_arm(s[None])[0] - target)


def test_blend_refuses_a_bad_k():
    with pytest.raises(ValueError, match="k must lie in 1..3"):
        blend(np.zeros((3, 2)), np.zeros((3, 1)), np.zeros(2), 4)


def _occluded_outline(rng, n_arc: int, n_chord: int) -> np.ndarray:
    """Points of a circle's outline (r 24 at 150, 110) with a straight cut through it, as a ball
    half hidden behind a finger traces it, on a 1-px grid."""
    t = rng.uniform(0.4, 2 * np.pi - 0.4, n_arc)
    arc = np.column_stack([150 + 24 * np.cos(t), 110 + 24 * np.sin(t)])
    s = rng.uniform(-1, 1, n_chord)
    chord = np.column_stack([150 + 22 * np.cos(0.4) + 0 * s, 110 + 24 * np.sin(0.4) * s])
    return np.round(np.vstack([arc, chord]))


@pytest.mark.parametrize("seed", range(6))
def test_trimmed_circle_matches_the_reference(seed):
    from nico_life.kernels.circle import trimmed_circle
    from nico_life.kernels.circle import trimmed_circle_reference

    rng = np.random.default_rng(seed)
    points = _occluded_outline(rng, 120, 30)
    kw = dict(trim=2.0, min_points=12, iterations=10)
    got, want = trimmed_circle(points, **kw), trimmed_circle_reference(points, **kw)
    np.testing.assert_allclose(got, want, rtol=0, atol=1e-9)
    assert np.hypot(got[0] - 150, got[1] - 110) < 1.0  # the cut is dropped: the circle's centre
    assert trimmed_circle(points[:8], **kw) is None is trimmed_circle_reference(points[:8], **kw)


def test_link_means_are_those_of_add_at_and_bincount_to_the_bit():
    from nico_life.kernels.local_fit import link_means_into

    rng = np.random.default_rng(5)
    owner = np.sort(rng.integers(0, 30, 400))
    weights = rng.uniform(0.01, 3.0, 400)
    vectors = rng.normal(0, 10, (400, 3))
    total = np.zeros((30, 3))
    np.add.at(total, owner, weights[:, None] * vectors)
    want = total / np.bincount(owner, weights=weights, minlength=30)[:, None]
    rows = rng.permutation(60)[:30]
    means = np.full((60, 3), np.nan)
    link_means_into(owner, weights, vectors, rows, means)
    assert np.array_equal(means[rows], want)
    assert np.isnan(np.delete(means, rows, axis=0)).all()  # only the groups' rows written
