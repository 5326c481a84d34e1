"""The paper's curriculum and evaluation protocol (Table II), repeat after repeat.

Each repeat trains from scratch with its own seed: gaze, arm, eye-hand, then the locked shoulder.
Test targets are drawn from their own generator stream, so they never coincide with training data.
"""

from __future__ import annotations

import time
from dataclasses import asdict, dataclass
from typing import Callable

import numpy as np

from nico_life.body import HEAD, RIGHT_ARM, NicoBody
from nico_life.body.entity import EYE_FOVY_DEG
from nico_life.skills.arm import REST_POSE, ArmSkill
from nico_life.skills.eye_hand import EyeHandSkill
from nico_life.skills.gaze import BALL_DEPTH_CM, MAX_CHANGE_DEG, GazeSkill
from nico_life.skills.perception import CENTRE_PX, Eye
from nico_life.skills.readout import check_method
from nico_life.skills.workspace import WORKSPACES, joint_bounds, sample_arm_configs
from nico_life.vision import SMALL_HEIGHT, SMALL_WIDTH, pinhole_project

__all__ = ["Protocol", "PAPER_PROTOCOL", "QUICK_PROTOCOL", "STAGES", "PAPER_TABLE", "evaluate",
           "format_table"]

STAGES = ("all", "gaze", "arm", "eye-hand", "env-change")
LOCKED_JOINT, LOCK_DEG = "r_shoulder_z", 0.0

# Table II of the paper and the text of section V (mean over 5 repeats)
PAPER_TABLE = {
    "gaze": {"median_px": 2.2, "min_px": 0.0, "max_px": 51.4},
    "arm": {"median_cm": 1.10, "min_cm": 0.50, "max_cm": 25.96},
    "eye_hand": {"median_cm": 2.44, "min_cm": 1.38, "max_cm": 16.63, "success_rate": 0.762},
    "env_change": {"original": {"median_cm": 6.93, "success_rate": 0.2068},
                   "adapted": {"median_cm": 5.08, "success_rate": 0.2308}},
}


@dataclass(frozen=True)
class Protocol:
    """Sizes of one evaluation: babbling iterations, GWR epochs, test trials, repeats."""

    gaze_iterations: int = 1000
    arm_iterations: int = 1000
    eye_hand_iterations: int = 1000
    env_change_iterations: int = 500
    epochs: int = 40
    trials: int = 1000
    env_change_trials: int = 500
    repeats: int = 5


PAPER_PROTOCOL = Protocol()
QUICK_PROTOCOL = Protocol(150, 150, 150, 75, 10, 200, 100, 1)

Progress = Callable[[str, int], Callable[[int], None]]


def _no_progress(name: str, total: int) -> Callable[[int], None]:
    return lambda n=1: None


def _stats(errors: np.ndarray, unit: str) -> dict:
    return {f"median_{unit}": float(np.median(errors)), f"min_{unit}": float(np.min(errors)),
            f"max_{unit}": float(np.max(errors))}


def _gaze_error_px(body: NicoBody, eye: Eye) -> float:
    """Distance of the ball from the image centre: measured when seen, projected when not."""
    s = eye.look()
    if s is not None:
        return float(np.linalg.norm(s - CENTRE_PX))
    pos, R = body.camera_pose()
    uv = pinhole_project(R.T @ (body.ball_position_cm() - pos), width=SMALL_WIDTH,
                         height=SMALL_HEIGHT, fovy_deg=EYE_FOVY_DEG)
    return float(np.linalg.norm(uv - CENTRE_PX)) if uv is not None else float(SMALL_WIDTH)


def gaze_trials(body, eye, gaze, rng, trials, tick) -> dict:
    """One saccade from where the ball is seen; the error is the ball's distance from the centre."""
    lo, hi = joint_bounds(HEAD)
    errors = []
    while len(errors) < trials:
        body.move_to(dict(zip(HEAD, rng.uniform(lo, hi))))
        pos, R = body.camera_pose()
        body.place_ball(pos + R @ np.array([0.0, 0.0, -rng.uniform(*BALL_DEPTH_CM)]))
        body.change_angles(dict(zip(HEAD, rng.uniform(-MAX_CHANGE_DEG, MAX_CHANGE_DEG))))
        s = eye.look()
        if s is None:
            continue  # the trial needs the ball in view to begin with
        body.change_angles(dict(zip(HEAD, gaze.command(s))))
        errors.append(_gaze_error_px(body, eye))
        tick(1)
    return _stats(np.array(errors), "px")


