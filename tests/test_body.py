import warnings

import numpy as np
import pytest

from nico_life.body import NicoBody
from nico_life.body.entity import EYE_FOVY_DEG, OUT_OF_SIGHT_GROUP
from nico_life.body.kinematics import forward_cm, frames, frames_reference
from nico_life.vision import find_ball, pinhole_project

# From tools/urdf_fk.py run on NICO's complete.urdf (NICO-software 7098cce): pose (r_shoulder_z,
# r_shoulder_y, r_arm_x, r_elbow_y in degrees), the r_elbow_y anchor and the r_wrist_x anchor in
# the torso frame, cm.
URDF_FK = [
    ((0, 0, 0, 0), (5.03, -17.06, 58.98), (7.35, -15.37, 39.34)),
    ((0, 90, 0, 0), (24.48, -17.06, 78.73), (44.12, -15.37, 81.05)),
    ((0, 90, 0, -90), (24.48, -17.06, 78.73), (22.16, -15.37, 98.37)),
    ((30, 45, -20, -60), (24.46, -13.02, 66.14), (40.97, -4.73, 73.39)),
    ((-60, 80, 40, -30), (11.89, -21.69, 75.76), (28.30, -27.15, 85.49)),
    ((50, 100, -100, -100), (22.27, -22.56, 78.19), (17.77, -19.66, 97.30)),
    ((-75, -30, 87, 0), (9.81, -2.60, 73.67), (29.44, 0.24, 73.08)),
    ((20, 60, 10, -45), (23.98, -6.84, 68.83), (39.55, 2.87, 76.40)),
    ((-30, 20, -60, -80), (-5.60, -30.08, 70.30), (11.00, -39.81, 75.15)),
    ((10, 95, 60, -10), (16.89, 1.71, 79.87), (21.26, 19.99, 86.24)),
    ((-45, 70, -30, -95), (0.53, -31.70, 73.22), (5.92, -32.17, 92.32)),
    ((40, 10, 20, -20), (10.91, -5.91, 59.52), (14.85, 7.35, 45.29)),
]


@pytest.fixture(scope="module")
def body():
    with NicoBody(seed=0) as b:
        yield b


@pytest.fixture(scope="module")
def open_body():
    """No table: it would hide balls placed below its top."""
    with NicoBody(seed=0, table=False) as b:
        yield b


def arm(pose):
    return dict(zip(NicoBody.RIGHT_ARM, pose))


@pytest.mark.parametrize("pose,elbow,wrist", URDF_FK)
def test_forward_kinematics_matches_the_urdf(body, pose, elbow, wrist):
    body.move_to(arm(pose))
    assert body.last_move_settled
    # 3 mm after settling with gravity on (the URDF figures are rounded to 0.05 mm)
    assert np.linalg.norm(body.point_cm("r_elbow") - elbow) < 0.3
    assert np.linalg.norm(body.point_cm("r_wrist") - wrist) < 0.3
    # the simulator-free kinematics agrees with the URDF exactly
    fk = forward_cm(arm(pose), points=("r_elbow", "r_wrist"))
    np.testing.assert_allclose(fk["r_elbow"][0], elbow, atol=0.006)
    np.testing.assert_allclose(fk["r_wrist"][0], wrist, atol=0.006)


def test_compiled_kinematics_matches_the_reference():
    rng = np.random.default_rng(3)
    angles = {j: rng.uniform(-60, 60, 300) for j in NicoBody.RIGHT_ARM + NicoBody.HEAD}
    angles["head_y"] = 12.0  # a scalar for every pose
    for joints in (None, ("r_elbow_y",), ("head_y",)):
        got, want = frames(angles, joints=joints), frames_reference(angles, joints=joints)
        assert set(got) == set(want)
        for name in want:
            for a, b in zip(got[name], want[name]):
                np.testing.assert_allclose(a, b, rtol=0, atol=1e-14)


def test_servos_reach_every_commanded_pose(body):
    rng = np.random.default_rng(1)
    for _ in range(40):
        target = body.random_angles(NicoBody.RIGHT_ARM + NicoBody.HEAD, rng=rng)
        reached = body.move_to(target)
        assert body.last_move_settled
        for j, deg in target.items():
            assert abs(reached[j] - deg) < 0.5, (j, deg, reached[j])


