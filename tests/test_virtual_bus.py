"""The physical backend over the virtual bus: the real wire protocol (dynamixel-sdk on a
pseudo-terminal) with the MuJoCo NICO behind it. Its servos against the simulator's joints,
limits, faults, SIGTERM and the watchdog (torque off, the memory resumable to the digest it would
have had), the CLI run without truth, and the calibration."""

import json
import signal
import subprocess
import time

import numpy as np
import pytest

from conftest import cli, cmd, one_error_line, stats_json

# the tiny scenario, smaller: two checkpoints, a probe each
BUS_TINY = """\
name: bus-tiny
seed: 5
steps: 8
checkpoint_every: 4
workspace: table
world: paper  # local is its readout
sensing: senses
method: local
bootstrap: {gaze_iterations: 30, arm_iterations: 30, eye_hand_iterations: 30, epochs: 3}
schedule:
  babble: {gaze: 1, arm: 2, eye_hand: 1}
  replay_epochs: 1
  reach_attempts: 2
experience_capacity: 1000
probe: {every: 4, targets: 6}
"""


class Bus:
    """A ``nico-life virtual-bus`` process: its port and side channel."""

    def __init__(self, *args):
        self.proc = subprocess.Popen(cmd("virtual-bus", *args), stdout=subprocess.PIPE,
                                     stderr=subprocess.PIPE, text=True)
        first = self.proc.stdout.readline()
        assert first.startswith("port: "), first + self.proc.stderr.read()
        self.port = first.split()[1]
        from nico_life.physical.rpc import RpcClient, lookup

        self.client = RpcClient(lookup(self.port)["url"])

    def torque(self) -> dict:
        return self.client.call("bus", "torque")

    def stop(self) -> None:
        self.client.close()
        self.proc.send_signal(signal.SIGTERM)
        self.proc.wait(timeout=30)


@pytest.fixture
def bus():
    b = Bus("--seed", "5")
    yield b
    b.stop()


def _connect(port, **kw):
    from nico_life.physical import connect

    return connect(port, seed=1, **kw)


def test_the_servos_are_the_simulated_joints_and_commands_are_clipped(bus):
    nico = _connect(bus.port)
    try:
        robot, truth = nico.body, nico.truth
        got = robot.move_to({"r_shoulder_y": 40.0, "r_elbow_y": -50.0, "head_z": 10.0})
        sim = truth.angles()
        for joint in robot.JOINTS:  # the encoder is the joint's, in the servo's units
            assert abs(got[joint] - sim[joint]) <= 0.088, joint
        assert got["r_shoulder_y"] == pytest.approx(40.0, abs=0.6)
        assert all(t for t in bus.torque().values())  # a goal turns the torque on
        # r_elbow_y's range ends at 0: +30 is clipped before it leaves
        got = robot.move_to({"r_elbow_y": 30.0})
        assert got["r_elbow_y"] == pytest.approx(0.0, abs=0.6)
        assert truth.angles()["r_elbow_y"] <= 0.3
        assert robot.moves == 2 and robot.motions == 2 and robot.clock_us > 0
        image = robot.render_eye(width=80, height=60)
        assert image.shape == (60, 80, 3) and image.dtype == np.uint8
        # an encoder offset set in the world reads through the wire
        truth.set_encoder_offset("head_z", 5.0)
        assert robot.angles()["head_z"] == pytest.approx(got["head_z"] + 5.0, abs=0.1)
        with pytest.raises(ValueError, match="unknown joint 'r_wrist'"):
            robot.move_to({"r_wrist": 1.0})
    finally:
        nico.close()
    assert not any(bus.torque().values())  # closed: torque off


@pytest.mark.parametrize("kind,status", [("silent", 20), ("checksum", 21), ("overload", 22)])
def test_a_servo_fault_is_named_and_turns_the_torque_off(bus, kind, status):
    from nico_life.physical import BusFault

    nico = _connect(bus.port, watchdog_s=None)
    try:
        nico.body.move_to({"r_shoulder_z": 10.0})
        bus.client.call("bus", "set_fault", f"{kind}:21")
        with pytest.raises(BusFault) as caught:
            nico.body.move_to({"r_shoulder_z": 20.0})
        assert caught.value.exit_status == status and caught.value.id == 21
        assert "servo 21 (r_shoulder_z)" in str(caught.value) and "torque off" in str(caught.value)
        assert not any(bus.torque().values())
    finally:
        nico.close()


