"""What can happen to NICO besides a lock (issue 20): each event kind from the command line, the
body it changes, its reachability ceiling, and a learner that adapts where a frozen one does not."""

import signal
import subprocess
import warnings

import numpy as np
import pytest
from scipy.spatial import cKDTree

from conftest import TINY, cli, cmd, one_error_line, stats_json
from nico_life.body.kinematics import RIGHT_ARM
from nico_life.events import EVENT_KINDS
from nico_life.skills.tools.reachability import nearest_reach_cm
from nico_life.skills.tools.workspace import joint_bounds, sample_arm_configs

HEADER = "name: a\nseed: 1\nsteps: 9\nevents:\n  - at: 2\n"
BAD_VALUES = {
    "encoder_offset": ("{joint: r_elbow_y, degrees: 45}", "outside [-30, 30] degrees"),
    "camera_offset": ("{yaw_deg: 2, pitch_deg: 1, eye: middle}", "is not one of right, left"),
    "tool": ("{length_cm: -5}", "outside [0, 30] cm"),
    "weak_joint": ("{joint: r_arm_x, strength: 0}", "outside (0, 1]"),
    "ball": ("{radius_cm: 20}", "outside [0.5, 8] cm"),
}


@pytest.mark.parametrize("kind", list(BAD_VALUES))
def test_a_bad_value_is_refused_at_its_line(tmp_path, kind):
    text, needle = BAD_VALUES[kind]
    path = tmp_path / f"{kind}.yaml"
    path.write_text(HEADER + f"    {kind}: {text}\n")
    out = cli("scenario", "validate", path)
    assert out.returncode == 2, out.stdout
    line = one_error_line(out.stderr)
    assert f"{path}:6: events[0].{kind}." in line and needle in line, line


def test_every_kind_is_in_the_docs_table():
    from conftest import ROOT

    page = (ROOT / "docs" / "reference" / "event-kinds.md").read_text()
    printed = cli("scenario", "events", "--markdown")
    assert printed.returncode == 0
    assert printed.stdout.strip() in page, "docs/reference/event-kinds.md: python tools/docs_pages.py"
    assert all(f"| `{k}` |" in printed.stdout for k in EVENT_KINDS)


def _body():
    from nico_life.body.nico_body import NicoBody

    return NicoBody(seed=0)


POSE = {"r_shoulder_z": 10.0, "r_shoulder_y": 40.0, "r_arm_x": 20.0, "r_elbow_y": -60.0}


def test_an_encoder_offset_reads_and_commands_in_the_sensors_frame():
    with _body() as b:
        b.move_to(POSE)
        hand, true_elbow = b.hand_position_cm(), b.angles()["r_elbow_y"]
        b.set_encoder_offset("r_elbow_y", 6.0)
        assert b.angles()["r_elbow_y"] == pytest.approx(true_elbow + 6.0, abs=1e-9)
        b.move_to(POSE)  # the same command: the joint goes 6 degrees short of it
        assert b.angles()["r_elbow_y"] == pytest.approx(POSE["r_elbow_y"], abs=0.5)
        assert np.linalg.norm(b.hand_position_cm() - hand) > 1.0
        b.set_encoder_offset("r_elbow_y", 0.0)
        b.move_to(POSE)
        assert np.linalg.norm(b.hand_position_cm() - hand) < 0.05 and b.changes.encoder_offset_deg == {}


def test_a_turned_eye_sees_the_same_ball_elsewhere():
    with _body() as b:
        b.move_to({"head_y": -20.0, **POSE})
        b.place_ball(b.hand_position_cm())
        pos, R = b.camera_pose()
        b.set_camera_offset("right", yaw_deg=3.0, pitch_deg=0.0)
        pos2, R2 = b.camera_pose()
        angle = np.degrees(np.arccos(np.clip(R[:, 2] @ R2[:, 2], -1, 1)))
        assert np.allclose(pos, pos2, atol=0.01) and angle == pytest.approx(3.0, abs=1e-3)
        assert R2[:, 2] @ R[:, 0] > 0, "yaw to the left: the view axis (-z) turns to -x (left)"
        b.set_camera_offset("right", yaw_deg=0.0, pitch_deg=0.0)
        assert np.allclose(b.camera_pose()[1], R, atol=1e-4)


