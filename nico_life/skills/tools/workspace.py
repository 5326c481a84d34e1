"""Where targets may lie, and which head pose centres a point in the right eye.

Targets are reachable by construction: the hand positions of random arm configurations within the
practical limits, kept only when the eye can centre them within the head's range and when they lie
in the chosen workspace:

- ``table``: on the table's surface (the ball resting on it: its centre within 2.5 mm of that
  height; a thicker band would hide up to 4 cm of depth along the shallow line of sight);
- ``free``: anywhere reachable and visible in front of NICO.

Everything here is vectorised forward kinematics; no simulator is needed to draw targets.
"""

from __future__ import annotations

import logging
from functools import lru_cache

import numpy as np

from nico_life.body.arena import BALL_RADIUS_M, TABLE_CENTER, TABLE_HALF, TABLE_TOP_Z
from nico_life.body.kinematics import HEAD, JOINTS, POINTS, RIGHT_ARM, forward_cm, frames
from nico_life.skills.tools.options import WORKSPACES

__all__ = ["WORKSPACES", "PosePool", "targets_in_region", "centring_head_angles", "sample_arm_configs", "joint_bounds",
           "TABLE_BALL_Z_CM"]

TABLE_BALL_Z_CM = 100.0 * (TABLE_TOP_Z + BALL_RADIUS_M)
_TABLE_BAND_CM = 0.25  # the ball rests on the table: its height is known to a few mm
_MIN_EYE_DISTANCE_CM = 18.0  # closer than this the ball fills the view
_EYE_FRAME, _RIGHT_EYE_M = POINTS["right_eye"][0], np.asarray(POINTS["right_eye"][1])


def joint_bounds(group=RIGHT_ARM) -> tuple[np.ndarray, np.ndarray]:
    return (np.array([JOINTS[j].lower_deg for j in group]),
            np.array([JOINTS[j].upper_deg for j in group]))


def centring_head_angles(points_cm: np.ndarray, *, iterations: int = 8) -> tuple[np.ndarray, np.ndarray]:
    """Head angles that put each point on the right eye's optical axis.

    Args:
        points_cm: (N, 3) points in the torso frame.

    Returns:
        (angles, ok): (N, 2) head_z, head_y in degrees, and whether that pose is within the head's
        practical range with the point in front of the eye.
    """
    P = np.atleast_2d(np.asarray(points_cm, np.float64)) / 100.0
    n = len(P)
    ang = np.zeros((n, 2))
    for _ in range(iterations):
        R, p = frames({"head_z": ang[:, 0], "head_y": ang[:, 1]}, joints=(_EYE_FRAME,))[_EYE_FRAME]
        eye_m = p + R @ _RIGHT_EYE_M  # the right eye in the torso frame, m
        d = np.einsum("nji,nj->ni", R, P - eye_m)  # in the head frame
        ang[:, 0] += np.degrees(np.arctan2(d[:, 1], d[:, 0]))
        ang[:, 1] -= np.degrees(np.arctan2(d[:, 2], np.hypot(d[:, 0], d[:, 1])))
    lo, hi = joint_bounds(HEAD)
    ok = np.all((ang >= lo) & (ang <= hi), axis=1) & (d[:, 0] > 0)
    ok &= np.abs(np.degrees(np.arctan2(d[:, 1], d[:, 0]))) < 0.05
    ok &= np.abs(np.degrees(np.arctan2(d[:, 2], d[:, 0]))) < 0.05
    return ang, ok


@lru_cache(maxsize=None)
def _eye_at_rest_cm() -> np.ndarray:
    return forward_cm({}, points=("right_eye",))["right_eye"][0]


def _in_workspace(hand_cm: np.ndarray, workspace: str) -> np.ndarray:
    eye = _eye_at_rest_cm()
    ok = (hand_cm[:, 0] > 12.0) & (np.linalg.norm(hand_cm - eye, axis=1) > _MIN_EYE_DISTANCE_CM)
    if workspace == "table":
        cx, cy = 100.0 * np.asarray(TABLE_CENTER)
        hx, hy = 100.0 * np.asarray(TABLE_HALF[:2])
        ok &= np.abs(hand_cm[:, 2] - TABLE_BALL_Z_CM) < _TABLE_BAND_CM
        ok &= (np.abs(hand_cm[:, 0] - cx) < hx) & (np.abs(hand_cm[:, 1] - cy) < hy)
    elif workspace != "free":
        raise ValueError(f"unknown workspace {workspace!r}; choose one of {', '.join(WORKSPACES)}")
    return ok


def _in_workspace_draws(rng: np.random.Generator, count: int, workspace: str,
                       locked: dict[str, float] | None) -> tuple[np.ndarray, np.ndarray]:
    """``count`` uniform random arm poses (``locked`` joints held), those whose hand lies in
    ``workspace``: (joints, hand positions cm), in draw order."""
    lo, hi = joint_bounds(RIGHT_ARM)
    q = rng.uniform(lo, hi, (count, 4))
    for name, deg in (locked or {}).items():
        q[:, RIGHT_ARM.index(name)] = deg
    hand = forward_cm(dict(zip(RIGHT_ARM, q.T)), points=("r_grasp",))["r_grasp"]
    keep = _in_workspace(hand, workspace)
    return q[keep], hand[keep]


