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


def test_two_eyes_place_a_ball_from_a_few_looks_in_the_heads_basis():
    """Looks at balls on the table (the head centring each, the disparity of the two eyes, as
    the stereo skill's views): 12 rows give the place of the others within a few millimetres,
    where the local blend over the same rows misses by centimetres."""
    from nico_life.body import HEAD, NicoBody
    from nico_life.skills.stereo import DISPARITY_WEIGHT_DEG, StereoEyeHandSkill
    from nico_life.skills.tools.chain_fits import ChainSight
    from nico_life.skills.tools.local_fits import blend
    from nico_life.skills.tools.perception import Eye
    from nico_life.skills.tools.workspace import centring_head_angles

    _, points, heads = sample_arm_configs(np.random.default_rng(3), 24, "table")
    inputs = []
    with NicoBody(seed=0) as body:
        eye = Eye(body, rng=np.random.default_rng(0))
        for p, h in zip(points, heads):
            body.place_ball(p)
            body.move_to(dict(zip(HEAD, h)))
            right, left = eye.look(eye="right"), eye.look(eye="left")
            assert right is not None and left is not None
            inputs.append(StereoEyeHandSkill.stereo_input(h[None], np.array([[left[0] - right[0]]]))[0])
    inputs = np.array(inputs)
    train, test = slice(0, 12), slice(12, 24)
    sight = ChainSight(samples=lambda: (inputs[train], points[train]),
                       disparity_weight=DISPARITY_WEIGHT_DEG, fallback=None)
    errors = np.linalg.norm(sight(inputs[test]) - points[test], axis=1)
    local = np.linalg.norm(blend(inputs[train], points[train], inputs[test], 12) - points[test],
                           axis=1)
    assert np.median(errors) < 0.5 and np.median(errors) < 0.3 * np.median(local), (errors, local)
    few = ChainSight(samples=lambda: (inputs[:2], points[:2]), disparity_weight=1.0,
                     fallback=lambda X: np.zeros((len(X), 3)))
    assert np.all(few(inputs[test]) == 0.0), "too few rows: the fallback answers"


def _centring_change_deg(px):
    """A pan-tilt eye at its axes' crossing, the 80 x 60 image's 60 degrees across: the head
    change that centres a ball seen at ``px`` (pan from the column, tilt from the row)."""
    from nico_life.skills.tools.perception import CENTRE_PX

    f = CENTRE_PX[0] / np.tan(np.radians(30.0))
    u, v = (np.asarray(px) - CENTRE_PX).T
    return np.degrees(np.stack([-np.arctan2(u, f), np.arctan2(v, np.hypot(f, u))], axis=1))


def test_the_gaze_fit_learns_the_centring_change_from_a_few_dozen_looks():
    from nico_life.skills.tools.gaze_fits import MIN_ROWS, GazeFit

    rng = np.random.default_rng(4)
    looks, test = rng.uniform((2, 2), (77, 57), (40, 2)), rng.uniform((2, 2), (77, 57), (200, 2))
    rows: dict = {}
    fit = GazeFit(samples=lambda: rows["now"], fallback=lambda X: np.full((len(X), 2), -1.0))
    rows["now"] = looks[:MIN_ROWS - 1], _centring_change_deg(looks[:MIN_ROWS - 1])
    assert np.all(fit(test) == -1.0), "too few looks: the fallback answers"
    rows["now"] = looks[:12], _centring_change_deg(looks[:12])  # a straight line below 30
    linear = np.abs(fit(test) - _centring_change_deg(test))
    assert np.median(linear) < 0.6 and linear.max() < 2.5  # degrees; 0.75 a pixel
    rows["now"] = looks, _centring_change_deg(looks)  # the cubic: a fraction of a pixel
    cubic = np.abs(fit(test) - _centring_change_deg(test))
    assert cubic.max() < 0.3 and np.median(cubic) < np.median(linear) / 10
    assert np.abs(fit(np.array([[39.5, 29.5]]))).max() < 0.02, "centred: (nearly) no change"


def test_the_inverse_with_its_joints_at_their_limits_reaches_what_clipped_steps_stall_on():
    lo, hi = joint_bounds()
    Q, H, _ = sample_arm_configs(np.random.default_rng(5), 300, "table")
    rng = np.random.default_rng(6)
    near = np.column_stack([rng.uniform(-20, 20, 40), rng.uniform(0, 40, 40),
                            rng.uniform(-80, -20, 40), np.full(40, lo[3])])
    targets = _hand(near)  # each reached with the elbow at its limit ...
    # ... and remembered postures there with the other joints 8 degrees off: the descents start
    # at the limit, and a clipped step loses the elbow's share
    starts = near + np.column_stack([rng.normal(0, 8, (40, 3)), np.zeros(40)])
    Q, H = np.vstack([Q, starts]), np.vstack([H, _hand(starts)])
    inverse = ChainInverse(lo, hi, samples=lambda: (H, Q))
    clipped = np.linalg.norm(_hand(inverse(targets)) - targets, axis=1)
    inverse.at_limits = True
    active = np.linalg.norm(_hand(inverse(targets)) - targets, axis=1)
    assert np.all(active < 1.0) and np.median(active) < 0.1
    assert np.mean(clipped < 1.0) < 0.95, "clipped steps stall short of some (88 %)"