def test_a_joint_that_does_not_arrive_is_reported_and_held_never_pushed(bus, caplog):
    from nico_life.physical.protocol import Table

    nico = _connect(bus.port, speed_fraction=0.5)  # asks for 500 deg/s
    try:
        robot = nico.body
        assert robot.speed_deg_s == 100.0  # the table's cap
        nico.truth.lock_joint("r_shoulder_z", 0.0)
        with caplog.at_level("WARNING", logger="nico_life"):
            got = robot.move_to({"r_shoulder_z": 30.0, "r_elbow_y": -40.0})
        assert got["r_shoulder_z"] == pytest.approx(0.0, abs=0.3)
        assert "servo 21 (r_shoulder_z) did not arrive" in caplog.text
        assert robot.not_arrived == {"r_shoulder_z": 1}
        motor = robot.table.motors["r_shoulder_z"]
        # its goal is where it stands, not the 30 degrees it cannot reach
        assert robot.bus.read(21, Table.GOAL_POSITION) == motor.raw_of(got["r_shoulder_z"])
        assert robot.bus.read(21, Table.MOVING_SPEED) == motor.speed_raw(100.0)
    finally:
        nico.close()


def test_the_watchdog_waits_while_a_person_answers(bus):
    from nico_life.physical.experimenter import PersonAtTerminal

    nico = _connect(bus.port, watchdog_s=0.3)
    try:
        robot = nico.body
        robot.move_to({"head_z": 5.0})
        # a person who takes longer than the watchdog's time to put the ball out
        robot.experimenter = PersonAtTerminal(ask=lambda prompt: time.sleep(1.5) or "",
                                              say=lambda line: None)
        robot.present_ball(np.array([30.0, -10.0, 70.0]))
        assert all(bus.torque().values())  # still held: no exchange was due
        robot.move_to({"head_z": 0.0})
    finally:
        nico.close()


def test_a_missing_servo_fails_the_connection():
    from nico_life.physical import BusFault

    b = Bus("--seed", "5", "--fault", "missing:5")
    try:
        with pytest.raises(BusFault, match=r"servo 5 \(r_elbow_y\): does not answer a ping"):
            _connect(b.port)
    finally:
        b.stop()


def test_the_watchdog_turns_the_torque_off_when_the_process_stops_talking(bus):
    from nico_life.physical import BusFault

    nico = _connect(bus.port, watchdog_s=0.3)
    try:
        nico.body.move_to({"head_z": 5.0})
        assert all(bus.torque().values())
        time.sleep(1.5)
        assert not any(bus.torque().values())
        with pytest.raises(BusFault, match="watchdog") as caught:
            nico.body.move_to({"head_z": 0.0})
        assert caught.value.exit_status == 26
    finally:
        nico.close()


@pytest.fixture(scope="module")
def bus_reference(tmp_path_factory):
    """The uninterrupted run of BUS_TINY over a virtual bus, and its digest."""
    d = tmp_path_factory.mktemp("bus_ref")
    (d / "s.yaml").write_text(BUS_TINY)
    b = Bus("--seed", "5")
    try:
        run = cli("run", d / "s.yaml", "--db", d / "ref.db", "--body", "physical", "--port",
                  b.port)
    finally:
        b.stop()
    assert run.returncode == 0, run.stderr
    return d, stats_json(d / "ref.db")


@pytest.mark.slow
def test_a_run_over_the_bus_probes_and_reports_its_body(bus_reference):
    d, stats = bus_reference
    assert stats["step"] == 8 and stats["body"] == "virtual bus"
    assert [p["step"] for p in stats["probe"]] == [0, 4, 8]  # the simulator behind scores


