"""``nico-life calibrate``: a NICO's servos, joints and eyes checked against its body schema by
small moves, before a run.

1. Every servo answers a ping with its model, voltage and temperature.
2. Every joint follows a small command (the encoder reads what was asked).
3. The head's signs: the experimenter holds the ball before the eyes; a small turn of each head
   joint moves it in the image the way the schema's cameras say it should.
4. The arm's signs and zeros: the ball in the hand, the eyes locate it (two lines of sight)
   while each arm joint moves a little; each joint must move it the way the schema's forward
   kinematics says, and the zeros that make the schema agree best with the eyes are fitted
   (least squares over the poses).

What only a person can check is printed as a list.
"""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass, field

import numpy as np

from nico_life.body.kinematics import HEAD, RIGHT_ARM
from nico_life.body.schema import FOCAL_PX, eye_rays, hand_cm, triangulate_cm
from nico_life.physical.protocol import Table
from nico_life.vision import SMALL_HEIGHT, SMALL_WIDTH, ball_outline_centre, find_ball

__all__ = ["Calibration", "calibrate", "BY_HAND"]

# a posture with the hand before the eyes, on no table (the arm's zeros are fitted around it)
ARM_POSE = {"r_shoulder_z": 0.0, "r_shoulder_y": 80.0, "r_arm_x": 30.0, "r_elbow_y": -60.0}
SHOW_DEPTH_CM = 40.0
SIGN_MIN_PX = 0.5  # an image shift smaller than this says nothing of a sign
ZERO_WARN_DEG = 2.0
FIT_SPREAD = 2  # the zeros' poses: each arm joint this many steps either way

BY_HAND = (
    "the real speed of a speed fraction: time a 40-degree swing at 0.05 (NICO's software asks "
    "for 50 deg/s)",
    "loads under gravity: each arm joint holds a stretched arm without overload or drift",
    "the zeros the fit could not see: the head's (look at a point at a known place) and the "
    "wrist's",
    "the cameras' exposure and white balance: the red ball stays red under the room's light",
    "the emergency stop: Ctrl-C (or SIGTERM) turns every servo's torque off",
)


@dataclass
class Calibration:
    """What :func:`calibrate` found: one line per finding, problems counted."""

    servos: dict = field(default_factory=dict)
    joints: dict = field(default_factory=dict)
    head_signs: dict = field(default_factory=dict)
    arm_signs: dict = field(default_factory=dict)
    arm_zeros_deg: dict = field(default_factory=dict)
    problems: list = field(default_factory=list)
    # over a virtual bus: each arm joint's zero as its reality drew it, beside the fit's (the
    # fit's "what to add" is minus the drawn "how much more the encoder reads")
    drawn_zeros_deg: dict = field(default_factory=dict)

    def compare_with_drawn(self, drawn: dict | None) -> None:
        """Put the arm's zeros a virtual bus's reality drew (``drawn``: its
        :meth:`~nico_life.body.nico_body.NicoBody.drawn_robot`; None when ideal) beside the
        fitted ones."""
        if drawn is not None:
            self.drawn_zeros_deg = {j: -float(drawn["joint_zero_deg"].get(j, 0.0))
                                    for j in RIGHT_ARM}

    def text(self) -> str:
        lines = ["servos:"] + [f"  {k}: {v}" for k, v in self.servos.items()]
        lines += ["joints (command -> reading):"] + [f"  {k}: {v}" for k, v in
                                                     self.joints.items()]
        lines += ["head signs (the ball's shift in the image, seen / the schema's):"]
        lines += [f"  {k}: {v}" for k, v in self.head_signs.items()]
        lines += ["arm signs (the hand's move, seen by the eyes / the schema's):"]
        lines += [f"  {k}: {v}" for k, v in self.arm_signs.items()]
        lines += ["arm zeros (what to add to each reading for the schema to agree with the "
                  "eyes):"]
        drawn = self.drawn_zeros_deg
        lines += [f"  {k}: {v:+.1f} deg" + (f" (the virtual bus drew {drawn[k]:+.1f})"
                                            if k in drawn else "")
                  for k, v in self.arm_zeros_deg.items()]
        if drawn and self.arm_zeros_deg:
            miss = [abs(self.arm_zeros_deg[k] - drawn[k]) for k in self.arm_zeros_deg]
            lines += [f"  found against drawn: {np.median(miss):.2f} deg at the median, "
                      f"{max(miss):.2f} at most"]
        lines += [f"problems: {len(self.problems)}"] + [f"  - {p}" for p in self.problems]
        lines += ["check by hand:"] + [f"  - {item}" for item in BY_HAND]
        return "\n".join(lines)

    def to_json(self) -> str:
        return json.dumps({**asdict(self), "by_hand": list(BY_HAND)}, indent=2)


