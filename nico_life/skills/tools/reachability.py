"""How close the current body can bring its hand to a target: the ceiling of reaching.

From forward kinematics alone (no simulator, no learning): for each target, the smallest distance
between it and a hand position the right arm can take with its locked joints where they are
locked, the tip of a held tool instead of the grasp point, and only the poses its weak servos can
hold against gravity (:func:`~nico_life.body.mechanics.holdable`). A coarse grid over the free joints gives starting poses; damped least squares on the
kinematics, within the joint limits, refines the best few. The share of targets within
:data:`~nico_life.skills.tools.trial.SUCCESS_CM` of the reachable set is the success a perfect
learner could reach: the ceiling a lifelong learner's probe is measured against.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from nico_life.body.kinematics import RIGHT_ARM, forward_cm, tool_tip_in_palm
from nico_life.body.mechanics import holdable
from nico_life.skills.tools.workspace import joint_bounds

__all__ = ["GRID_STEP_DEG", "ceiling", "nearest_reach_cm"]

GRID_STEP_DEG = 4.0  # the finest starting grid: about 1.5 cm between neighbouring hands
_GRID_POSES = 200_000  # at most (a coarser grid when more joints are free)
_STARTS = 8  # grid poses refined per target
_ITERATIONS = 25


def _hand_cm(q: np.ndarray, tool_cm: float = 0.0, *, chunk: int = 50_000) -> np.ndarray:
    """What reaches (the grasp point, or a tool's tip) for poses ``q`` (N, 4), cm."""
    if len(q) > chunk:  # bounded memory: the kinematics keeps every joint's frame per pose
        return np.vstack([_hand_cm(q[i:i + chunk], tool_cm) for i in range(0, len(q), chunk)])
    tip = {"tip": ("r_wrist_x", tool_tip_in_palm(tool_cm))}  # length 0: the grasp point
    return forward_cm(dict(zip(RIGHT_ARM, q.T)), points=("tip",), offsets=tip)["tip"]


def _holdable(q: np.ndarray, strength: tuple[tuple[str, float], ...]) -> np.ndarray:
    return holdable(dict(zip(RIGHT_ARM, q.T)), dict(strength)) if strength else \
        np.ones(len(q), bool)


def _free_and_fixed(locked: dict[str, float] | None) -> tuple[np.ndarray, np.ndarray]:
    fixed = np.full(len(RIGHT_ARM), np.nan)
    for name, deg in (locked or {}).items():
        if name in RIGHT_ARM:
            fixed[RIGHT_ARM.index(name)] = deg
    return np.isnan(fixed), fixed


@lru_cache(maxsize=8)
def _grid(locks: tuple[tuple[str, float], ...], tool_cm: float = 0.0,
          strength: tuple[tuple[str, float], ...] = ()) -> tuple[np.ndarray, np.ndarray]:
    """(poses (N, 4) degrees, hand positions (N, 3) cm) on a grid over the free joints, the
    poses the servos cannot hold left out."""
    free, fixed = _free_and_fixed(dict(locks))
    lo, hi = joint_bounds(RIGHT_ARM)
    step = GRID_STEP_DEG
    count = lambda st: [max(2, int(np.ceil((hi[j] - lo[j]) / st)) + 1) if free[j] else 1
                        for j in range(len(RIGHT_ARM))]
    while np.prod(count(step)) > _GRID_POSES:
        step *= 1.1
    axes = [np.linspace(lo[j], hi[j], n) if free[j] else np.array([fixed[j]])
            for j, n in enumerate(count(step))]
    q = np.stack(np.meshgrid(*axes, indexing="ij"), -1).reshape(-1, len(RIGHT_ARM))
    q = q[_holdable(q, strength)]
    return q, _hand_cm(q, tool_cm)


_DAMPING = (1e-3, 1e-2, 1e-1, 1.0, 10.0)  # (cm/deg)^2: from Gauss-Newton to gradient steps


def _step(J: np.ndarray, err: np.ndarray, damping: float) -> np.ndarray:
    """Damped least-squares joint steps (N, k) for Jacobians (N, 3, k) and errors (N, 3)."""
    JT = np.transpose(J, (0, 2, 1))
    return np.linalg.solve(JT @ J + damping * np.eye(J.shape[2]), JT @ err[:, :, None])[:, :, 0]


def _jacobian(q: np.ndarray, cols: np.ndarray, p: np.ndarray, tool_cm: float) -> np.ndarray:
    eps = 1e-3  # degrees
    J = np.empty((len(q), 3, len(cols)))
    for c, j in enumerate(cols):
        dq = q.copy()
        dq[:, j] += eps
        J[:, :, c] = (_hand_cm(dq, tool_cm) - p) / eps
    return J


def _refine(targets: np.ndarray, q: np.ndarray, free: np.ndarray, tool_cm: float) -> np.ndarray:
    """Levenberg-Marquardt from poses ``q`` towards ``targets`` (one pose each), free joints
    only, within the limits: each pose takes the least damped step that brings its hand
    closer (near a stretched, singular arm only strongly damped steps do)."""
    lo, hi = joint_bounds(RIGHT_ARM)
    q = q.copy()
    cols = np.flatnonzero(free)
    for _ in range(_ITERATIONS):
        p = _hand_cm(q, tool_cm)
        J, err = _jacobian(q, cols, p, tool_cm), targets - p
        dist = np.linalg.norm(err, axis=1)
        todo = np.ones(len(q), bool)
        for damping in _DAMPING:
            idx = np.flatnonzero(todo)
            step = _step(J[idx], err[idx], damping)
            trial = q[idx].copy()
            trial[:, cols] = np.clip(trial[:, cols] + np.clip(step, -10.0, 10.0), lo[cols], hi[cols])
            better = np.linalg.norm(_hand_cm(trial, tool_cm) - targets[idx], axis=1) < \
                dist[idx] - 1e-6
            q[idx[better]] = trial[better]
            todo[idx[better]] = False
            if not todo.any():
                break
        if todo.all():
            break
    return q


def nearest_reach_cm(targets_cm, *, locked: dict[str, float] | None = None, tool_cm: float = 0.0,
                     strength: dict[str, float] | None = None) -> np.ndarray:
    """For each target, the distance (cm) to the nearest hand position the arm can take.

    Args:
        targets_cm: (N, 3) points in the torso frame.
        locked: joints held at a fixed angle (degrees), e.g. ``{"r_shoulder_z": 0.0}``.
        tool_cm: the length of a tool held in the hand (its tip is what reaches); 0: none.
        strength: {joint: share} of weak servos: only the poses they hold count.

    Returns:
        (N,) distances in cm (0 for a target the hand can be put on exactly).
    """
    from scipy.spatial import cKDTree

    targets = np.atleast_2d(np.asarray(targets_cm, np.float64))
    if not len(targets):
        return np.zeros(0)
    free, _ = _free_and_fixed(locked)
    weak = tuple(sorted((strength or {}).items()))
    grid_q, grid_hand = _grid(tuple(sorted((locked or {}).items())), float(tool_cm), weak)
    k = min(_STARTS, len(grid_q))
    _, idx = cKDTree(grid_hand).query(targets, k=k)
    idx = np.asarray(idx).reshape(len(targets), k)
    starts = grid_q[idx.ravel()]
    repeated = np.repeat(targets, k, axis=0)
    best = _refine(repeated, starts, free, tool_cm) if free.any() else starts
    d = np.linalg.norm(_hand_cm(best, tool_cm) - repeated, axis=1)
    d[~_holdable(best, weak)] = np.inf  # refined past what a weak servo holds: the grid's stands
    d = d.reshape(len(targets), k)
    grid_d = np.linalg.norm(grid_hand[idx] - targets[:, None], axis=2)
    return np.minimum(d, grid_d).min(axis=1)


def ceiling(targets_cm, *, locked: dict[str, float] | None = None, tool_cm: float = 0.0,
            strength: dict[str, float] | None = None, within_cm: float = 3.0) -> float:
    """The share of targets the arm (with its locks, tool and weak servos; see
    :func:`nearest_reach_cm`) can bring what reaches within ``within_cm`` of."""
    d = nearest_reach_cm(targets_cm, locked=locked, tool_cm=tool_cm, strength=strength)
    return float(np.mean(d <= within_cm)) if len(d) else float("nan")
