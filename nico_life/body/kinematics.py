"""NICO's kinematics: joint origins, axes and limits, and a vectorised forward kinematics.

The figures are NICO's official robot description (complete.urdf / kinematics.urdf of the
NICO-software repository, CC BY-SA 4.0), re-typed here as numbers: the MJCF model is built from
them, and :func:`forward_cm` gives the same points without a simulator (for fast evaluation).

Frames follow the URDF: the root is ``torso:11`` (x forward, y to the robot's left, z up); a
child frame is parent * translate(xyz) * rpy * rotate(axis, q). Angles are degrees in the public
API, as in NICO's motor API.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

__all__ = ["JOINTS", "HEAD", "RIGHT_ARM", "JointSpec", "POINTS", "EYE_BASELINE_M", "forward_cm",
           "TOOL_AXIS_IN_PALM", "tool_tip_in_palm",
           "frames", "frames_reference", "rpy_matrix"]


@dataclass(frozen=True)
class JointSpec:
    name: str
    parent: str  # the joint whose frame this one hangs from ("" for the torso)
    xyz: tuple[float, float, float]  # origin in the parent frame, metres
    rpy: tuple[float, float, float]  # fixed rotation before the joint, radians
    axis: tuple[float, float, float]
    lower_deg: float  # practical range (kinematics.urdf / NICO's tracking demo)
    upper_deg: float


JOINTS: dict[str, JointSpec] = {j.name: j for j in (
    JointSpec("head_z", "", (0.001283, -0.000212, 0.756309), (0, 0, 0), (0, 0, 1), -65.0, 65.0),
    JointSpec("head_y", "head_z", (0.0, 0.023001, 0.0745), (0, 0, 0), (0, 1, 0), -45.0, 25.0),
    JointSpec("r_shoulder_z", "", (0.026783, -0.049912, 0.748809), (0, 0, -0.20444), (0, 0, 1),
              -75.0, 55.0),
    JointSpec("r_shoulder_y", "r_shoulder_z", (0.026211, -0.018056, 0.037), (0, 0, 0.20444),
              (0, -1, 0), -30.0, 100.0),
    JointSpec("r_arm_x", "r_shoulder_y", (0.0245, -0.073664, -0.022853), (0, 0, 0), (1, 0, 0),
              -118.0, 87.0),
    JointSpec("r_elbow_y", "r_arm_x", (-0.023001, -0.024001, -0.1732), (0, 0, 0), (0, 1, 0),
              -100.0, 0.0),
    # the wrist joints stay at 0 (they do not move the hand's position in the paper's setup)
    JointSpec("r_wrist_z", "r_elbow_y", (0.0, 0.0102, -0.12605), (0, 0, 0.028946), (0, 0, 1), 0, 0),
    JointSpec("r_wrist_x", "r_wrist_z", (0.023416, 0.006052, -0.070337), (-0.433097, 0, 0),
              (1, 0, 0), 0, 0),
)}

HEAD = ("head_z", "head_y")
RIGHT_ARM = ("r_shoulder_z", "r_shoulder_y", "r_arm_x", "r_elbow_y")

# The head frame (head:21) sits on the pitch axis 2.3 cm left of the head's midline (the head's
# centre of mass is at y = -0.0238 there); the right eye is 3.5 cm right of the midline, and
# 7 cm forward of and 8 cm above the pitch axis (an estimate from the CAD drawings, +-1.5 cm;
# the eye holes are 70 mm apart).
RIGHT_EYE_IN_HEAD = (0.07, -0.023 - 0.035, 0.08)
EYE_BASELINE_M = 0.07  # between the two eyes' optical centres; the left eye mirrors the right
LEFT_EYE_IN_HEAD = (0.07, -0.023 + 0.035, 0.08)
# The grasp point: in the open palm, on the thumb's side, 4.7 cm past the r_wrist_x axis (where a
# 5 cm ball sits when the hand would close on it: 4-5 cm past the wrist, in the palm).
GRASP_IN_PALM = (-0.018, 0.025, -0.035)
# A held tool (a stick) points on along the line from the wrist (the palm frame's origin)
# through the grasp point: its tip lies this unit vector times (grasp distance + length) out.
TOOL_AXIS_IN_PALM = tuple(float(v) for v in np.asarray(GRASP_IN_PALM) /
                          np.linalg.norm(GRASP_IN_PALM))


def tool_tip_in_palm(length_cm: float) -> tuple[float, float, float]:
    """Where the tip of a tool ``length_cm`` long held at the grasp point lies, in the palm's
    frame (metres); 0 is the grasp point itself."""
    return tuple(float(g + a * length_cm / 100.0) for g, a in zip(GRASP_IN_PALM, TOOL_AXIS_IN_PALM))


# point name -> (frame of the joint it hangs from, offset in that frame, metres)
POINTS: dict[str, tuple[str, tuple[float, float, float]]] = {
    "r_shoulder": ("r_shoulder_z", (0.0, 0.0, 0.0)),
    "r_elbow": ("r_elbow_y", (0.0, 0.0, 0.0)),
    "r_wrist": ("r_wrist_x", (0.0, 0.0, 0.0)),
    "r_grasp": ("r_wrist_x", GRASP_IN_PALM),
    "right_eye": ("head_y", RIGHT_EYE_IN_HEAD),
    "left_eye": ("head_y", LEFT_EYE_IN_HEAD),
}


def rpy_matrix(rpy) -> np.ndarray:
    """URDF roll-pitch-yaw: R = Rz(yaw) @ Ry(pitch) @ Rx(roll)."""
    r, p, y = rpy
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    return np.array([[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
                     [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
                     [-sp, cp * sr, cp * cr]])


@lru_cache(maxsize=None)
def _rpy_of(rpy: tuple) -> np.ndarray:
    """:func:`rpy_matrix` of a joint's fixed rotation, computed once (kinematics runs per pose
    batch, many times a step)."""
    R = rpy_matrix(rpy)
    R.flags.writeable = False  # shared by every call
    return R


@lru_cache(maxsize=None)
def _axis_matrices(axis: tuple) -> tuple[np.ndarray, np.ndarray]:
    """The cross-product matrix K of a unit axis, and K @ K (Rodrigues' constants)."""
    a = np.asarray(axis, np.float64)
    a = a / np.linalg.norm(a)
    K = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    KK = K @ K
    K.flags.writeable = KK.flags.writeable = False  # shared by every call
    return K, KK


def _axis_rotations(axis, q_rad: np.ndarray) -> np.ndarray:
    """Rodrigues' rotation about a unit axis for many angles: (N, 3, 3)."""
    K, KK = _axis_matrices(tuple(axis))
    s = np.sin(q_rad)[:, None, None]
    c = np.cos(q_rad)[:, None, None]
    return np.eye(3)[None] + s * K[None] + (1 - c) * KK[None]


def _as_angle_arrays(angles_deg) -> tuple[dict[str, np.ndarray], int]:
    arrays = {k: np.atleast_1d(np.asarray(v, np.float64)) for k, v in angles_deg.items()}
    unknown = set(arrays) - set(JOINTS)
    if unknown:
        raise ValueError(f"unknown joint(s) {sorted(unknown)}; known: {sorted(JOINTS)}")
    return arrays, max((len(v) for v in arrays.values()), default=1)


@lru_cache(maxsize=None)
def _chain(joints: tuple[str, ...]) -> frozenset[str]:
    """The joints and every joint above them."""
    out = set()
    for name in joints:
        while name and name not in out:
            out.add(name)
            name = JOINTS[name].parent
    return frozenset(out)


@lru_cache(maxsize=None)
def _tree() -> tuple[np.ndarray, ...]:
    """The joint tree as arrays for the compiled kernel: parents, origins, fixed rotations and
    Rodrigues' constants, in :data:`JOINTS` order."""
    names = list(JOINTS)
    parent = np.array([names.index(s.parent) if s.parent else -1 for s in JOINTS.values()])
    xyz = np.array([s.xyz for s in JOINTS.values()], np.float64)
    fixed = np.array([_rpy_of(s.rpy) if s.rpy != (0, 0, 0) else np.eye(3) for s in JOINTS.values()])
    K, KK = (np.array(m) for m in zip(*(_axis_matrices(tuple(s.axis)) for s in JOINTS.values())))
    return parent, xyz, fixed, K, KK


def frames(angles_deg: dict[str, np.ndarray | float], *,
           joints: tuple[str, ...] | None = None) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """Every joint's frame in the torso frame after its rotation: name -> (R (N,3,3), p (N,3) m).

    Args:
        angles_deg: joint name -> angle(s) in degrees (scalars or arrays of one length N);
            missing joints are 0.
        joints: only these joints' frames (and those above them) are computed (None: all);
            target sampling runs the kinematics of thousands of poses a step (compiled:
            :mod:`nico_life.kernels.kinematics`).
    """
    # here, not at the top: scenario validation reads the joint table without the compiler
    from nico_life.kernels.kinematics import chain_frames

    arrays, n = _as_angle_arrays(angles_deg)
    names = list(JOINTS)
    needed = set(names) if joints is None else _chain(tuple(joints))
    q = np.zeros((n, len(names)))
    for name, v in arrays.items():
        q[:, names.index(name)] = np.deg2rad(np.broadcast_to(v, (n,)))
    R = np.empty((len(names), n, 3, 3))
    p = np.empty((len(names), n, 3))
    chain_frames(*_tree(), q, np.array([name in needed for name in names]), R, p)
    return {name: (R[i], p[i]) for i, name in enumerate(names) if name in needed}


def frames_reference(angles_deg: dict[str, np.ndarray | float], *,
                     joints: tuple[str, ...] | None = None
                     ) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """:func:`frames` in plain numpy (the reference the compiled kernel is checked against)."""
    arrays, n = _as_angle_arrays(angles_deg)
    needed = None if joints is None else _chain(tuple(joints))
    out: dict[str, tuple[np.ndarray, np.ndarray]] = {}
    for name, spec in JOINTS.items():  # parents come before their children
        if needed is not None and name not in needed:
            continue
        if spec.parent:
            R0, p0 = out[spec.parent]
        else:
            R0, p0 = np.broadcast_to(np.eye(3), (n, 3, 3)), np.zeros((n, 3))
        p = p0 + R0 @ np.asarray(spec.xyz)
        q = np.deg2rad(np.broadcast_to(arrays.get(name, np.zeros(1)), (n,)))
        out[name] = (R0 @ _rpy_of(spec.rpy) @ _axis_rotations(spec.axis, q), p)
    return out


def forward_cm(angles_deg: dict[str, np.ndarray | float], points=tuple(POINTS), *,
               offsets: dict[str, tuple[str, tuple[float, float, float]]] | None = None
               ) -> dict[str, np.ndarray]:
    """Forward kinematics of NICO's head and right arm.

    Args:
        angles_deg: joint name -> angle(s) in degrees (scalars or arrays of one length N);
            missing joints are 0.
        points: names from :data:`POINTS` (or from ``offsets``).
        offsets: further points, as :data:`POINTS` gives them: name -> (the joint's frame they
            hang from, offset in metres), e.g. a held tool's tip.

    Returns:
        point name -> (N, 3) positions in the torso frame, in centimetres.
    """
    known = {**POINTS, **(offsets or {})}
    tf = frames(angles_deg, joints=tuple(known[name][0] for name in points))
    out = {}
    for name in points:
        joint, offset = known[name]
        R, p = tf[joint]
        out[name] = 100.0 * (p + R @ np.asarray(offset))
    return out
