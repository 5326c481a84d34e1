"""The learner's boundary (issue 37): under ``sensing: senses`` no learning path reads the
simulator's truth; the eyes locate the hand, touch decides, the body schema is a prior."""

import sys

import numpy as np
import pytest

from conftest import TINY, cli, one_error_line, run_and_stop_after, stats_json

from nico_life.agent.replica import replica
from nico_life.body import HEAD, RIGHT_ARM, NicoBody, schema
from nico_life.senses import Senses
from nico_life.skills.arm import REST_POSE
from nico_life.skills.base import World
from nico_life.skills.tools.perception import Eye
from nico_life.skills.tools.sight import seen_ball_cm
from nico_life.skills.tools.workspace import PosePool, centring_head_angles, sample_arm_configs

TRUTH = ("hand_position_cm", "ball_position_cm", "point_cm", "camera_pose", "locked",
         "reach_limits")
# who may read the truth: the world's acts and the scorer (and the body itself)
ALLOWED = ("nico_life.senses", "nico_life.body.", "nico_life.skills.tools.trial",
           "nico_life.skills.tools.reachability", "nico_life.agent.probe", "nico_life.events.")


class TruthRead(AssertionError):
    """A learning path read the simulator's truth."""


@pytest.fixture
def tripwire(monkeypatch):
    """Every truth accessor of the body raises when a module outside :data:`ALLOWED` calls it;
    yields the list of (accessor, caller) reads that were let through."""
    seen = []
    for name in TRUTH:
        original = getattr(NicoBody, name)

        def guarded(self, *a, __original=original, __name=name, **kw):
            caller = sys._getframe(1).f_globals.get("__name__", "?")
            if not caller.startswith(ALLOWED) and caller.startswith("nico_life"):
                raise TruthRead(f"{caller} read NicoBody.{__name}")
            seen.append((__name, caller))
            return __original(self, *a, **kw)

        monkeypatch.setattr(NicoBody, name, guarded)
    return seen


def _agent_steps(text: str, tmp_path, steps: int = 3) -> None:
    from nico_life.agent import Agent
    from nico_life.scenario import parse_scenario
    from nico_life.store import MemoryStore

    sc = parse_scenario(text)
    with MemoryStore.create(tmp_path / "m.db", scenario=sc.text, seed=sc.seed) as store:
        agent = Agent(sc, store)
        try:
            agent.bootstrap()
            for _ in range(steps):
                agent.run_step()
        finally:
            agent.close()


SMALL = TINY.replace("gaze_iterations: 40, arm_iterations: 40, eye_hand_iterations: 40",
                     "gaze_iterations: 30, arm_iterations: 30, eye_hand_iterations: 30")


@pytest.mark.parametrize("method", ["local", "maps-stereo"])
def test_no_learning_path_reads_the_truth(tripwire, tmp_path, method):
    """A bootstrap and lifelong steps (practice, reaches, learning, a probe) under senses: only
    the world's acts and the scorer read the truth."""
    _agent_steps(SMALL.replace("method: local", f"method: {method}"), tmp_path)
    callers = {c for _, c in tripwire}
    assert "nico_life.skills.tools.trial" in callers  # the scorer did score
    assert not any(c.startswith("nico_life.skills.") and not c.endswith(("trial", "reachability"))
                   for c in callers)


def test_the_tripwire_catches_the_simulators_learner(tripwire, tmp_path):
    """The same agent with sensing: simulator reads the hand from its skills: the test above
    can fail."""
    with pytest.raises(TruthRead, match=r"nico_life\.skills\.\w+ read NicoBody\.\w+"):
        _agent_steps(SMALL.replace("sensing: senses ", "sensing: simulator "),
                     tmp_path, steps=0)


def test_senses_hand_no_truth():
    with NicoBody(seed=0) as body:
        senses = Senses(body)
        for name in TRUTH + ("model", "data", "changes", "body"):
            assert not hasattr(senses, name), name
        assert isinstance(Eye(senses, rng=np.random.default_rng(0)).look(), (np.ndarray, type(None)))


