"""Two worlds (issue 50): ``world: paper | nico`` sets the sensing; a field set alone overrides
its world; NICO's world refuses, in one line, the readouts not fit for the senses and a start
from nothing to the readouts that cannot make one; the world object answers what skills ask."""

import numpy as np
import pytest

from conftest import cli, one_error_line, stats_json

from nico_life.scenario import parse_scenario
from nico_life.worlds import NICO_FROM_NOTHING

HEAD = "name: w\nseed: 1\nsteps: 2\n"
# the smallest run that shows the world in stats (a bootstrap of 20 iterations a stage)
SMALL = HEAD + """\
checkpoint_every: 1
bootstrap: {gaze_iterations: 20, arm_iterations: 20, eye_hand_iterations: 20, epochs: 2}
schedule:
  babble: {gaze: 1, arm: 1, eye_hand: 1}
  reach_attempts: 1
experience_capacity: 500
probe: {every: 0, targets: 1}
snapshots: {every: 0}
"""


@pytest.mark.parametrize("text, world, sensing, method", [
    ("", "nico", "senses", "maps-stereo"),
    ("world: nico\n", "nico", "senses", "maps-stereo"),
    ("world: paper\n", "paper", "simulator", "maps-stereo"),
    ("world: paper\nsensing: senses\n", "paper", "senses", "maps-stereo"),  # one field alone
    ("world: nico\nsensing: schema\n", "nico", "schema", "maps-stereo"),
    ("world: paper\nmethod: local\n", "paper", "simulator", "local"),
])
def test_a_world_sets_the_sensing_and_a_field_alone_overrides_it(text, world, sensing, method):
    sc = parse_scenario(HEAD + text)
    assert (sc.world, sc.sensing, sc.method) == (world, sensing, method)


def test_a_start_from_nothing_in_nicos_world_is_the_agent_measured_to_make_one():
    sc = parse_scenario(HEAD + "bootstrap: none\n")
    assert sc.method == NICO_FROM_NOTHING["method"] == "chain-stereo"
    assert (sc.schedule.babble, sc.schedule.goals, sc.schedule.reach_attempts) == \
        ({"gaze": 1, "arm": 0, "eye_hand": 4}, "random", 1)
    # a field set alone stays; the paper's world keeps its defaults
    assert parse_scenario(HEAD + "bootstrap: none\nschedule: {goals: interest}\n").schedule.goals \
        == "interest"
    paper = parse_scenario(HEAD + "bootstrap: none\nworld: paper\n")
    assert (paper.method, paper.schedule.goals) == ("maps-stereo", "none")


def test_a_start_from_nothing_from_the_cli_runs_the_measured_agent(tmp_path):
    """``bootstrap: none`` alone, run from the CLI: the memory learnt with chain-stereo in
    NICO's world."""
    path = tmp_path / "nothing.yaml"
    path.write_text(HEAD + "checkpoint_every: 1\nbootstrap: none\nprobe: {every: 0, targets: 1}\n"
                    "snapshots: {every: 0}\n")
    run = cli("run", path, "--db", tmp_path / "m.db", "--quiet")
    assert run.returncode == 0, run.stderr
    learner = stats_json(tmp_path / "m.db")["learner"]
    assert (learner["world"], learner["method"]) == ("nico", "chain-stereo")


@pytest.mark.parametrize("text, line, needle", [
    ("method: local\n", 4, "local is not offered in NICO's world"),
    ("world: nico\nmethod: paper\n", 5, "paper is not offered in NICO's world"),
    ("method: maps\n", 4, "use maps-stereo (from nothing: chain-stereo), or world: paper"),
    ("method: chain-stereo\n", 4, "chain-stereo runs in NICO's world from nothing only"),
    ("bootstrap: none\nmethod: maps-stereo\n", 5, "maps-stereo does not reach from nothing"),
    ("world: moon\n", 4, "'moon' is not one of nico, paper"),
])
def test_nicos_world_refuses_in_one_line_naming_what_to_use(tmp_path, text, line, needle):
    path = tmp_path / "bad.yaml"
    path.write_text(HEAD + text)
    for command in (("scenario", "validate", path), ("run", path, "--db", tmp_path / "m.db")):
        out = cli(*command)
        assert out.returncode == 2, out.stderr
        error = one_error_line(out.stderr)
        assert f"bad.yaml:{line}:" in error and needle in error, error
        assert not (tmp_path / "m.db").exists()


