"""The paper's curriculum and evaluation protocol (Table II), repeat after repeat.

Each repeat trains from scratch with its own seed: gaze, arm, eye-hand, then the locked shoulder.
Test targets are drawn from their own generator stream, so they never coincide with training data.
"""

from __future__ import annotations

import time
from dataclasses import asdict, dataclass, field, replace
from typing import Callable

import numpy as np

from nico_life.body import HEAD, RIGHT_ARM, NicoBody, schema
from nico_life.body.entity import EYE_FOVY_DEG
from nico_life.body.reality import IDEAL, reality_named
from nico_life.readings import DEFAULT_READING, Reading, reading_named
from nico_life.senses import SIMULATOR, check_sensing
from nico_life.skills.arm import ARM_SAMPLES, REST_POSE
from nico_life.skills.base import Collected, World
from nico_life.skills.gaze import spread
from nico_life.skills.catalog import ARM, EYE_HAND, GAZE, SKILLS
from nico_life.skills.tools.readouts import PaperReadout, readout_named
from nico_life.skills.curriculum import curriculum
from nico_life.skills.gaze import BALL_DEPTH_CM, MAX_CHANGE_DEG
from nico_life.skills.tools.perception import CENTRE_PX, Eye
from nico_life.skills.nico import build_nico
from nico_life.skills.repertoire import Repertoire
from nico_life.streams import Streams
from nico_life.skills.tools.reachability import ceiling
from nico_life.skills.tools.trial import CLOSE_CM, reach_trial, success_rate
from nico_life.skills.tools.workspace import WORKSPACES, joint_bounds, sample_arm_configs
from nico_life.vision import SMALL_HEIGHT, SMALL_WIDTH, pinhole_project

__all__ = ["Protocol", "PAPER_PROTOCOL", "QUICK_PROTOCOL", "STAGES", "PAPER_TABLE", "evaluate",
           "format_table"]

ALL, ENV_CHANGE = "all", "env-change"
STAGES = (ALL, *(s.stage for s in SKILLS), ENV_CHANGE)
LOCKED_JOINT, LOCK_DEG = "r_shoulder_z", 0.0
UNITS = {GAZE.name: "px", ARM.name: "cm", EYE_HAND.name: "cm"}  # of each skill's test error

# Table II of the paper and the text of section V (mean over 5 repeats)
PAPER_TABLE = {
    GAZE.name: {"median_px": 2.2, "min_px": 0.0, "max_px": 51.4},
    ARM.name: {"median_cm": 1.10, "min_cm": 0.50, "max_cm": 25.96},
    EYE_HAND.name: {"median_cm": 2.44, "min_cm": 1.38, "max_cm": 16.63, "success_rate": 0.762},
    "env_change": {"original": {"median_cm": 6.93, "min_cm": 1.93, "max_cm": 26.83,
                                "success_rate": 0.2068},
                   "adapted": {"median_cm": 5.08, "min_cm": 1.61, "max_cm": 26.70,
                               "success_rate": 0.2308}},
}
# the paper's maps (section V): after each stage, (map, neurons, neurons linked by that stage's
# association; None: not given). After the eye-hand stage the arm maps have had the transfer.
PAPER_MAPS = {
    GAZE.name: (("gaze_sensory", 3306, 3014), ("gaze_motor", 6000, 4633)),
    ARM.name: (("arm_sensory", 6000, 6000 - 299), ("arm_motor", 6000, 6000 - 119)),
    EYE_HAND.name: (("eye_hand_head", 1000, 950), ("arm_sensory", 5925, 791),
                    ("arm_motor", 5937, None)),
}


def _iterations(n: int) -> dict[str, int]:
    return {s.name: n for s in SKILLS}


@dataclass(frozen=True)
class Protocol:
    """Sizes of one evaluation: babbling iterations by skill, GWR epochs, test trials, repeats;
    and the reading of the paper's open choices (a name in :data:`~nico_life.readings.READINGS`)."""

    iterations: dict[str, int] = field(default_factory=lambda: _iterations(1000))
    env_change_iterations: int = 500
    epochs: int = 40
    trials: int = 1000
    env_change_trials: int = 500
    repeats: int = 5
    reading: str = DEFAULT_READING.name
    corrective: bool = False  # also reach with a corrective sub-movement (reported beside)
    # what the skills know of the hand while they learn and reach (nico_life.senses); the tests
    # score against the truth either way
    sensing: str = SIMULATOR
    # how the simulated body differs from its URDF (nico_life.body.reality): a name or a file
    reality: str = IDEAL