def test_the_schema_is_the_simulators_body_as_built():
    """Before any change the URDF's forward kinematics and cameras are the simulator's."""
    with NicoBody(seed=0) as body:
        rng = np.random.default_rng(3)
        for _ in range(5):
            body.move_to({**body.random_angles(RIGHT_ARM, rng=rng), **body.random_angles(HEAD, rng=rng)})
            assert np.abs(schema.hand_cm(body.angles_of(RIGHT_ARM)) - body.hand_position_cm()).max() < 1e-6
            centre, _ = schema.eye_rays(body.angles_of(HEAD), {"right": (0, 0)})["right"]
            assert np.linalg.norm(centre - body.camera_pose()[0]) < 0.01
        body.set_encoder_offset("r_elbow_y", 6.0)  # an offset moves the schema's hand, not the hand
        gap = np.linalg.norm(schema.hand_cm(body.angles_of(RIGHT_ARM)) - body.hand_position_cm())
        assert 1.5 < gap < 4.0


def test_the_schema_refits_to_what_the_eyes_see():
    """The schema refitted to the hands the eyes would see (the simulator's, with 0.2 cm of
    sighting noise) of postures on the table: a held tool's tip and an encoder offset are found,
    and the refit generalises to postures all over the free workspace (the arm's prior after a
    surprise: :meth:`~nico_life.skills.arm.ArmSkill.after_surprise`)."""
    rng = np.random.default_rng(5)
    table, _, _ = sample_arm_configs(rng, 150, "table")
    free, _, _ = sample_arm_configs(rng, 200, "free")
    with NicoBody(seed=0) as body:
        for change in ("tool", "encoder", "none"):
            if change == "tool":
                body.set_tool(10.0)
            elif change == "encoder":
                body.set_tool(0.0)
                body.set_encoder_offset("r_elbow_y", 6.0)
            else:
                body.set_encoder_offset("r_elbow_y", 0.0)

            def seen(poses):  # (readings, the hand) at each commanded posture
                q, h = [], []
                for pose in poses:
                    body.move_to(dict(zip(RIGHT_ARM, pose)))
                    q.append(body.angles_of(RIGHT_ARM))
                    h.append(body.hand_position_cm())
                return np.array(q), np.array(h)

            q, hands = seen(table)
            fit = schema.fit_hand(q, hands + rng.normal(0.0, 0.2, hands.shape))
            assert fit.residual_cm < 0.4, (change, fit)
            q_free, hands_free = seen(free)
            miss = np.linalg.norm(fit.hand_cm(q_free) - hands_free, axis=1)
            urdf = np.linalg.norm(schema.hand_cm(q_free) - hands_free, axis=1)
            print(change, fit, np.median(miss), np.median(urdf))
            assert np.median(miss) < 0.3 and np.percentile(miss, 90) < 0.8, (change, fit)
            if change != "none":
                assert np.median(urdf) > 2.0  # the URDF's own schema is off by the change


def _world(body, workspace="table"):
    senses = Senses(body)
    rng = np.random.default_rng(1)
    return World(senses, Eye(senses, rng=rng), rng, workspace, sensing="senses")


def test_the_eyes_locate_the_ball_and_the_held_hand():
    """Two eyes triangulate a whole ball to a few millimetres and a ball held in the hand (the
    grasp point) to under a centimetre at the median; the figures are the note's."""
    with NicoBody(seed=0, table=False) as body:
        world = _world(body, "free")
        q, hands, heads = sample_arm_configs(np.random.default_rng(5), 60, "free")
        whole, held, placed = [], [], 0
        for qi, hand, head in zip(q, hands, heads):
            body.move_to({**dict(zip(RIGHT_ARM, qi)), **dict(zip(HEAD, head))})
            body.place_ball_in_hand()
            seen = world.holding_hand_cm(eyes=2)
            if seen is not None:
                held.append(np.linalg.norm(seen - body.hand_position_cm()))
            body.place_ball(hand)
            body.move_to(REST_POSE)
            seen = seen_ball_cm(world, eyes=2, fresh=True)
            placed += seen is not None
            if seen is not None:
                whole.append(np.linalg.norm(seen - hand))
        assert placed >= 55 and np.median(whole) < 0.4 and np.percentile(whole, 90) < 0.8
        assert len(held) >= 20 and np.median(held) < 0.6 and np.percentile(held, 90) < 1.5