def test_a_settled_joint_is_at_rest(body):
    """A move stops within 0.5 deg of its command and slow: left alone, the joints stay near
    where it stopped (measured over 1200 random moves: 99th percentile 0.07 deg, max 0.23; a
    joint caught slow at the turn of an overshoot drifts most)."""
    import mujoco  # after nico_life, which has chosen the headless GL backend

    rng = np.random.default_rng(4)
    drift = []
    for _ in range(300):
        body.move_to(body.random_angles(NicoBody.RIGHT_ARM + NicoBody.HEAD, rng=rng))
        stopped = body.angles_of(NicoBody.JOINTS)
        state = body.get_state()
        mujoco.mj_step(body.model, body.data, nstep=500)
        drift.append(np.abs(body.angles_of(NicoBody.JOINTS) - stopped))
        body.set_state(state)
    drift = np.concatenate(drift)
    assert np.percentile(drift, 99) < 0.1 and drift.max() < 0.5, np.percentile(drift, [99, 100])


def test_commands_are_clipped_to_the_limits(body):
    lo, hi = body.limits()["r_elbow_y"]
    assert body.move_to({"r_elbow_y": 40})["r_elbow_y"] == pytest.approx(hi, abs=0.5)
    assert body.move_to({"r_elbow_y": -300})["r_elbow_y"] == pytest.approx(lo, abs=0.5)


def test_locked_joint_holds_and_unlocking_frees_it():
    with NicoBody(seed=0) as b:
        b.move_to({"r_shoulder_z": 30, "r_shoulder_y": 60})
        b.lock_joint("r_shoulder_z", 0.0)
        assert b.locked() == {"r_shoulder_z": 0.0}
        assert abs(b.angles()["r_shoulder_z"]) < 0.5
        for cmd in (55, -75, 20):
            reached = b.move_to({"r_shoulder_z": cmd, "r_elbow_y": -60, "r_shoulder_y": 90})
            assert abs(reached["r_shoulder_z"]) < 0.5
            assert abs(reached["r_elbow_y"] + 60) < 0.5  # the other joints still obey
        for delta in (30, -30):
            assert abs(b.change_angles({"r_shoulder_z": delta})["r_shoulder_z"]) < 0.5
        b.unlock_joint("r_shoulder_z")
        assert b.locked() == {}
        assert abs(b.move_to({"r_shoulder_z": 40})["r_shoulder_z"] - 40) < 0.5
        with pytest.raises(ValueError, match="outside"):
            b.lock_joint("r_elbow_y", 20)


def eye_frame(angles):
    """Camera position (cm) and axes from the kinematics alone: right = -y, up = z of the head."""
    R, _ = frames(angles)["head_y"]
    eye = forward_cm(angles, points=("right_eye",))["right_eye"][0]
    return eye, np.column_stack([-R[0][:, 1], R[0][:, 2], -R[0][:, 0]])


@pytest.mark.parametrize("head", [{"head_z": 0, "head_y": 0}, {"head_z": -20, "head_y": 15},
                                  {"head_z": 35, "head_y": -10}])
def test_ball_is_found_where_a_pinhole_camera_sees_it(open_body, head):
    body = open_body
    angles = body.move_to({**head, **arm((0, 0, 0, 0))})  # the arm hangs out of view
    eye, axes = eye_frame(angles)
    rng = np.random.default_rng(2)
    for _ in range(6):
        depth = rng.uniform(25, 55)
        cam = np.array([rng.uniform(-0.3, 0.3) * depth, rng.uniform(-0.22, 0.22) * depth, -depth])
        body.place_ball(eye + axes @ cam)
        obs = find_ball(body.render_eye())
        expected = pinhole_project(cam, width=80, height=60, fovy_deg=EYE_FOVY_DEG)
        assert obs is not None
        assert np.linalg.norm(obs.xy - expected) < 0.5, (obs, expected)
        full = pinhole_project(cam, width=640, height=480, fovy_deg=EYE_FOVY_DEG)
        assert np.linalg.norm([obs.x_full - full[0], obs.y_full - full[1]]) < 3.0
        assert obs.area > 5


def test_no_ball_when_behind_the_head_or_out_of_view(open_body):
    body = open_body
    angles = body.move_to({"head_z": 0, "head_y": 0, **arm((0, 0, 0, 0))})
    eye, axes = eye_frame(angles)
    body.place_ball(eye + axes @ np.array([0.0, 0.0, 40.0]))  # behind the head
    assert find_ball(body.render_eye()) is None
    body.place_ball(eye + axes @ np.array([40.0, 0.0, -30.0]))  # far to the right of the view
    assert find_ball(body.render_eye()) is None
    body.place_ball(eye + axes @ np.array([0.0, 30.0, -30.0]))  # above the view
    assert find_ball(body.render_eye()) is None


def test_ball_in_hand_follows_the_hand(open_body):
    body = open_body
    body.place_ball_in_hand()
    for pose in ((20, 90, -30, -70), (0, 60, 0, -40)):
        body.move_to(arm(pose))
        np.testing.assert_allclose(body.ball_position_cm(), body.hand_position_cm(), atol=1e-9)
    body.move_to({"head_y": 20, "head_z": -20})
    assert find_ball(body.render_eye()) is not None  # the hand is in view looking down-right
    body.place_ball([30, -15, 60])
    assert not body.ball_in_hand
    np.testing.assert_allclose(body.ball_position_cm(), [30, -15, 60])


