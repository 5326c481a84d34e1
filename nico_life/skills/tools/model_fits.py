"""The answers of the ``maps`` readouts, read from the neurons' models (:mod:`nico_life.neuron_models`).

- :class:`ModelMapping`, a one-to-one mapping (gaze, eye-hand): the blend of the models of
  the few sensory neurons nearest the input.
- :class:`ModelInverse`, the redundant arm: damped Gauss-Newton (Levenberg-Marquardt) on the
  blended forward models of the motor neurons (joints -> hand), started from the motor neurons
  whose own hand lies nearest the target; the descent the models say lands nearest wins. A stuck
  joint keeps its angle and the others make up for it, started from the neurons whose hand is
  nearest among those with that joint near where it is stuck. :meth:`ModelInverse.servo` is the
  corrective sub-movement: one step along the blended Jacobian by a seen error.

Before a map's neurons have learnt a model (a memory of another readout, or the first samples)
both answer as the paper does, from the Hebbian links; with no links either (a ``maps`` skill
learns none) they answer what knows nothing: no change, or the middle of the joints' range.
"""

from __future__ import annotations

import numpy as np

from nico_life.kernels import neuron_models as K
from nico_life.neuron_models import NeuronModels

__all__ = ["ModelInverse", "ModelMapping", "STARTS", "ITERATIONS"]

STARTS = 4  # descents per target, from the motor neurons whose hand is nearest it
ITERATIONS = 12  # Gauss-Newton steps a descent
STUCK_NEAR_DEG = 2.0  # with a stuck joint, start from neurons with it this near its angle


class ModelMapping:
    """Input -> output from the sensory map's neuron models (the links when there are none)."""

    def __init__(self, assoc, models: NeuronModels | None):
        self.assoc, self.models = assoc, models

    def __call__(self, X) -> np.ndarray:
        X = np.atleast_2d(np.asarray(X, np.float64))
        if self.models is None or self.models.n_models == 0:
            if not self.assoc.has_links:
                return np.zeros((len(X), self.assoc.motor.dim))
            return self.assoc.predict(X)
        return self.models.predict(X)


class ModelInverse:
    """Hand -> joints from the motor map's forward models.

    Args:
        assoc: the hand -> joints association (the answer before any model).
        models: the motor map's neuron models (joints -> hand).
        lower, upper: joint limits, degrees.
    """

    def __init__(self, assoc, models: NeuronModels | None, lower, upper):
        self.assoc, self.models = assoc, models
        self.lower = np.asarray(lower, np.float64)
        self.upper = np.asarray(upper, np.float64)
        # a joint at its limit sits out the steps that push on it (the senses' arm: a held
        # tool's targets at the edge of its reach); off, steps are clipped (the paper's
        # protocol under the simulator keeps its seeded figures)
        self.at_limits = False

    def __call__(self, targets, *, fixed: dict[int, float] | None = None) -> np.ndarray:
        """Joint vectors for the target hand positions (``fixed``: stuck joints by index)."""
        targets = np.atleast_2d(np.asarray(targets, np.float64))
        if self.models is None or self.models.n_models < 2:
            if not self.assoc.has_links:
                middle = (self.lower + self.upper) / 2
                for j, angle in (fixed or {}).items():
                    middle[j] = angle
                return np.repeat(middle[None, :], len(targets), axis=0)
            return self.assoc.predict(targets)
        points, coef, anchor = self.models.table()
        value, free = self._stuck(points.shape[1], fixed)
        starts_from = None  # every neuron may start a descent
        if fixed:
            near = np.ones(len(points), bool)
            for j, angle in fixed.items():
                near &= np.abs(points[:, j] - angle) < STUCK_NEAR_DEG
            starts_from = np.flatnonzero(near) if near.any() else None
        kw = dict(fixed=value, free=free, starts=STARTS, m=self.models.params.blend,
                  iterations=ITERATIONS, lower=self.lower, upper=self.upper,
                  pool=self.models.pool(), at_limits=self.at_limits)
        outputs = self.models.outputs_at_neurons()
        found = K.inverse(points, coef, anchor, outputs, targets, starts_from=starts_from, **kw)
        if starts_from is None:
            return found
        # few neurons lie near a stuck joint's angle, and near the edge of what the arm can still
        # reach none may: descend too from the neurons whose hand is nearest, the joint set where
        # it is stuck, and keep the answer the models say lands nearer
        other = K.inverse(points, coef, anchor, outputs, targets, **kw)
        nearer = (np.linalg.norm(self.models.predict(other) - targets, axis=1) <
                  np.linalg.norm(self.models.predict(found) - targets, axis=1))
        found[nearer] = other[nearer]
        return found

    def servo(self, start, delta, *, fixed: dict[int, float] | None = None) -> np.ndarray | None:
        """Joints from ``start`` that move the hand by ``delta`` (cm) to first order: one damped
        step along the motor neurons' blended Jacobian (a corrective sub-movement from the seen
        error; the models' value, which may be off, plays no part). None before any model."""
        if self.models is None or self.models.n_models < 2:
            return None
        points, coef, anchor = self.models.table()
        value, free = self._stuck(points.shape[1], fixed)
        q = np.where(free == 0.0, value, np.asarray(start, np.float64))
        return K.servo(points, coef, anchor, q, np.asarray(delta, np.float64), free=free,
                       m=self.models.params.blend, lower=self.lower, upper=self.upper,
                       pool=self.models.pool())

    @staticmethod
    def _stuck(dim: int, fixed: dict[int, float] | None) -> tuple[np.ndarray, np.ndarray]:
        """Per joint, the angle a stuck one keeps and whether it is free (1) or stuck (0)."""
        value, free = np.zeros(dim), np.ones(dim)
        for j, angle in (fixed or {}).items():
            value[j], free[j] = angle, 0.0
        return value, free
