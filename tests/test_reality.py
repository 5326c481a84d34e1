"""A NICO as imperfect as the real one (issue 51): each imperfection of ``reality: nico`` is there
and sized as its source says; the same seed draws the same robot; ``ideal`` is bit for bit; a
bad reality file is refused in one line; the URDF's own answer is exact under ``ideal`` and
misses under a deviated robot by what the deviation predicts."""

import dataclasses
import math

import cv2
import numpy as np
import pytest

from conftest import cli, one_error_line, stats_json

from nico_life.body import NicoBody, schema
from nico_life.body.imperfections import Lens
from nico_life.body.mechanics import gravity_torque_nm
from nico_life.body.reality import (IDEAL, Reality, RealityError, deviations_for, load_reality,
                                    reality_named)

NICO = reality_named("nico")
ARM = ("r_shoulder_z", "r_shoulder_y", "r_arm_x", "r_elbow_y")


def _servos_only(**servos) -> Reality:
    """nico's servos (changed by ``servos``), with no drawn deviation: what one servo does."""
    robot = dataclasses.replace(NICO.robot, joint_zero_deg=0.0, link_mm=0.0, axis_deg=0.0,
                                eye_mount_mm=0.0, eye_mount_deg=0.0, focal_share=0.0,
                                principal_point_px=0.0, distortion=(0.0, 0.0, 0.0, 0.0))
    return dataclasses.replace(NICO, robot=robot,
                               servos=dataclasses.replace(NICO.servos, **servos))


def test_the_nico_profile_names_a_source_for_every_number():
    parts = {"robot": NICO.robot, "servos": NICO.servos, "eyes": NICO.eyes}
    for part, values in parts.items():
        for f in dataclasses.fields(values):
            assert NICO.sources.get(f"{part}.{f.name}"), f"{part}.{f.name} has no source"
    # the figures as their sources give them
    assert NICO.servos.encoder_step_deg == pytest.approx(360 / 4096)
    assert NICO.servos.backlash_deg == pytest.approx(20 / 60)
    assert NICO.servos.stiffness_nm_per_rad == pytest.approx(0.158 * 32 * 12 * 1.62 / 3.95, rel=1e-3)
    assert NICO.servos.torque_limit_nm == pytest.approx(1.62 * 12 * 0.9625 / 3.95, rel=1e-3)


def test_an_encoder_reads_in_steps_of_its_resolution():
    with NicoBody(seed=2, reality=NICO) as body:
        body.move_to({"r_shoulder_y": 31.0, "r_elbow_y": -47.3, "head_z": 5.55})
        step = NICO.servos.encoder_step_deg
        for deg in body.angles().values():
            assert abs(deg / step - round(deg / step)) < 1e-9
        assert np.allclose(body.angles_of(ARM), [body.angles()[j] for j in ARM])


def test_a_reversal_loses_the_backlash():
    """head_z turns about the vertical: no load takes up its slack, so the link stops lagging on
    the side it was driven from, a whole backlash from where the other side leaves it, and the
    encoder (on the servo's shaft) does not see it."""
    reality = _servos_only()
    with NicoBody(seed=0, table=False, reality=reality) as body:
        link = body.model.joint("nico/head_z_slack").qposadr[0]
        ends, read = [], []
        for start in (-20.0, 20.0):
            body.move_to({"head_z": start})
            body.move_to({"head_z": 0.0})
            ends.append(math.degrees(body.data.qpos[link]))
            read.append(body.angles()["head_z"])
    assert ends[0] < 0 < ends[1], "driven leftwards it lags to the right of its shaft, and back"
    assert ends[1] - ends[0] == pytest.approx(NICO.servos.backlash_deg, abs=0.05)
    assert abs(read[1] - read[0]) <= 2 * NICO.servos.encoder_step_deg + 1e-9