def calibrate(robot, *, step_deg: float = 4.0) -> Calibration:
    """Calibrate ``robot`` (a :class:`~nico_life.physical.PhysicalNico`); see the module."""
    out = Calibration()
    _servos(robot, out)
    _joints(robot, out, step_deg)
    _head_signs(robot, out, step_deg)
    _arm(robot, out, step_deg)
    return out


def _servos(robot, out: Calibration) -> None:
    for joint, motor in robot.table.motors.items():
        model = robot.bus.ping(motor.id)
        volts = robot.bus.read(motor.id, Table.PRESENT_VOLTAGE) / 10
        temp = robot.bus.read(motor.id, Table.PRESENT_TEMPERATURE)
        out.servos[joint] = f"id {motor.id}, model {model}, {volts:.1f} V, {temp} C"
        if model != Table.MX64_MODEL and motor.model == "MX-64":
            out.problems.append(f"{joint}: servo {motor.id} is model {model}, the table says "
                                f"MX-64 ({Table.MX64_MODEL})")


def _joints(robot, out: Calibration, step_deg: float) -> None:
    for joint in robot.JOINTS:
        lo, hi = robot.limits()[joint]
        start = robot.angles()[joint]
        goal = min(max(start + step_deg if start + step_deg <= hi else start - step_deg, lo), hi)
        got = robot.move_to({joint: goal})[joint]
        robot.move_to({joint: start})
        out.joints[joint] = f"{goal - start:+.1f} -> {got - start:+.1f} deg"
        if abs(got - goal) > 1.0:
            out.problems.append(f"{joint}: commanded {goal:.1f}, read {got:.1f} (blocked, or a "
                                "wrong id)")


def _project(head_deg, point_cm, eye: str) -> np.ndarray:
    """The schema's pixel (80 x 60) of a point, for the head at ``head_deg``."""
    ray = eye_rays(head_deg, {eye: np.array([(SMALL_WIDTH - 1) / 2, (SMALL_HEIGHT - 1) / 2])})
    centre, forward = ray[eye]
    # the camera's axes from rays through neighbouring pixels
    right = eye_rays(head_deg, {eye: np.array([SMALL_WIDTH / 2 + 0.5, (SMALL_HEIGHT - 1) / 2])})
    down = eye_rays(head_deg, {eye: np.array([(SMALL_WIDTH - 1) / 2, SMALL_HEIGHT / 2 + 0.5])})
    x_axis, y_axis = right[eye][1] - forward, down[eye][1] - forward
    x_axis, y_axis = x_axis / np.linalg.norm(x_axis), y_axis / np.linalg.norm(y_axis)
    v = np.asarray(point_cm) - centre
    depth = v @ forward
    return np.array([(SMALL_WIDTH - 1) / 2 + FOCAL_PX * (v @ x_axis) / depth,
                     (SMALL_HEIGHT - 1) / 2 + FOCAL_PX * (v @ y_axis) / depth])


def _seen(robot, *, in_hand: bool = False) -> tuple[np.ndarray | None, np.ndarray | None]:
    """The ball in each eye's image (in the hand: the centre of its outline's circle, which the
    fingers hide less of a bias in than the centroid)."""
    pixels = []
    for eye in ("right", "left"):
        image = robot.render_eye(width=SMALL_WIDTH, height=SMALL_HEIGHT, eye=eye)
        ball = find_ball(image)
        if ball is not None and in_hand:
            outline = ball_outline_centre(image)
            pixels.append(ball.xy if outline is None else outline)
        else:
            pixels.append(None if ball is None else ball.xy)
    return pixels[0], pixels[1]


def _head_deg(robot) -> np.ndarray:
    return robot.angles_of(HEAD)


def _head_signs(robot, out: Calibration, step_deg: float) -> None:
    robot.move_to({j: min(max(0.0, robot.limits()[j][0]), robot.limits()[j][1])
                   for j in RIGHT_ARM})  # the arm out of the way
    robot.move_to({"head_z": 0.0, "head_y": 0.0})
    robot.show_ball(SHOW_DEPTH_CM)
    right, left = _seen(robot)
    if right is None or left is None:
        out.problems.append("the eyes do not see the ball held before them: check the "
                            "cameras and the ball's colour")
        return
    ball = triangulate_cm(_head_deg(robot), right, left)
    for joint in HEAD:
        before_head = _head_deg(robot)
        robot.move_to({joint: step_deg})
        seen, _ = _seen(robot)
        predicted = _project(_head_deg(robot), ball, "right") - _project(before_head, ball,
                                                                         "right")
        robot.move_to({joint: 0.0})
        if seen is None:
            out.problems.append(f"{joint}: the ball left the right eye's view after a "
                                f"{step_deg:g}-degree turn")
            continue
        shift = seen - right
        axis = int(np.argmax(np.abs(predicted)))
        agree = np.sign(shift[axis]) == np.sign(predicted[axis])
        out.head_signs[joint] = (f"{shift[axis]:+.1f} / {predicted[axis]:+.1f} px "
                                 f"({'agrees' if agree else 'OPPOSITE'})")
        if abs(shift[axis]) >= SIGN_MIN_PX and not agree:
            out.problems.append(f"{joint}: turns the other way than the schema: flip its "
                                "orientation in the motor table")
    robot.release_ball()