def test_eval_takes_a_world_and_refuses_what_nicos_world_does_not_offer():
    out = cli("eval", "--world", "nico", "--method", "local", "--quick")
    assert out.returncode == 2
    assert "--method: local is not offered in NICO's world" in one_error_line(out.stderr)
    assert "--world paper" in out.stderr
    out = cli("eval", "--world", "mars")
    assert out.returncode == 2 and "--world: 'mars' is not one of" in one_error_line(out.stderr)


@pytest.mark.parametrize("world, alone, sensing", [("nico", "", "senses"),
                                                  ("paper", "", "simulator"),
                                                  ("paper", "sensing: senses\n", "senses")])
def test_stats_prints_the_world_a_memory_lived_in(tmp_path, world, alone, sensing):
    """From the CLI: a world sets the sensing, and a field set alone overrides it."""
    path = tmp_path / "s.yaml"
    path.write_text(SMALL + f"world: {world}\n" + alone)
    run = cli("run", path, "--db", tmp_path / "m.db", "--quiet")
    assert run.returncode == 0, run.stderr
    learner = stats_json(tmp_path / "m.db")["learner"]
    assert (learner["world"], learner["sensing"]) == (world, sensing)
    assert f"world: {world} (" in cli("stats", tmp_path / "m.db").stdout


def test_an_arm_that_knows_nothing_learns_from_the_ball_it_still_holds():
    """NICO's world from nothing with the arm's practice on: the eyes place the ball the hand
    still holds until the arm knows enough to put one down (before, every put-down of an arm
    that knew nothing missed the table and no arm row was ever learnt)."""
    from nico_life.body import schema
    from nico_life.skills.nico import build_nico

    with build_nico(seed=3, workspace="table", method="chain-stereo", epochs=1,
                    sensing="senses") as nico:
        skills, world = nico.skills, nico.world
        assert skills.arm.knows_nothing and not world.reports_hand
        rows = skills.practice.arm_practise(world, 6).rows
        assert len(rows) >= 3, len(rows)
        f = skills.arm.fields(rows)
        # the eyes' place of a held ball against the URDF's hand of the joints (exact here)
        miss = np.linalg.norm(f["hand_cm"] - schema.hand_cm(f["arm_deg"]), axis=1)
        assert np.median(miss) < 1.5, miss


def test_under_a_lock_the_senses_arm_keeps_the_schema_as_its_models_prior():
    """Every PRIOR_RENEW_ROWS arm rows learnt while a joint is stuck, NICO's world's maps arm
    folds the schema's hand at every motor neuron into its models; not without a stuck joint,
    not in the paper's world; the count since survives a checkpoint."""
    from nico_life.body import schema
    from nico_life.skills.arm import PRIOR_RENEW_ROWS, SCHEMA_PRIOR_WEIGHT, ArmSkill
    from nico_life.skills.tools.readouts import readout_named
    from nico_life.streams import Streams

    rng = np.random.default_rng(0)
    q = rng.uniform([-30, 10, -20, -60], [30, 60, 40, -10], (400, 4))
    rows = ArmSkill.layout.join(hand_cm=schema.hand_cm(q), arm_deg=q)

    def folds(senses_only: bool, locked: bool) -> list:
        arm = ArmSkill(rng=Streams(1), epochs=1, readout=readout_named("maps-stereo"))
        arm.learn_in(senses_only=senses_only)
        arm.learn(rows[:100])
        if locked:  # four clear commands the shoulder did not follow
            for k in range(4):
                arm.health.observe([0, 20, 0, -30], [10, 25 + k, 0, -30], [0, 25 + k, 0, -30])
        seen = []
        learn = arm.model.learn
        arm.model.learn = lambda X, Y, **kw: (seen.append(kw.get("weight")), learn(X, Y, **kw))
        arm.learn(rows[100:100 + PRIOR_RENEW_ROWS - 50])
        assert SCHEMA_PRIOR_WEIGHT not in seen  # not yet: fewer rows than PRIOR_RENEW_ROWS
        state = arm.get_state()
        again = ArmSkill(rng=Streams(1), epochs=1, readout=readout_named("maps-stereo"))
        again.set_state(state)
        assert again._rows_since_prior == arm._rows_since_prior
        arm.learn(rows[100 + PRIOR_RENEW_ROWS - 50:])
        return seen

    assert folds(senses_only=True, locked=True).count(SCHEMA_PRIOR_WEIGHT) == 1
    assert SCHEMA_PRIOR_WEIGHT not in folds(senses_only=True, locked=False)
    assert SCHEMA_PRIOR_WEIGHT not in folds(senses_only=False, locked=True)
