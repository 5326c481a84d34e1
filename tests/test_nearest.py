"""The compiled k-nearest search of the local readouts against its numpy reference."""

import numpy as np
import pytest

from nico_life.kernels.nearest import k_nearest, k_nearest_reference


@pytest.mark.parametrize("dim,k", [(2, 1), (2, 12), (3, 12), (4, 16)])
def test_k_nearest_matches_the_reference(dim, k):
    rng = np.random.default_rng(dim * 100 + k)
    rows = rng.uniform(-30, 30, (3000, dim + 3))
    points = rows[:, 1:dim + 1]  # a strided view, as a readout passes a field of its rows
    X = rng.uniform(-30, 30, (7, dim))
    X[0] = points[5]  # a query on a sample: distance 0
    got = k_nearest(points, X, k)
    want = k_nearest_reference(points, X, k)
    np.testing.assert_array_equal(got[0], want[0])
    np.testing.assert_allclose(got[1], want[1], rtol=1e-12, atol=1e-12)
    assert got[0][0, 0] == 5 and got[1][0, 0] == 0.0


def test_ties_keep_the_earlier_sample_and_bad_k_is_refused():
    points = np.array([[1.0, 0.0], [0.0, 1.0], [-1.0, 0.0], [3.0, 3.0]])
    idx, d2 = k_nearest(points, np.zeros(2), 3)
    assert idx.tolist() == [[0, 1, 2]] and d2.tolist() == [[1.0, 1.0, 1.0]]
    with pytest.raises(ValueError, match="k must lie in 1..4"):
        k_nearest(points, np.zeros(2), 5)


@pytest.mark.parametrize("dim,k", [(2, 1), (3, 12), (6, 12), (6, 16)])
def test_the_sorted_index_finds_what_the_full_search_finds_to_the_bit(dim, k):
    """Through a :class:`SortedIndex` the same rows, in the same order, at the same distances,
    ties included (rows on a coarse grid: many equal distances, duplicates too)."""
    from nico_life.kernels.nearest import sorted_index

    rng = np.random.default_rng(dim * 10 + k)
    rows = np.round(rng.uniform(-10, 10, (4000, dim + 2)))  # whole numbers: ties everywhere
    rows[:, 1] *= 4.0  # one field spread widest: the axis the index sorts on
    points = rows[:, 1:dim + 1]  # a strided view, as a readout passes a field of its rows
    index = sorted_index(points)
    assert index.axis == 0 and len(index.order) == len(points)
    X = np.vstack([np.round(rng.uniform(-12, 12, (40, dim))), points[[7, 3999]],
                   rng.uniform(-60, 60, (5, dim))])  # on samples, between, and far outside
    full = k_nearest(points, X, k)
    fast = k_nearest(points, X, k, index=index)
    np.testing.assert_array_equal(fast[0], full[0])
    np.testing.assert_array_equal(fast[1], full[1])
    want = k_nearest_reference(points, X, k)
    np.testing.assert_array_equal(fast[0], want[0])


def test_the_index_serves_the_local_fits_to_the_bit():
    """A blend and an inverse through the index give the full search's answer to the bit; few
    points get no index."""
    from nico_life.kernels.local_fit import blend, inverse_steps
    from nico_life.kernels.nearest import NO_INDEX, sorted_index

    rng = np.random.default_rng(11)
    rows = np.empty((5000, 7))  # fields of one array of rows, as a skill's memory offers them
    hands, joints = rows[:, :3], rows[:, 3:]
    joints[:] = rng.uniform(-40, 90, (5000, 4))
    hands[:] = np.column_stack([np.cos(np.radians(joints[:, 0])) * 30 + joints[:, 1] * 0.1,
                                np.sin(np.radians(joints[:, 2])) * 20, joints[:, 3] * 0.2])
    index = sorted_index(joints)
    X = rng.uniform(-40, 90, (25, 4))
    np.testing.assert_array_equal(blend(joints, hands, X, 12, index=index),
                                  blend(joints, hands, X, 12))
    steps = dict(k=12, iterations=5, lower=np.full(4, -40.0), upper=np.full(4, 90.0))
    free = np.array([True, True, False, True])
    for start, target in zip(X[:10], hands[:10]):
        np.testing.assert_array_equal(
            inverse_steps(joints, hands, target, start, free, index=index, **steps),
            inverse_steps(joints, hands, target, start, free, **steps))
    assert sorted_index(joints[:100]) is NO_INDEX