def test_the_arms_sag_grows_with_its_load():
    """P-only position control: a held joint stops short of its command by the load over the
    servo's stiffness (beyond the friction that holds it)."""
    reality = _servos_only(backlash_deg=0.0)
    stiff = NICO.servos.stiffness_nm_per_rad
    sags, loads = [], []
    with NicoBody(seed=0, table=False, reality=reality) as body:
        for shoulder in (10.0, 45.0, 80.0):  # the arm lifted further: more torque at r_shoulder_y
            pose = {"r_shoulder_z": 0.0, "r_shoulder_y": shoulder, "r_arm_x": 0.0,
                    "r_elbow_y": 0.0}
            body.move_to(pose)
            got = body.angles()["r_shoulder_y"]
            torque = float(gravity_torque_nm({j: np.array([body.angles()[j]]) for j in ARM},
                                             "r_shoulder_y")[0])
            sags.append(shoulder - got)
            loads.append(abs(torque))
    assert loads[0] < loads[1] < loads[2]
    assert abs(sags[0]) < abs(sags[1]) < abs(sags[2])
    predicted = np.degrees((loads[2] - NICO.servos.friction_nm) / stiff)
    assert abs(sags[2]) == pytest.approx(predicted, abs=0.35)


def test_a_grid_bends_as_the_lens_coefficients_say():
    """A dot rendered by the pinhole camera lands where OpenCV's fisheye model puts its
    direction, through the drawn focal length, principal point and k1..k4."""
    lens = Lens(focal_share=1.04, principal_px=(12.0, -20.0), distortion=NICO.robot.distortion,
                nominal_fovy_deg=47.0, size=(320, 240))
    h, w = 240, 320
    fr = (h / 2) / math.tan(math.radians(lens.render_fovy_deg) / 2)
    for direction in ((0.0, 0.0), (0.3, 0.2), (-0.4, 0.25), (0.45, -0.3)):
        render = np.zeros((h, w, 3), np.uint8)
        u, v = (w - 1) / 2 + fr * direction[0], (h - 1) / 2 + fr * direction[1]
        cv2.circle(render, (int(round(u * 8)), int(round(v * 8))), 8 * 3, (255, 255, 255), -1,
                   shift=3, lineType=cv2.LINE_AA)
        out = lens.apply(render)[..., 0].astype(np.float64)
        m = cv2.moments(out)
        seen = np.array([m["m10"] / m["m00"], m["m01"] / m["m00"]])
        expected = lens.project([direction[0], direction[1], 1.0])[0]
        assert np.linalg.norm(seen - expected) < 0.3, (direction, seen, expected)
    # the fisheye's k1..k4 pull a corner in: the image shrinks towards its edges
    corner = lens.project([0.45, 0.35, 1.0])[0] - lens.K[:2, 2]
    assert np.linalg.norm(corner) < lens.K[0, 0] * np.hypot(0.45, 0.35)


def test_the_same_seed_draws_the_same_robot_and_another_seed_another():
    a, b, c = (deviations_for(NICO, s).to_json() for s in (5, 5, 6))
    assert a == b and a != c
    zeros = np.array(list(a["joint_zero_deg"].values()))
    assert 0.1 < np.std(zeros) < 3.0, "drawn at the profile's spread (1 degree)"
    with NicoBody(seed=5, reality=NICO) as x, NicoBody(seed=5, reality=NICO) as y:
        x.move_to({"r_elbow_y": -40.0})
        y.move_to({"r_elbow_y": -40.0})
        assert np.array_equal(x.render_eye(width=80, height=60), y.render_eye(width=80, height=60))
        assert np.array_equal(x.get_state()["physics"], y.get_state()["physics"])
    assert deviations_for(Reality(IDEAL), 5) is None


def test_ideal_is_the_body_as_it_was_bit_for_bit():
    with NicoBody(seed=3) as a, NicoBody(seed=3, reality=reality_named("ideal")) as b:
        for body in (a, b):
            body.move_to({"r_shoulder_y": 40.0, "head_y": 10.0})
        assert np.array_equal(a.get_state()["physics"], b.get_state()["physics"])
        assert np.array_equal(a.render_eye(width=80, height=60), b.render_eye(width=80, height=60))
        assert "reality_live" not in a.get_state()


def test_a_nico_body_resumes_bit_for_bit():
    """The eyes' noise stream, drift and a pending stale frame are part of the state."""
    with NicoBody(seed=4, reality=NICO) as a, NicoBody(seed=4, reality=NICO) as b:
        a.move_to({"r_elbow_y": -50.0, "head_z": 10.0})
        a.rederive()  # as the agent does before a checkpoint
        b.set_state(a.get_state())
        for body in (a, b):
            body.move_to({"head_y": 12.0})
        assert np.array_equal(a.render_eye(width=80, height=60), b.render_eye(width=80, height=60))
        assert np.array_equal(a.render_eye(width=80, height=60, eye="left"),
                              b.render_eye(width=80, height=60, eye="left"))


