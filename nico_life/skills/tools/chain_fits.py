"""The arm's forward model in the basis of a chain of revolute joints, and its inverse.

A serial arm of revolute joints puts its hand at ``p(q) = R1(q1) (a1 + R2(q2) (a2 + ...))``, and
each rotation about a fixed axis is linear in (1, cos q_i, sin q_i). So the hand's position is a
linear combination of the 81 products ``prod_i (1 | cos q_i | sin q_i)`` of the four joints,
whatever the links' lengths, the axes, an encoder's offset (cos(q + d) is linear in cos q and
sin q) or a held tool: least squares over remembered (joints, hand) rows learns the arm's
kinematics exactly up to the noise of the seen hands, from about as many rows as it has
coefficients (ridge-regularised below that). It knows only that the joints are revolute and in a
chain, none of the URDF's numbers. Measured (`benchmarks/bench_small_data.py`: rows from the
workspace's postures with the physics' hand, 200 table targets, median reach error by forward
kinematics): 25 rows 2.55 cm, 50 0.24, 100 0.03; the local fit 7.23, 4.57, 2.86; the maps
17.75, 9.45, 5.50.

Two eyes place a ball likewise: its centre lies on the right eye's optical axis at a depth that
goes as 1 / disparity, and the eye sits on the head's chain of two revolute joints, so the hand
is a linear combination of the head's 9 products times (1, 1 / disparity)
(:class:`ChainSight`): 0.39 cm at the median from 10 looks where the local blend misses by 3.33
(0.21 against 0.71 from 40; 60 looks held out; the same benchmark).

The inverse starts from the remembered row whose hand is nearest the target and takes damped
Gauss-Newton steps on the fitted model, within the joints' limits and keeping the fixed joints
(a locked one, or those the recent moves kept still); the redundancy is resolved by staying near
that posture (the damping).
"""

from __future__ import annotations

import itertools

import numpy as np

__all__ = ["ChainForward", "ChainInverse", "ChainSight", "chain_features", "sight_features"]

_JOINTS = 4
# each feature: one factor per joint, 0 = 1, 1 = cos, 2 = sin
_FACTORS = np.array(list(itertools.product(range(3), repeat=_JOINTS)))
RIDGE = 1e-6  # per row, on features of order one: a nudge where rows are too few to decide
DAMPING = 1e-2  # of the Gauss-Newton steps, cm^2 per rad^2
STEPS = 25
MAX_STEP_DEG = 10.0
MIN_SIGHT_ROWS = 4  # rows before the sight's fit answers (the local blend before)
_ORDER = (_FACTORS > 0).sum(1)  # how many joints each feature varies with
FULL_ORDER_ROWS, LOW_ORDER = 40, 2


def _solve(X: np.ndarray, Y: np.ndarray, weights: np.ndarray | None, ridge: float) -> np.ndarray:
    """Weighted ridge least squares: the coefficients W of X W ~ Y."""
    w = np.ones(len(X)) if weights is None else np.asarray(weights, np.float64)
    A = (X * w[:, None]).T @ X + ridge * max(w.sum(), 1.0) * np.eye(X.shape[1])
    return np.linalg.solve(A, (X * w[:, None]).T @ Y)