PAPER_PROTOCOL = Protocol()
QUICK_PROTOCOL = Protocol(_iterations(150), env_change_iterations=75, epochs=10, trials=200,
                          env_change_trials=100, repeats=1)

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


def gaze_trials(world: World, gaze, rng, trials, tick) -> dict:
    """One saccade from where the ball is seen; the error is the ball's distance from the centre."""
    body, eye = world.body, world.eye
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


def arm_trials(world: World, arm, rng, trials, tick, *, targets: str = "configurations",
               rows: np.ndarray | None = None, corrective: bool = False) -> dict:
    """Reach from each test pose for where it put the hand (one-shot; with ``corrective`` the
    errors after a corrective sub-movement too, under ``corrected``).

    Args:
        targets: where the test poses come from (the reading's ``arm_targets``):
            ``configurations``, random held-out joint configurations within the limits;
            ``babbling``, the poses of a held-out babbling run of ``trials`` motions;
            ``training``, the arm's training samples ``rows``.
    """
    body = world.body
    if targets == "configurations":
        lo, hi = joint_bounds(RIGHT_ARM)
        poses = rng.uniform(lo, hi, (trials, 4))
    else:
        if targets == "babbling":
            rows = _held_out_babbling(world, arm, rng, trials)
        poses = arm.fields(rows)["arm_deg"][_pick(rng, len(rows), trials)]
    errors, corrected = [], []
    for q in poses:
        body.move_to(dict(zip(RIGHT_ARM, q)))
        target = body.hand_position_cm()
        errors.append(arm.reach(body, target))
        if corrective:
            arm.correct(body, target)
            corrected.append(float(np.linalg.norm(body.hand_position_cm() - target)))
        tick(1)
    out = _stats(np.array(errors), "cm")
    if corrective:
        out["corrected"] = _stats(np.array(corrected), "cm")
    return out


def _interpolated_arm(arm, world: World, iterations: int, tick) -> Collected:
    """The reading ``arm_samples: interpolated``: one recorded pose a babbled motion (its goal),
    and between each two recorded rows (from the rest pose on) points interpolated linearly in
    hand position and joints alike, the paper's 14,910 samples for 1000 motions in all."""
    body = world.body
    body.move_to(REST_POSE)  # where babbling starts from
    q = body.angles_of(RIGHT_ARM)
    # sensing, the first babbling is seeded by the body schema (as ArmSkill.collect's)
    rest = arm.layout.join(hand_cm=schema.hand_cm(q) if not world.reports_hand else
                           body.hand_position_cm(), arm_deg=q)
    recorded = arm.collect(world, iterations, samples=iterations, tick=tick).rows
    points = np.vstack([rest, recorded])
    rows = []
    for k, a, b in zip(spread(round(ARM_SAMPLES * iterations / 1000), iterations),
                       points[:-1], points[1:]):
        t = (np.arange(1, k + 1) / k)[:, None]
        rows.append(a + t * (b - a))
    return Collected(np.vstack(rows))


def _pick(rng, n: int, k: int) -> np.ndarray:
    """``k`` of ``n`` rows, distinct while there are enough."""
    return rng.choice(n, k, replace=k > n)


def _held_out_babbling(world: World, arm, rng, iterations: int) -> np.ndarray:
    """The rows of a babbling run of the arm drawn from ``rng`` (not the training's stream); the
    joints' health, which babbling observes, is left as it was."""
    health = arm.health.get_state()
    rows = arm.collect(replace(world, rng=rng), iterations).rows
    arm.health.set_state(health)
    return rows


