"""Arm control: from a hand position (cm, torso frame) to the right arm's four joint angles.

Babbling (paper IV-C2): random joint values within the practical limits; each motion from one pose
to the next passes through intermediate poses, each settled and recorded as (hand position, joint
angles), which is how 1000 motions give about 14,910 samples. Every move is also proprioceptive
evidence of which joints obey (:class:`~nico_life.skills.tools.health.JointHealth`).

Experience rows (:data:`ArmSkill.layout`):

| field | width | unit | what |
|---|---|---|---|
| ``hand_cm`` | 3 | cm, torso frame (x forward, y left, z up) | the grasp point, as the world's sensing knows it: the physics' (``simulator``), the body schema's forward kinematics of the readings (``schema``; and every sensing's first babbling), the eyes' place of the ball the hand let go (``senses``: :mod:`nico_life.skills.practice`) |
| ``arm_deg`` | 4 | degrees (r_shoulder_z, r_shoulder_y, r_arm_x, r_elbow_y) | the joints reached |

Maps: ``arm_sensory`` (hand_cm; a_T 0.5, h_T 0.7) and ``arm_motor`` (arm_deg; a_T 0.1, h_T 0.5),
linked by the association ``arm``.
"""

from __future__ import annotations

import logging

import numpy as np

from nico_life.body import RIGHT_ARM, schema
from nico_life.gwr import GWRParams
from nico_life.neuron_models import ModelParams
from nico_life.kernels.local_fit import blend
from nico_life.skills.base import Collected, MapPairSkill, Tick, World
from nico_life.skills.catalog import ARM
from nico_life.skills.gaze import spread
from nico_life.skills.tools.health import JointHealth
from nico_life.skills.tools.readouts import Readout
from nico_life.skills.tools.workspace import joint_bounds
from nico_life.store.experience import ExperienceLayout

log = logging.getLogger(__name__)

__all__ = ["ArmSkill", "SENSORY_PARAMS", "MOTOR_PARAMS", "ARM_SAMPLES", "REST_POSE", "arm_angles"]

SENSORY_PARAMS = GWRParams(0.5, 0.7)
MOTOR_PARAMS = GWRParams(0.1, 0.5)
ARM_SAMPLES = 14910  # the paper's interpolated data set size for 1000 babbling motions
REST_POSE = dict.fromkeys(RIGHT_ARM, 0.0)  # hanging down, out of the eye's view
PREDICTED_ROWS = 16  # new rows a step whose hand the remembered ones predict (a surprise test)
SHORTFALL_DEG = 1.0  # a joint this far short of its command is commanded again ...
CORRECTIONS = 2  # ... at most this many times a move (a weak servo; gravity sags a sound one
# by 0.1-0.2 degrees)
# The motor neurons' forward models (joints -> hand) are quadratic: the arm's kinematics curve
# within a neuron's reach, and an affine model leaves that curvature as error. The paper's
# protocol, seed 0, 300 random poses, median reach: affine over 6000 neurons 0.27 cm, over 3000
# 0.32; quadratic over 6000 0.09, over 3000 0.12 (30 neighbours learn from each sample, 8 blend).
# A quadratic neuron's statistics take 120 floats, an affine one's 35: the maps readouts cap the
# motor map at 3000 neurons, which keeps the memory under half of what it was with rows.
MODEL_PARAMS = ModelParams(degree=2, neighbours=30, ridge=1e-2, forgetting=0.99, blend=8,
                           quadratic_mass=15.0)
