"""NICO's body, the ball and the eyes in a recording: the MuJoCo model's geoms as Rerun
primitives (logged once per change of the body), posed by the physics at every frame."""

from __future__ import annotations

import math

import cv2
import mujoco
import numpy as np

from nico_life.body.entity import TOOL_GROUP  # the held stick's geoms: shown while held
from nico_life.recording import entities as E
from nico_life.recording.sdk import rerun
from nico_life.vision import SMALL_HEIGHT, SMALL_WIDTH, find_ball

__all__ = ["BodyScene", "EYES", "log_eye_image"]

SCENE_GEOMS = ("table", "seat")  # of the room's geoms, what a viewer needs (no walls)
IMAGE_PLANE_M = 0.06  # where a viewer draws an eye's image in front of it
DETECTED = (255, 230, 0)
EYES = ("right", "left")


def _xyzw(wxyz: np.ndarray) -> list[float]:
    return [float(wxyz[1]), float(wxyz[2]), float(wxyz[3]), float(wxyz[0])]


def _primitive(rr, kind: int, size: np.ndarray, rgba: np.ndarray):
    """The Rerun archetype of one MuJoCo geom in its own frame (None: a kind not drawn)."""
    colour = [np.round(255 * rgba).astype(np.uint8)]
    G = mujoco.mjtGeom
    if kind == G.mjGEOM_BOX:
        return rr.Boxes3D(half_sizes=[size], colors=colour, fill_mode="solid")
    if kind == G.mjGEOM_SPHERE:
        return rr.Ellipsoids3D(half_sizes=[[size[0]] * 3], colors=colour, fill_mode="solid")
    if kind == G.mjGEOM_ELLIPSOID:
        return rr.Ellipsoids3D(half_sizes=[size], colors=colour, fill_mode="solid")
    if kind == G.mjGEOM_CAPSULE:  # MuJoCo's is centred; Rerun's starts at its origin
        return rr.Capsules3D(lengths=[2 * size[1]], radii=[size[0]],
                             translations=[[0, 0, -size[1]]], colors=colour)
    if kind == G.mjGEOM_CYLINDER:
        return rr.Cylinders3D(lengths=[2 * size[1]], radii=[size[0]], colors=colour,
                              fill_mode="solid")
    return None


class BodyScene:
    """Logs one simulated NICO (:class:`~nico_life.body.nico_body.NicoBody`) into a stream.

    Args:
        body: the body whose model and physics are drawn (read only).
    """

    def __init__(self, body):
        self.body = body
        self.rr = rerun()
        m = body.model
        self._ball = m.body("ball").id
        nico = [g for g in range(m.ngeom) if m.body(m.geom_bodyid[g]).name.startswith("nico/")]
        self._scene = [m.geom(n).id for n in SCENE_GEOMS if _has_geom(m, n)]
        self._geoms = nico + [m.geom("ball").id]
        self._bodies = sorted({int(m.geom_bodyid[g]) for g in self._geoms})

    def _path(self, g: int) -> str:
        m = self.body.model
        if g == m.geom("ball").id:
            return E.BALL
        return E.geom(m.body(m.geom_bodyid[g]).name, m.geom(g).name)

    def log_geometry(self, rec) -> None:
        """The geoms as they are now (a tool held or not, the ball's size), each in its body's
        frame; log again after the body changes."""
        rr, m = self.rr, self.body.model
        held = self.body.changes.tool_cm > 0
        for g in self._geoms + self._scene:
            path = self._path(g) if g not in self._scene else E.geom(None, m.geom(g).name)
            if m.geom_group[g] == TOOL_GROUP and not held:
                rec.log(path, rr.Clear(recursive=False))
                continue
            shape = _primitive(rr, int(m.geom_type[g]), m.geom_size[g], m.geom_rgba[g])
            if shape is None:
                continue
            if g in self._scene or path == E.BALL:  # in the world's frame / posed as the ball
                pose = (self.body.data.geom_xpos[g], self.body.data.geom_xquat[g]) \
                    if g in self._scene else (np.zeros(3), np.array([1.0, 0, 0, 0]))
            else:
                pose = (m.geom_pos[g], m.geom_quat[g])
            rec.log(path, shape)
            if path != E.BALL:
                rec.log(path, rr.Transform3D(translation=pose[0], quaternion=_xyzw(pose[1])))
        for eye in EYES:  # the eyes' lenses: a pinhole each (posed by log_eyes)
            fovy = math.radians(float(m.camera(f"nico/{eye}_eye").fovy[0]))
            rec.log(E.eye(eye), rr.Pinhole(
                focal_length=(SMALL_HEIGHT / 2) / math.tan(fovy / 2),
                width=SMALL_WIDTH, height=SMALL_HEIGHT, camera_xyz=rr.ViewCoordinates.RUB,
                image_plane_distance=IMAGE_PLANE_M))

    def poses(self) -> list[tuple[str, np.ndarray, list[float]]]:
        """(entity, translation in metres, quaternion xyzw) of every body of NICO, the ball and
        each eye camera, where the physics has them now."""
        m, d = self.body.model, self.body.data
        out = [(E.BALL if b == self._ball else E.body(m.body(b).name), d.xpos[b].copy(),
                _xyzw(d.xquat[b])) for b in self._bodies]
        for eye in EYES:
            position_cm, rotation = self.body.camera_pose(eye=eye)
            quat = np.zeros(4)
            mujoco.mju_mat2Quat(quat, rotation.reshape(-1))
            out.append((E.eye(eye), position_cm / 100.0, _xyzw(quat)))
        return out

    def log_pose(self, rec) -> None:
        """Every body of NICO, the ball and the eyes where the physics has them now."""
        rr = self.rr
        for path, translation, quaternion in self.poses():
            rec.log(path, rr.Transform3D(translation=translation, quaternion=quaternion))

    def log_eyes(self, rec, eyes: tuple[str, ...] = EYES) -> None:
        """Each eye's 80 x 60 image now, and where vision finds the ball in it; the eyes' poses
        are :meth:`log_pose`'s."""
        for eye in eyes:
            log_eye_image(rec, eye, self.body.render_eye(width=SMALL_WIDTH, height=SMALL_HEIGHT,
                                                         eye=eye))


def log_eye_image(rec, eye: str, image: np.ndarray) -> None:
    """One eye's image (at 80 x 60: a larger one is downscaled as vision does) and where vision
    finds the ball in it (nothing when it finds none)."""
    rr = rerun()
    if image.shape[:2] != (SMALL_HEIGHT, SMALL_WIDTH):
        image = cv2.resize(image, (SMALL_WIDTH, SMALL_HEIGHT), interpolation=cv2.INTER_AREA)
    rec.log(E.eye_image(eye), rr.Image(image))
    seen = find_ball(image)
    rec.log(E.ball_seen(eye), rr.Clear(recursive=False) if seen is None else
            rr.Points2D([[seen.x + 0.5, seen.y + 0.5]], radii=1.5, colors=[DETECTED]))


def _has_geom(m, name: str) -> bool:
    try:
        m.geom(name)
    except KeyError:
        return False
    return True