def reach_trials(world: World, reacher, targets, tick, *, truth=None) -> dict:
    """Reach for each target; the hand's error, split into the estimate's (``estimate_median_cm``:
    how far from the ball the eyes put it) and the arm's (``arm_median_cm``: how far from that
    estimate the hand went), and the estimate's error along the line of sight (``depth_*``: the
    median and 90th percentile of its size, and its median sign: the bias)."""
    trials = []
    for p in targets:
        trials.append(reach_trial(world, reacher, p, truth=truth))
        tick(1)
    errors = np.array([t.reach.one_shot_error_cm for t in trials])
    out = _rates(errors)
    if reacher.corrective:
        out["corrected"] = _rates(np.array([t.error_cm for t in trials]))
    out["seen_rate"] = sum(t.seen for t in trials) / len(trials)
    seen = [t for t in trials if t.seen]
    if seen:  # the error in two: where the eyes put the ball, and where the arm put the hand
        out.update(estimate_median_cm=float(np.median([t.estimate_error_cm for t in seen])),
                   arm_median_cm=float(np.median([t.arm_error_cm for t in seen])))
    depth = np.array([t.depth_error_cm for t in seen])
    if len(depth):
        out.update(depth_median_cm=float(np.median(np.abs(depth))),
                   depth_p90_cm=float(np.percentile(np.abs(depth), 90)),
                   depth_bias_cm=float(np.median(depth)))
    return out


def _rates(errors: np.ndarray) -> dict:
    """Median, minimum, maximum and the success within 3 cm and 1 cm of reach errors."""
    return {**_stats(errors, "cm"), "success_rate": success_rate(errors),
            "success_1cm_rate": success_rate(errors, within_cm=CLOSE_CM)}


def _trained_in(stage: str) -> tuple[str, ...]:
    """The skills a stage trains: every one for the whole protocol and the locked shoulder; a
    skill's own stage trains it and what it builds on."""
    if stage in (ALL, ENV_CHANGE):
        return tuple(s.name for s in SKILLS)
    entry = next(s for s in SKILLS if s.stage == stage)
    return (*entry.builds_on, entry.name)


def _tested_in(stage: str, skill_name: str) -> bool:
    """A skill is tested in the whole protocol and in its own stage."""
    return stage in (ALL, _label(skill_name))


def run_repeat(seed: int, protocol: Protocol, *, stage: str = "all", workspace: str = "table",
               method: str = PaperReadout.name, progress: Progress = _no_progress) -> dict:
    """Train from scratch with ``seed`` (the curriculum) and test the stages asked for.

    Returns:
        {"gaze": ..., "arm": ..., "eye_hand": ..., "env_change": ..., "maps": ..., "seconds": ...}
        with the keys of the stages that were tested.
    """
    test_rng = np.random.default_rng([seed, 1])  # test targets: a stream of their own
    p = protocol
    reading = reading_named(p.reading)
    out: dict = {"seed": seed, "seconds": {}, "maps_after": {}}
    with build_nico(seed=seed, workspace=workspace, method=method, epochs=p.epochs,
                    streams=Streams(seed), sensing=p.sensing,
                    reality=reality_named(p.reality)) as nico:
        world, skills = nico.world, nico.skills
        # the tests' own acts and scores (placing balls, the arm's test poses) read the truth:
        # the same body and eyes, as the simulator
        truth = replace(world, body=nico.body, sensing=SIMULATOR)
        skills.reacher.corrective = p.corrective
        t = time.perf_counter()
        collect = {}
        if reading.arm_samples == "interpolated":
            collect[ARM.name] = lambda world, n, tick: _interpolated_arm(skills.arm, world, n, tick)
        for skill, got in curriculum(
                skills, world, {k: p.iterations[k] for k in _trained_in(stage)},
                progress=lambda name, n: progress(f"{_label(name)}: babbling", n),
                collect=collect):
            if skill is skills.eye_hand:
                out[f"{skill.name}_cancelled"] = got.cancelled
            out["maps_after"][skill.name] = _stage_maps(skills, skill)
            if _tested_in(stage, skill.name):
                tick = progress(f"{_label(skill.name)}: testing", p.trials)
                out[skill.name] = _TESTS[skill.name](world, truth, skills, p, workspace,
                                                     test_rng, tick, reading, got.rows)
            out["seconds"][skill.name] = time.perf_counter() - t
            t = time.perf_counter()
        if stage in (ALL, ENV_CHANGE):
            out["env_change"] = _env_change(world, truth, skills, p, workspace, test_rng,
                                            progress, reading)
            out["seconds"]["env_change"] = time.perf_counter() - t
        out["maps"] = _map_info(skills)
        out["links"] = {link.name: {"links": link.assoc.n_links,
                                    "connected_sensory": link.assoc.connected("sensory"),
                                    "connected_motor": link.assoc.connected("motor")}
                        for link in skills.links()}
        out["frames_rendered"] = world.eye.frames
    return out


def _label(skill_name: str) -> str:
    return skill_name.replace("_", "-")


