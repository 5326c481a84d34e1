"""A start from nothing: `bootstrap: none`, goal babbling by interest or random goals, and what
learning costs the robot (motions, and the robot's clock)."""

import json
import re
import signal
import subprocess
import time

import numpy as np
import pytest

from conftest import ROOT, cli, cmd, one_error_line, stats_json
from nico_life.body.mechanics import ROBOT_SPEED_DEG_S
from nico_life.scenario import ScenarioError, parse_scenario
from nico_life.skills.tools.interest import FLOOR, Interest

FROM_NOTHING = """\
name: from-nothing
seed: 3
steps: {steps}
checkpoint_every: 2
workspace: table
world: paper  # stereo is its readout
sensing: senses
method: stereo
bootstrap: none
schedule:
  babble: {{gaze: 1, arm: 0, eye_hand: 2}}
  goals: {goals}
  replay_epochs: 1
  reach_attempts: 1
probe: {{every: 4, targets: 8}}
snapshots: {{every: 0}}
"""


def test_interest_follows_learning_progress_as_computed_by_hand():
    goals = Interest((0.0, 0.0), (2.0, 1.0), (2, 1), window=2, random_share=0.2)
    assert goals.region_of((0.5, 0.5)) == 0 and goals.region_of((1.5, 0.2)) == 1
    assert goals.region_of((9.0, -3.0)) == 1, "outside the box: the nearest region"
    # never tried: both count as the most interesting, an even choice
    np.testing.assert_allclose(goals.probabilities(), [0.5, 0.5])
    for e in (4.0, 3.0, 2.0, 1.0):  # region 0 improves: (4 + 3) / 2 - (2 + 1) / 2 = 2
        goals.update((0.5, 0.5), e)
    for e in (1.0, 1.0, 1.0, 1.0, 1.0):  # region 1 does not (and keeps only 2 x window)
        goals.update((1.5, 0.5), e)
    assert goals.errors[1] == [1.0] * 4
    np.testing.assert_allclose(goals.progress(), [2.0, 0.0])
    total = 2.0 + FLOOR
    np.testing.assert_allclose(goals.probabilities(),
                               [0.1 + 0.8 * 2.0 / total, 0.1 + 0.8 * FLOOR / total])
    rng = np.random.default_rng(0)
    drawn = np.array([goals.choose(rng) for _ in range(2000)])
    share = np.mean(drawn[:, 0] < 1.0)
    assert abs(share - goals.probabilities()[0]) < 0.03
    assert np.all((drawn >= 0.0) & (drawn <= (2.0, 1.0)))
    # a region that got worse shows no progress (a swing between a miss and a failure would)
    for e in (1.0, 5.0):
        goals.update((1.5, 0.5), e)
    np.testing.assert_allclose(goals.progress()[1], 0.0)
    for e in (1.0, 1.0):  # ... and one that falls back from it does: (1 + 5) / 2 - 1 = 2
        goals.update((1.5, 0.5), e)
    np.testing.assert_allclose(goals.progress()[1], 2.0)
    restored = Interest((0.0, 0.0), (2.0, 1.0), (2, 1), window=2)
    restored.set_state(json.loads(json.dumps(goals.get_state())))
    assert restored.errors == goals.errors
    with pytest.raises(ValueError, match="another grid"):
        Interest((0.0,), (1.0,), (3,)).set_state(goals.get_state())


def test_random_goals_are_uniform_over_the_box():
    goals = Interest((0.0, 10.0), (1.0, 20.0), (2, 2), mode="random")
    for _ in range(8):
        goals.update((0.1, 11.0), 5.0)  # no interest is read
    drawn = np.array([goals.choose(np.random.default_rng(i)) for i in range(400)])
    assert abs(np.mean(drawn[:, 0] < 0.5) - 0.5) < 0.08
    assert abs(np.mean(drawn[:, 1] < 15.0) - 0.5) < 0.08


