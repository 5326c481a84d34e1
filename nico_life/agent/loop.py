"""The lifelong agent: the paper's curriculum as a bootstrap, then step after step of scenario
events, babbling, reach attempts, and learning with replay, checkpointed into its memory.

One step, in the order the code runs it:

1. the scenario events due at this step (:mod:`nico_life.events`: a lock, an encoder or an eye
   off, a tool, a weak servo, another ball, the targets moved, eye noise);
2. practice: each skill in turn (gaze, arm, eye-hand) practises the iterations of the schedule
   (babbling; on a table the eye-hand skill puts the ball down and looks at it);
3. reach attempts at fresh targets: gaze at the ball, then reach; the errors are metrics, every
   seen reach is an arm sample, and what the eye-hand skill makes of it
   (:meth:`~nico_life.skills.practice.TablePractice.after_reach`) an eye-hand sample;
4. learning, skill by skill: first the skill's predictions for the new rows are tested (a jump
   in their errors is a surprise: the body or the world changed, and the skill's memory turns
   over to what comes after, :mod:`nico_life.skills.tools.surprise`); then one online GWR pass
   and Hebbian update over the new rows (which the skill then remembers), then replay of
   remembered rows (4 per new row, at least 64);
5. the probe when one is due (held-out targets, reached without learning: the clean curve);
6. a checkpoint when one is due; after it, a snapshot (a whole copy of the memory, to restore or
   fork from) when one of the scenario's ``snapshots.every`` steps has passed since the last.

With ``learning: false`` (a frozen baseline, the paper's "original model") steps 2 and 4 are
skipped and nothing of a reach is kept: the agent stays what its bootstrap made it.

A checkpoint that fails (disk full, read-only file, I/O error) is retried at the next one, with
a warning each time, while the agent keeps learning; after three failures in a row the agent
stops with :class:`MemoryUnwritable`, and the memory holds its last good checkpoint.
"""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass
from typing import Callable

import numpy as np

from nico_life.agent.probe import Probe, ProbeResult
from nico_life.agent.robot import body_label, connect_robot
from nico_life.agent.state import AgentState
from nico_life.events import event_kind
from nico_life.body.reality import Reality, reality_named
from nico_life.scenario import Event, Scenario, reality_path
from nico_life.skills.base import Skill
from nico_life.skills.curriculum import curriculum
from nico_life.skills.nico import build_nico
from nico_life.skills.tools.surprise import Surprise
from nico_life.skills.tools.trial import reach_trial, sensed_reach, success_rate
from nico_life.skills.tools.workspace import targets_in_region
from nico_life.store import CheckpointError, CheckpointInfo, MemoryStore, StoreError, digest_of
from nico_life.streams import SingleStream, Streams

__all__ = ["Agent", "MemoryUnwritable", "StepSummary", "MAX_FAILED_CHECKPOINTS"]

log = logging.getLogger("nico_life.agent")

REPLAY_FACTOR = 4  # replayed samples per new sample
STALE_LINKS = 0.01  # after a surprise, the weight left to a skill's links from before it
MAX_FAILED_CHECKPOINTS = 3  # in a row; then the agent stops