def _trig(Q_deg: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    q = np.radians(np.atleast_2d(np.asarray(Q_deg, np.float64)))
    return np.cos(q), np.sin(q)


def chain_features(Q_deg: np.ndarray) -> np.ndarray:
    """(N, 81): the products of (1, cos q_i, sin q_i) over the four joints."""
    c, s = _trig(Q_deg)
    per = np.stack([np.ones_like(c), c, s], axis=2)  # (N, joints, 3)
    out = np.ones((len(c), len(_FACTORS)))
    for j in range(_JOINTS):
        out *= per[:, j, _FACTORS[:, j]]
    return out


def _feature_jacobian(q_deg: np.ndarray) -> np.ndarray:
    """(81, 4): d features / d joints (per degree) at one posture."""
    c, s = _trig(q_deg)
    c, s = c[0], s[0]
    value = np.stack([np.ones(_JOINTS), c, s], axis=1)  # (joints, 3)
    slope = np.stack([np.zeros(_JOINTS), -s, c], axis=1) * (np.pi / 180.0)
    J = np.empty((len(_FACTORS), _JOINTS))
    for k in range(_JOINTS):
        col = np.ones(len(_FACTORS))
        for j in range(_JOINTS):
            col *= (slope if j == k else value)[j, _FACTORS[:, j]]
        J[:, k] = col
    return J


class ChainForward:
    """Least squares of hand positions on :func:`chain_features` of the joints; from fewer than
    :data:`FULL_ORDER_ROWS` rows, on the features of at most two joints each (33 of the 81: the
    products of three and four joints are left out until the rows can tell them apart; 24-32
    table postures: reaches 1.4-1.8 cm off at the median where all 81 gave 2.3-2.4)."""

    def __init__(self, Q_deg: np.ndarray, H_cm: np.ndarray, *, ridge: float = RIDGE,
                 weights: np.ndarray | None = None):
        X = chain_features(Q_deg)
        self.W = np.zeros((len(_FACTORS), 3))  # (81, 3)
        used = _ORDER <= (_JOINTS if len(X) >= FULL_ORDER_ROWS else LOW_ORDER)
        self.W[used] = _solve(X[:, used], np.asarray(H_cm, np.float64), weights, ridge)

    def predict(self, Q_deg: np.ndarray) -> np.ndarray:
        return chain_features(Q_deg) @ self.W

    def jacobian(self, q_deg: np.ndarray) -> np.ndarray:
        """(3, 4): d hand (cm) / d joints (degrees) at one posture."""
        return self.W.T @ _feature_jacobian(q_deg)


class ChainInverse:
    """Joints for hand targets from :class:`ChainForward` over the remembered rows.

    Args:
        lower, upper: joint limits, degrees.
        samples: ``samples()`` -> (hands (N, 3) cm, joints (N, 4) degrees[, weights (N,)]), the
            remembered rows (weighted: a row from before a change counts little).
    """

    def __init__(self, lower, upper, *, samples):
        self.lower, self.upper = np.asarray(lower, np.float64), np.asarray(upper, np.float64)
        self.samples = samples
        # a joint at its limit that a step pushes on sits that step out, the others taking it
        # (the senses' arm: :meth:`~nico_life.skills.arm.ArmSkill.learn_in`); else the
        # clipped steps stall: targets near the body, the elbow at its limit, 3.4-3.7 cm off
        self.at_limits = False
        self._fitted: tuple | None = None  # (fingerprint of the rows, model, hands, joints)

    def model(self) -> tuple[ChainForward, np.ndarray, np.ndarray] | None:
        """The forward model of the rows remembered now (refitted when they changed)."""
        H, Q, *w = self.samples()
        if not len(H):
            return None
        w = w[0] if w else np.ones(len(H))
        key = (len(H), float(H.sum()), float(Q.sum()), float(w @ np.arange(len(w))),
               H[-1].tobytes(), Q[0].tobytes())
        if self._fitted is None or self._fitted[0] != key:
            trusted = w >= 1.0  # the nearest posture to start from: a trusted row's, if any
            start = (H[trusted], Q[trusted]) if trusted.any() else (H, Q)
            self._fitted = (key, ChainForward(Q, H, weights=w), *start)
        return self._fitted[1:]

    def predict_hand(self, Q_deg: np.ndarray) -> np.ndarray:
        """Where the model puts the hand for joints (what the arm's surprise test asks)."""
        found = self.model()
        Q = np.atleast_2d(np.asarray(Q_deg, np.float64))
        return np.full((len(Q), 3), np.nan) if found is None else found[0].predict(Q)

    def __call__(self, targets, *, fixed: dict[int, float] | None = None) -> np.ndarray:
        T = np.atleast_2d(np.asarray(targets, np.float64))
        found = self.model()
        if found is None:  # nothing remembered: the middle of the ranges
            return np.tile(0.5 * (self.lower + self.upper), (len(T), 1))
        forward, H, Q = found
        free = np.ones(_JOINTS, bool)
        for j in (fixed or {}):
            free[j] = False
        out = np.empty((len(T), _JOINTS))
        for n, t in enumerate(T):
            q = Q[np.argmin(((H - t) ** 2).sum(1))].copy()
            for j, deg in (fixed or {}).items():
                q[j] = deg
            out[n] = self._descend(forward, q, t, free)
        return out

    def _descend(self, forward: ChainForward, q: np.ndarray, target: np.ndarray,
                 free: np.ndarray) -> np.ndarray:
        for _ in range(STEPS):
            error = target - forward.predict(q)[0]
            if error @ error < 1e-6:
                break
            J = forward.jacobian(q)
            moving = free.copy()
            for _ in range(_JOINTS):
                Jm = J[:, moving]
                step = Jm.T @ np.linalg.solve(Jm @ Jm.T + DAMPING * np.eye(3), error)
                if not self.at_limits:
                    break
                qm, lo, hi = q[moving], self.lower[moving], self.upper[moving]
                pushing = ((qm <= lo) & (step < 0)) | ((qm >= hi) & (step > 0))
                if not pushing.any() or pushing.all():
                    break
                moving[np.flatnonzero(moving)[pushing]] = False
            step = np.clip(step, -MAX_STEP_DEG, MAX_STEP_DEG)
            q[moving] = np.clip(q[moving] + step, self.lower[moving], self.upper[moving])
        return q


def sight_features(head_deg: np.ndarray, disparity_px: np.ndarray) -> np.ndarray:
    """(N, 18): the head's chain products (head_z, head_y) times (1, 1 / disparity)."""
    c, s = _trig(head_deg)
    z = np.stack([np.ones(len(c)), c[:, 0], s[:, 0]], axis=1)
    y = np.stack([np.ones(len(c)), c[:, 1], s[:, 1]], axis=1)
    head = (z[:, :, None] * y[:, None, :]).reshape(len(c), 9)
    d = np.maximum(np.asarray(disparity_px, np.float64).reshape(-1), 1.0)
    return np.hstack([head, head / d[:, None]])


class ChainSight:
    """Where two eyes' look puts the ball: least squares over the remembered rows on
    :func:`sight_features`.

    Args:
        samples: ``samples()`` -> (inputs (N, 3): head angles and ``disparity_weight`` x
            disparity, hands (N, 3) cm[, weights (N,)]).
        disparity_weight: the inputs' weight of the disparity.
        fallback: the mapping that answers before :data:`MIN_SIGHT_ROWS` rows are remembered.
    """

    def __init__(self, *, samples, disparity_weight: float, fallback):
        self.samples, self.weight, self.fallback = samples, float(disparity_weight), fallback
        self._fitted: tuple | None = None

    def __call__(self, X) -> np.ndarray:
        X = np.atleast_2d(np.asarray(X, np.float64))
        inputs, hands, *w = self.samples()
        if len(inputs) < MIN_SIGHT_ROWS:
            return self.fallback(X)
        w = w[0] if w else np.ones(len(inputs))
        key = (len(inputs), float(inputs.sum()), float(hands.sum()), float(w @ np.arange(len(w))),
               inputs[-1].tobytes())
        if self._fitted is None or self._fitted[0] != key:
            F = sight_features(inputs[:, :2], inputs[:, 2] / self.weight)
            self._fitted = (key, _solve(F, hands, w, RIDGE))
        return sight_features(X[:, :2], X[:, 2] / self.weight) @ self._fitted[1]