def test_a_hidden_hand_gives_no_row():
    """The hand out of view (hanging at rest, the head turned away) is not placed; one eye
    places no held ball; the arm's practice then records nothing of that motion."""
    with NicoBody(seed=0) as body:
        world = _world(body)
        body.move_to({**REST_POSE, "head_z": 60.0, "head_y": 20.0})
        body.place_ball_in_hand()
        assert world.holding_hand_cm(eyes=2) is None
        body.move_to({"r_shoulder_z": 0.0, "r_shoulder_y": 60.0, "r_arm_x": 0.0,
                      "r_elbow_y": -60.0, "head_z": 0.0, "head_y": -20.0})
        assert seen_ball_cm(world, eyes=1, fresh=True) is None  # one eye: no depth in the air
        body.let_go_ball()  # let go in free space: one eye still has no plane to put it on
        assert _world(body, "free").resting_ball_cm(eyes=1, released_deg=np.zeros(4),
                               fresh=True) is None


def test_touch_from_contacts():
    with NicoBody(seed=0) as body:
        senses = Senses(body)
        pose = sample_arm_configs(np.random.default_rng(2), 1, "table")[0][0]
        body.move_to(dict(zip(RIGHT_ARM, pose)))
        hand = body.hand_position_cm()
        body.place_ball(hand)
        assert senses.touching_ball() and not senses.ball_in_hand
        body.place_ball(hand + (0, 0, 8.0))
        assert not senses.touching_ball()
        assert senses.grasp_ball() is False  # nothing to grasp
        body.place_ball(hand)
        assert senses.grasp_ball() and senses.ball_in_hand
        assert senses.ball_on_table()  # the table pose holds it at the table's height
        body.move_to({"r_shoulder_y": pose[1] + 15.0})  # lifted off the table
        assert not senses.ball_on_table()
        senses.release_ball()
        assert not senses.ball_in_hand


@pytest.mark.parametrize("text, field, line", [
    ("sensing: eyes\n", "sensing", 2),
    ("sensing: senses\nschedule: {corrective: true}\n", "schedule.corrective", 3),
    ("world: paper\nsensing: senses\nworkspace: free\nmethod: local\n", "method", 5),
    ("sensing: senses\nworkspace: free\nmethod: local\n", "method", 4),  # the world's refusal
])
def test_sensing_is_checked(tmp_path, text, field, line):
    path = tmp_path / "bad.yaml"
    path.write_text("name: bad\nseed: 1\nsteps: 2\n".replace("steps: 2\n", "steps: 2\n") + text)
    out = cli("scenario", "validate", path)
    assert out.returncode == 2
    error = one_error_line(out.stderr)
    assert f"bad.yaml:{line + 2}: {field}:" in error, error


def test_old_memories_keep_the_simulator(tmp_path):
    """A scenario without sensing senses; a memory whose state predates the field goes on with
    the simulator and the local readout (what it was made with)."""
    from nico_life.agent.state import stored_scenario
    from nico_life.scenario import parse_scenario
    from nico_life.store import MemoryStore

    text = "name: x\nseed: 1\nsteps: 4\n"
    sc = parse_scenario(text)
    assert (sc.sensing, sc.method) == ("senses", "maps-stereo")
    with MemoryStore.create(tmp_path / "old.db", scenario=text, seed=1) as store:
        store.checkpoint(0, state={"next_step": 1})
        assert (stored_scenario(store).sensing, stored_scenario(store).method) == ("simulator", "local")
    with MemoryStore.create(tmp_path / "new.db", scenario=text, seed=1) as store:
        store.checkpoint(0, state={"next_step": 1, "sensing": "senses", "method": "maps-stereo"})
        assert stored_scenario(store).sensing == "senses"


RECOVERS = """\
name: recovers
seed: 4
steps: 61
checkpoint_every: 30
workspace: table
method: maps-stereo
experience_capacity: 0
bootstrap: {gaze_iterations: 100, arm_iterations: 100, eye_hand_iterations: 100, epochs: 10}
schedule:
  babble: {gaze: 1, arm: 5, eye_hand: 2}
  replay_epochs: 1
  reach_attempts: 5
probe: {every: 30, targets: 30}
snapshots: {every: 0}
events:
  - at: 12
    encoder_offset: {joint: r_elbow_y, degrees: 6}
"""