def arm_trials(body, arm, rng, trials, tick) -> dict:
    """Targets: hand positions of random held-out arm configurations."""
    lo, hi = joint_bounds(RIGHT_ARM)
    errors = []
    for q in rng.uniform(lo, hi, (trials, 4)):
        body.move_to(dict(zip(RIGHT_ARM, q)))
        errors.append(arm.reach(body, body.hand_position_cm()))
        tick(1)
    return _stats(np.array(errors), "cm")


def reach_trials(body, eye, gaze, eye_hand, targets, tick) -> dict:
    errors = []
    seen = 0
    for p in targets:
        body.place_ball(p)
        r = eye_hand.reach(body, eye, gaze)
        errors.append(r.error_cm)
        seen += r.seen
        tick(1)
    errors = np.array(errors)
    out = _stats(errors, "cm")
    out["success_rate"] = float(np.mean(errors <= 3.0))
    out["seen_rate"] = seen / len(errors)
    return out


def run_repeat(seed: int, protocol: Protocol, *, stage: str = "all", workspace: str = "table",
               method: str = "paper", progress: Progress = _no_progress) -> dict:
    """Train from scratch with ``seed`` and test the stages asked for.

    Returns:
        {"gaze": ..., "arm": ..., "eye_hand": ..., "env_change": ..., "maps": ..., "seconds": ...}
        with the keys of the stages that were tested.
    """
    rng = np.random.default_rng(seed)
    test_rng = np.random.default_rng([seed, 1])  # test targets: a stream of their own
    p = protocol
    out: dict = {"seed": seed, "seconds": {}}
    with NicoBody(seed=seed, table=workspace == "table") as body:
        eye = Eye(body, rng=rng)
        need_arm = stage in ("all", "arm", "eye-hand", "env-change")
        need_gaze = stage in ("all", "gaze", "eye-hand", "env-change")
        need_reach = stage in ("all", "eye-hand", "env-change")
        gaze = GazeSkill(rng=rng, epochs=p.epochs, method=method)
        arm = ArmSkill(rng=rng, epochs=p.epochs, method=method)
        eye_hand = EyeHandSkill(arm, rng=rng, epochs=p.epochs, method=method)
        if need_gaze:
            t = time.perf_counter()
            gaze.learn(*gaze.collect(body, eye, rng, p.gaze_iterations,
                                     tick=progress("gaze: babbling", p.gaze_iterations)))
            if stage in ("all", "gaze"):
                out["gaze"] = gaze_trials(body, eye, gaze, test_rng, p.trials,
                                        progress("gaze: testing", p.trials))
            out["seconds"]["gaze"] = time.perf_counter() - t
        if need_arm:
            t = time.perf_counter()
            body.move_to(REST_POSE)
            arm.learn(*arm.collect(body, rng, p.arm_iterations,
                                   tick=progress("arm: babbling", p.arm_iterations)))
            if stage in ("all", "arm"):
                out["arm"] = arm_trials(body, arm, test_rng, p.trials, progress("arm: testing", p.trials))
            out["seconds"]["arm"] = time.perf_counter() - t
        if need_reach:
            t = time.perf_counter()
            H, Q, A, cancelled = eye_hand.collect(
                body, eye, gaze, rng, p.eye_hand_iterations, workspace,
                tick=progress("eye-hand: babbling", p.eye_hand_iterations))
            eye_hand.learn(H, Q, A)
            out["eye_hand_cancelled"] = cancelled
            if stage in ("all", "eye-hand"):
                _, targets, _ = sample_arm_configs(test_rng, p.trials, workspace)
                out["eye_hand"] = reach_trials(body, eye, gaze, eye_hand, targets,
                                             progress("eye-hand: testing", p.trials))
            out["seconds"]["eye_hand"] = time.perf_counter() - t
        if stage in ("all", "env-change"):
            t = time.perf_counter()
            # the same targets as before the damage: some are now out of reach (as in the paper)
            _, targets, _ = sample_arm_configs(test_rng, p.env_change_trials, workspace)
            body.lock_joint(LOCKED_JOINT, LOCK_DEG)
            original = reach_trials(body, eye, gaze, eye_hand, targets,
                                  progress("locked shoulder: original model", len(targets)))
            H, Q, A, cancelled = eye_hand.collect(
                body, eye, gaze, rng, p.env_change_iterations, workspace,
                tick=progress("locked shoulder: babbling", p.env_change_iterations))
            eye_hand.learn(H, Q, A)
            adapted = reach_trials(body, eye, gaze, eye_hand, targets,
                                 progress("locked shoulder: adapted model", len(targets)))
            out["env_change"] = {"original": original, "adapted": adapted,
                                 "cancelled": cancelled}
            out["seconds"]["env_change"] = time.perf_counter() - t
        out["maps"] = {
            "gaze_sensory": _map_info(gaze.sensory, gaze.assoc, "sensory"),
            "gaze_motor": _map_info(gaze.motor, gaze.assoc, "motor"),
            "arm_sensory": _map_info(arm.sensory, arm.assoc, "sensory"),
            "arm_motor": _map_info(arm.motor, arm.assoc, "motor"),
            "eye_hand_head": _map_info(eye_hand.head, eye_hand.assoc, "sensory"),
            "eye_hand_cartesian": {"connected": eye_hand.assoc.connected("motor")},
        }
        out["frames_rendered"] = eye.frames
    return out


