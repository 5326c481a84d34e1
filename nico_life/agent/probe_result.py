"""What one probe measured (:class:`ProbeResult`) and the names its figures are stored under.

Apart from :mod:`~nico_life.agent.probe` (which reaches, and so needs the body and the skills):
a report of a memory reads these names alone.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, fields

__all__ = ["PROBE_FIELDS", "ProbeResult"]


@dataclass(frozen=True)
class ProbeResult:
    """One probe: medians and shares over its targets.

    Attributes:
        step: the steps of practice done when it ran.
        success_rate: share of targets reached within 3 cm.
        success_1cm_rate: share of targets reached within 1 cm (memories written before it
            have none).
        median_cm: median distance from the hand to the ball.
        estimate_cm: median distance from the eye-hand estimate to the ball (targets seen).
        arm_cm: median distance from the hand to the estimate (targets seen).
        seen_rate: share of targets the eye found and centred.
        ceiling: share the current body could reach within 3 cm (forward kinematics).
    """

    step: int
    success_rate: float
    success_1cm_rate: float
    median_cm: float
    estimate_cm: float
    arm_cm: float
    seen_rate: float
    ceiling: float

    def metrics(self) -> dict[str, float]:
        """{metric name: value} as the memory stores them (``probe:success_rate``, ...)."""
        return {f"probe:{k}": float(v) for k, v in asdict(self).items() if k != "step"}


PROBE_FIELDS = tuple(f.name for f in fields(ProbeResult) if f.name != "step")