MODELLED_MAX_NEURONS = 3000
STALE_WEIGHT = 0.02  # a row from before a turnover, in a fit over every row (the chain readouts)
# After a surprise under a sensing, the body schema's hand at every motor neuron is folded back
# into the weakened models at this weight (a sensed sample counts 1): what the senses have not
# revisited since falls back on the URDF's body, not on what the bodies before left there. After
# a second change (a repair) the stale models were the first change's, learnt only where the hand
# put balls down: their fits were flat across the rest of the joint space, and the inverse found
# false answers there (an encoder repaired: the probe 100 -> 62-71 % for 300 steps)
SCHEMA_PRIOR_WEIGHT = 0.05
# ... and once RECALIBRATION_ROWS rows were seen since, the schema refitted to them (each joint's
# zero and what reaches in the palm: an encoder offset, a held tool, a repair;
# :func:`~nico_life.body.schema.fit_hand`) replaces the prior everywhere: the models are weakened
# by RECALIBRATION_STALE and the refitted schema's hand at every motor neuron folded in as sensed
# samples are. Only when it explains the rows to RECALIBRATION_FIT_CM at the median (the eyes
# place a let-go ball to 0.23 cm): a change no kinematic chain explains (an eye turned in its
# mount) is left to the senses' samples alone
RECALIBRATION_ROWS = 120
RECALIBRATION_FIT_CM = 0.5
RECALIBRATION_STALE = 0.1
# ... and refitted again every RECALIBRATION_ROWS rows after that, until the next surprise, each
# refit folded in at this weight: the neurons beside those the hand visits learn from samples a
# dozen degrees away, and once the senses' samples have outweighed the refit there their fits
# extrapolate (a held tool's probe 80 % at 50 steps after the change, 68 % at 400, refitted once)
RECALIBRATION_KEEP_WEIGHT = 0.25
# While a joint is stuck (a lock) NICO's world's rows lie on a surface of the joint space: on the
# table, with a joint fewer, the hand fixes the posture. The motor neurons' quadratic models,
# forgetting, lose what they knew across it, and the inverse found false answers a few degrees
# off it (scenarios/shoulder_lock.yaml, maps-stereo under the senses: the inverse's miss on locked
# postures 0.21 cm at step 1000, 0.41 at 1500, 1.22 cm at the 90th percentile, every answer the
# models said lands exactly; 0.20 cm at 1500 with the prior: benchmarks/diagnose_lock.py). So every PRIOR_RENEW_ROWS rows learnt while a joint is stuck, the
# schema's hand at every motor neuron (the refitted one where it explains the rows, else the
# URDF's) is folded in again at SCHEMA_PRIOR_WEIGHT: where the rows come, they outweigh it
PRIOR_RENEW_ROWS = 200
# A readout that fits every remembered row (the chain readouts: a start from nothing) refits the
# schema to every row since a surprise once CHAIN_FIRST_RECALIBRATION_ROWS are seen and each
# CHAIN_RECALIBRATION_ROWS more (a chain fit needs ~100 rows of the new body, a schema of seven
# numbers a dozen: a held tool from nothing was back after 500 motions); while the last refit
# explains its rows, the refitted hand at every remembered posture joins the fit, each at
# CHAIN_PRIOR_WEIGHT, in place of the rows from before the change: they, corrected. Where the
# chain's refit misses (an eye turned in its mount), the eyes' frame is refitted instead
# (:func:`~nico_life.body.schema.fit_seen`)
# After the curriculum, where the eyes see the hand that the arm's stage knew only by the URDF
# (the senses), the arm checks its models against where the eyes saw the hand in the eye-hand
# stage; a median miss over SCHEMA_DOUBT_CM says the body is not its URDF (a real NICO's zeros,
# sag and cameras: 2-4 cm under reality nico, 0.2 under ideal), and what the eyes saw replaces
# the URDF: the models weakened by RECALIBRATION_STALE, the URDF refitted to the seen hands
# (the chain's zeros, or the eyes' frame: the better; 1.4 and 0.6 cm from them after a
# curriculum of 300 a stage, seed 0, where the URDF missed by 3.1) folded in at every motor
# neuron, the seen rows learnt, the refits begun
SCHEMA_DOUBT_CM = 1.0
CHAIN_FIRST_RECALIBRATION_ROWS = 10
CHAIN_RECALIBRATION_ROWS = 5
CHAIN_RECALIBRATION_MAX_ROWS = 150  # refitted no more after these (the new rows outweigh it)
CHAIN_PRIOR_WEIGHT = 0.25