def _test_reaches(world, truth, skills, p: Protocol, workspace, test_rng, tick,
                  reading: Reading, rows: np.ndarray) -> dict:
    """Reach for balls where held-out arm poses put the hand in the workspace, or (the reading's
    ``eye_hand_targets``: ``training``) where the training triplets held it."""
    if reading.eye_hand_targets == "training":
        targets = skills.eye_hand.fields(rows)["hand_cm"][_pick(test_rng, len(rows), p.trials)]
    else:
        _, targets, _ = sample_arm_configs(test_rng, p.trials, workspace)
    return reach_trials(world, skills.reacher, targets, tick, truth=truth.body)


# each skill's test (Table II's rows): (the learner's world, the truth's world, skills, protocol,
# workspace, test rng, tick, reading, the stage's training rows) -> its figures. The gaze's and
# the arm's tests pose the robot and score from the truth (the skills learn nothing there)
_TESTS = {
    GAZE.name: lambda world, truth, skills, p, ws, rng, tick, reading, rows: gaze_trials(
        truth, skills.gaze, rng, p.trials, tick),
    ARM.name: lambda world, truth, skills, p, ws, rng, tick, reading, rows: arm_trials(
        truth, skills.arm, rng, p.trials, tick, targets=reading.arm_targets, rows=rows,
        corrective=p.corrective),
    EYE_HAND.name: _test_reaches,
}


def _env_change(world, truth, skills, p: Protocol, workspace, test_rng, progress,
                reading: Reading = DEFAULT_READING) -> dict:
    """The locked shoulder: the same targets before and after learning from the damaged body."""
    # the free arm's targets: some are now out of reach (as in the paper); or, the reading's
    # env_change_targets ``reachable``, only targets the locked arm can reach
    locked = {LOCKED_JOINT: LOCK_DEG} if reading.env_change_targets == "reachable" else None
    _, targets, _ = sample_arm_configs(test_rng, p.env_change_trials, workspace, locked=locked)
    truth.body.lock_joint(LOCKED_JOINT, LOCK_DEG)
    original = reach_trials(world, skills.reacher, targets,
                            progress("locked shoulder: original model", len(targets)),
                            truth=truth.body)
    got = skills.collect(skills.eye_hand, world, p.env_change_iterations,
                         tick=progress("locked shoulder: babbling", p.env_change_iterations))
    skills.eye_hand.learn(got.rows)
    adapted = reach_trials(world, skills.reacher, targets,
                           progress("locked shoulder: adapted model", len(targets)),
                           truth=truth.body)
    # the share of these targets the locked arm can reach at all (3 cm): what either model's
    # success is bounded by
    bound = ceiling(targets, locked={LOCKED_JOINT: LOCK_DEG})
    return {"original": original, "adapted": adapted, "cancelled": got.cancelled,
            "ceiling": bound}


def _stage_maps(skills: Repertoire, skill) -> dict:
    """After ``skill`` has learnt: the neurons of every map grown so far, and how many of them
    the skill's own associations link (None: not one of its maps), as the paper counts them in
    section V: {map: {"neurons", "connected"}}."""
    connected = {}
    for link in skill.links():
        connected[link.sensory] = link.assoc.connected("sensory")
        connected[link.motor] = link.assoc.connected("motor")
    return {name: {"neurons": gwr.n_neurons, "connected": connected.get(name)}
            for name, gwr in skills.maps().items() if gwr.n_neurons}


def _map_info(skills: Repertoire) -> dict:
    """Neurons per map, and how many of them any association links."""
    linked: dict[str, set] = {}
    for link in skills.links():
        s_ids, m_ids, _ = link.assoc.table()
        linked.setdefault(link.sensory, set()).update(s_ids.tolist())
        linked.setdefault(link.motor, set()).update(m_ids.tolist())
    return {name: {"neurons": gwr.n_neurons, "connected": len(linked.get(name, ()))}
            for name, gwr in skills.maps().items()}


def _aggregate(values: list) -> dict | float:
    """Mean and standard deviation over repeats, key by key."""
    first = values[0]
    if first is None:
        return None
    if isinstance(first, dict):
        return {k: _aggregate([v[k] for v in values]) for k in first}
    arr = np.asarray(values, np.float64)
    return {"mean": float(arr.mean()), "std": float(arr.std())}


