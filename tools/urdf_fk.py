"""Forward kinematics straight from a URDF file: the reference numbers for tests/test_body.py.

Run once, by hand, against NICO's official description (the project never reads it at run time):
    python tools/urdf_fk.py path/to/complete.urdf
It prints, for a fixed list of poses, the r_elbow_y and r_wrist_x joint anchors in the torso frame
(cm). The test keeps those numbers, not the URDF.
"""

from __future__ import annotations

import sys
import xml.etree.ElementTree as ET

import numpy as np

POSES = [  # r_shoulder_z, r_shoulder_y, r_arm_x, r_elbow_y (degrees)
    (0, 0, 0, 0), (0, 90, 0, 0), (0, 90, 0, -90), (30, 45, -20, -60), (-60, 80, 40, -30),
    (50, 100, -100, -100), (-75, -30, 87, 0), (20, 60, 10, -45), (-30, 20, -60, -80),
    (10, 95, 60, -10), (-45, 70, -30, -95), (40, 10, 20, -20),
]


def rpy(r, p, y):
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    return np.array([[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
                     [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
                     [-sp, cp * sr, cp * cr]])


def axis_angle(axis, q):
    a = np.asarray(axis, float) / np.linalg.norm(axis)
    K = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    return np.eye(3) + np.sin(q) * K + (1 - np.cos(q)) * K @ K


def chain(root, tip):
    joints = {j.find("child").get("link"): j for j in root.findall("joint")}
    out, link = [], tip
    while link in joints:
        j = joints[link]
        out.append(j)
        link = j.find("parent").get("link")
    return out[::-1]


def anchor(root, joint_name, angles):
    target = next(j for j in root.findall("joint") if j.get("name") == joint_name)
    R, p = np.eye(3), np.zeros(3)
    for j in chain(root, target.find("child").get("link")):
        o = j.find("origin")
        p = p + R @ np.array([float(v) for v in o.get("xyz").split()])
        R = R @ rpy(*[float(v) for v in o.get("rpy").split()])
        axis = [float(v) for v in j.find("axis").get("xyz").split()]
        R = R @ axis_angle(axis, np.deg2rad(angles.get(j.get("name"), 0.0)))
    return 100 * p


def main(path):
    root = ET.parse(path).getroot()
    names = ("r_shoulder_z", "r_shoulder_y", "r_arm_x", "r_elbow_y")
    for pose in POSES:
        angles = dict(zip(names, pose))
        e = anchor(root, "r_elbow_y", angles)
        w = anchor(root, "r_wrist_x", angles)
        print(f"    ({pose}, ({e[0]:.2f}, {e[1]:.2f}, {e[2]:.2f}), ({w[0]:.2f}, {w[1]:.2f}, {w[2]:.2f})),")


if __name__ == "__main__":
    main(sys.argv[1])
