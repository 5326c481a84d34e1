"""Two eyes: the left-eye camera, the disparity against the pinhole model, the outline centre of
a half-hidden ball, the stereo readout against the monocular one in free space, and a stereo
memory (its map and links, restored exactly)."""

from dataclasses import replace

import numpy as np
import pytest

from conftest import TINY, cli, restored_agents, stats_json
from nico_life.skills.eye_hand import View
from nico_life.body import HEAD, RIGHT_ARM, NicoBody
from nico_life.body.entity import EYE_FOVY_DEG
from nico_life.body.kinematics import EYE_BASELINE_M
from nico_life.evaluation import QUICK_PROTOCOL, evaluate
from nico_life.skills.arm import REST_POSE
from nico_life.skills.tools.perception import Eye, disparity_px
from nico_life.skills.tools.workspace import sample_arm_configs
from nico_life.vision import ball_outline_centre, find_ball, pinhole_project

# f = 30 px / tan(23.5 deg) at 80 x 60
FOCAL_PX = 30.0 / np.tan(np.radians(EYE_FOVY_DEG / 2))


@pytest.fixture(scope="module")
def body():
    with NicoBody(seed=0, table=False) as b:
        yield b


def projected(body, point_cm, eye):
    pos, R = body.camera_pose(eye=eye)
    return pinhole_project(R.T @ (point_cm - pos), width=80, height=60, fovy_deg=EYE_FOVY_DEG)


def test_the_left_eye_mirrors_the_right(body):
    body.move_to({"head_z": 20, "head_y": -10})
    right, R_right = body.camera_pose()
    left, R_left = body.camera_pose(eye="left")
    np.testing.assert_allclose(R_left, R_right, atol=1e-12)  # parallel, no vergence
    # 7 cm apart along the image's x axis (the left eye on NICO's left, the image's left)
    np.testing.assert_allclose(R_right.T @ (left - right), [-100 * EYE_BASELINE_M, 0, 0], atol=1e-9)
    np.testing.assert_allclose(body.point_cm("left_eye"), left, atol=1e-3)
    assert body.render_eye(eye="left", width=80, height=60).shape == (60, 80, 3)
    with pytest.raises(ValueError, match="unknown eye 'middle'.*right, left"):
        body.render_eye(eye="middle")


@pytest.mark.parametrize("head", [(0, 0), (-25, 10), (30, -20)])
def test_disparity_shrinks_with_depth_as_the_pinhole_model_predicts(body, head):
    body.move_to({**dict(zip(HEAD, head)), **REST_POSE})
    pos, R = body.camera_pose()
    eye = Eye(body, rng=np.random.default_rng(0))
    seen = []
    # from 25 cm on (the gaze skill's range): nearer, the 2.5 cm ball's image is an ellipse whose
    # centre lies outward of its centre's projection (0.4 px at 20 cm, 24 px off the axis)
    for depth in (25, 30, 35, 40, 45, 50, 55):
        ball = pos + R @ np.array([0.0, 0.0, -depth])  # on the right eye's optical axis
        body.place_ball(ball)
        right, left = eye.look(), eye.look(eye="left")
        expected = projected(body, ball, "left")[0] - projected(body, ball, "right")[0]
        assert expected == pytest.approx(FOCAL_PX * 100 * EYE_BASELINE_M / depth, rel=1e-9)
        assert abs(disparity_px(right, left) - expected) < 0.3, (depth, right, left)
        outline = disparity_px(eye.outline(), eye.outline(eye="left"))
        assert abs(outline - expected) < 0.3, depth
        seen.append(outline)
    assert np.all(np.diff(seen) < 0)


def test_the_outline_centre_finds_a_ball_half_hidden_in_the_hand(body):
    """The arm hides part of a held ball: its centroid is ~1.5 px off the ball's centre, the
    outline's circle much nearer."""
    q, _, head = sample_arm_configs(np.random.default_rng(3), 12, "free")
    centroid_err, outline_err = [], []
    for arm, look in zip(q, head):
        body.place_ball_in_hand()
        body.move_to({**dict(zip(RIGHT_ARM, arm)), **dict(zip(HEAD, look))})
        image = body.render_eye(width=80, height=60)
        expected = projected(body, body.ball_position_cm(), "right")
        centroid_err.append(np.linalg.norm(find_ball(image).xy - expected))
        outline_err.append(np.linalg.norm(ball_outline_centre(image) - expected))
    body.place_ball([40.0, 0.0, 50.0])
    assert np.median(centroid_err) > 1.0, centroid_err
    assert np.median(outline_err) < 0.6 * np.median(centroid_err), (outline_err, centroid_err)
    assert ball_outline_centre(np.zeros((60, 80, 3), np.uint8)) is None


def test_the_outline_needs_a_look_first(body):
    with pytest.raises(RuntimeError, match="look"):
        Eye(body, rng=np.random.default_rng(0)).outline(eye="left")


@pytest.mark.slow
def test_stereo_beats_local_in_free_space_after_quick_training():
    protocol = replace(QUICK_PROTOCOL, trials=150)
    res = {m: evaluate(stage="eye-hand", workspace="free", method=m, protocol=protocol,
                       seed=1)["eye_hand"] for m in ("local", "stereo")}
    local, stereo = ({k: v["mean"] for k, v in res[m].items()} for m in ("local", "stereo"))
    # measured: local 20-30 %, median ~5 cm, depth error ~5 cm; stereo 80-85 %, ~1.6 cm, ~0.7 cm
    assert stereo["success_rate"] >= local["success_rate"] + 0.35, (local, stereo)
    assert stereo["median_cm"] <= 0.5 * local["median_cm"], (local, stereo)
    assert stereo["depth_median_cm"] <= 0.3 * local["depth_median_cm"], (local, stereo)


STEREO_TINY = TINY.replace("workspace: table", "workspace: free").replace("method: local",
                                                                          "method: stereo")


def test_a_stereo_memory_keeps_its_map_and_links_and_continues_exactly(tmp_path):
    with restored_agents(STEREO_TINY, tmp_path / "m.db", steps=1) as (first, again):
        skill = first.skills.eye_hand
        assert "eye_hand_stereo" in skill.maps() and skill.stereo.n_neurons > 0
        assert skill.stereo_assoc.n_links > 0
        assert skill.memory.layout.names == ("hand_cm", "arm_deg", "head_deg", "disparity_px")
        assert again.digest() == first.digest()
        f = skill.fields(skill.memory.rows[:5])
        for h, d in zip(f["head_deg"], f["disparity_px"]):
            np.testing.assert_array_equal(skill.estimate(View(h, d)),
                                          again.skills.eye_hand.estimate(View(h, d)))
        first.run_step()
        again.run_step()
        assert again.digest() == first.digest()


@pytest.mark.slow
def test_stats_shows_a_stereo_runs_map_and_links(tmp_path):
    (tmp_path / "s.yaml").write_text(STEREO_TINY.replace("steps: 16", "steps: 10"))
    run = cli("run", tmp_path / "s.yaml", "--db", tmp_path / "s.db", "--quiet")
    assert run.returncode == 0, run.stderr
    s = stats_json(tmp_path / "s.db")
    assert s["maps"]["eye_hand_stereo"]["neurons"] > 0
    assert s["associations"]["eye_hand_stereo"]["links"] > 0
    assert s["associations"]["eye_hand"]["links"] > 0  # the monocular fallback learns too
    text = cli("stats", tmp_path / "s.db")
    assert "eye_hand_stereo" in text.stdout