def check_protocol(protocol: Protocol, *, workspace: str, method: str) -> None:
    """A ValueError that says what to change when the protocol's sensing cannot do what it asks:
    a corrective sub-movement (it steps by the hand's seen error, which the simulator alone
    reports of an empty hand), or one eye in free space (no depth off the table)."""
    check_sensing(protocol.sensing)
    if protocol.sensing == SIMULATOR:
        return
    if protocol.corrective:
        raise ValueError("--corrective steps by the hand's seen error, which only --sensing "
                         "simulator gives of an empty hand; drop --corrective or use --sensing "
                         "simulator")
    if workspace == "free" and readout_named(method).eyes != 2:
        raise ValueError(f"--method {method} has one eye, which cannot sense a hand's depth off "
                         "the table; use a two-eyed method (stereo, maps-stereo) in the free "
                         "workspace, or --sensing simulator")


def evaluate(*, stage: str = "all", workspace: str = "table", method: str = PaperReadout.name,
             protocol: Protocol = PAPER_PROTOCOL, seed: int = 0,
             progress: Progress = _no_progress,
             map_repeats: Callable[[list[tuple]], list[dict]] | None = None) -> dict:
    """Run ``protocol.repeats`` repeats with seeds seed, seed+1, ... and aggregate them.

    Args:
        map_repeats: runs the repeats, given their (seed, protocol, stage, workspace, method),
            and returns their results in that order (e.g. on a pool of workers); default: one
            after the other here, with ``progress``. Each repeat depends on its seed alone, so
            the results are the same either way.
    """
    if stage not in STAGES:
        raise ValueError(f"unknown stage {stage!r}; choose one of {', '.join(STAGES)}")
    if workspace not in WORKSPACES:
        raise ValueError(f"unknown workspace {workspace!r}; choose one of {', '.join(WORKSPACES)}")
    readout_named(method)  # a ValueError naming the readouts
    reading_named(protocol.reading)  # a ValueError naming the readings
    check_protocol(protocol, workspace=workspace, method=method)
    t0 = time.perf_counter()
    repeats = [(seed + r, protocol, stage, workspace, method) for r in range(protocol.repeats)]
    if map_repeats is None:
        runs = [run_repeat(s, p, stage=st, workspace=w, method=m, progress=progress)
                for s, p, st, w, m in repeats]
    else:
        runs = map_repeats(repeats)
    result: dict = {"stage": stage, "workspace": workspace, "method": method,
                    "protocol": asdict(protocol), "seeds": [r["seed"] for r in runs]}
    for key in (s.name for s in SKILLS):
        if key in runs[0]:
            result[key] = _aggregate([r[key] for r in runs])
    if "env_change" in runs[0]:
        result["env_change"] = {
            side: _aggregate([r["env_change"][side] for r in runs])
            for side in ("original", "adapted", "ceiling")}
    result["reading"] = protocol.reading
    result["maps"] = _aggregate([r["maps"] for r in runs])
    result["maps_after"] = _aggregate([r["maps_after"] for r in runs])
    result["links"] = _aggregate([r["links"] for r in runs])
    result["seconds"] = _aggregate([r["seconds"] for r in runs])
    result["seconds"]["total"] = time.perf_counter() - t0
    result["repeats"] = runs
    return result


def _fmt(v: dict | None, scale: float = 1.0, digits: int = 2) -> str:
    if v is None:
        return "-"
    return f"{v['mean'] * scale:.{digits}f} (±{v['std'] * scale:.{digits}f})"


def _close(ours: dict) -> str:
    """The success within 1 cm, beside the paper's 3 cm (results written before it: none)."""
    v = ours.get("success_1cm_rate")
    return "" if v is None else f"; 1 cm {100 * v['mean']:.1f} %"


def _paper(v: float | None, scale: float = 1.0, digits: int = 2) -> str:
    return "-" if v is None else f"{v * scale:.{digits}f}"