def trajectory(b, steps=100):
    import mujoco

    out = []
    for _ in range(steps):
        mujoco.mj_step(b.model, b.data)
        out.append(np.concatenate([b.data.qpos, b.data.qvel, b.data.qacc_warmstart]))
    return np.array(out)


def test_no_eye_ever_sees_the_geoms_the_eyes_skip():
    """Segmentation renders of both eyes (every group drawn) over random head and arm poses, the
    head's corners among them: no geom of the skipped group shows."""
    import mujoco

    body = NicoBody(seed=0, table=True)
    m, d = body.model, body.data
    skipped = {i for i in range(m.ngeom) if m.geom_group[i] == OUT_OF_SIGHT_GROUP}
    assert len(skipped) >= 10  # the torso, legs, left arm, neck, head, lenses, seat, back wall
    option = mujoco.MjvOption()
    option.geomgroup[:] = 1
    rng = np.random.default_rng(4)
    limits = body.limits()
    with mujoco.Renderer(m, 60, 80) as renderer:
        renderer.enable_segmentation_rendering()
        for i in range(300):
            pose = {j: rng.uniform(*limits[j]) for j in NicoBody.RIGHT_ARM + NicoBody.HEAD}
            if i < 36:  # the head at its limits' corners
                pose["head_z"] = limits["head_z"][i % 2]
                pose["head_y"] = limits["head_y"][(i // 2) % 2]
            for j, deg in pose.items():
                d.qpos[m.joint("nico/" + j).qposadr[0]] = np.radians(deg)
            mujoco.mj_kinematics(m, d)
            mujoco.mj_camlight(m, d)
            for eye in ("right_eye", "left_eye"):
                renderer.update_scene(d, camera="nico/" + eye, scene_option=option)
                seg = renderer.render()
                shown = set(np.unique(seg[..., 0][seg[..., 1] == mujoco.mjtObj.mjOBJ_GEOM]).tolist())
                assert not shown & skipped, [m.geom(g).name for g in shown & skipped]
    body.close()


def test_state_round_trip_is_bit_identical():
    with NicoBody(seed=0) as a, NicoBody(seed=5) as b:
        a.move_to({"r_shoulder_y": 70, "r_elbow_y": -40})
        a.lock_joint("r_arm_x", 10)
        a.place_ball_in_hand()
        a.data.ctrl[:] = a.data.ctrl + 0.3  # mid-motion: velocities and warm-start matter
        state = a.get_state()
        first = trajectory(a)
        a.set_state(state)
        np.testing.assert_array_equal(trajectory(a), first)
        b.set_state(state)  # another body, as after a restart
        assert b.locked() == {"r_arm_x": 10.0} and b.ball_in_hand
        np.testing.assert_array_equal(trajectory(b), first)


def test_not_settling_is_reported():
    b = NicoBody(seed=0, max_settle_steps=10)  # it starts at rest where it is commanded to be
    assert b.last_move_settled
    with b, pytest.warns(Warning, match="settle"):
        b.move_to({"r_shoulder_y": 90})
        assert not b.last_move_settled


@pytest.mark.parametrize("call,match", [
    (lambda b: b.move_to({"r_knee": 10}), "r_knee"),
    (lambda b: b.move_to({"r_elbow_y": float("nan")}), "r_elbow_y"),
    (lambda b: b.move_to({"head_z": "left"}), "head_z"),
    (lambda b: b.change_angles({"head_y": float("inf")}), "head_y"),
    (lambda b: b.lock_joint("shoulder", 0), "shoulder"),
    (lambda b: b.place_ball([1, 2]), "3 finite numbers"),
    (lambda b: b.place_ball([1, 2, float("nan")]), "3 finite numbers"),
    (lambda b: b.place_ball("here"), "3 finite numbers"),
    (lambda b: b.point_cm("r_knee"), "r_knee"),
])
def test_bad_input_names_the_culprit(body, call, match):
    before = body.angles()
    with pytest.raises(ValueError, match=match):
        call(body)
    assert body.angles() == before


def test_render_shapes_and_close():
    b = NicoBody(seed=0)
    img = b.render_eye()
    assert img.shape == (480, 640, 3) and img.dtype == np.uint8
    assert b.render_eye(width=80, height=60).shape == (60, 80, 3)
    b.close()
    b.close()  # closing twice is harmless
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with NicoBody() as c:
            assert set(c.angles()) == set(NicoBody.HEAD + NicoBody.RIGHT_ARM)