def test_a_tool_tip_reaches_and_holds_the_ball_and_the_eye_sees_it():
    q, _, head = sample_arm_configs(np.random.default_rng(1), 1, "table")  # the hand in sight
    with _body() as b:
        b.move_to({**dict(zip(RIGHT_ARM, q[0])), "head_z": head[0][0], "head_y": head[0][1]})
        grasp = b.hand_position_cm()
        before = b.render_eye(width=80, height=60).astype(int)
        b.set_tool(12.0)
        tip = b.hand_position_cm()
        assert np.linalg.norm(tip - grasp) == pytest.approx(12.0, abs=1e-6)
        assert np.allclose(b.point_cm("r_grasp"), grasp)
        b.place_ball_in_hand()
        assert np.allclose(b.ball_position_cm(), tip)
        after = b.render_eye(width=80, height=60).astype(int)
        assert (np.abs(after - before).sum(axis=2) > 30).sum() >= 10, "the stick is in sight"
        b.set_tool(0.0)
        assert np.allclose(b.hand_position_cm(), grasp)


def test_a_weak_servo_stops_short_and_the_statics_agree_with_mujoco():
    import mujoco

    from nico_life.body.mechanics import gravity_torque_nm

    with _body() as b:
        m, d = b.model, b.data
        rng = np.random.default_rng(4)
        q = np.array([list(b.random_angles(rng=rng).values()) for _ in range(10)])
        for joint in RIGHT_ARM:
            ours = gravity_torque_nm(dict(zip(RIGHT_ARM, q.T)), joint)
            theirs = []
            for pose in q:
                for name, v in zip(RIGHT_ARM, pose):
                    d.qpos[m.joint("nico/" + name).qposadr[0]] = np.radians(v)
                d.qvel[:] = 0
                mujoco.mj_forward(m, d)
                theirs.append(-d.qfrc_bias[m.joint("nico/" + joint).dofadr[0]])
            assert np.allclose(ours, theirs, atol=1e-9), joint
        pose = {**POSE, "r_shoulder_y": 80.0, "r_elbow_y": -10.0}  # the arm held out
        b.move_to(pose)
        strong = b.angles()["r_shoulder_y"]
        b.set_strength("r_shoulder_y", 0.02)
        b.move_to(pose)
        assert strong - b.angles()["r_shoulder_y"] > 1.0 and b.last_move_settled


def test_the_tool_and_weak_servo_ceilings_match_simulation():
    rng = np.random.default_rng(5)
    _, targets, _ = sample_arm_configs(rng, 40, "table")
    far = targets + np.array([25.0, 0.0, 0.0])
    far = far[nearest_reach_cm(far) > 3.0]  # beyond the grasp point's reach, not a tool's
    assert len(far) >= 10
    tool = nearest_reach_cm(far, tool_cm=20.0)
    with _body() as b:
        b.set_tool(20.0)
        lo, hi = joint_bounds(RIGHT_ARM)
        tips = []
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            for pose in rng.uniform(lo, hi, (600, 4)):
                b.move_to(dict(zip(RIGHT_ARM, pose)))
                tips.append(b.hand_position_cm())
        simulated = cKDTree(np.array(tips)).query(far)[0]
        assert np.all(tool <= simulated + 0.05), "never further than the simulated tip gets"
        assert np.mean(tool <= 3.0) > 0.5, "a 20 cm stick reaches most of them"
    from nico_life.body.mechanics import holdable

    weak = {"r_shoulder_y": 0.004}  # gravity sags the held-out arm by up to ~25 degrees
    with _body() as b:
        b.set_strength("r_shoulder_y", weak["r_shoulder_y"])
        reached = []
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            for pose in rng.uniform(lo, hi, (150, 4)):
                b.move_to(dict(zip(RIGHT_ARM, pose)))
                reached.append(b.angles_of(RIGHT_ARM))
    reached = np.array(reached)
    assert holdable(dict(zip(RIGHT_ARM, reached.T)), weak).mean() > 0.95, \
        "where the simulated weak arm came to rest, the statics say it can be held"
    weak = {"r_shoulder_y": 0.001}
    poses = rng.uniform(lo, hi, (2000, 4))
    held = holdable(dict(zip(RIGHT_ARM, poses.T)), weak)
    assert 0.03 < 1 - held.mean() < 0.5, "some poses need more than the weak servo gives"
    from nico_life.body.kinematics import forward_cm

    hands = forward_cm(dict(zip(RIGHT_ARM, poses[~held].T)), points=("r_grasp",))["r_grasp"]
    weak_d = nearest_reach_cm(hands, strength=weak)
    assert nearest_reach_cm(hands).max() < 0.01 and weak_d.max() > 0.3, \
        "some of those hands no holdable pose gives (four joints for three coordinates: few)"