def format_table(result: dict) -> str:
    """Table II: ours beside the paper's, one row per stage; then each map's neurons after each
    stage beside the paper's counts."""
    rows = [("stage", "median", "min", "max", "success (3 cm; 1 cm)", "paper: median", "min",
             "max", "success")]

    def add(name, ours, paper, unit):
        success = "success_rate" in ours
        rows.append((name, _fmt(ours.get(f"median_{unit}")), _fmt(ours.get(f"min_{unit}")),
                     _fmt(ours.get(f"max_{unit}")),
                     _fmt(ours.get("success_rate"), 100, 1) + " %" + _close(ours) if success
                     else "",
                     *(_paper(paper.get(f"{k}_{unit}")) for k in ("median", "min", "max")),
                     _paper(paper.get("success_rate"), 100, 1) + " %"
                     if "success_rate" in paper else ""))

    for s in SKILLS:
        if s.name in result:
            unit = UNITS[s.name]
            add(f"{s.stage} ({unit})", result[s.name], PAPER_TABLE[s.name], unit)
    if "env_change" in result:
        for side in ("original", "adapted"):
            add(f"locked shoulder, {side} (cm)", result["env_change"][side],
                PAPER_TABLE["env_change"][side], "cm")
    eye_hand = result.get(EYE_HAND.name, {})
    head = (f"method {result['method']}, workspace {result['workspace']}, reading "
            f"{result.get('reading', DEFAULT_READING.name)}, {len(result['seeds'])} repeat(s), "
            f"seeds {result['seeds']}")
    secs = result["seconds"]
    stage_times = ", ".join(f"{k} {v['mean']:.1f} s" for k, v in secs.items() if k != "total")
    out = [head, *_columns(rows)]
    if "env_change" in result:
        out.append(f"locked shoulder: the locked arm can reach "
                   f"{_fmt(result['env_change']['ceiling'], 100, 1)} % of its targets (3 cm)")
    if "estimate_median_cm" in eye_hand:
        out.append(f"eye-hand error in two (medians): the estimate "
                   f"{_fmt(eye_hand['estimate_median_cm'])} cm from the ball, the hand "
                   f"{_fmt(eye_hand['arm_median_cm'])} cm from the estimate")
    if "depth_median_cm" in eye_hand:
        out.append(f"eye-hand estimate, error along the line of sight (depth): median "
                   f"{_fmt(eye_hand['depth_median_cm'])} cm, 90th percentile "
                   f"{_fmt(eye_hand['depth_p90_cm'])} cm, bias {_fmt(eye_hand['depth_bias_cm'])} cm")
    out += _corrected_lines(result)
    maps = _maps_rows(result.get("maps_after", {}))
    if len(maps) > 1:
        out += ["", *_columns(maps)]
    return "\n".join([*out, f"time per repeat: {stage_times}; total {secs['total']:.1f} s"])


def _corrected_lines(result: dict) -> list[str]:
    """The figures after a corrective sub-movement, where the protocol made one."""
    parts = []
    for key, name in ((ARM.name, ARM.stage), (EYE_HAND.name, EYE_HAND.stage)):
        c = result.get(key, {}).get("corrected")
        if c:
            rate = f", success {_fmt(c['success_rate'], 100, 1)} %{_close(c)}" \
                if "success_rate" in c else ""
            parts.append(f"{name} median {_fmt(c['median_cm'])} cm{rate}")
    for side in ("original", "adapted"):
        c = result.get("env_change", {}).get(side, {}).get("corrected")
        if c:
            parts.append(f"locked {side} success {_fmt(c['success_rate'], 100, 1)} %{_close(c)}")
    return ["with a corrective sub-movement: " + "; ".join(parts)] if parts else []


def _maps_rows(after: dict) -> list[tuple]:
    """After each stage, each map's neurons and how many the stage's association links, ours
    (mean over repeats) beside the paper's."""
    rows = [("after stage", "map", "neurons", "linked", "paper: neurons", "linked")]
    for s in SKILLS:
        if s.name not in after:
            continue  # a stage this evaluation did not run
        ours = after[s.name]
        paper = {m: (n, c) for m, n, c in PAPER_MAPS.get(s.name, ())}
        mine_only = [m for m in ours if m not in paper and ours[m].get("connected") is not None]
        for name in [*paper, *mine_only]:
            mine = ours.get(name) or {}
            n, c = paper.get(name, (None, None))
            rows.append((s.stage, name,
                         *(f"{mine[k]['mean']:.0f}" if mine.get(k) else "-"
                           for k in ("neurons", "connected")),
                         "-" if n is None else str(n), "-" if c is None else str(c)))
    return rows


def _columns(rows: list[tuple]) -> list[str]:
    widths = [max(len(r[i]) for r in rows) for i in range(len(rows[0]))]
    lines = ["  ".join(c.ljust(w) for c, w in zip(r, widths)).rstrip() for r in rows]
    lines.insert(1, "  ".join("-" * w for w in widths))
    return lines