def _run_to_checkpoint_4(tmp_path):
    """BUS_TINY run over a fresh bus from the CLI, read up to its checkpoint of step 4:
    (the bus, the run's process)."""
    (tmp_path / "s.yaml").write_text(BUS_TINY)
    b = Bus("--seed", "5")
    p = subprocess.Popen(cmd("run", tmp_path / "s.yaml", "--db", tmp_path / "m.db", "--body",
                             "physical", "--port", b.port), stderr=subprocess.PIPE, text=True)
    for line in p.stderr:
        if "checkpoint at step 4" in line:
            break
    return b, p


def _resume_on_a_fresh_bus(db) -> str:
    """The memory resumed to its end over a fresh bus (the simulator's state restored): its
    digest."""
    b = Bus("--seed", "5")
    try:
        again = cli("resume", db, "--body", "physical", "--port", b.port)
    finally:
        b.stop()
    assert again.returncode == 0, again.stderr
    return stats_json(db)["digest"]


@pytest.mark.slow
@pytest.mark.parametrize("kind,status", [("silent", 20), ("checksum", 21), ("overload", 22)])
def test_a_fault_mid_run_leaves_a_memory_that_resumes_to_the_same_digest(bus_reference, tmp_path,
                                                                        kind, status):
    d, reference = bus_reference
    b, p = _run_to_checkpoint_4(tmp_path)
    try:
        b.client.call("bus", "set_fault", f"{kind}:3")  # r_arm_x's cable comes loose, ...
        _, rest = p.communicate(timeout=300)
        assert p.returncode == status, rest
        line = one_error_line(rest)
        assert "servo 3 (r_arm_x)" in line and "torque off" in line and "resume" in line
        assert not any(b.torque().values())
    finally:
        b.stop()
    assert stats_json(tmp_path / "m.db")["step"] == 4
    assert _resume_on_a_fresh_bus(tmp_path / "m.db") == reference["digest"]


@pytest.mark.slow
def test_sigterm_turns_the_torque_off_and_the_memory_resumes(bus_reference, tmp_path):
    d, reference = bus_reference
    b, p = _run_to_checkpoint_4(tmp_path)
    try:
        p.send_signal(signal.SIGTERM)  # in step 4 (or, rarely, between steps)
        _, rest = p.communicate(timeout=300)
        assert p.returncode in (0, 25), rest  # 0: the signal came between steps
        assert not any(b.torque().values())
    finally:
        b.stop()
    assert _resume_on_a_fresh_bus(tmp_path / "m.db") == reference["digest"]


def test_resuming_a_bus_memory_needs_its_body(bus_reference):
    d, _ = bus_reference
    out = cli("resume", d / "ref.db", "--steps", "1")
    assert out.returncode == 2
    assert "--body physical --port PORT" in one_error_line(out.stderr)


@pytest.mark.slow
def test_without_truth_touch_judges_and_there_is_no_probe(tmp_path):
    text = BUS_TINY.replace("steps: 8", "steps: 2")
    (tmp_path / "s.yaml").write_text(text + "events:\n  - at: 1\n    sensor_noise: {pixels: 0.2}\n")
    b = Bus("--seed", "5")
    try:
        run = cli("run", tmp_path / "s.yaml", "--db", tmp_path / "m.db", "--body", "physical",
                  "--port", b.port, "--no-truth")
        locked = tmp_path / "l.yaml"
        locked.write_text(text + "events:\n  - at: 1\n    lock_joint: {joint: r_elbow_y, "
                                 "angle_deg: -20}\n")
        refused = cli("run", locked, "--db", tmp_path / "l.db", "--body", "physical", "--port",
                      b.port, "--no-truth")
    finally:
        b.stop()
    assert run.returncode == 0, run.stderr
    stats = stats_json(tmp_path / "m.db")
    assert stats["body"] == "virtual bus, no truth"
    assert stats["probe"] == [] and stats["touch_rate"] is not None
    shown = cli("stats", tmp_path / "m.db")
    assert "the probe's true error and the ceilings are absent" in " ".join(shown.stdout.split())
    assert refused.returncode == 2
    assert "lock_joint at step 1" in one_error_line(refused.stderr)


def test_a_port_that_is_not_there_is_one_line(tmp_path):
    (tmp_path / "s.yaml").write_text(BUS_TINY)
    out = cli("run", tmp_path / "s.yaml", "--db", tmp_path / "m.db", "--body", "physical",
              "--port", tmp_path / "no-such-tty")
    assert out.returncode == 2
    assert "cannot open the serial port" in one_error_line(out.stderr)