def sample_arm_configs(rng: np.random.Generator, n: int, workspace: str, *,
                       locked: dict[str, float] | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Random arm configurations whose hand lies in ``workspace`` and can be centred by the eye.

    Args:
        rng: the generator the configurations are drawn from.
        n: how many.
        workspace: ``table`` or ``free``.
        locked: joints held at a fixed angle (degrees), e.g. a locked shoulder.

    Returns:
        (joints (n, 4) degrees, hand positions (n, 3) cm, centring head angles (n, 2) degrees).
    """
    out_q, out_h, out_a = [], [], []
    have = 0
    for _ in range(1000):
        q, hand = _in_workspace_draws(rng, max(4 * n, 4096), workspace, locked)
        # centre the candidates in draw order, a chunk at a time, until enough are visible: the
        # same poses as centring them all (rows are independent), at a fraction of the cost
        start = 0
        while start < len(hand) and have < n:
            chunk = slice(start, start + 2 * (n - have) + 32)
            ang, ok = centring_head_angles(hand[chunk])
            out_q.append(q[chunk][ok])
            out_h.append(hand[chunk][ok])
            out_a.append(ang[ok])
            have += int(ok.sum())
            start = chunk.stop
        if have >= n:
            break
    else:  # pragma: no cover - every shipped workspace has a large reachable area
        raise RuntimeError(f"workspace {workspace!r}: too few reachable, visible targets")
    return (np.concatenate(out_q)[:n], np.concatenate(out_h)[:n], np.concatenate(out_a)[:n])


POOL_DRAWS = 16384  # random arm poses a pool draws at a time (about 100 of them lie on the table)
_EMPTY_BATCHES = 20  # a pool gives up after this many draws in a row without one usable pose


class PosePool:
    """Arm poses as :func:`sample_arm_configs` draws them, drawn many at a time and handed out in
    order: the agent asks for a few a step, and on the table 1 random pose in 160 lands on it.

    A batch is drawn from a generator seeded from ``rng`` (one number), so the pool's state is
    that seed and how many poses it has handed out (:meth:`get_state`): a restored pool hands out
    the same poses. A change of the locked joints starts a new batch.

    Args:
        rng: the generator the batches' seeds are drawn from.
        workspace: ``table`` or ``free``.
    """

    def __init__(self, rng: np.random.Generator, workspace: str):
        self.rng = rng
        self.workspace = workspace
        self._seed: int | None = None
        self._used = 0
        self._locked: dict[str, float] = {}
        self._batch: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None

    def draw(self, n: int, *, locked: dict[str, float] | None = None
             ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``n`` poses (as :func:`sample_arm_configs` returns them) with ``locked`` joints held."""
        locked = {k: float(v) for k, v in (locked or {}).items()}
        if locked != self._locked:
            self._locked, self._batch, self._seed = locked, None, None
        parts, have, empty = [], 0, 0
        while have < n:
            if self._batch is None or self._used >= len(self._batch[0]):
                self._seed, self._used = int(self.rng.integers(2 ** 63)), 0
                self._batch = self._draw_batch()
                empty = empty + 1 if len(self._batch[0]) == 0 else 0
                if empty >= _EMPTY_BATCHES:
                    raise RuntimeError(f"workspace {self.workspace!r}: too few reachable, visible "
                                       f"targets with {locked or 'no'} joints locked")
                continue
            take = slice(self._used, self._used + n - have)
            parts.append([a[take] for a in self._batch])
            have += len(parts[-1][0])
            self._used = take.start + len(parts[-1][0])
        if not parts:
            return np.zeros((0, 4)), np.zeros((0, 3)), np.zeros((0, 2))
        return tuple(np.concatenate(a) for a in zip(*parts))

    def _draw_batch(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        q, hand = _in_workspace_draws(np.random.default_rng(self._seed), POOL_DRAWS,
                                      self.workspace, self._locked)
        ang, ok = centring_head_angles(hand)
        return q[ok], hand[ok], ang[ok]

    def get_state(self) -> dict:
        return {"seed": self._seed, "used": self._used, "locked": dict(self._locked)}

    def set_state(self, state: dict) -> None:
        self._seed, self._used = state["seed"], int(state["used"])
        self._locked = {k: float(v) for k, v in state["locked"].items()}
        self._batch = None if self._seed is None else self._draw_batch()


def targets_in_region(pool: PosePool, n: int, region: dict | None) -> np.ndarray:
    """``n`` fresh targets (cm) from ``pool``, within ``region`` (a ``target_region`` event's
    ``{center_cm, radius_cm}``) when one is set; a region with too few reachable targets is
    filled up from the whole workspace, with a warning."""
    if region is None:
        return pool.draw(n)[1]
    c = np.asarray(region["center_cm"])
    r = region["radius_cm"]
    picked = np.zeros((0, 3))
    for _ in range(50):
        hand = pool.draw(64 * n)[1]
        picked = np.vstack([picked, hand[np.linalg.norm(hand - c, axis=1) <= r]])
        if len(picked) >= n:
            return picked[:n]
    logging.getLogger(__name__).warning(
        "target region %s holds few reachable targets; using the whole workspace", c)
    return np.vstack([picked, pool.draw(n)[1]])[:n]