def test_bootstrap_none_and_goals_parse_and_bad_ones_name_the_line():
    sc = parse_scenario(FROM_NOTHING.format(steps=4, goals="interest"))
    assert sc.bootstrap.none and sc.schedule.goals == "interest"
    assert not parse_scenario(FROM_NOTHING.format(steps=4, goals="none").replace(
        "bootstrap: none", "bootstrap: {epochs: 5}")).bootstrap.none
    with pytest.raises(ScenarioError) as bad:
        parse_scenario(FROM_NOTHING.format(steps=4, goals="interest").replace(
            "bootstrap: none", "bootstrap: nothing"), source="s.yaml")
    assert bad.value.problems[0].startswith("s.yaml:9: bootstrap:") and "none" in \
        bad.value.problems[0]
    with pytest.raises(ScenarioError) as bad:
        parse_scenario(FROM_NOTHING.format(steps=4, goals="curious"), source="s.yaml")
    assert bad.value.problems[0].startswith("s.yaml:12: schedule.goals:")


def test_the_clock_runs_at_nicos_speed():
    from nico_life.body import NicoBody

    with NicoBody(seed=0) as body:
        start, before = body.clock_s, body.angles()["head_z"]
        body.move_to({"head_z": before + 30.0})
        moved = body.angles()["head_z"] - before
        assert abs(moved - 30.0) < 0.5
        assert body.clock_s - start == pytest.approx(abs(moved) / ROBOT_SPEED_DEG_S, rel=0.05)
        assert ROBOT_SPEED_DEG_S == 50.0  # NICO's examples' fraction 0.05 of pypot's 1000


def test_a_start_from_nothing_learns_counts_and_resumes_after_a_kill(tmp_path):
    steps = 40  # long enough that the run is still going when a checkpoint is seen
    scenario = tmp_path / "nothing.yaml"
    scenario.write_text(FROM_NOTHING.format(steps=steps, goals="interest"))
    ref = cli("run", scenario, "--db", tmp_path / "ref.db", "--quiet")
    assert ref.returncode == 0, ref.stderr
    s = stats_json(tmp_path / "ref.db")
    assert s["motions"]["bootstrap"] == 0 and s["motions"]["total"] > 10 * steps
    assert s["clock_s"]["bootstrap"] == 0 and s["clock_s"]["total"] > 0
    probes = s["probe"]
    assert [p["step"] for p in probes] == list(range(0, steps + 1, 4))
    assert probes[0]["success_rate"] == 0.0 and probes[0]["motions"] == 0, "nothing: no reach"
    assert all(a["motions"] < b["motions"] and a["clock_s"] < b["clock_s"]
               for a, b in zip(probes, probes[1:]))
    assert probes[-1]["success_rate"] > 0, "it learnt to reach some targets"
    assert s["maps"]["eye_hand_head"]["neurons"] > 0 and s["experience"]["eye_hand"] > 0
    shown = cli("stats", tmp_path / "ref.db")
    assert "the robot's clock:" in shown.stdout and "0 in the bootstrap" in shown.stdout
    for x in ("motions", "clock"):  # the probe plotted against what learning cost the robot
        plots = cli("report", tmp_path / "ref.db", "--out", tmp_path / x, "--x", x)
        assert plots.returncode == 0, plots.stderr
        assert (tmp_path / x / "probe.png").stat().st_size > 10_000
    bad = cli("report", tmp_path / "ref.db", "--out", tmp_path / "bad", "--x", "hours")
    assert bad.returncode == 2 and "--x" in one_error_line(bad.stderr)

    db = tmp_path / "killed.db"
    p = subprocess.Popen(cmd("run", scenario, "--db", db, "--quiet"), stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True)
    step = None
    while p.poll() is None and (step is None or step < 2):
        out = cli("stats", db, "--json") if db.exists() else None
        if out is not None and out.returncode == 0:
            step = json.loads(out.stdout)["step"]
        time.sleep(0.05)
    assert p.poll() is None, "the run ended before the kill: make it longer"
    p.send_signal(signal.SIGKILL)
    p.wait()
    assert stats_json(db)["step"] < steps
    resumed = cli("resume", db, "--quiet")
    assert resumed.returncode == 0, resumed.stderr
    final = stats_json(db)
    assert final["digest"] == s["digest"]
    assert final["probe"] == probes and final["motions"] == s["motions"]