def test_a_body_state_carries_its_changes_bit_for_bit():
    with _body() as a, _body() as b:
        a.set_encoder_offset("r_arm_x", -4.0)
        a.set_camera_offset("left", yaw_deg=1.0, pitch_deg=-2.0)
        a.set_tool(7.5)
        a.set_strength("r_elbow_y", 0.3)
        a.set_ball_radius(3.0)
        a.move_to(POSE)
        b.set_state(a.get_state())
        assert b.changes == a.changes
        for body in (a, b):
            body.move_to({**POSE, "r_elbow_y": -30.0})
        assert np.array_equal(a.hand_position_cm(), b.hand_position_cm())
        assert np.array_equal(a.render_eye(width=80, height=60, eye="left"),
                              b.render_eye(width=80, height=60, eye="left"))


CHANGES = TINY.replace("""events:
  - at: 8
    lock_joint: {joint: r_shoulder_z, angle_deg: 0}""", """events:
  - at: 3
    encoder_offset: {joint: r_elbow_y, degrees: 6}
  - at: 3
    camera_offset: {yaw_deg: 2, pitch_deg: 1}
  - at: 5
    tool: {length_cm: 10}
  - at: 5
    weak_joint: {joint: r_shoulder_y, strength: 0.05}
  - at: 6
    ball: {radius_cm: 3.5}
  - at: 11
    encoder_offset: {joint: r_elbow_y, degrees: 0}
  - at: 11
    tool: {length_cm: 0}""")


def test_every_kind_applies_repairs_and_survives_a_kill_and_resume(tmp_path):
    scenario = tmp_path / "changes.yaml"
    scenario.write_text(CHANGES)
    ref = cli("run", scenario, "--db", tmp_path / "ref.db", "--quiet")
    assert ref.returncode == 0, ref.stderr
    ref = stats_json(tmp_path / "ref.db")
    labels = [e["label"] for e in ref["probe_adaptation"]]
    assert labels == ["r_elbow_y encoder +6°", "right eye turned 2° yaw, 1° pitch", "10 cm tool",
                      "r_shoulder_y servo at 5 %", "3.5 cm ball", "r_elbow_y encoder repaired",
                      "tool put away"], labels
    db = tmp_path / "stopped.db"
    p = subprocess.Popen(cmd("run", scenario, "--db", db), stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True)
    for line in p.stderr:
        if "checkpoint at step 8" in line:  # the tool, the weak servo, the eye: all in force
            break
    p.send_signal(signal.SIGKILL)
    p.communicate(timeout=300)
    assert 8 <= stats_json(db)["step"] < 16
    assert cli("resume", db, "--quiet").returncode == 0
    assert stats_json(db)["digest"] == ref["digest"]


def test_a_turned_over_memory_fits_the_new_rows_and_replaces_the_old_first():
    from nico_life.store.experience import ExperienceBuffer, ExperienceLayout

    buf = ExperienceBuffer(ExperienceLayout(x=1), capacity=100, rng=np.random.default_rng(0))
    buf.add(np.zeros((100, 1)), step=1)
    buf.turn_over(5)
    assert buf.stale == 100 and len(buf.rows) == 100, "too few new rows: all of them still fit"
    buf.add(np.ones((30, 1)), step=5)
    assert buf.stale == 70 and np.all(buf.rows == 1), "30 new rows: a quarter, they alone fit"
    again = ExperienceBuffer(ExperienceLayout(x=1), capacity=100, rng=np.random.default_rng(0))
    changes = buf.drain_changes()
    again.restore(changes.slots, changes.rows, changes.steps, seen=buf.seen)
    again.restore_turnover(5)
    assert again.stale == 70 and np.array_equal(again.rows, buf.rows) and again.seen == buf.seen
    rows, weights = buf.weighted(0.02)  # what a fit over every row sees (the chain readouts)
    assert len(rows) == 100 and sorted(set(weights)) == [0.02, 1.0]
    assert np.all(weights[rows[:, 0] == 1] == 1.0) and np.all(weights[rows[:, 0] == 0] == 0.02)
    buf.add(np.full((70, 1), 2.0), step=6)
    assert buf.stale == 0 and buf.trusted_from is None and len(buf.rows) == 100
    assert np.all(buf.weighted(0.02)[1] == 1.0), "no turnover in force: every row counts"
    assert buf.seen == 100, "the reservoir goes on over what came after the change"


