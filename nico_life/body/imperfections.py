"""What a reality profile does to the simulated NICO (:mod:`nico_life.body.reality`): this
robot's build put into the model, its encoders' steps, and its eyes' lens, sensor and drift.

:class:`~nico_life.body.nico_body.NicoBody` owns one :class:`Imperfections` when its reality is
not ideal; the ideal body never touches this module, so it stays bit for bit what it was.
"""

from __future__ import annotations

import math

import cv2
import mujoco
import numpy as np

from nico_life.body.entity import EYE_FOVY_DEG
from nico_life.body.reality import DEVIATING_JOINTS, ENCODED_JOINTS, Reality, RobotDeviations

__all__ = ["Imperfections", "Lens", "LINK_OF_JOINT"]

# the MJCF body each joint turns (the entity's names): where its origin's deviation goes
LINK_OF_JOINT = {"head_z": "neck", "head_y": "head", "r_shoulder_z": "r_shoulder",
                 "r_shoulder_y": "r_collarbone", "r_arm_x": "r_upper_arm",
                 "r_elbow_y": "r_lower_arm", "r_wrist_z": "r_wrist", "r_wrist_x": "r_palm"}
_NOMINAL_SIZE = (640, 480)  # the camera's own image: the principal point's pixels are of it
_RENDER_MARGIN = 1.03  # the undistorted view rendered this much wider than the lens needs


def _quat_turn(quat: np.ndarray, turns) -> np.ndarray:
    out = np.array(quat, np.float64)
    for axis, deg in turns:
        step = np.empty(4)
        mujoco.mju_axisAngle2Quat(step, np.asarray(axis, np.float64), math.radians(deg))
        mujoco.mju_mulQuat(out, out.copy(), step)
    return out