def _map_info(gwr, assoc, side: str) -> dict:
    return {"neurons": gwr.n_neurons, "connected": assoc.connected(side)}


def _aggregate(values: list) -> dict | float:
    """Mean and standard deviation over repeats, key by key."""
    first = values[0]
    if isinstance(first, dict):
        return {k: _aggregate([v[k] for v in values]) for k in first}
    arr = np.asarray(values, np.float64)
    return {"mean": float(arr.mean()), "std": float(arr.std())}


def evaluate(*, stage: str = "all", workspace: str = "table", method: str = "paper",
             protocol: Protocol = PAPER_PROTOCOL, seed: int = 0,
             progress: Progress = _no_progress) -> dict:
    """Run ``protocol.repeats`` repeats with seeds seed, seed+1, ... and aggregate them."""
    if stage not in STAGES:
        raise ValueError(f"unknown stage {stage!r}; choose one of {', '.join(STAGES)}")
    if workspace not in WORKSPACES:
        raise ValueError(f"unknown workspace {workspace!r}; choose one of {', '.join(WORKSPACES)}")
    check_method(method)
    t0 = time.perf_counter()
    runs = [run_repeat(seed + r, protocol, stage=stage, workspace=workspace, method=method,
                       progress=progress) for r in range(protocol.repeats)]
    result: dict = {"stage": stage, "workspace": workspace, "method": method,
                    "protocol": asdict(protocol), "seeds": [r["seed"] for r in runs]}
    for key in ("gaze", "arm", "eye_hand"):
        if key in runs[0]:
            result[key] = _aggregate([r[key] for r in runs])
    if "env_change" in runs[0]:
        result["env_change"] = {
            side: _aggregate([r["env_change"][side] for r in runs]) for side in ("original", "adapted")}
    result["maps"] = _aggregate([r["maps"] for r in runs])
    result["seconds"] = _aggregate([r["seconds"] for r in runs])
    result["seconds"]["total"] = time.perf_counter() - t0
    result["repeats"] = runs
    return result


def _fmt(v: dict | None, scale: float = 1.0, digits: int = 2) -> str:
    if v is None:
        return "-"
    return f"{v['mean'] * scale:.{digits}f} (±{v['std'] * scale:.{digits}f})"


def format_table(result: dict) -> str:
    """Table II: ours beside the paper's, one row per stage."""
    rows = [("stage", "median", "min", "max", "success", "paper median", "paper success")]

    def add(name, ours, paper, unit, success=None, paper_success=None):
        rows.append((name, _fmt(ours.get(f"median_{unit}")), _fmt(ours.get(f"min_{unit}")),
                     _fmt(ours.get(f"max_{unit}")),
                     _fmt(ours.get("success_rate"), 100, 1) + " %" if "success_rate" in ours else "",
                     f"{paper[f'median_{unit}']:.2f}",
                     f"{100 * paper['success_rate']:.1f} %" if "success_rate" in paper else ""))

    if "gaze" in result:
        add("gaze (px)", result["gaze"], PAPER_TABLE["gaze"], "px")
    if "arm" in result:
        add("arm (cm)", result["arm"], PAPER_TABLE["arm"], "cm")
    if "eye_hand" in result:
        add("eye-hand (cm)", result["eye_hand"], PAPER_TABLE["eye_hand"], "cm")
    if "env_change" in result:
        for side in ("original", "adapted"):
            add(f"locked shoulder, {side} (cm)", result["env_change"][side],
                PAPER_TABLE["env_change"][side], "cm")
    widths = [max(len(r[i]) for r in rows) for i in range(len(rows[0]))]
    lines = ["  ".join(c.ljust(w) for c, w in zip(r, widths)).rstrip() for r in rows]
    lines.insert(1, "  ".join("-" * w for w in widths))
    head = (f"method {result['method']}, workspace {result['workspace']}, "
            f"{len(result['seeds'])} repeat(s), seeds {result['seeds']}")
    secs = result["seconds"]
    stage_times = ", ".join(f"{k} {v['mean']:.1f} s" for k, v in secs.items() if k != "total")
    return "\n".join([head, *lines, f"time per repeat: {stage_times}; total {secs['total']:.1f} s"])