@pytest.mark.slow
def test_an_encoder_offset_is_recovered_through_the_eyes(tmp_path):
    """Under senses the eyes see where the hand puts the ball, and the arm relearns: its error
    0.28 cm 18 steps after the offset, 0.27 after 48, with this small bootstrap (the schema
    refitted to the seen rows after the surprise; 1.46 and 0.93 before the refit); with the hand
    placed by forward kinematics of the readings (schema) the arm stays off by the offset
    (2.38, 2.42): the recovery is the eyes'."""
    probe = {}
    for sensing in ("senses", "schema"):
        path = tmp_path / f"{sensing}.yaml"
        path.write_text(RECOVERS.replace("method: maps-stereo", f"method: maps-stereo\nsensing: {sensing}"))
        out = cli("run", path, "--db", tmp_path / f"{sensing}.db", "--quiet")
        assert out.returncode == 0, out.stderr
        probe[sensing] = {p["step"]: p for p in stats_json(tmp_path / f"{sensing}.db")["probe"]}
    senses, schema_ = probe["senses"], probe["schema"]
    print({k: {s: (round(p["arm_cm"], 2), p["success_1cm_rate"]) for s, p in v.items()}
           for k, v in probe.items()})
    # the schema never sees the offset; the eyes do, and the arm's error falls (the schema's
    # probe within 1 cm recovers some too: its eye-hand map learns views of balls put where the
    # wrong schema says, and its estimate drifts by the offset; the arm's error tells them apart)
    assert schema_[60]["arm_cm"] > 2.0 and schema_[60]["arm_cm"] > 0.95 * schema_[30]["arm_cm"]
    assert senses[30]["arm_cm"] < 0.25 * schema_[30]["arm_cm"], (senses, schema_)
    assert senses[60]["arm_cm"] < 0.25 * schema_[60]["arm_cm"], (senses, schema_)
    assert senses[60]["arm_cm"] < 1.25 * senses[0]["arm_cm"], (senses, schema_)  # as good as before
    fit = stats_json(tmp_path / "senses.db")["schema_fit"]  # what stats says of the refit
    assert fit["used"] and fit["residual_cm"] < 0.5 and fit["step"] > 12, fit
    assert "the arm's schema refitted to the eyes at step" in cli("stats", tmp_path / "senses.db").stdout
    assert stats_json(tmp_path / "schema.db")["schema_fit"] is None or \
        abs(stats_json(tmp_path / "schema.db")["schema_fit"]["zeros_deg"][3]) < 0.5
    # stopped at the checkpoint of step 30, between two refits of the schema (its rows since the
    # last one are in the checkpoint), and resumed: the memory of the run that went on
    killed = tmp_path / "killed.db"
    run_and_stop_after(tmp_path / "senses.yaml", killed, step=30)
    with replica(killed) as agent:
        assert agent.step >= 30 and agent.skills.arm.schema_fit is not None
        assert agent.skills.arm.get_state()["since_surprise"]  # a refit under way
    assert cli("resume", killed, "--quiet").returncode == 0
    assert stats_json(killed)["digest"] == stats_json(tmp_path / "senses.db")["digest"]


def test_a_turned_eye_is_refitted_as_the_eyes_frame_not_the_arms_chain():
    """An eye turned in its mount bends where two eyes place the hand (3-4 cm, unevenly): no
    joint zero or reaching point explains it, a quadratic map of the URDF's hand does, to under
    a centimetre over the whole table (:func:`~nico_life.body.schema.fit_seen`, the chain arm's
    prior for it)."""
    rng = np.random.default_rng(8)
    q_all, _, _ = sample_arm_configs(rng, 60, "table")
    with NicoBody(seed=0) as body:
        world = _world(body)
        body.set_camera_offset("right", yaw_deg=2.0, pitch_deg=1.0)
        q, seen = [], []
        for pose in q_all:
            body.move_to(dict(zip(RIGHT_ARM, pose)))
            at = body.angles_of(RIGHT_ARM)
            body.place_ball(body.hand_position_cm())
            head, _ = centring_head_angles(schema.hand_cm(at)[None])
            body.move_to({**REST_POSE, **dict(zip(HEAD, np.clip(head[0], -40, 20)))})
            where = seen_ball_cm(world, eyes=2, fresh=True, whole=True)
            if where is not None:
                q.append(at)
                seen.append(where)
    q, seen = np.array(q), np.array(seen)
    assert len(q) >= 40
    shift = np.linalg.norm(seen - schema.hand_cm(q), axis=1)
    assert np.median(shift) > 2.0, "the turned eye places the hand centimetres off"
    for n in (15, 40):  # over the whole table (a run's rows since a change lie nearer: 0.2-0.3)
        chain = schema.fit_hand(q[:n], seen[:n])
        fit = schema.fit_seen(q[:n], seen[:n])
        held_out = np.linalg.norm(fit.hand_cm(q[n:]) - seen[n:], axis=1)
        assert chain.residual_cm > 2.0 and fit.residual_cm < 1.0, (n, chain, fit)
        assert np.median(held_out) < 1.0 < np.median(shift) / 2, n
    assert schema.fit_seen(q, schema.hand_cm(q)).residual_cm < 1e-6, "no change: the identity"