def _tilted(axis: np.ndarray, tilt_deg) -> np.ndarray:
    """``axis`` turned by two small angles about two directions across it."""
    a = np.asarray(axis, np.float64) / np.linalg.norm(axis)
    helper = np.array([1.0, 0.0, 0.0]) if abs(a[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    u = np.cross(a, helper)
    u /= np.linalg.norm(u)
    v = np.cross(a, u)
    t1, t2 = np.deg2rad(tilt_deg)
    out = a + t1 * u + t2 * v
    return out / np.linalg.norm(out)


# MJPG at a smaller image than the camera's: a 640 x 480 frame at quality 75 (4:2:0), downscaled
# by 8, differs from the clean one by 0.43 of 255 at the mean and moves the ball's centroid by
# 0.003 px (the median of 40 table scenes); at 80 x 60 itself a JPEG of quality 95 without
# chroma subsampling comes closest (0.60, 0.010 px; quality 75 there: 0.95, 0.046 px). So an
# image smaller than the camera's is compressed so: what the camera's MJPG leaves of it
SMALL_JPEG_QUALITY = 95


def _jpeg(img: np.ndarray, quality: int, *, full: bool) -> np.ndarray:
    """``img`` (RGB) through JPEG: at the camera's size at its ``quality`` (4:2:0), at a smaller
    size as :data:`SMALL_JPEG_QUALITY` says."""
    params = [cv2.IMWRITE_JPEG_QUALITY, int(quality)] if full else \
        [cv2.IMWRITE_JPEG_QUALITY, SMALL_JPEG_QUALITY, cv2.IMWRITE_JPEG_SAMPLING_FACTOR,
         cv2.IMWRITE_JPEG_SAMPLING_FACTOR_444]
    ok, data = cv2.imencode(".jpg", cv2.cvtColor(img, cv2.COLOR_RGB2BGR), params)
    return cv2.cvtColor(cv2.imdecode(data, cv2.IMREAD_COLOR), cv2.COLOR_BGR2RGB)


_GAUSS_SIZE = 1 << 16
_GAUSS: np.ndarray | None = None


def _gaussian_table() -> np.ndarray:
    """A standard normal's 65536 quantiles (float32): a pixel's noise is one, drawn by a uniform
    16-bit index (a sixth of the cost of the generator's own normals, the same distribution to
    a 65536th)."""
    global _GAUSS
    if _GAUSS is None:
        from statistics import NormalDist

        inv = NormalDist().inv_cdf
        _GAUSS = np.array([inv((i + 0.5) / _GAUSS_SIZE) for i in range(_GAUSS_SIZE)], np.float32)
    return _GAUSS


class Lens:
    """One eye's lens at one image size: the drawn focal length and principal point and the
    fisheye distortion, as a remap from a wider pinhole render.

    Args:
        focal_share: the focal length over the nominal one.
        principal_px: the principal point's offset, pixels of the 640 x 480 image.
        distortion: OpenCV's fisheye k1..k4.
        nominal_fovy_deg: the URDF's field of view (vertical).
        size: (width, height) of the image the lens makes.
        render_fovy_deg: the pinhole render's field of view it remaps (None: as wide as the
            lens needs, with a margin; :attr:`render_fovy_deg`).
    """

    def __init__(self, *, focal_share: float, principal_px, distortion, nominal_fovy_deg: float,
                 size: tuple[int, int], render_fovy_deg: float | None = None):
        w, h = size
        scale = w / _NOMINAL_SIZE[0]
        f = focal_share * (h / 2) / math.tan(math.radians(nominal_fovy_deg) / 2)
        cx = (w - 1) / 2 + principal_px[0] * scale
        cy = (h - 1) / 2 + principal_px[1] * scale
        K = np.array([[f, 0, cx], [0, f, cy], [0, 0, 1]], np.float64)
        D = np.asarray(distortion, np.float64).reshape(4, 1)
        xs, ys = np.meshgrid(np.arange(w, dtype=np.float64), np.arange(h, dtype=np.float64))
        pts = np.stack([xs.ravel(), ys.ravel()], 1).reshape(-1, 1, 2)
        # each output pixel's undistorted direction (x right, y down, over the depth)
        und = cv2.fisheye.undistortPoints(pts, K, D).reshape(h, w, 2)
        if render_fovy_deg is None:
            tan_half = _RENDER_MARGIN * max(np.abs(und[..., 1]).max(),
                                            np.abs(und[..., 0]).max() * h / w)
        else:
            tan_half = math.tan(math.radians(render_fovy_deg) / 2)
        self.render_fovy_deg = math.degrees(2 * math.atan(tan_half))
        fr = (h / 2) / tan_half
        self.map_x = ((w - 1) / 2 + fr * und[..., 0]).astype(np.float32)
        self.map_y = ((h - 1) / 2 + fr * und[..., 1]).astype(np.float32)
        self.K, self.D = K, D

    def project(self, direction_cam) -> np.ndarray:
        """Where a direction in the camera's frame (x right, y down, z forward) lands, pixels."""
        d = np.atleast_2d(np.asarray(direction_cam, np.float64))
        pts = (d[:, :2] / d[:, 2:3]).reshape(-1, 1, 2)
        return cv2.fisheye.distortPoints(pts, self.K, self.D).reshape(-1, 2)

    def apply(self, render: np.ndarray) -> np.ndarray:
        return cv2.remap(render, self.map_x, self.map_y, cv2.INTER_LINEAR,
                         borderMode=cv2.BORDER_REPLICATE)


class Imperfections:
    """A body's reality (not ideal): its drawn build and what its servos and eyes do live.

    Args:
        reality: the profile.
        deviations: this robot's build (:func:`~nico_life.body.reality.deviations_for`).
        rng: the live imperfections' generator (noise, drift, a frame's age); its state is the
            body's (:meth:`get_state`).
    """

    def __init__(self, reality: Reality, deviations: RobotDeviations, rng: np.random.Generator):
        self.reality, self.deviations, self.rng = reality, deviations, rng
        self.servos, self.eyes = reality.servos, reality.eyes
        self.step_deg = float(self.servos.encoder_step_deg)
        self.stopped_rad_s = math.radians(self.servos.stopped_deg_s)
        self._lenses: dict[tuple[str, int, int], Lens] = {}
        # log gains: per eye exposure and white balance (r, g, b); the room's light (r, g, b)
        self.gains = {"right": np.zeros(4), "left": np.zeros(4), "light": np.zeros(3)}
        # eye -> the joint positions its first frame after the last move shows (None: fresh)
        self.stale: dict[str, np.ndarray | None] = {"right": None, "left": None}

    # --------------------------------------------------------------------------- the build
    def build(self, model: mujoco.MjModel, prefix: str, cameras: dict[str, int],
              mount_quat: dict[str, np.ndarray]) -> None:
        """Put this robot's build into ``model``: joint origins and axes, the eyes' mounts
        (``mount_quat`` is updated in place: a turned-eye event turns the mount as built)."""
        dev = self.deviations
        for joint in DEVIATING_JOINTS:
            body = model.body(prefix + LINK_OF_JOINT[joint]).id
            model.body_pos[body] += np.asarray(dev.link_offset_mm[joint]) / 1000.0
            for name in (joint, f"{joint}_slack"):
                try:
                    jid = model.joint(prefix + name).id
                except KeyError:
                    continue
                model.jnt_axis[jid] = _tilted(model.jnt_axis[jid], dev.axis_tilt_deg[joint])
        for eye, cam in cameras.items():
            model.cam_pos[cam] += np.asarray(dev.eye_offset_mm[eye]) / 1000.0
            yaw, pitch, roll = dev.eye_turn_deg[eye]
            mount_quat[eye] = _quat_turn(mount_quat[eye], (((0, 1, 0), yaw), ((1, 0, 0), pitch),
                                                           ((0, 0, 1), roll)))
            model.cam_quat[cam] = mount_quat[eye]
            model.cam_fovy[cam] = self.render_fovy_deg(eye)

    def zeros_deg(self, joints) -> np.ndarray:
        """How much more each joint's encoder reads than its true angle (this robot's zeros)."""
        return np.array([self.deviations.joint_zero_deg.get(j, 0.0) if j in ENCODED_JOINTS
                         else 0.0 for j in joints])

    def quantized(self, deg: np.ndarray) -> np.ndarray:
        """Degrees in whole encoder steps (what the servo reads, and what it can be told)."""
        return np.round(np.asarray(deg) / self.step_deg) * self.step_deg

    # ----------------------------------------------------------------------------- the eyes
    def lens(self, eye: str, width: int, height: int) -> Lens:
        """``eye``'s lens making images of ``width`` x ``height`` from a render of the eye's
        camera (whose field of view :meth:`render_fovy_deg` sets, the same at every size)."""
        key = (eye, int(width), int(height))
        lens = self._lenses.get(key)
        if lens is None:
            fovy = None if key[1:] == _NOMINAL_SIZE else self.render_fovy_deg(eye)
            lens = self._lenses[key] = self._lens(eye, key[1:], fovy)
        return lens

    def centre_line(self, eye: str) -> np.ndarray:
        """The unit direction the centre pixel of ``eye``'s image sees, in the camera's frame
        (MuJoCo's: x right, y up, looking along -z)."""
        from nico_life.vision import SMALL_HEIGHT, SMALL_WIDTH

        lens = self.lens(eye, SMALL_WIDTH, SMALL_HEIGHT)
        centre = np.array([[[(SMALL_WIDTH - 1) / 2, (SMALL_HEIGHT - 1) / 2]]])
        x, y = cv2.fisheye.undistortPoints(centre, lens.K, lens.D).ravel()
        d = np.array([x, -y, -1.0])
        return d / np.linalg.norm(d)

    def render_fovy_deg(self, eye: str) -> float:
        """The field of view ``eye``'s camera renders with: what its lens sees at the camera's
        own size, with a margin."""
        return self.lens(eye, *_NOMINAL_SIZE).render_fovy_deg

    def _lens(self, eye: str, size, fovy: float | None) -> Lens:
        dev = self.deviations
        return Lens(focal_share=dev.focal_share[eye], principal_px=dev.principal_point_px[eye],
                    distortion=dev.distortion, nominal_fovy_deg=EYE_FOVY_DEG, size=size,
                    render_fovy_deg=fovy)

    def drift(self, eye: str) -> np.ndarray:
        """One look's colour gains (r, g, b) for ``eye``: the drifts moved on by one look."""
        e = self.eyes
        keep = math.exp(-1.0 / e.drift_looks)
        fresh = math.sqrt(1.0 - keep * keep)
        g, light = self.gains[eye], self.gains["light"]
        g *= keep
        g += fresh * self.rng.normal(0.0, 1.0, 4) * (e.exposure_drift, *(e.white_balance_drift,) * 3)
        light *= keep
        light += fresh * e.light_drift * self.rng.normal(0.0, 1.0, 3)
        return np.exp(g[0] + g[1:] + light)

    def develop(self, eye: str, render: np.ndarray) -> np.ndarray:
        """The image the camera gives for a pinhole ``render``: through the lens, the drifting
        exposure and colour, MJPG (:func:`_jpeg`), and the sensor's noise as it is at the
        image's size (the camera's, averaged over the pixels each pixel here holds)."""
        h, w = render.shape[:2]
        img = self.lens(eye, w, h).apply(render)
        gain = self.drift(eye)
        # each channel through its gain: a lookup table, 256 x 3 entries (cv2.multiply by a
        # per-channel scalar costs ten times more)
        lut = np.clip(np.arange(256.0)[:, None] * gain[None, :] + 0.5, 0, 255).astype(np.uint8)
        img = cv2.LUT(img, lut[None])
        img = _jpeg(img, self.eyes.jpeg_quality, full=(w, h) == _NOMINAL_SIZE)
        sigma = self.eyes.noise_dn * w / _NOMINAL_SIZE[0]
        if sigma > 0:
            noise = _gaussian_table()[self.rng.integers(0, _GAUSS_SIZE, img.shape, dtype=np.uint16)]
            noise *= sigma
            noise += img
            noise += 0.5
            img = np.clip(noise, 0, 255).astype(np.uint8)
        return img

    def after_move(self, history: list[np.ndarray], check_s: float) -> None:
        """A move ended: each eye's next frame shows the joints as they were up to
        ``frame_age_s`` before (``history``: the joint positions at each check, the last the
        end)."""
        for eye in self.stale:
            age = self.rng.uniform(0.0, self.eyes.frame_age_s)
            back = min(int(round(age / check_s)), len(history) - 1)
            self.stale[eye] = None if back == 0 else history[-1 - back].copy()

    # ------------------------------------------------------------------------------- state
    def get_state(self) -> dict:
        return {"rng": self.rng.bit_generator.state,
                "gains": {k: v.tolist() for k, v in self.gains.items()},
                "stale": {k: (None if v is None else v.tolist()) for k, v in self.stale.items()}}

    def set_state(self, state: dict | None) -> None:
        if not state:
            return
        self.rng.bit_generator.state = state["rng"]
        self.gains = {k: np.asarray(v, np.float64) for k, v in state["gains"].items()}
        self.stale = {k: (None if v is None else np.asarray(v, np.float64))
                      for k, v in state["stale"].items()}