def test_the_stale_count_and_first_stale_slot_follow_every_kind_of_write():
    """The count of stale rows and the first stale slot are kept as rows come (superseding,
    filling, replacing): they match a pass over every row after each add."""
    from nico_life.store.experience import ExperienceBuffer, ExperienceLayout

    rng = np.random.default_rng(3)
    buf = ExperienceBuffer(ExperienceLayout(x=1, y=1), capacity=60,
                           rng=np.random.default_rng(0), supersede=("x", 0.05))
    buf.add(rng.uniform(0, 1, (40, 2)), step=1)
    buf.turn_over(10)
    for step in range(10, 25):
        late = step % 5 == 0  # now and then a row stamped before the turnover: stale at once
        buf.add(rng.uniform(0, 1, (int(rng.integers(1, 5)), 2)), step=5 if late else step)
        mask = buf._steps[: len(buf)] < 10
        assert buf.stale == int(mask.sum()) > 0
        assert not mask[: buf._stale_cursor].any(), "no stale slot below the cursor"
    # more rows than stale ones in one go: the last of them fill free slots
    held = len(buf)
    n = buf.stale + 10
    far = np.column_stack([5 + 0.1 * np.arange(n), np.zeros(n)])  # none supersedes another
    buf.add(far, step=30)
    assert buf.trusted_from is None and buf.stale == 0, "every stale row replaced"
    assert len(buf) == held + 10


def test_a_surprise_is_a_jump_beyond_the_floor_once():
    from nico_life.skills.tools.surprise import BASELINE, WINDOW, Surprise

    rng = np.random.default_rng(2)
    s = Surprise(floor=0.5)
    s.observe(rng.gamma(4.0, 0.03, 5 * BASELINE))  # ~0.1 cm, heavy-ish tail
    assert not s.surprised()
    s.observe(rng.gamma(4.0, 0.03, WINDOW) + 1.5)
    assert s.surprised() and not s.surprised(), "noticed once; then the history starts over"
    quiet = Surprise(floor=5.0)
    quiet.observe(np.r_[np.full(BASELINE, 0.1), np.full(WINDOW, 1.0)])
    assert not quiet.surprised(), "ten times, but within the floor"


FROZEN = TINY.replace("experience_capacity: 2000", "experience_capacity: 2000\nlearning: false")


def test_a_frozen_agent_reaches_and_probes_but_learns_nothing(tmp_path):
    from nico_life.agent import Agent
    from nico_life.scenario import parse_scenario
    from nico_life.store import MemoryStore

    sc = parse_scenario(FROZEN)
    assert sc.learning is False and parse_scenario(TINY).learning is True
    with MemoryStore.create(tmp_path / "f.db", scenario=sc.text, seed=sc.seed) as store:
        agent = Agent(sc, store)
        try:
            agent.bootstrap()
            learnt = agent.digest()
            rows = {s.name: len(s.memory) for s in agent.skills}
            summaries = [agent.run_step() for _ in range(9)]  # the lock at step 8 too
            assert agent.digest() == learnt, "nothing learnt"
            assert {s.name: len(s.memory) for s in agent.skills} == rows, "nothing remembered"
            assert all(np.isfinite(s.median_cm) for s in summaries), "it reaches every step"
            agent.checkpoint()
        finally:
            agent.close()
    s = stats_json(tmp_path / "f.db")
    assert [p["step"] for p in s["probe"]] == [0, 4, 8], "and probes"


# the simulator's learner: its turnover at the change's step needs the rows babbling gives it
# (a senses learner senses its arm through its put-downs: test_senses's recovery test)
ADAPTS = """\
name: adapts
seed: 2
steps: 40
checkpoint_every: 10
workspace: table
world: paper
method: local
bootstrap: {gaze_iterations: 150, arm_iterations: 150, eye_hand_iterations: 150, epochs: 10}
schedule:
  babble: {gaze: 1, arm: 3, eye_hand: 1}
  replay_epochs: 1
  reach_attempts: 5
experience_capacity: 3000
probe: {every: 10, targets: 30}
events:
  - at: 10
    encoder_offset: {joint: r_elbow_y, degrees: 12}
"""


def test_after_a_change_the_learner_beats_the_frozen_baseline(tmp_path):
    probes, turnovers = {}, {}
    for learning in ("true", "false"):
        path = tmp_path / f"{learning}.yaml"
        path.write_text(ADAPTS + f"learning: {learning}\n")
        out = cli("run", path, "--db", tmp_path / f"{learning}.db", "--quiet")
        assert out.returncode == 0, out.stderr
        s = stats_json(tmp_path / f"{learning}.db")
        probes[learning] = {p["step"]: p["success_rate"] for p in s["probe"]}
        turnovers[learning] = [(t["skill"], t["step"]) for t in s["turnovers"]]
    assert ("arm", 10) in turnovers["true"] and not turnovers["false"], turnovers
    learnt, frozen = probes["true"], probes["false"]
    # the probe of step 10 runs before step 10's event
    assert frozen[20] < 0.5 * frozen[10], ("the change costs the frozen model most of its "
                                           "reaches", frozen)
    assert learnt[40] > frozen[40] + 0.25 and learnt[40] > learnt[20], (learnt, frozen)