def arm_angles(body) -> np.ndarray:
    return body.angles_of(RIGHT_ARM)


class ArmSkill(MapPairSkill):
    """Two GWR maps (hand position in cm; joints in degrees) and their Hebbian links, and the
    proprioceptive record of which joints obey; arguments as
    :class:`~nico_life.skills.base.MapPairSkill`'s."""

    name = ARM.name
    layout = ExperienceLayout(hand_cm=3, arm_deg=4)
    sensory_field, motor_field = "hand_cm", "arm_deg"
    sensory_params, motor_params = SENSORY_PARAMS, MOTOR_PARAMS
    modelled = "motor"  # each motor neuron: where the hand is for joints near it
    model_params, modelled_max_neurons = MODEL_PARAMS, MODELLED_MAX_NEURONS
    surprise_floor = 0.5  # cm: the remembered rows predict a new hand within ~0.1 cm

    def __init__(self, **kwargs):
        self.health = JointHealth(RIGHT_ARM)
        self.corrects = False  # re-command joints that fell short (the lifelong agent's arm)
        # the rows seen since a surprise, until the schema is refitted to them (None: no refit due)
        self._since_surprise: list[list[float]] | None = None
        self._refits = 0  # schemas refitted since the last surprise
        self.schema_fit: schema.SchemaFit | None = None  # the last refitted schema ...
        self.seen_fit: schema.SeenFit | None = None  # ... and the eyes' frame, when it missed
        self._fit_step: int | None = None  # ... and its step
        self._at_limits = False
        self._senses_only = False  # the arm learns from NICO's senses alone (learn_in)
        self._rows_since_prior = 0  # arm rows learnt since the schema prior was renewed
        self._prior_rows: tuple | None = None  # (fingerprint, the prior fit's hands) cached
        super().__init__(**kwargs)

    def _bind(self, readout: Readout) -> None:
        # a local readout corrects from the remembered samples nearest the plan
        self._inverse = readout.inverse(self.assoc, *joint_bounds(RIGHT_ARM), neighbours=12,
                                        iterations=5, models=self.model,
                                        samples=lambda: self.remembered("hand_cm", "arm_deg"),
                                        weighted=self._weighted_rows)
        self.learn_in(senses_only=self._senses_only)

    def learn_in(self, *, senses_only: bool) -> None:
        """Whether the arm learns from the senses alone (NICO's world:
        :func:`~nico_life.skills.nico.build_nico`). Then the readout's descents leave a joint at
        its limit out of the steps that push on it, the other joints taking them (a ``maps``
        readout's; the others' plans are as they are: a held tool's targets at the edge of its
        reach, 5-20 cm off with clipped steps), and under a lock the motor neurons' models keep
        the schema as a prior (:data:`PRIOR_RENEW_ROWS`). Neither under the simulator, whose
        protocol keeps the paper's seeded figures."""
        self._senses_only = self._at_limits = bool(senses_only)
        if hasattr(self._inverse, "at_limits"):
            self._inverse.at_limits = self._at_limits

    def get_state(self) -> dict:
        state = {"health": self.health.get_state()}
        if self._rows_since_prior:
            state["rows_since_prior"] = self._rows_since_prior
        if self._since_surprise is not None:
            state["since_surprise"] = self._since_surprise
            state["refits"] = self._refits
        if self.schema_fit is not None:
            state["schema_fit"] = {"zeros_deg": list(self.schema_fit.zeros_deg),
                                   "tip_in_palm_m": list(self.schema_fit.tip_in_palm_m),
                                   "residual_cm": self.schema_fit.residual_cm,
                                   "step": self._fit_step,
                                   "used": self.schema_fit.residual_cm <= RECALIBRATION_FIT_CM}
        if self.seen_fit is not None:
            state["seen_fit"] = {"coefficients": [list(c) for c in self.seen_fit.coefficients],
                                 "centre_cm": list(self.seen_fit.centre_cm),
                                 "scale_cm": self.seen_fit.scale_cm,
                                 "residual_cm": self.seen_fit.residual_cm,
                                 "used": self.seen_fit.residual_cm <= RECALIBRATION_FIT_CM}
        return state

    def set_state(self, state: dict) -> None:
        if "health" in state:
            self.health.set_state(state["health"])
        self._since_surprise = state.get("since_surprise")
        self._rows_since_prior = int(state.get("rows_since_prior", 0))
        self._refits = int(state.get("refits", 0))
        fit = state.get("schema_fit")
        self.schema_fit = None if fit is None else schema.SchemaFit(
            tuple(fit["zeros_deg"]), tuple(fit["tip_in_palm_m"]), float(fit["residual_cm"]))
        self._fit_step = None if fit is None else fit.get("step")
        seen = state.get("seen_fit")
        self.seen_fit = None if seen is None else schema.SeenFit(
            tuple(map(tuple, seen["coefficients"])), tuple(seen["centre_cm"]),
            float(seen["scale_cm"]), float(seen["residual_cm"]))

    def learn(self, rows: np.ndarray, *, epochs: int | None = None) -> None:
        super().learn(rows, epochs=epochs)
        self._keep_prior_under_lock(len(rows))
        since = self._since_surprise
        if since is None or not len(rows):
            return
        if self.readout.uses_models:  # refitted to the rows since the last refit
            since.extend(np.asarray(rows, np.float64).tolist())
            if len(since) >= RECALIBRATION_ROWS:
                self._recalibrate()
            return
        seen = len(since)  # a fit over every row: refitted to every row since, each 5 more
        if seen >= CHAIN_RECALIBRATION_MAX_ROWS:
            return  # the last refit stays
        since.extend(np.asarray(rows, np.float64).tolist())
        if len(since) >= CHAIN_FIRST_RECALIBRATION_ROWS and \
                len(since) // CHAIN_RECALIBRATION_ROWS > seen // CHAIN_RECALIBRATION_ROWS:
            self._recalibrate()

    def _keep_prior_under_lock(self, learnt: int) -> None:
        """Every :data:`PRIOR_RENEW_ROWS` rows learnt from the senses while a joint is stuck,
        fold the schema's hand at every motor neuron into their models (a ``maps`` readout's)."""
        if not (self._senses_only and self.readout.uses_models and learnt and
                self.model.n_models and self.health.stuck()):
            return
        self._rows_since_prior += learnt
        if self._rows_since_prior < PRIOR_RENEW_ROWS:
            return
        self._rows_since_prior = 0
        fit = self.schema_fit
        joints = self._motor_joints()
        hands = fit.hand_cm(joints) if fit is not None and \
            fit.residual_cm <= RECALIBRATION_FIT_CM else schema.hand_cm(joints)
        self.model.learn(joints, hands, weight=SCHEMA_PRIOR_WEIGHT)

    def _weighted_rows(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Every remembered (hand, joints) row and its weight, for a readout that fits them all
        (a stale row weighs :data:`STALE_WEIGHT`); with :meth:`prior_fit`, its hand at every
        remembered posture too (:data:`CHAIN_PRIOR_WEIGHT` each) and the stale rows nothing."""
        H, Q, w = self.remembered_weighted("hand_cm", "arm_deg", stale=STALE_WEIGHT)
        fit = self.prior_fit()
        if fit is None or not len(Q):
            return H, Q, w
        key = (fit, len(Q), float(Q.sum()), Q[-1].tobytes())
        if self._prior_rows is None or self._prior_rows[0] != key:
            self._prior_rows = (key, fit.hand_cm(Q))
        # the rows from before the change give way to themselves corrected
        return (np.vstack([H, self._prior_rows[1]]), np.vstack([Q, Q]),
                np.concatenate([np.where(w < 1.0, 0.0, w), np.full(len(Q), CHAIN_PRIOR_WEIGHT)]))

    def prior_fit(self) -> schema.SchemaFit | schema.SeenFit | None:
        """The schema last refitted since the surprise (the arm's chain, or else the eyes'
        frame: :func:`~nico_life.body.schema.fit_seen`) when it explained its rows and the
        readout fits every row (None otherwise)."""
        if self.readout.uses_models or self._since_surprise is None or not self._refits:
            return None
        for fit in (self.schema_fit, self.seen_fit):
            if fit is not None and fit.residual_cm <= RECALIBRATION_FIT_CM:
                return fit
        return None

    # ------------------------------------------------------------------------------- babbling
    def collect(self, world: World, iterations: int, *, samples: int | None = None,
                tick: Tick = None) -> Collected:
        """Babble the arm from its rest pose; rows (hand_cm, arm_deg)."""
        body, rng = world.body, world.rng
        body.move_to(REST_POSE)
        if iterations <= 0:
            return Collected(self.layout.empty())
        samples = round(ARM_SAMPLES * iterations / 1000) if samples is None else samples
        lo, hi = joint_bounds(RIGHT_ARM)
        H, Q = [], []
        start = arm_angles(body)
        for k in spread(samples, iterations):
            goal = rng.uniform(lo, hi)
            for i, t in enumerate(np.arange(1, k + 1) / k):
                before = arm_angles(body)
                command = start + t * (goal - start)
                body.move_to(dict(zip(RIGHT_ARM, command)), along=i > 0)  # one motion, k stops
                if world.reports_hand:  # the paper's simulator reports it at each stop
                    H.append(body.hand_position_cm())
                Q.append(arm_angles(body))
                self.health.observe(before, command, Q[-1])
            start = Q[-1]
            if tick:
                tick(1)
        return Collected(self.layout.join(hand_cm=world.babbled_hands_cm(Q, H), arm_deg=Q))

    def prediction_errors(self, rows: np.ndarray) -> np.ndarray:
        """How far from each new row's hand the remembered rows put it (a local linear fit over
        the 12 nearest in joint space; with the ``maps`` readouts, the motor neurons' forward
        models), cm, for up to :data:`PREDICTED_ROWS` rows spread over
        the new ones: a changed body puts the hand elsewhere for the same joints."""
        hands, joints = self.remembered("hand_cm", "arm_deg")
        out = np.full(len(rows), np.nan)
        by_models = self.readout.uses_models and self.model.n_models >= 64
        if (len(hands) < 64 and not by_models) or not len(rows):
            return out
        pick = np.unique(np.linspace(0, len(rows) - 1, min(PREDICTED_ROWS, len(rows))).astype(int))
        f = self.fields(rows[pick])
        # the readout's own forward model when it has one (the chain readouts': 0.2 cm where a
        # local blend over a few hundred rows misses by centimetres), the maps' when it reads
        # them, else the remembered rows
        forward = getattr(self._inverse, "predict_hand", None)
        if forward is not None:
            predicted = forward(f["arm_deg"])
        else:
            predicted = self.model.predict(f["arm_deg"]) if by_models else \
                blend(joints, hands, f["arm_deg"], 12)
        out[pick] = np.linalg.norm(predicted - f["hand_cm"], axis=1)
        return out

    def expected_hand(self, arm_deg: np.ndarray) -> np.ndarray | None:
        """Where the readout's own forward model puts the hand for joints (cm), or None when it
        has none (the chain readouts have one) or knows nothing yet."""
        forward = getattr(self._inverse, "predict_hand", None)
        if forward is None or self.knows_nothing:
            return None
        return forward(np.asarray(arm_deg, np.float64))[0]

    def _motor_joints(self) -> np.ndarray:
        """Every motor neuron's joints, in the order of their ids (a restored map may hold its
        neurons in another order: the folds' samples come in one order, so a resumed run
        learns what the run that went on did)."""
        return self.motor.weights[np.argsort(self.motor.ids, kind="stable")]

    def after_surprise(self, world: World) -> None:
        """Under a sensing with a readout that reads the motor neurons' models: fold the body
        schema's hand at every motor neuron into them at :data:`SCHEMA_PRIOR_WEIGHT` (a prior
        that the senses' samples outweigh where they come; the simulator's learner babbles the
        whole joint space with the physics' hand and needs none); with either, or a readout
        that fits every row, refit the schema once enough rows are seen (:meth:`learn`)."""
        if world.reports_hand:
            return
        if self.readout.uses_models:
            if not self.model.n_models:
                return
            joints = self._motor_joints()
            self.model.learn(joints, schema.hand_cm(joints), weight=SCHEMA_PRIOR_WEIGHT)
        elif not self.readout.fits_all_rows:
            return
        self._since_surprise, self._refits = [], 0  # refit the schema once enough rows are seen

    def doubt_schema(self, world: World, arm_deg: np.ndarray, hand_cm: np.ndarray) -> float | None:
        """After the curriculum: test the URDF (what the arm's stage learnt, with no eyes on the
        hand) against hands the eyes saw (``arm_deg`` (N, 4), ``hand_cm`` (N, 3));
        when they miss by more than :data:`SCHEMA_DOUBT_CM` at the median, let the seen hands
        replace the URDF's (see the constant). Only under a sensing, with a readout that reads
        the models.

        Returns:
            The median miss (cm), or None when not tested.
        """
        if world.reports_hand or not self.readout.uses_models or not self.model.n_models or \
                not len(arm_deg):
            return None
        miss = float(np.median(np.linalg.norm(schema.hand_cm(arm_deg) - hand_cm, axis=1)))
        if miss <= SCHEMA_DOUBT_CM:
            return miss
        arm_deg, hand_cm = np.asarray(arm_deg, np.float64), np.asarray(hand_cm, np.float64)
        # the URDF refitted to the seen hands (each joint's zero and the reaching point), or
        # the eyes' frame refitted (their own distortion of where they see the hand): whichever
        # explains them better stands in for the URDF at every motor neuron
        fits = [schema.fit_hand(arm_deg, hand_cm), schema.fit_seen(arm_deg, hand_cm)]
        best = min(fits, key=lambda f: f.residual_cm)
        self.schema_fit, self.seen_fit = fits
        self._fit_step = int(self.memory.step)
        joints = self._motor_joints()
        self.model.weaken(RECALIBRATION_STALE)
        self.model.learn(joints, best.hand_cm(joints))
        self.model.learn(arm_deg, hand_cm)
        self._since_surprise, self._refits = [], 0  # refit again once enough rows are seen
        log.info("the eyes saw the hand %.2f cm at the median from where the URDF puts it: the "
                 "body is not its URDF; the %s refitted to %d seen hands (%.2f cm) replaces it",
                 miss, "arm's chain" if best is fits[0] else "eyes' frame", len(arm_deg),
                 best.residual_cm)
        return miss

    def _recalibrate(self) -> None:
        """Refit the schema to the rows seen since the surprise; when it explains them, fold it
        into the motor neurons' models (see :data:`RECALIBRATION_ROWS`; the next refit's rows
        start over) or, for a readout that fits every row, let that fit read it
        (:meth:`prior_fit`; the rows stay for the next refit)."""
        f = self.fields(np.array(self._since_surprise))
        if self.readout.uses_models:
            self._since_surprise = []
        fit = schema.fit_hand(f["arm_deg"], f["hand_cm"])
        self.schema_fit, self._fit_step, self.seen_fit = fit, int(self.memory.step), None
        if fit.residual_cm > RECALIBRATION_FIT_CM:
            if not self.readout.uses_models:  # no change of the chain: of the eyes' frame?
                self.seen_fit = seen = schema.fit_seen(f["arm_deg"], f["hand_cm"])
                if seen.residual_cm <= RECALIBRATION_FIT_CM:
                    self._refits += 1
                    log.info("the eyes' frame refitted to %d seen rows (the arm's chain missed "
                             "them by %.2f cm): %.2f cm", len(f["arm_deg"]), fit.residual_cm,
                             seen.residual_cm)
                    return
            log.info("the arm's schema refitted to %d seen rows misses them by %.2f cm: not used",
                     len(f["arm_deg"]), fit.residual_cm)
            return
        self._refits += 1
        if not self.readout.uses_models:  # the fit over every row reads it (:meth:`prior_fit`)
            return
        joints = self._motor_joints()
        if self._refits > 1:  # kept up: folded in beside what the senses taught since
            self.model.learn(joints, fit.hand_cm(joints), weight=RECALIBRATION_KEEP_WEIGHT)
            return
        self.model.weaken(RECALIBRATION_STALE)
        self.model.learn(joints, fit.hand_cm(joints))
        log.info("the arm's schema refitted to %d seen rows (zeros %s deg, reaching point %s cm "
                 "in the palm; %.2f cm): folded into its models", len(f["arm_deg"]),
                 np.round(fit.zeros_deg, 2).tolist(),
                 np.round(100 * np.asarray(fit.tip_in_palm_m), 1).tolist(), fit.residual_cm)

    # -------------------------------------------------------------------------------- control
    def move(self, body, command: np.ndarray) -> np.ndarray:
        """Move the arm to ``command`` (degrees); with :attr:`corrects`, command again what the
        joints fell short of (a weak servo under gravity), except the stuck ones. Returns the
        joints reached."""
        body.move_to(dict(zip(RIGHT_ARM, command)))
        reached = arm_angles(body)
        if not self.corrects:
            return reached
        stuck = list(self.health.stuck())
        goal = np.asarray(command, np.float64)
        asked = goal.copy()
        for _ in range(CORRECTIONS):
            short = goal - reached
            short[stuck] = 0.0
            if np.abs(short).max() < SHORTFALL_DEG:
                break
            asked = asked + short
            body.move_to(dict(zip(RIGHT_ARM, asked)))
            reached = arm_angles(body)
        return reached

    def fixed_joints(self) -> dict[int, float]:
        """{joint index: angle} the plans keep: the stuck joints, and the held ones when the
        readout :attr:`~nico_life.skills.tools.readouts.Readout.keeps_held_joints`."""
        stuck = self.health.stuck()
        return {**self.health.held(), **stuck} if self.readout.keeps_held_joints else stuck

    def command(self, target_cm: np.ndarray) -> np.ndarray:
        """Joint angles (degrees) that put the hand at ``target_cm``."""
        target = np.asarray(target_cm, np.float64)[None]
        return self._inverse(target, fixed=self.fixed_joints())[0]

    def reach(self, body, target_cm: np.ndarray) -> float:
        """Move the hand to the target; return the remaining distance, cm."""
        self.move(body, self.command(target_cm))
        return float(np.linalg.norm(body.hand_position_cm() - target_cm))

    def correct(self, body, target_cm: np.ndarray) -> np.ndarray:
        """A corrective sub-movement from the seen error (where a camera locates the grasp point:
        the simulator's, exactly). A readout with a Jacobian (``maps``) steps from the joints
        reached along it by the error, staying in the posture; the others aim again as far beyond
        the target as the hand landed short of it (an error that is locally a shift cancels).
        Returns the joints reached."""
        target = np.asarray(target_cm, np.float64)
        landed = body.hand_position_cm()
        servo = getattr(self._inverse, "servo", None)  # a readout with a Jacobian at hand
        command = servo(arm_angles(body), target - landed, fixed=self.fixed_joints()) \
            if servo else None
        if command is None:
            command = self.command(2 * target - landed)
        return self.move(body, command)