@pytest.mark.parametrize("text, found", [
    ("servos:\n  backlash_deg: lots\n", "bad.yaml:2: servos.backlash_deg: expected a finite number"),
    ("eyes:\n  jpeg_quality: 300\n", "bad.yaml:2: eyes.jpeg_quality: must be 1..100"),
    ("robot:\n  distortion: [1, 2]\n", "bad.yaml:2: robot.distortion: expected 4 numbers"),
    ("servoes: {}\n", "bad.yaml:1: servoes: unknown key; did you mean 'servos'?"),
])
def test_a_bad_reality_file_is_one_line_naming_the_file_and_field(tmp_path, text, found):
    bad = tmp_path / "bad.yaml"
    bad.write_text(text)
    with pytest.raises(RealityError) as err:
        load_reality(bad)
    assert found in str(err.value) and "\n" not in str(err.value)
    scenario = tmp_path / "s.yaml"
    scenario.write_text("name: r\nseed: 1\nsteps: 2\nreality: bad.yaml\n")
    run = cli("run", scenario, "--db", tmp_path / "m.db")
    assert run.returncode == 2 and found in one_error_line(run.stderr)
    assert not (tmp_path / "m.db").exists(), "a refused run writes nothing"
    ev = cli("eval", "--quick", "--world", "nico", "--reality", bad)
    assert ev.returncode == 2 and found in one_error_line(ev.stderr)


def test_a_users_file_keeps_nicos_numbers_where_it_is_silent(tmp_path):
    mine = tmp_path / "mine.yaml"
    mine.write_text("robot:\n  joint_zero_deg: {r_elbow_y: 2.5}\nservos:\n  backlash_deg: 0.5\n")
    r = load_reality(mine)
    assert r.servos.backlash_deg == 0.5 and r.servos.stiffness_nm_per_rad == \
        NICO.servos.stiffness_nm_per_rad
    dev = deviations_for(r, 1)
    assert dev.joint_zero_deg["r_elbow_y"] == 2.5 and dev.joint_zero_deg["r_shoulder_y"] == 0.0


def _urdf_reach_misses(reality, seed=0, n=12):
    """The URDF's answer for the arm: invert the URDF for a target, move there, and where the
    hand truly lands (cm)."""
    from nico_life.skills.tools.urdf_fits import UrdfInverse
    from nico_life.body.kinematics import JOINTS

    lo = [JOINTS[j].lower_deg for j in ARM]
    hi = [JOINTS[j].upper_deg for j in ARM]
    inverse = UrdfInverse(lo, hi)
    rng = np.random.default_rng(seed)
    targets = schema.hand_cm(rng.uniform([-30, 10, -20, -90], [30, 70, 40, -20], (n, 4)))
    out = []
    with NicoBody(seed=seed, table=False, reality=reality) as body:
        for t in targets:
            q = inverse(t[None])[0]
            body.move_to(dict(zip(ARM, q)))
            out.append((t, body.hand_position_cm(), body.angles_of(ARM)))
    return out


def test_the_urdf_answer_is_exact_when_the_body_is_its_urdf():
    misses = [np.linalg.norm(hand - t) for t, hand, _ in _urdf_reach_misses(None)]
    assert np.median(misses) < 0.3


def test_the_urdf_answer_misses_by_what_a_joints_zero_predicts(tmp_path):
    """One joint's zero off by 3 degrees, the servos made stiff and frictionless: the hand lands
    where the URDF puts the joints the servos truly took (the readings less the zero)."""
    mine = tmp_path / "zero.yaml"
    mine.write_text("robot: {joint_zero_deg: {r_shoulder_y: 3.0}, link_mm: 0, axis_deg: 0,\n"
                    "        eye_mount_mm: 0, eye_mount_deg: 0, focal_share: 0,\n"
                    "        principal_point_px: 0, distortion: [0, 0, 0, 0]}\n"
                    "servos: {backlash_deg: 0, friction_nm: 0, stiffness_nm_per_rad: 400,\n"
                    "         damping_nm_s_per_rad: 8, torque_limit_nm: 30}\n")
    misses = []
    for t, hand, read in _urdf_reach_misses(load_reality(mine)):
        true = read - np.array([0.0, 3.0, 0.0, 0.0])
        assert np.linalg.norm(hand - schema.hand_cm(true)) < 0.15
        assert np.linalg.norm(hand - t) == pytest.approx(
            np.linalg.norm(schema.hand_cm(true) - schema.hand_cm(read)), abs=0.15)
        misses.append(np.linalg.norm(hand - t))
    assert np.median(misses) > 0.5, "3 degrees at the shoulder move the hand off the target"