def test_calibration_finds_a_zero_that_is_off(bus):
    bus.client.call("world", "set_encoder_offset", "r_elbow_y", 6.0)
    out = cli("calibrate", "--port", bus.port)
    assert out.returncode == 0, out.stderr
    text = out.stdout
    assert "servos:" in text and "check by hand:" in text
    assert "r_elbow_y: its zero looks" in text  # the offset, found by the eyes
    zeros = {line.split(":")[0].strip(): float(line.split(":")[1].split()[0])
             for line in text.split("arm zeros")[1].split("problems:")[0].splitlines()[1:]}
    assert zeros["r_elbow_y"] == pytest.approx(-6.0, abs=1.5)
    assert all(abs(zeros[j]) < 1.5 for j in ("r_shoulder_z", "r_shoulder_y", "r_arm_x"))
    assert "OPPOSITE" not in text


def test_a_person_at_the_terminal_is_the_experimenter():
    from nico_life.physical.experimenter import PersonAtTerminal

    answers, said = iter(["maybe", "y", "", "n"]), []
    person = PersonAtTerminal(ask=lambda prompt: next(answers), say=said.append)
    assert person.touching_ball() is True and said == ["answer y or n"]
    person.place_ball_in_hand()
    assert person.ball_in_hand() is True
    assert person.ball_on_table() is False


def test_a_physical_scenario_cannot_ask_for_the_simulators_truth(tmp_path):
    (tmp_path / "s.yaml").write_text(BUS_TINY.replace("sensing: senses", "sensing: simulator") +
                                     "body: {kind: physical, port: /dev/null}\n")
    out = cli("scenario", "validate", tmp_path / "s.yaml")
    assert out.returncode == 2
    assert "s.yaml:" in out.stderr and "a physical NICO has no simulator" in out.stderr


def test_both_bodies_have_the_one_interface_and_no_truth(bus):
    from nico_life.body import NicoBody
    from nico_life.senses import ROBOT_MEMBERS, Senses

    nico = _connect(bus.port)
    try:
        with NicoBody(seed=1) as body:
            for robot in (Senses(body), nico.body):
                missing = [m for m in ROBOT_MEMBERS if not hasattr(robot, m)]
                assert not missing, (type(robot).__name__, missing)
                for truth in ("hand_position_cm", "ball_position_cm", "camera_pose", "get_state"):
                    assert not hasattr(robot, truth), (type(robot).__name__, truth)
    finally:
        nico.close()


def test_cameras_that_are_not_two_are_one_line(tmp_path):
    (tmp_path / "s.yaml").write_text(BUS_TINY)
    out = cli("run", tmp_path / "s.yaml", "--db", tmp_path / "m.db", "--body", "physical",
              "--port", "/dev/null", "--cameras", "0")
    assert out.returncode == 2
    assert "cameras '0': expected RIGHT,LEFT" in one_error_line(out.stderr)


def test_calibration_over_a_real_nicos_bus_reports_the_zeros_it_drew(tmp_path):
    """``virtual-bus --reality nico``: the servos serve this robot's encoders (steps of 0.088
    degrees, its zeros) and ``calibrate`` prints each fitted zero beside the one drawn."""
    b = Bus("--seed", "5", "--reality", "nico")
    try:
        nico = _connect(b.port)
        try:
            reading = nico.body.move_to({"r_elbow_y": -33.3})["r_elbow_y"]
            drawn = nico.truth.drawn_robot()
        finally:
            nico.close()
        out = cli("calibrate", "--port", b.port, "--out", tmp_path / "c.json")
    finally:
        b.stop()
    step = 360 / 4096
    assert abs(reading / step - round(reading / step)) < 1e-6, "the servo's own steps"
    assert out.returncode == 0, out.stderr
    assert "(the virtual bus drew" in out.stdout and "found against drawn:" in out.stdout
    found = json.loads((tmp_path / "c.json").read_text())["drawn_zeros_deg"]
    assert found["r_elbow_y"] == pytest.approx(-drawn["joint_zero_deg"]["r_elbow_y"])