def _arm(robot, out: Calibration, step_deg: float) -> None:
    robot.move_to(ARM_POSE)
    robot.place_ball_in_hand()
    robot.move_to(_head_towards(hand_cm(robot.angles_of(RIGHT_ARM))))
    poses, points = [], []

    def look():
        right, left = _seen(robot, in_hand=True)
        if right is None or left is None:
            return None
        return triangulate_cm(_head_deg(robot), right, left)

    base = look()
    base_arm = robot.angles_of(RIGHT_ARM)
    if base is None:
        out.problems.append("the eyes do not see the ball in the hand: check the cameras")
        robot.release_ball()
        return
    poses.append(base_arm), points.append(base)
    for joint in RIGHT_ARM:
        # each joint both ways (the zeros' fit needs the spread), the sign from the first
        sights = []
        for sign in (1, -1):
            robot.move_to({joint: ARM_POSE[joint] + sign * FIT_SPREAD * step_deg})
            sights.append((look(), robot.angles_of(RIGHT_ARM)))
            robot.move_to({joint: ARM_POSE[joint]})
            if sights[-1][0] is not None:
                poses.append(sights[-1][1]), points.append(sights[-1][0])
        seen, arm = sights[0]
        if seen is None:
            out.problems.append(f"{joint}: the hand left the eyes' view")
            continue
        moved, predicted = seen - base, hand_cm(arm) - hand_cm(base_arm)
        agree = moved @ predicted > 0
        out.arm_signs[joint] = (f"{np.linalg.norm(moved):.1f} / {np.linalg.norm(predicted):.1f}"
                                f" cm ({'agrees' if agree else 'OPPOSITE'})")
        if not agree:
            out.problems.append(f"{joint}: moves the hand the other way than the schema: flip "
                                "its orientation in the motor table")
    robot.release_ball()
    if len(poses) >= 2 * len(RIGHT_ARM) + 1:
        zeros = _fit_zeros(np.array(poses), np.array(points))
        out.arm_zeros_deg = {j: float(z) for j, z in zip(RIGHT_ARM, zeros)}
        for joint, z in out.arm_zeros_deg.items():
            if abs(z) > ZERO_WARN_DEG:
                out.problems.append(f"{joint}: its zero looks {z:+.1f} degrees off: subtract "
                                    "it from the motor table's offset, then calibrate again")


def _head_towards(point_cm: np.ndarray) -> dict[str, float]:
    """The head's angles that centre ``point_cm`` best in both eyes (a grid search)."""
    best, angles = np.inf, {"head_z": 0.0, "head_y": 0.0}
    centre = np.array([(SMALL_WIDTH - 1) / 2, (SMALL_HEIGHT - 1) / 2])
    for z in np.arange(-60.0, 61.0, 5.0):
        for y in np.arange(-45.0, 26.0, 5.0):
            miss = sum(np.linalg.norm(_project((z, y), point_cm, eye) - centre)
                       for eye in ("right", "left"))
            if miss < best:
                best, angles = miss, {"head_z": float(z), "head_y": float(y)}
    return angles


def _fit_zeros(arm_deg: np.ndarray, seen_cm: np.ndarray, *, iterations: int = 10) -> np.ndarray:
    """The offsets (degrees, one per arm joint) whose schema best agrees with the eyes."""
    zeros = np.zeros(len(RIGHT_ARM))
    for _ in range(iterations):
        r = (hand_cm(arm_deg + zeros) - seen_cm).ravel()
        J = np.empty((r.size, len(zeros)))
        for k in range(len(zeros)):
            dz = np.zeros_like(zeros)
            dz[k] = 1e-3
            J[:, k] = ((hand_cm(arm_deg + zeros + dz) - seen_cm).ravel() - r) / 1e-3
        step = np.linalg.lstsq(J, -r, rcond=None)[0]
        zeros += step
        if np.abs(step).max() < 1e-4:
            break
    return zeros