def test_the_chain_arm_falls_back_on_its_schema_refitted_after_a_surprise():
    """A chain arm's fit over every row, after a surprise under a sensing: the seen rows of a
    held tool refit the schema (ten), and its hand at every remembered posture joins the fit (the
    rows from before, corrected), so the arm reaches with the tool at once; state round trip."""
    from types import SimpleNamespace

    from nico_life.body.kinematics import tool_tip_in_palm
    from nico_life.skills.arm import CHAIN_FIRST_RECALIBRATION_ROWS as FIRST, ArmSkill
    from nico_life.skills.tools.readouts import readout_named

    tool = schema.SchemaFit((0.0,) * 4, tool_tip_in_palm(10.0), 0.0)
    q, _, _ = sample_arm_configs(np.random.default_rng(9), 240, "table")
    targets_q, _, _ = sample_arm_configs(np.random.default_rng(10), 40, "table")
    targets = tool.hand_cm(targets_q)  # what the tool's tip reaches
    noise = np.random.default_rng(11).normal(0.0, 0.2, (FIRST, 3))

    def arm_after_the_tool(*, prior: bool) -> ArmSkill:
        arm = ArmSkill(rng=np.random.default_rng(0), epochs=1,
                       readout=readout_named("chain-stereo"))
        arm.learn_in(senses_only=True)
        arm.learn(arm.layout.join(hand_cm=schema.hand_cm(q[:200]), arm_deg=q[:200]))
        arm.memory.step = 1
        arm.memory.turn_over(1)
        if prior:
            arm.after_surprise(SimpleNamespace(reports_hand=False))
        new = q[200:200 + FIRST]
        arm.learn(arm.layout.join(hand_cm=tool.hand_cm(new) + noise, arm_deg=new))
        return arm

    def miss(arm):
        reached = np.array([arm.command(t) for t in targets])
        return np.median(np.linalg.norm(tool.hand_cm(reached) - targets, axis=1))

    arm = arm_after_the_tool(prior=True)
    fit = arm.prior_fit()
    assert isinstance(fit, schema.SchemaFit) and fit.residual_cm < 0.5
    assert np.linalg.norm(np.subtract(fit.tip_in_palm_m, tool.tip_in_palm_m)) < 0.015  # m
    without = arm_after_the_tool(prior=False)
    assert without.prior_fit() is None
    assert miss(arm) < 0.5 and miss(without) > 2 * miss(arm), (miss(arm), miss(without))
    again = ArmSkill(rng=np.random.default_rng(0), epochs=1, readout=readout_named("chain-stereo"))
    again.memory.add(arm.memory.rows)
    again.set_state(arm.get_state())
    assert again.prior_fit() == fit


def test_stats_says_which_refit_the_chain_arm_reads():
    from rich.console import Console

    from nico_life.cli.stats_cmd import _print_schema_fit

    fit = {"zeros_deg": [0.5, -6.8, -9.7, -0.2], "tip_in_palm_m": [-0.01, 0.09, -0.08],
           "residual_cm": 3.43, "step": 65, "used": False}
    lines = {}
    for name, report in {
            "eye": {"schema_fit": fit, "seen_fit": {"residual_cm": 0.31, "used": True},
                    "learner": {"method": "chain-stereo"}},
            "tool": {"schema_fit": dict(fit, residual_cm=0.2, used=True),
                     "learner": {"method": "chain-stereo"}},
            "maps": {"schema_fit": dict(fit, residual_cm=0.2, used=True),
                     "learner": {"method": "maps-stereo"}}}.items():
        console = Console(record=True, width=400)
        _print_schema_fit(console, report)
        lines[name] = console.export_text()
    assert "the eyes' frame refitted instead misses them by 0.31 cm: the arm's fit reads it" \
        in lines["eye"] and "by 3.43 cm: not used" in lines["eye"]
    assert lines["tool"].strip().endswith("by 0.20 cm: the arm's fit reads it")
    assert lines["maps"].strip().endswith("folded into the arm's models")