def test_stats_prints_the_reality_a_memory_lived_in(tmp_path):
    scenario = tmp_path / "s.yaml"
    scenario.write_text("name: r\nseed: 1\nsteps: 1\nreality: nico\nmethod: urdf\n"
                        "checkpoint_every: 1\nbootstrap: none\nprobe: {every: 1, targets: 5}\n"
                        "snapshots: {every: 0}\n")
    run = cli("run", scenario, "--db", tmp_path / "m.db", "--quiet")
    assert run.returncode == 0, run.stderr
    assert stats_json(tmp_path / "m.db")["reality"] == "nico"
    human = cli("stats", tmp_path / "m.db").stdout
    assert "reality: nico (a physical NICO's build" in human


NICO_TINY = """\
name: tiny-nico
seed: 5
steps: 8
checkpoint_every: 2
workspace: table
reality: nico
bootstrap: {gaze_iterations: 40, arm_iterations: 40, eye_hand_iterations: 40, epochs: 3}
schedule:
  babble: {gaze: 1, arm: 2, eye_hand: 1}
  replay_epochs: 1
  reach_attempts: 2
experience_capacity: 2000
probe: {every: 4, targets: 8}
snapshots: {every: 0}
"""


def test_a_life_in_nicos_reality_stopped_and_resumed_is_the_same_memory(tmp_path):
    from conftest import run_and_stop_after

    scenario = tmp_path / "s.yaml"
    scenario.write_text(NICO_TINY)
    ref = cli("run", scenario, "--db", tmp_path / "ref.db", "--quiet")
    assert ref.returncode == 0, ref.stderr
    run_and_stop_after(scenario, tmp_path / "stopped.db", step=2)
    assert stats_json(tmp_path / "stopped.db")["step"] < 8
    resumed = cli("resume", tmp_path / "stopped.db", "--quiet")
    assert resumed.returncode == 0, resumed.stderr
    a, b = stats_json(tmp_path / "ref.db"), stats_json(tmp_path / "stopped.db")
    assert a["digest"] == b["digest"] and a["probe"] == b["probe"]
    assert a["reality"] == "nico"


def test_a_ball_held_before_a_real_eye_shows_at_its_images_centre():
    """The experimenter holds the ball where the eye sees it at the image's centre: on a real
    lens that is not its optical axis (the principal point lies off the centre), and gaze
    babbling that started from the axis learnt to centre balls at the principal point."""
    from nico_life.skills.tools.perception import CENTRE_PX, Eye

    with NicoBody(seed=23, reality=NICO) as body:
        eye = Eye(body, rng=np.random.default_rng(0))
        body.move_to({"head_y": -20.0})  # looking over the table: nothing hides the ball
        body.place_ball(body.before_eye_cm(35.0))
        body.render_eye(width=80, height=60)  # the move's stale first frame
        centred = np.linalg.norm(eye.look() - CENTRE_PX)
        pos, R = body.camera_pose()
        body.place_ball(pos + R @ np.array([0.0, 0.0, -35.0]))  # the optical axis
        axis = np.linalg.norm(eye.look() - CENTRE_PX)
    assert centred < 0.3 < axis


def test_a_memory_whose_scenario_text_leaves_the_reality_out_reads_back(tmp_path):
    """A scenario built in code (its text without ``reality:``) that ran in ``nico``: the
    memory's stats, report and resume read the reality from its record."""
    from dataclasses import replace

    from nico_life.agent import Agent
    from nico_life.agent.report import memory_report
    from nico_life.scenario import parse_scenario
    from nico_life.store import MemoryStore

    sc = replace(parse_scenario(NICO_TINY.replace("reality: nico\n", "").replace(
        "steps: 8", "steps: 2")), reality="nico")
    db = tmp_path / "m.db"
    with MemoryStore.create(db, scenario=sc.text, seed=sc.seed) as store:
        agent = Agent(sc, store)
        try:
            agent.live(sc.steps)
        finally:
            agent.close()
    assert memory_report(db)["reality"] == "nico"
    assert cli("resume", db, "--steps", 1, "--quiet").returncode == 0