def test_goals_need_a_valid_choice_from_the_cli(tmp_path):
    scenario = tmp_path / "bad.yaml"
    scenario.write_text(FROM_NOTHING.format(steps=4, goals="sometimes"))
    out = cli("run", scenario, "--db", tmp_path / "x.db")
    assert out.returncode == 2
    assert "schedule.goals" in one_error_line(out.stderr)
    assert not (tmp_path / "x.db").exists()


@pytest.mark.parametrize("sensing", ["simulator", "senses"])
def test_goal_babbling_practises_under_every_sensing_from_nothing(sensing):
    from nico_life.skills.nico import build_nico

    with build_nico(seed=2, workspace="table", method="stereo", epochs=1, sensing=sensing) as nico:
        skills, world = nico.skills, nico.world
        skills.explore("random", workspace="table")
        hand = skills.practise(skills.eye_hand, world, 2)
        assert len(hand.rows) == 0 and hand.cancelled == 2, "no gaze yet: no look can centre"
        gaze = skills.practise(skills.gaze, world, 3)
        assert len(gaze.rows) > 3 and sum(map(len, skills.goals.gaze_goals.errors)) == 3
        skills.gaze.learn(gaze.rows)
        before = nico.body.motions
        hand = skills.practise(skills.eye_hand, world, 3)
        assert nico.body.motions > before and len(hand.rows) + hand.cancelled == 3
        assert sum(map(len, skills.goals.hand_goals.errors)) == 3


def test_a_probe_changes_nothing_a_run_from_nothing_learns(tmp_path):
    """Restored from its state alone, the body's derived quantities were the present joints'
    where the run's were the last physics step's: a camera pose 4e-8 m away, a ball shown a pixel's
    edge elsewhere, and a run with probes learnt another memory than one without."""
    text = FROM_NOTHING.format(steps=8, goals="interest").replace("method: stereo",
                                                                   "method: chain-stereo")
    digests = []
    for every in (2, 0):
        scenario = tmp_path / f"probe{every}.yaml"
        scenario.write_text(text.replace("probe: {every: 4, targets: 8}",
                                         f"probe: {{every: {every}, targets: 8}}").replace(
            "seed: 3", "seed: 7"))
        out = cli("run", scenario, "--db", tmp_path / f"probe{every}.db", "--quiet")
        assert out.returncode == 0, out.stderr
        digests.append(stats_json(tmp_path / f"probe{every}.db")["digest"])
    assert digests[0] == digests[1]


def test_a_centring_gives_the_gaze_exact_samples_under_goal_babbling():
    from nico_life.body import HEAD
    from nico_life.skills.nico import build_nico
    from nico_life.skills.tools.perception import CENTRE_PX

    with build_nico(seed=2, workspace="table", method="chain-stereo", epochs=1,
                    sensing="senses") as nico:
        skills, world, body = nico.skills, nico.world, nico.body
        skills.explore("random", workspace="table")
        skills.gaze.learn(skills.practise(skills.gaze, world, 4).rows)
        with skills.learning_along() as along:
            pass
        assert set(along) == {"gaze"} and along["gaze"] == [], "nothing centred: no rows"
        kept = []
        for change in ((12.0, -8.0), (-15.0, 6.0)):
            world.show_ball(40.0)
            start = body.angles_of(HEAD) + change
            body.move_to(dict(zip(HEAD, start)))
            with skills.learning_along() as along:
                assert skills.gaze.centre(world) is not None
            rows = skills.gaze.fields(np.vstack(along["gaze"]))
            assert len(rows["ball_px"]) >= 1
            body.move_to(dict(zip(HEAD, start + rows["head_change_deg"][0])))
            kept.append(np.linalg.norm(nico.eye.look() - CENTRE_PX))
        assert max(kept) < 1.0, "the first look's change centres the ball (within a pixel)"
        plain = build_nico(seed=2, workspace="table", method="chain-stereo", epochs=1,
                           sensing="senses")
        with plain, plain.skills.learning_along() as along:
            assert along == {}, "the paper's curriculum learns from its babbling only"


