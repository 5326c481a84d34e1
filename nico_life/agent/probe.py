"""The probe: a fixed set of held-out targets, reached now and then without learning.

The per-step success of a lifelong run mixes what the agent knows with the targets it happened
to draw; the probe is the clean curve. Its targets are drawn once from the scenario's seed (a
child of the seed sequence the agent's own generator starts from, so they never depend on the
run's history and are never learnt from), and every probe reaches all of them with the body as
it is (its locks, its eye noise) and the skills as they are. Nothing is learnt, no experience
is recorded and the body is put back exactly as it was: a run with probes learns bit for bit
what a run without them learns.

Each probe also splits the error: ``estimate_cm`` (how far the eye-hand estimate is from the
ball) and ``arm_cm`` (how far the hand ends from where it was sent), and the ``ceiling``: the
share of the targets the current body could reach within 3 cm at all
(:func:`~nico_life.skills.tools.reachability.ceiling`).
"""

from __future__ import annotations

import numpy as np

from nico_life.agent.probe_result import PROBE_FIELDS, ProbeResult
from nico_life.senses import SIMULATOR
from nico_life.skills.world import World
from nico_life.skills.tools.perception import Eye
from nico_life.skills.tools.reachability import ceiling
from nico_life.skills.tools.trial import CLOSE_CM, SUCCESS_CM, reach_trial, success_rate
from nico_life.skills.tools.workspace import sample_arm_configs
from nico_life.streams import SingleStream

__all__ = ["PROBE_FIELDS", "Probe", "ProbeResult"]

_PROBE_KEY = 0x9B0BE  # the probe's branch of the scenario's seed sequence


class Probe:
    """Held-out targets of one run, and the reaching test over them.

    Args:
        seed: the scenario's seed.
        workspace: where the targets lie (``table`` or ``free``).
        targets: how many.
        sensing: what the skills may know while they reach (the scorer knows the truth).
    """

    def __init__(self, *, seed: int, workspace: str, targets: int, sensing: str = SIMULATOR):
        self.seed = int(seed)
        self.workspace = workspace
        self.sensing = sensing  # the skills reach as they learn: from the senses, or not
        rng = np.random.default_rng(np.random.SeedSequence(self.seed, spawn_key=(_PROBE_KEY,)))
        self.targets_cm = sample_arm_configs(rng, targets, workspace)[1]
        self._ceilings: dict[tuple, float] = {}

    def ceiling(self, locked: dict[str, float], *, tool_cm: float = 0.0,
                strength: dict[str, float] | None = None) -> float:
        """The share of the targets the arm with these locks, tool and weak servos can reach
        within 3 cm (cached; the arguments as :meth:`NicoBody.reach_limits` gives them)."""
        strength = strength or {}
        key = (tuple(sorted(locked.items())), float(tool_cm), tuple(sorted(strength.items())))
        if key not in self._ceilings:
            self._ceilings[key] = ceiling(self.targets_cm, locked=locked, tool_cm=tool_cm,
                                          strength=strength, within_cm=SUCCESS_CM)
        return self._ceilings[key]

    def reaches(self, skills, body, *, step: int, noise_px: float = 0.0,
                robot=None) -> dict[str, np.ndarray]:
        """Reach every target once with ``skills`` (a Repertoire); learn nothing.

        Args:
            skills: the agent's skills (read only).
            body: the agent's body; its state is restored afterwards.
            step: the steps of practice so far (seeds the eye noise of this probe).
            noise_px: the eye's current noise.
            robot: what the skills move and sense with, when it is not ``body`` (a virtual
                bus's NICO; ``body`` is then its simulated body, the scorer).

        Returns:
            Per target: ``error_cm`` (hand -> ball), ``estimate_cm`` (eye-hand estimate -> ball),
            ``arm_cm`` (hand -> estimate), both NaN where the eye did not centre the ball.
        """
        rng = np.random.default_rng(np.random.SeedSequence(self.seed, spawn_key=(_PROBE_KEY, step)))
        world = World.build(body, Eye(body if robot is None else robot, rng=rng,
                                      noise_px=noise_px), SingleStream(rng),
                            self.workspace, sensing=self.sensing, robot=robot)
        out = np.full((len(self.targets_cm), 3), np.nan)
        with body.kept():  # exactly: a probe changes nothing the run learns next
            for i, target in enumerate(self.targets_cm):
                t = reach_trial(world, skills.reacher, target, truth=body)
                out[i] = t.error_cm, t.estimate_error_cm, t.arm_error_cm
        return dict(zip(("error_cm", "estimate_cm", "arm_cm"), out.T))

    def run(self, skills, body, *, step: int, noise_px: float = 0.0,
            robot=None) -> ProbeResult:
        """:meth:`reaches`, summarised by :meth:`summary`."""
        return self.summary(self.reaches(skills, body, step=step, noise_px=noise_px,
                                         robot=robot), step=step, **body.reach_limits())

    def summary(self, reaches: dict[str, np.ndarray], *, step: int, locked: dict[str, float],
                tool_cm: float = 0.0, strength: dict[str, float] | None = None) -> ProbeResult:
        """A :class:`ProbeResult` from :meth:`reaches`' arrays and the body's reach limits
        (:meth:`NicoBody.reach_limits`)."""
        err, est, arm = reaches["error_cm"], reaches["estimate_cm"], reaches["arm_cm"]
        seen = ~np.isnan(est)
        med = lambda v: float(np.median(v)) if len(v) else float("nan")
        return ProbeResult(int(step), success_rate(err), success_rate(err, within_cm=CLOSE_CM),
                           med(err), med(est[seen]),
                           med(arm[seen]), float(seen.mean()),
                           self.ceiling(locked, tool_cm=tool_cm, strength=strength))
