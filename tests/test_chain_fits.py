"""The arm's forward model in a revolute chain's basis: exact kinematics from rows, and its
inverse against the URDF's forward kinematics."""

import numpy as np

from nico_life.body.kinematics import RIGHT_ARM, forward_cm
from nico_life.skills.tools.chain_fits import ChainForward, ChainInverse, chain_features
from nico_life.skills.tools.workspace import joint_bounds, sample_arm_configs


def _hand(Q):
    return forward_cm(dict(zip(RIGHT_ARM, np.asarray(Q).T)), points=("r_grasp",))["r_grasp"]


def test_the_basis_holds_the_arms_kinematics_exactly_an_encoder_offset_too():
    rng = np.random.default_rng(0)
    lo, hi = joint_bounds()
    Q, test = rng.uniform(lo, hi, (120, 4)), rng.uniform(lo, hi, (50, 4))
    assert chain_features(Q).shape == (120, 81)
    fit = ChainForward(Q, _hand(Q), ridge=1e-12)
    assert np.abs(fit.predict(test) - _hand(test)).max() < 1e-3  # cm, conditioning aside
    offset = np.array([0.0, 6.0, 0.0, 0.0])  # the encoders read 6 degrees more than the joint
    fit = ChainForward(Q + offset, _hand(Q), ridge=1e-12)
    assert np.abs(fit.predict(test + offset) - _hand(test)).max() < 1e-3
    # the analytic Jacobian against finite differences
    q, h = test[0], 1e-4
    numeric = np.stack([(fit.predict(q + h * e) - fit.predict(q - h * e))[0] / (2 * h)
                        for e in np.eye(4)], axis=1)
    np.testing.assert_allclose(fit.jacobian(q), numeric, atol=1e-5)


def test_the_inverse_reaches_table_targets_from_a_hundred_rows_and_keeps_fixed_joints():
    Q, H, _ = sample_arm_configs(np.random.default_rng(1), 100, "table")
    _, targets, _ = sample_arm_configs(np.random.default_rng(2), 60, "table")
    lo, hi = joint_bounds()
    inverse = ChainInverse(lo, hi, samples=lambda: (H, Q))
    errors = np.linalg.norm(_hand(inverse(targets)) - targets, axis=1)
    assert np.median(errors) < 0.1 and np.mean(errors < 1.0) > 0.9
    locked = inverse(targets[:10], fixed={0: 0.0})
    assert np.all(locked[:, 0] == 0.0)
    assert np.all((inverse(targets) >= lo - 1e-9) & (inverse(targets) <= hi + 1e-9))
    nothing = ChainInverse(lo, hi, samples=lambda: (np.zeros((0, 3)), np.zeros((0, 4))))
    np.testing.assert_allclose(nothing(targets[:2]), [0.5 * (lo + hi)] * 2)
