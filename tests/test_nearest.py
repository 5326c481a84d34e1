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