class MemoryUnwritable(Exception):
    """Checkpoints keep failing; the memory holds its last good checkpoint. The message is one
    line naming the file, the cause and the fix."""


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

    Every random choice draws from the run's streams (:mod:`nico_life.streams`), one per
    component; a memory from before the streams goes on drawing from its one generator.
    """

    def __init__(self, scenario: Scenario, store: MemoryStore):
        self.scenario = sc = scenario
        self.store = store
        state = self._saved_state(store)
        streams = SingleStream(np.random.default_rng(sc.seed)) \
            if state is not None and state.single_stream else Streams(sc.seed)
        # a physical NICO (or a virtual bus's): the skills drive it, its truth (if any) scores
        self.connection = connect_robot(sc) if sc.body.physical else None
        try:
            self.nico = nico = self._build(sc, state, streams)
        except BaseException:
            if self.connection is not None:
                self.connection.close()
            raise
        self.streams, self.body, self.eye, self.world = nico.streams, nico.body, nico.eye, nico.world
        # what moves and senses (the body itself, its senses, or a physical NICO); ``body`` is
        # the truth: None on a physical NICO
        self.robot = nico.robot
        self.body_label = body_label(self.connection)
        self.skills = nico.skills
        self.skills.explore(sc.schedule.goals, workspace=sc.workspace)
        self.surprises = {s.name: Surprise(floor=s.surprise_floor) for s in self.skills}
        self.skills.arm.corrects = sc.learning  # the frozen model reaches as it was made
        self.skills.reacher.corrective = sc.schedule.corrective
        # reach targets: anywhere the whole arm reaches (a locked joint does not move them)
        self.target_poses = nico.target_poses
        self.probe = Probe(seed=sc.seed, workspace=sc.workspace, targets=sc.probe.targets,
                           sensing=sc.sensing) if sc.probe.every and self.body is not None \
            else None  # a physical NICO has no truth to score a probe
        self.target_region: dict | None = None
        self.step = 0  # the next step to run
        self.moves = 0  # physical moves made learning and reaching (the probe's not counted)
        self.motions = 0  # the commanded motions among them (a babbled motion's stops are one)
        self.clock_us = 0  # the robot's clock: the microseconds those moves take NICO
        self.bootstrapped = False
        self.failed_checkpoints = 0  # in a row
        # called with the step of each checkpoint written (a live recording logs the maps)
        self.checkpoint_listeners: list[Callable[[int], None]] = []
        if state is not None:
            self._restore(state)
        else:
            self._track()
        # the snapshot taken last: each multiple of snapshots.every passed gets one
        self._snapshot_mark = self.step // sc.snapshots.every if sc.snapshots.every else 0

    # ------------------------------------------------------------------------------- memory
    @staticmethod
    def _saved_state(store: MemoryStore) -> AgentState | None:
        """The state of the memory's last checkpoint (None before the first one)."""
        if store.last_step() is None:
            return None
        try:
            return AgentState.from_rows(store.state())
        except KeyError as exc:
            raise StoreError(f"{store.path}: not an agent's memory (its state has no {exc} row); "
                             "was it written by `nico-life run`?") from None

    def maps(self) -> dict:
        return self.skills.maps()

    def digest(self) -> str:
        """The digest of what the agent has learnt (equals ``stats``' after a checkpoint)."""
        return digest_of(self.skills.maps(), self.skills.associations(), self.skills.models())

    def _track(self) -> None:
        for name, gwr in self.skills.maps().items():
            self.store.track_map(name, gwr)
        for link in self.skills.links():
            self.store.track_association(link.name, link.assoc, sensory=link.sensory,
                                         motor=link.motor)
        for skill in self.skills:
            self.store.track_experience(skill.name, skill.memory)
        for name, models in self.skills.models().items():
            self.store.track_models(name, models)

    def _build(self, sc: Scenario, state: AgentState | None, streams):
        """The NICO the scenario asks for: simulated in its reality, or the connection's."""
        robot = {} if self.connection is None else {"robot": self.connection.body,
                                                    "truth": self.connection.truth}
        return build_nico(
            seed=sc.seed, workspace=sc.workspace, method=sc.method, epochs=sc.bootstrap.epochs,
            experience_capacity=sc.experience_capacity, streams=streams,
            arm_motor_activity=sc.maps.arm_motor_activity_threshold, sensing=sc.sensing,
            reality=self._reality(sc, state), **robot)

    @staticmethod
    def _reality(sc: Scenario, state: AgentState | None):
        """The body's reality: the memory's own record when it has one (the same robot, whatever
        the file says now), else the scenario's (a file's path relative to the scenario's)."""
        if sc.body.physical:
            return None
        if state is not None and state.reality is not None:
            return Reality.from_json(state.reality)
        return reality_named(reality_path(sc.reality, sc.source))

    def _restore(self, state: AgentState) -> None:
        st = self.store
        self.streams.set_state(state.streams)
        for name, gwr in self.skills.maps().items():
            st.load_map(name, into=gwr)
        for link in self.skills.links():
            st.load_association(link.name, into=link.assoc)
        for name, models in self.skills.models().items():
            st.load_models(name, into=models)
        for skill in self.skills:
            st.load_experience(skill.name, into=skill.memory)
            skill.set_state(state.skills.get(skill.name, {}))
        self.skills.set_state(state.repertoire or {})
        for skill in self.skills:
            kept = (state.adaptation or {}).get(skill.name, {})
            skill.memory.restore_turnover(kept.get("trusted_from"))
            self.surprises[skill.name].set_state(kept.get("surprise", []))
        if self.body is not None and state.physics is not None:
            self.body.set_state({"physics": state.physics, "locks": state.locks,
                                 "ball_in_hand": state.ball_in_hand,
                                 "changes": state.body_changes,
                                 "reality_live": state.reality_live})
        elif self.body is not None:
            log.warning("%s: its last checkpoint was made on a physical NICO (no simulator "
                        "state): the simulated body starts where it stands", self.store.path)
        self.eye.noise_px = state.noise_px
        self.target_region = state.target_region
        if state.poses is not None:  # None: the pools as the seed makes them
            self.world.poses.set_state(state.poses["babble"])
            self.target_poses.set_state(state.poses["targets"])
        self.step = int(state.next_step)
        self.moves = int(state.moves or 0)
        self.motions = int(state.motions or 0)
        self.clock_us = round(1e6 * (state.clock_s or 0.0))
        self.bootstrapped = True

    def _state(self) -> AgentState:
        if self.body is not None:  # go on from here as a body restored from here does
            self.body.rederive()
        body = self.body.get_state() if self.body is not None else {
            "physics": None, "locks": {}, "ball_in_hand": self.robot.ball_in_hand,
            "changes": None}  # a physical NICO: the robot is where it is
        return AgentState(
            next_step=self.step, streams=self.streams.get_state(), physics=body["physics"],
            locks=body["locks"], ball_in_hand=body["ball_in_hand"], noise_px=self.eye.noise_px,
            target_region=self.target_region,
            poses={"babble": self.world.poses.get_state(), "targets": self.target_poses.get_state()},
            skills={s.name: s.get_state() for s in self.skills}, body_changes=body["changes"],
            repertoire=self.skills.get_state() or None,
            moves=self.moves, motions=self.motions, clock_s=self.clock_us / 1e6,
            sensing=self.scenario.sensing, world=self.scenario.world,
            # the in-process body's reality (a virtual bus's body keeps its own, behind the wire)
            reality=None if self.connection is not None else self.body.reality.to_json(),
            reality_live=body.get("reality_live"),
            method=self.scenario.method, body=self.body_label,
            adaptation={s.name: {"trusted_from": s.memory.trusted_from,
                                 "surprise": self.surprises[s.name].get_state()}
                        for s in self.skills})

    def checkpoint(self, *, final: bool = False) -> CheckpointInfo | None:
        """Write what changed since the last good checkpoint.

        Args:
            final: the last chance (the agent is stopping): a failure raises at once.

        Returns:
            What was written, or None when the write failed and will be retried.

        Raises:
            MemoryUnwritable: the third failure in a row, or a failed final checkpoint.
        """
        for name, gwr in self.skills.maps().items():
            self.store.record_metric(self.step, f"neurons:{name}", gwr.n_neurons)
        try:
            info = self.store.checkpoint(self.step, state=self._state().to_rows())
        except CheckpointError as exc:
            self.failed_checkpoints += 1
            if final or self.failed_checkpoints >= MAX_FAILED_CHECKPOINTS:
                raise self._unwritable(exc, final=final) from None
            log.warning("step %d: %s (failure %d of %d in a row; learning goes on, the next "
                        "checkpoint retries)", self.step, exc, self.failed_checkpoints,
                        MAX_FAILED_CHECKPOINTS)
            return None
        self.failed_checkpoints = 0
        log.info("checkpoint at step %d: %d rows in %.1f ms", self.step, info.rows_written,
                 1e3 * info.seconds)
        self._snapshot_if_due()
        for listener in self.checkpoint_listeners:
            listener(self.step)
        return info

    def _snapshot_if_due(self) -> None:
        """A snapshot right after the first checkpoint of each ``snapshots.every`` steps (the
        bootstrap's, at step 0, has none). A failed one is a warning: the memory is unharmed."""
        every = self.scenario.snapshots.every
        if not every or self.step // every <= self._snapshot_mark:
            return
        t = time.perf_counter()
        try:
            snap = self.store.take_snapshot(every=every, keep=self.scenario.snapshots.keep)
        except StoreError as exc:
            log.warning("%s", exc)
            return
        self._snapshot_mark = self.step // every
        log.info("snapshot of step %d: %.1f MB in %.1f ms (%s)", self.step, snap.size_bytes / 1e6,
                 1e3 * (time.perf_counter() - t), snap.path)

    def _unwritable(self, exc: CheckpointError, *, final: bool) -> MemoryUnwritable:
        last = self.store.last_step()
        n = self.failed_checkpoints
        what = f"{n} checkpoint{'s' if n > 1 else ''} in a row failed" + \
            (", the last as the run stopped" if final else "")
        kept = "no checkpoint yet" if last is None else f"the checkpoint of step {last}"
        return MemoryUnwritable(f"{exc.path}: {what}: {exc.cause}; {exc.fix} (the memory holds "
                                f"{kept})")

    # ---------------------------------------------------------------------------- bootstrap
    def bootstrap(self, progress: Callable[[str, int], Callable[[int], None]] | None = None) -> None:
        """The paper's curriculum (gaze, then arm, then eye-hand) at the scenario's sizes; with
        ``bootstrap: none`` nothing (the first probe and checkpoint, of empty maps)."""
        t = time.perf_counter()
        label = None if progress is None else \
            (lambda name, n: progress(f"bootstrap: {name.replace('_', '-')} babbling", n))
        before = self.robot.moves, self.robot.motions, self.robot.clock_us
        cancelled = sum(got.cancelled for _, got in curriculum(
            self.skills, self.world, self.scenario.bootstrap.iterations, progress=label))
        self._count_moves(before, 0, "bootstrap_")
        self.bootstrapped = True
        if self.scenario.bootstrap.none:
            log.info("no bootstrap: the agent learns from its first motion")
        else:
            log.info("bootstrap done in %.1f s (%d eye-hand iterations cancelled); maps: %s",
                     time.perf_counter() - t, cancelled, self.skills.describe())
        self.run_probe()
        self.checkpoint()

    def _count_moves(self, before: tuple[int, int, int], step: int, prefix: str = "") -> None:
        """Add the body's moves, motions and clock since ``before`` and record the totals
        (metrics ``moves``, ``motions``, ``clock_s``, each with ``prefix``)."""
        self.moves += self.robot.moves - before[0]
        self.motions += self.robot.motions - before[1]
        self.clock_us += self.robot.clock_us - before[2]
        self.store.record_metric(step, f"{prefix}moves", self.moves)
        self.store.record_metric(step, f"{prefix}motions", self.motions)
        self.store.record_metric(step, f"{prefix}clock_s", self.clock_us / 1e6)

    # --------------------------------------------------------------------------------- a step
    def apply_event(self, event: Event) -> None:
        event_kind(event.kind).apply(event.args, self)
        self.store.record_event(self.step, event.kind, event.args)
        log.info("step %d: %s", self.step, event.describe())

    def _targets(self, n: int) -> np.ndarray:
        """Fresh reach targets in the workspace (within the target region when one is set)."""
        return targets_in_region(self.target_poses, n, self.target_region)

    def _reach_attempts(self) -> tuple[np.ndarray, dict[str, list]]:
        """Reach for fresh targets; return the errors (cm) and the new rows by skill name."""
        skills = self.skills
        arm, eye_hand = skills.arm, skills.eye_hand
        errors, rows = [], {arm.name: [], eye_hand.name: []}
        self.touches = []
        for target in self._targets(self.scenario.schedule.reach_attempts):
            if self.body is None:  # no truth: the experimenter puts the ball out, touch judges
                self.robot.present_ball(target)
                r = sensed_reach(self.world, skills.reacher)
                self.touches.append(float(r.look is not None and bool(r.look.touched)))
                self.store.record_metric(self.step, "reach_touched", self.touches[-1])
            else:
                r = reach_trial(self.world, skills.reacher, target, truth=self.body).reach
                self.store.record_metric(self.step, "reach_error_cm", r.error_cm)
            errors.append(r.error_cm)
            if r.look is None:
                continue
            look = r.look
            self.store.record_metric(self.step, "gaze_error_px", r.gaze_error_px)
            if not self.scenario.learning:  # frozen: nothing of the reach is kept
                continue
            arm.health.observe(look.before_deg, look.command_deg, look.reached_deg)
            if look.hand_cm is not None:  # sensing: the empty hand is not located, no row
                rows[arm.name].append(arm.layout.join(hand_cm=look.hand_cm,
                                                      arm_deg=look.reached_deg))
            rows[eye_hand.name].append(skills.practice.after_reach(self.world, r))
        return np.array(errors), rows

    def _notice(self, skill: Skill, new: np.ndarray) -> None:
        """Test the skill's predictions on the new rows; after a surprise its memory turns over
        (the rows from before now stale), its links and neuron models from before weaken (new
        co-activations and samples outweigh them), the skill falls back on its prior where it has
        one (:meth:`~nico_life.skills.base.Skill.after_surprise`: the senses' arm, its body schema
        refitted to what the eyes see) and ``turnover:<skill>`` records how many rows went
        stale."""
        surprise = self.surprises[skill.name]
        surprise.observe(skill.prediction_errors(new))
        if surprise.surprised():
            skill.memory.turn_over(self.step)
            for link in skill.links():
                link.assoc.weaken(STALE_LINKS)
            for models in skill.models().values():
                models.weaken(STALE_LINKS)
            skill.after_surprise(self.world)
            self.store.record_metric(self.step, f"turnover:{skill.name}", skill.memory.stale)
            log.info("step %d: %s's predictions failed; its memory turns over (%d rows stale)",
                     self.step, skill.name, skill.memory.stale)

    def _evidence(self, skill: Skill, new: dict[str, np.ndarray]) -> np.ndarray | None:
        """What tests ``skill``'s predictions this step (None: its own new rows). Sensing, the
        arm's too are the eye-hand rows' hands and joints (which it learns from by transfer):
        where the eyes see the hand is most of what the arm senses of itself."""
        arm, eye_hand = self.skills.arm, self.skills.eye_hand
        if skill is not arm or self.world.reports_hand or not len(new[eye_hand.name]):
            return None
        f = eye_hand.fields(new[eye_hand.name])
        return np.vstack([new[arm.name], arm.layout.join(hand_cm=f["hand_cm"],
                                                         arm_deg=f["arm_deg"])])

    def _learn(self, skill: Skill, new: np.ndarray, evidence: np.ndarray | None = None) -> None:
        """Test the predictions on ``evidence`` (default: the new rows), online update on the
        new rows (remembered), then replay from the skill's memory."""
        evidence = new if evidence is None else evidence
        if len(evidence):
            self._notice(skill, evidence)
        if len(new):
            skill.learn(new, epochs=1)
        epochs = self.scenario.schedule.replay_epochs
        if epochs and len(skill.memory):
            k = min(len(skill.memory), REPLAY_FACTOR * max(len(new), 16))
            skill.replay(skill.memory.sample(k), epochs=epochs)

    def run_step(self) -> StepSummary:
        """Events due now, babbling, reach attempts, learning; a checkpoint when due."""
        t0 = time.perf_counter()
        sc = self.scenario
        before = self.robot.moves, self.robot.motions, self.robot.clock_us
        for skill in self.skills:
            skill.memory.step = self.step  # rows added from here on are stamped with this step
        events = tuple(sc.events_at(self.step))
        for event in events:
            self.apply_event(event)
        # frozen (learning: false): no practice and nothing learnt, the reaches only
        with self.skills.learning_along() as along:
            babbled = {s.name: self.skills.practise(s, self.world, sc.schedule.babble[s.name])
                       .rows for s in self.skills} if sc.learning else {}
            errors, reached = self._reach_attempts()
        new = {s.name: np.vstack([babbled[s.name], *reached.get(s.name, []),
                                  *along.get(s.name, [])])
               for s in self.skills} if sc.learning else {}
        for skill in self.skills if sc.learning else ():
            self._learn(skill, new[skill.name], self._evidence(skill, new))
        step = self.step
        self._count_moves(before, step)
        self.step += 1
        self.run_probe()
        # no truth: success is what touch judged
        rate = success_rate(errors) if self.body is not None else float(np.mean(self.touches))
        summary = StepSummary(step, rate, float(np.median(errors)),
                              events, time.perf_counter() - t0)
        if self.step % sc.checkpoint_every == 0:
            self.checkpoint()
        return summary

    def run_probe(self) -> ProbeResult | None:
        """The probe, when one is due after :attr:`step` steps: its figures become metrics."""
        every = self.scenario.probe.every
        if self.probe is None or self.step % every:
            return None
        result = self.probe.run(self.skills, self.body, step=self.step, noise_px=self.eye.noise_px,
                                robot=None if self.connection is None else self.robot)
        for name, value in result.metrics().items():
            if np.isfinite(value):  # no target seen leaves the estimate's error undefined
                self.store.record_metric(self.step, name, value)
        log.info("probe at step %d: success %.1f %% (ceiling %.1f %%; within 1 cm %.1f %%), "
                 "median %.2f cm (estimate %.2f cm, arm %.2f cm)", self.step,
                 100 * result.success_rate, 100 * result.ceiling, 100 * result.success_1cm_rate,
                 result.median_cm, result.estimate_cm, result.arm_cm)
        return result

    def live(self, stop_at: int | None, *, should_stop: Callable[[], bool] = lambda: False,
             progress: Callable[[str, int], Callable[[int], None]] | None = None,
             on_step: Callable[[StepSummary], None] | None = None) -> None:
        """Bootstrap when needed, then step until ``stop_at`` (None: forever) or until
        ``should_stop()`` says so between steps, then checkpoint what is left.

        Raises:
            MemoryUnwritable: the memory could not be written (see :meth:`checkpoint`).
        """
        if not self.bootstrapped:
            self.bootstrap(progress)
        while (stop_at is None or self.step < stop_at) and not should_stop():
            summary = self.run_step()
            if on_step is not None:
                on_step(summary)
        if self.store.last_step() != self.step:
            self.checkpoint(final=True)

    def halt(self) -> None:
        """A physical NICO stops at its next exchange with the torque off (from a signal
        handler: nothing else happens here)."""
        if self.connection is not None:
            self.connection.body.halt("halted")

    def close(self) -> None:
        self.nico.close()  # a physical NICO's torque off, its port and channel closed
