"""The lifelong agent: bootstrap with the paper's curriculum, then step after step of scenario
events, babbling, GWR growth with replay, Hebbian learning and reach attempts, checkpointed into
its memory.
"""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass
from typing import Callable

import numpy as np

from nico_life.body import NicoBody
from nico_life.scenario import Event, Scenario
from nico_life.skills.arm import REST_POSE, ArmSkill
from nico_life.skills.eye_hand import SUCCESS_CM, EyeHandSkill
from nico_life.skills.gaze import GazeSkill
from nico_life.skills.perception import Eye
from nico_life.skills.workspace import sample_arm_configs
from nico_life.store import ExperienceBuffer, MemoryStore

__all__ = ["Agent", "StepSummary", "MAPS", "ASSOCIATIONS"]

log = logging.getLogger("nico_life.agent")

MAPS = ("gaze_sensory", "gaze_motor", "arm_sensory", "arm_motor", "eye_hand_head")
ASSOCIATIONS = {"gaze": ("gaze_sensory", "gaze_motor"), "arm": ("arm_sensory", "arm_motor"),
                "eye_hand": ("eye_hand_head", "arm_sensory")}
REPLAY_FACTOR = 4  # replayed samples per new sample
TOUCH_CM = 1.0  # a reach this close counts as the hand being where the eye looked


@dataclass(frozen=True)
class StepSummary:
    step: int
    success_rate: float
    median_cm: float
    events: tuple[Event, ...]
    seconds: float