def test_a_start_from_nothing_refits_its_schema_to_a_held_tool_from_the_cli(tmp_path):
    """The shipped start from nothing handed a 10 cm stick at step 40: the arm's surprise turns
    its memory over, its schema refitted to the rows since finds the stick's tip, and the chain
    fit reads it (``stats`` and ``stats --json``)."""
    from nico_life.body.kinematics import GRASP_IN_PALM, tool_tip_in_palm

    text = (ROOT / "scenarios" / "from_nothing.yaml").read_text()
    text = re.sub(r"(?m)^steps: .*$", "steps: 46", text)
    text = re.sub(r"(?m)^probe: .*$", "probe: {every: 0, targets: 50}", text)
    scenario = tmp_path / "tool.yaml"
    scenario.write_text(text + "events:\n  - at: 40\n    tool: {length_cm: 10}\n")
    out = cli("run", scenario, "--db", tmp_path / "tool.db", "--quiet")
    assert out.returncode == 0, out.stderr
    s = stats_json(tmp_path / "tool.db")
    assert [t["skill"] for t in s["turnovers"] if t["step"] >= 40] == ["arm"]
    fit = s["schema_fit"]
    assert fit["used"] and fit["step"] > 40 and s["seen_fit"] is None
    tip = np.subtract(fit["tip_in_palm_m"], GRASP_IN_PALM)
    assert np.linalg.norm(np.subtract(fit["tip_in_palm_m"], tool_tip_in_palm(10.0))) < 0.015
    assert 0.085 < np.linalg.norm(tip) < 0.115  # m: the stick's 10 cm
    shown = cli("stats", tmp_path / "tool.db").stdout
    assert "the arm's fit reads it" in " ".join(shown.split())


def test_the_saccade_rows_do_not_teach_the_gaze_its_own_bias():
    """A gaze whose answer at the image centre is off by a bias (a real NICO's early rows can
    leave one) still centres the ball, a little short; the first row its centring keeps must say
    the change that centred the ball, as the same gaze without the bias says it, not that change
    plus the bias (the rows would teach it the bias again)."""
    from nico_life.skills.nico import build_nico
    from nico_life.skills.tools.urdf_fits import UrdfGaze

    bias = np.array([0.4, -0.3])  # degrees: within the centring's tolerance of the centre
    pinhole = UrdfGaze()
    with build_nico(seed=0, workspace="table", method="urdf", epochs=1, sensing="senses") as nico:
        gaze, world, body = nico.skills.gaze, nico.world, nico.body
        for target in ([30.0, -12.0, 80.0], [38.0, 4.0, 80.0], [26.0, -25.0, 80.0]):
            body.place_ball(target)
            body.move_to({"head_z": 0.0, "head_y": 10.0})
            first = {}
            for name, off in (("clean", 0.0), ("biased", bias)):
                gaze.command = lambda s, off=off: pinhole(np.asarray(s))[0] + off
                with body.kept(), gaze.learning_from_saccades() as kept:
                    assert gaze.centre(world) is not None
                first[name] = gaze.fields(np.vstack(kept))["head_change_deg"][0]
            assert np.abs(first["biased"] - first["clean"]).max() < 0.5 * np.abs(bias).max()