class Agent:
    """A NICO that keeps learning; its memory lives in ``store``.

    Args:
        scenario: what to run.
        store: an open, writable memory; if it holds a checkpoint the agent continues from it.
    """

    def __init__(self, scenario: Scenario, store: MemoryStore):
        self.scenario = sc = scenario
        self.store = store
        self.rng = np.random.default_rng(sc.seed)
        self.body = NicoBody(seed=sc.seed, table=sc.workspace == "table")
        self.eye = Eye(self.body, rng=self.rng)
        self.gaze = GazeSkill(rng=self.rng, epochs=sc.epochs, method=sc.method)
        self.arm = ArmSkill(rng=self.rng, epochs=sc.epochs, method=sc.method,
                            experience_capacity=sc.experience_capacity)
        self.eye_hand = EyeHandSkill(self.arm, rng=self.rng, epochs=sc.epochs, method=sc.method,
                                     experience_capacity=sc.experience_capacity)
        # the skills' own memories are the experience the store keeps and the agent replays
        self.experience = {"gaze": ExperienceBuffer(4, capacity=sc.experience_capacity, rng=self.rng),
                           "arm": self.arm.memory, "eye_hand": self.eye_hand.memory}
        self.target_region: dict | None = None
        self.step = 0  # the next step to run
        self.bootstrapped = False
        if store.last_step() is not None:
            self._restore()
        else:
            self._track()

    # ------------------------------------------------------------------------------- memory
    def maps(self) -> dict:
        return {"gaze_sensory": self.gaze.sensory, "gaze_motor": self.gaze.motor,
                "arm_sensory": self.arm.sensory, "arm_motor": self.arm.motor,
                "eye_hand_head": self.eye_hand.head}

    def associations(self) -> dict:
        return {"gaze": self.gaze.assoc, "arm": self.arm.assoc, "eye_hand": self.eye_hand.assoc}

    def _track(self) -> None:
        for name, gwr in self.maps().items():
            self.store.track_map(name, gwr)
        for name, assoc in self.associations().items():
            s, m = ASSOCIATIONS[name]
            self.store.track_association(name, assoc, sensory=s, motor=m)
        for skill, buf in self.experience.items():
            self.store.track_experience(skill, buf)

    def _restore(self) -> None:
        st = self.store
        state = st.state()
        self.rng.bit_generator.state = state["rng"]
        maps = {name: st.restore_map(name, rng=self.rng) for name in MAPS}
        self.gaze.sensory, self.gaze.motor = maps["gaze_sensory"], maps["gaze_motor"]
        self.arm.sensory, self.arm.motor = maps["arm_sensory"], maps["arm_motor"]
        self.eye_hand.head = maps["eye_hand_head"]
        self.gaze.assoc = st.restore_association("gaze")
        self.arm.assoc = st.restore_association("arm")
        self.eye_hand.assoc = st.restore_association("eye_hand")
        self.gaze.rebind()
        self.arm.rebind()
        self.eye_hand.rebind()
        for skill in self.experience:
            self.experience[skill] = st.restore_experience(skill, rng=self.rng)
        self.arm.memory = self.experience["arm"]
        self.eye_hand.memory = self.experience["eye_hand"]
        self.body.set_state({"physics": state["body"], **state["body_meta"]})
        self.eye.noise_px = state["noise_px"]
        self.target_region = state["target_region"]
        self.arm.health.set_state(state["health"])
        self.step = int(state["next_step"])
        self.bootstrapped = True

    def checkpoint(self):
        body = self.body.get_state()
        state = {"rng": self.rng.bit_generator.state, "body": body["physics"],
                 "body_meta": {"locks": body["locks"], "ball_in_hand": body["ball_in_hand"]},
                 "noise_px": self.eye.noise_px, "target_region": self.target_region,
                 "health": self.arm.health.get_state(), "next_step": self.step,
                 "frames": self.eye.frames}
        for name, gwr in self.maps().items():
            self.store.record_metric(self.step, f"neurons:{name}", gwr.n_neurons)
        info = self.store.checkpoint(self.step, state=state)
        log.info("checkpoint at step %d: %d rows in %.1f ms", self.step, info.rows_written,
                 1e3 * info.seconds)
        return info

    # ---------------------------------------------------------------------------- bootstrap
    def bootstrap(self, progress: Callable[[str, int], Callable[[int], None]] | None = None) -> None:
        """The paper's curriculum: gaze, then arm, then eye-hand, at the scenario's sizes."""
        sc, body, rng = self.scenario, self.body, self.rng
        task = progress or (lambda name, total: (lambda n=1: None))
        t = time.perf_counter()
        S, M = self.gaze.collect(body, self.eye, rng, sc.gaze_iterations,
                                 tick=task("bootstrap: gaze babbling", sc.gaze_iterations))
        self.gaze.learn(S, M)
        self.experience["gaze"].add(np.hstack([S, M]), step=0)
        body.move_to(REST_POSE)
        H, Q = self.arm.collect(body, rng, sc.arm_iterations,
                                tick=task("bootstrap: arm babbling", sc.arm_iterations))
        self.arm.learn(H, Q)
        H, Q, A, cancelled = self.eye_hand.collect(
            body, self.eye, self.gaze, rng, sc.eye_hand_iterations, sc.workspace,
            tick=task("bootstrap: eye-hand babbling", sc.eye_hand_iterations))
        self.eye_hand.learn(H, Q, A)
        self.bootstrapped = True
        log.info("bootstrap done in %.1f s (%d eye-hand iterations cancelled); maps: %s",
                 time.perf_counter() - t, cancelled,
                 ", ".join(f"{n} {g.n_neurons}" for n, g in self.maps().items()))
        self.checkpoint()

    # --------------------------------------------------------------------------------- a step
    def apply_event(self, event: Event) -> None:
        a = event.args
        if event.kind == "lock_joint":
            self.body.lock_joint(a["joint"], a["angle_deg"])
        elif event.kind == "unlock_joint":
            self.body.unlock_joint(a["joint"])
        elif event.kind == "target_region":
            self.target_region = {"center_cm": list(a["center_cm"]), "radius_cm": a["radius_cm"]}
        elif event.kind == "sensor_noise":
            self.eye.noise_px = a["pixels"]
        self.store.record_event(self.step, event.kind, a)
        log.info("step %d: %s", self.step, event.describe())

    def _targets(self, n: int) -> np.ndarray:
        """Fresh reach targets in the workspace (within the target region when one is set)."""
        if self.target_region is None:
            return sample_arm_configs(self.rng, n, self.scenario.workspace)[1]
        c = np.asarray(self.target_region["center_cm"])
        r = self.target_region["radius_cm"]
        picked = np.zeros((0, 3))
        for _ in range(50):
            _, hand, _ = sample_arm_configs(self.rng, 64 * n, self.scenario.workspace)
            picked = np.vstack([picked, hand[np.linalg.norm(hand - c, axis=1) <= r]])
            if len(picked) >= n:
                return picked[:n]
        log.warning("target region %s holds few reachable targets; using the whole workspace", c)
        return np.vstack([picked, sample_arm_configs(self.rng, n, self.scenario.workspace)[1]])[:n]

    def _learn(self, skill: str, new: np.ndarray, learn: Callable[..., None], split) -> None:
        """Online update on the new samples, replay from stored experience, then remember them."""
        buf = self.experience[skill]
        if len(new):
            learn(*split(new), epochs=1)
        if self.scenario.replay_epochs and len(buf):
            k = min(len(buf), REPLAY_FACTOR * max(len(new), 16))
            replay = buf.rows[self.rng.choice(len(buf), k, replace=False)]
            self._replay(skill, replay, split)
        if len(new) and skill == "gaze":  # the arm and eye-hand skills remember their own
            buf.add(new, step=self.step)

    def _replay(self, skill: str, rows: np.ndarray, split) -> None:
        e = self.scenario.replay_epochs
        parts = split(rows)
        if skill == "gaze":
            self.gaze.sensory.fit(parts[0], e)
            self.gaze.motor.fit(parts[1], e)
        elif skill == "arm":
            self.arm.sensory.fit(parts[0], e)
            self.arm.motor.fit(parts[1], e)
        else:
            self.eye_hand.head.fit(parts[2], e)

    def run_step(self) -> StepSummary:
        """Events due now, babbling, learning, reach attempts; a checkpoint when due."""
        t0 = time.perf_counter()
        sc, body, rng = self.scenario, self.body, self.rng
        for buf in self.experience.values():
            buf.step = self.step  # rows added from here on are stamped with this step
        events = tuple(sc.events_at(self.step))
        for event in events:
            self.apply_event(event)
        # babbling
        S, M = self.gaze.collect(body, self.eye, rng, sc.babble_gaze) if sc.babble_gaze else \
            (np.zeros((0, 2)), np.zeros((0, 2)))
        body.move_to(REST_POSE)
        H, Q = self.arm.collect(body, rng, sc.babble_arm) if sc.babble_arm else \
            (np.zeros((0, 3)), np.zeros((0, 4)))
        He, Qe, Ae, _ = self.eye_hand.collect(body, self.eye, self.gaze, rng, sc.babble_eye_hand,
                                              sc.workspace) if sc.babble_eye_hand else \
            (np.zeros((0, 3)), np.zeros((0, 4)), np.zeros((0, 2)), 0)
        # reach attempts: their outcomes are metrics and new experience
        errors = []
        fb_arm, fb_eh = [], []
        for target in self._targets(sc.reach_attempts):
            body.place_ball(target)
            r = self.eye_hand.reach(body, self.eye, self.gaze)
            errors.append(r.error_cm)
            self.store.record_metric(self.step, "reach_error_cm", r.error_cm)
            if not r.seen:
                continue
            self.store.record_metric(self.step, "gaze_error_px", r.gaze_error_px)
            self.arm.health.observe(r.before, r.command, r.reached)
            hand = body.hand_position_cm()
            fb_arm.append(np.concatenate([hand, r.reached]))
            # the head centred the ball, not the hand: only a hand that touches the ball makes an
            # eye-hand sample (a 3 cm miss recorded as "here is where I looked" would teach
            # the head -> hand map a 3 cm error)
            if r.error_cm <= TOUCH_CM:
                fb_eh.append(np.concatenate([hand, r.reached, r.head]))
        # growth, replay and links
        arm_new = np.vstack([np.hstack([H, Q]), np.reshape(fb_arm, (-1, 7))])
        eh_new = np.vstack([np.hstack([He, Qe, Ae]), np.reshape(fb_eh, (-1, 9))])
        self._learn("gaze", np.hstack([S, M]), self.gaze.learn, lambda r: (r[:, :2], r[:, 2:]))
        self._learn("arm", arm_new, self.arm.learn, lambda r: (r[:, :3], r[:, 3:]))
        self._learn("eye_hand", eh_new, self.eye_hand.learn,
                    lambda r: (r[:, :3], r[:, 3:7], r[:, 7:]))
        errors = np.array(errors)
        summary = StepSummary(self.step, float(np.mean(errors <= SUCCESS_CM)),
                              float(np.median(errors)), events, time.perf_counter() - t0)
        self.step += 1
        if self.step % sc.checkpoint_every == 0:
            self.checkpoint()
        return summary

    def close(self) -> None:
        self.body.close()
