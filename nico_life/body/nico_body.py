"""``NicoBody``: the simulated NICO behind a motor API that mirrors NICO's own (degrees).

Joints are driven by position servos; :meth:`NicoBody.move_to` steps the physics until the arm and
head have settled. A locked joint (a damaged servo) is held by an equality constraint at its lock
angle whatever is commanded. What else can happen to the body (:mod:`nico_life.body.changes`): an
encoder that reads off, an eye turned in its mount, a stick in the hand, a weak servo, another
ball. The two eye cameras (right and left, 7 cm apart, parallel, the same
intrinsics), and a third-person scene camera for people, render headless through EGL.

With a reality other than ideal (:mod:`nico_life.body.reality`) the body is a real NICO's: its
build drawn from the seed, MX-64 servos (encoder steps, backlash, sag, a move that ends when they
report no speed) and real cameras (:mod:`nico_life.body.imperfections`).
"""

from __future__ import annotations

import copy
import math
import warnings
from contextlib import contextmanager
from typing import Callable, Iterator, Mapping

import mujoco  # headless: nico_life/__init__ has set MUJOCO_GL=egl unless it was set
import numpy as np

from nico_life.body.arena import SCENE_CAMERA, SCENE_MAX_SIZE, Arena
from nico_life.body.changes import PAPER_BALL_RADIUS_CM, BodyChanges
from nico_life.body.entity import (ALL_JOINTS, EYE_HEIGHT, EYE_WIDTH, OUT_OF_SIGHT_GROUP,
                                   TOOL_GROUP, TOOL_RADIUS_M)
from nico_life.body.kinematics import HEAD, JOINTS, POINTS, RIGHT_ARM, tool_tip_in_palm
from nico_life.body.mechanics import ROBOT_SPEED_DEG_S
from nico_life.body.reality import IDEAL, Reality, deviations_for

__all__ = ["EYES", "NicoBody", "NotSettledWarning", "RenderingUnavailable", "gl_backend"]

PREFIX = "nico/"
_STATE = mujoco.mjtState.mjSTATE_INTEGRATION
# A move has settled once every joint is this close to its command and this slow: a joint
# stopped there drifts on by 0.07 deg at most in 99 of 100 moves (0.23 at most, 1200 random
# moves with 8 ms steps; at 0.05 rad/s it was 0.54) as it comes to rest, and ends where waiting
# for 0.005 rad/s put it (gravity sags it 0.1-0.2 deg either way), in 40 steps instead of 50
# (medians over 600 random moves)
_SETTLED_RAD = math.radians(0.5)
_AT_REST_RAD_S = 0.03
_STEPS_PER_CHECK = 5
EYES = ("right", "left")
EYE_SLICES, EYE_STACKS = 16, 8  # facets of the round shapes an eye sees (MuJoCo's default: 28, 16)


HAND_GEOMS = ("r_palm", "r_index", "r_ring", "r_thumb")
# Touch: two surfaces this close (or closer: MuJoCo's geoms here pass through each other, as
# contacts are off) touch; about a contact margin
TOUCH_MARGIN_CM = 0.1


class NotSettledWarning(RuntimeWarning):
    """A move ended at the step limit before the joints came to rest."""


class RenderingUnavailable(RuntimeError):
    """No OpenGL context for NICO's eyes; the message is one line that says what to do.

    Attributes:
        cause: what failed (mujoco's error).
        fix: what to do about it.
    """

    def __init__(self, cause: str, fix: str):
        super().__init__(f"cannot render NICO's eyes ({cause}): {fix}")
        self.cause, self.fix = cause, fix


def gl_backend() -> str:
    """The OpenGL backend mujoco rendering uses (``egl``, ``osmesa``, ``glfw``), which it chose
    from ``MUJOCO_GL`` when it was first imported."""
    from mujoco.rendering.classic import gl_context

    return getattr(gl_context, "GLContext").__module__.rsplit(".", 1)[-1]


def _rendering_unavailable(exc: Exception) -> RenderingUnavailable:
    backend = gl_backend()
    if backend == "glfw":  # a window system's backend: mujoco was imported before nico_life
        fix = ("mujoco was imported before nico_life without MUJOCO_GL, so it renders through "
               "GLFW (a window system); set MUJOCO_GL=egl before importing mujoco, or import "
               "nico_life first")
    else:
        fix = (f"the {backend} backend (MUJOCO_GL) failed; check the GPU driver or Mesa's "
               "libEGL, or try MUJOCO_GL=osmesa; `nico-life doctor` checks rendering")
    return RenderingUnavailable(str(exc), fix)


def _turned_quat(mount_quat: np.ndarray, *, yaw_deg: float, pitch_deg: float) -> np.ndarray:
    """A camera's orientation turned in its mount: ``yaw_deg`` about its up axis (positive: it
    looks to the left), then ``pitch_deg`` about its image-right axis (positive: it looks up);
    MuJoCo cameras look along their -z with +y up."""
    out = np.array(mount_quat, np.float64)
    for axis, deg in (((0.0, 1.0, 0.0), yaw_deg), ((1.0, 0.0, 0.0), pitch_deg)):
        turn = np.empty(4)
        mujoco.mju_axisAngle2Quat(turn, np.array(axis), math.radians(deg))
        mujoco.mju_mulQuat(out, out.copy(), turn)
    return out


def _finite_position(position_cm, what: str) -> np.ndarray:
    try:
        p = np.asarray(position_cm, dtype=np.float64)
    except (TypeError, ValueError):
        raise ValueError(f"{what}: expected 3 finite numbers (x, y, z in cm), got {position_cm!r}")
    if p.shape != (3,) or not np.all(np.isfinite(p)):
        raise ValueError(f"{what}: expected 3 finite numbers (x, y, z in cm), got {position_cm!r}")
    return p


class NicoBody:
    """The simulated NICO: head (head_z, head_y), right arm (4 joints), two eye cameras, red ball.

    Args:
        seed: seeds :attr:`rng`, the body's own generator (used by :meth:`random_angles`).
        table: put the table of the table workspace in front of NICO.
        max_settle_steps: physics steps (8 ms each) a move may take before it gives up settling.
        reality: how this NICO differs from its URDF (:mod:`nico_life.body.reality`; None:
            ideal, the body bit for bit as it always was); its robot is drawn from ``seed``.

    Positions are in cm in NICO's torso frame (x forward, y left, z up), angles in degrees.
    """

    HEAD = HEAD
    RIGHT_ARM = RIGHT_ARM
    JOINTS = ALL_JOINTS
    POINTS = tuple(POINTS)

    def __init__(self, *, seed: int | None = None, table: bool = True, max_settle_steps: int = 1500,
                 reality: Reality | None = None):
        self.rng = np.random.default_rng(seed)
        self.max_settle_steps = int(max_settle_steps)
        self.reality = Reality(IDEAL) if reality is None else reality
        arena = Arena(table=table, servos=None if self.reality.ideal else self.reality.servos)
        self.model = mujoco.MjModel.from_xml_string(arena.to_xml(), arena.mjcf_model.get_assets())
        self.data = mujoco.MjData(self.model)
        m = self.model
        self._address_joints()
        # joint group -> (qpos addresses, joint indices)
        self._group: dict[tuple[str, ...], tuple[np.ndarray, list[int]]] = {}
        self._sites = {p: m.site(PREFIX + p).id for p in POINTS}
        self._cameras = {eye: m.camera(f"{PREFIX}{eye}_eye").id for eye in EYES}
        self._scene_camera = m.camera(SCENE_CAMERA).id
        self._observer: Callable[[], None] | None = None  # called as moves run (videos)
        self._ball = m.body("ball").mocapid[0]
        self._ball_geom = m.geom("ball").id
        # touch: the hand's geoms (and a held tool) against the ball, the ball against the table
        self._hand_geoms = [m.geom(PREFIX + g).id for g in HAND_GEOMS]
        self._table_geom = m.geom("table").id if table else None
        self._renderers: dict[tuple[int, int], mujoco.Renderer] = {}
        self._eye_option, self._scene_option = self._scene_options()
        self._tool_site, self._tool_geom = m.site(PREFIX + "r_tool_tip").id, m.geom(PREFIX + "r_tool").id
        self._effector = self._sites["r_grasp"]  # what reaches: the grasp point, or a tool's tip
        self._mount_quat = {eye: m.cam_quat[c].copy() for eye, c in self._cameras.items()}
        self._build_reality(seed)
        # the joints a move waits for (None: all; a weak servo's stops where gravity lets it)
        self._must_reach: np.ndarray | None = None
        self._ball_size = (m.geom_size[self._ball_geom, 0], m.geom_rbound[self._ball_geom])
        self.changes = BodyChanges()
        self._lo = np.array([JOINTS[j].lower_deg for j in ALL_JOINTS])
        self._hi = np.array([JOINTS[j].upper_deg for j in ALL_JOINTS])
        self._locks: dict[str, float] = {}
        self._ball_in_hand = False
        self._kept: tuple | None = None  # (state, physics data) between keep and restore_kept
        self.last_move_settled, self.last_move_steps = True, 0
        # what learning costs: settled (or given-up) moves; commanded motions (a move that goes
        # on along the motion before it, a stop on its way, is no new one); the robot's clock,
        # microseconds at ROBOT_SPEED_DEG_S, whole so that totals add up alike in any process
        self.moves, self.motions, self.clock_us = 0, 0, 0
        # no geom collides (see the entity): skip collision detection
        m.opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_CONTACT
        self._constrain_locks()
        if self._real is not None:  # powered on holding 0 as its encoders read it
            self.data.ctrl[self._act] = np.deg2rad(np.clip(-self._offset, self._lo, self._hi))
        mujoco.mj_forward(m, self.data)
        self.move_to({})

    def _address_joints(self) -> None:
        """Each joint's places in the model: its position and velocity, its servo, its lock."""
        m = self.model
        self._qadr = np.array([m.joint(PREFIX + j).qposadr[0] for j in ALL_JOINTS])
        self._vadr = np.array([m.joint(PREFIX + j).dofadr[0] for j in ALL_JOINTS])
        self._act = np.array([m.actuator(PREFIX + j).id for j in ALL_JOINTS])
        self._eq = np.array([m.equality(PREFIX + "lock_" + j).id for j in ALL_JOINTS])
        self._index = {j: i for i, j in enumerate(ALL_JOINTS)}

    def _build_reality(self, seed: int | None) -> None:
        """This robot's build put into the model, what its servos and eyes do live (none when
        ideal), and its joints' zeros against their encoders (events' offsets add on)."""
        from nico_life.body.imperfections import Imperfections
        from nico_life.streams import Streams

        self._real = None
        if not self.reality.ideal:
            live = Streams(seed)("reality:live") if seed is not None else np.random.default_rng()
            self._real = Imperfections(self.reality, deviations_for(self.reality, seed), live)
            self._real.build(self.model, PREFIX, self._cameras, self._mount_quat)
        self._kp = self.model.actuator_gainprm[self._act, 0].copy()
        self._zero = np.zeros(len(ALL_JOINTS)) if self._real is None else \
            self._real.zeros_deg(ALL_JOINTS)
        self._offset = self._zero.copy()  # encoder offsets, degrees
        self._offset_any = bool(self._offset.any())

    @staticmethod
    def _scene_options() -> tuple[mujoco.MjvOption, mujoco.MjvOption]:
        """What the eyes draw (no geom that no eye ever sees: see the entity), and the scene
        camera (everything)."""
        eye = mujoco.MjvOption()
        eye.geomgroup[OUT_OF_SIGHT_GROUP] = 0
        return eye, mujoco.MjvOption()

    # ------------------------------------------------------------------------------ motor API
    def limits(self) -> dict[str, tuple[float, float]]:
        """Practical range of every joint, degrees."""
        return {j: (float(lo), float(hi)) for j, lo, hi in zip(ALL_JOINTS, self._lo, self._hi)}

    def angles(self) -> dict[str, float]:
        """Current joint angles, degrees, as the encoders read them."""
        q = np.rad2deg(self.data.qpos[self._qadr])
        if self._offset_any:
            q = q + self._offset
        if self._real is not None:
            q = self._real.quantized(q)
        return {j: float(v) for j, v in zip(ALL_JOINTS, q)}

    def angles_of(self, joints: tuple[str, ...]) -> np.ndarray:
        """Current angles of ``joints`` (e.g. :attr:`RIGHT_ARM`), degrees, in that order."""
        key = tuple(joints)
        found = self._group.get(key)
        if found is None:
            for name in key:
                if name not in self._index:
                    raise ValueError(f"angles_of: unknown joint {name!r}; NICO's joints here are "
                                     f"{', '.join(ALL_JOINTS)}")
            joints = [self._index[j] for j in key]
            found = self._group[key] = (self._qadr[joints], joints)
        idx, joints = found
        q = np.rad2deg(self.data.qpos[idx])
        if self._offset_any:
            q += self._offset[joints]
        if self._real is not None:
            q = self._real.quantized(q)
        return q

    def _check(self, targets: Mapping[str, float], what: str) -> dict[str, float]:
        if not isinstance(targets, Mapping):
            raise ValueError(f"{what}: expected a mapping {{joint: degrees}}, got {type(targets).__name__}")
        out = {}
        for name, value in targets.items():
            if name not in self._index:
                raise ValueError(f"{what}: unknown joint {name!r}; NICO's joints here are "
                                 f"{', '.join(ALL_JOINTS)}")
            try:
                v = float(value)
            except (TypeError, ValueError):
                raise ValueError(f"{what}: joint {name!r} got {value!r}, not a number of degrees")
            if not math.isfinite(v):
                raise ValueError(f"{what}: joint {name!r} got {value!r}; angles must be finite")
            out[name] = v
        return out

    def move_to(self, targets: Mapping[str, float], *, along: bool = False) -> dict[str, float]:
        """Command joint angles (degrees, clipped to the limits) and step until settled.

        Joints not named keep their current command; a locked joint stays at its lock angle.
        Commands are in the encoders' frame (an encoder that reads D degrees more drives its
        joint to the command less D).

        Args:
            targets: joint name -> degrees.
            along: this move goes on along the motion the one before began (a stop on its way,
                where a sample is recorded): it counts in ``moves``, not in ``motions``.

        Returns:
            The angles reached. ``last_move_settled`` says whether the joints came to rest within
            ``max_settle_steps`` (a :class:`NotSettledWarning` is issued when they did not).
        """
        for _ in self.moving(targets, along=along):
            pass
        return self.angles()

    def moving(self, targets: Mapping[str, float], *, along: bool = False) -> Iterator[None]:
        """:meth:`move_to` a few physics steps at a time: each ``next`` runs the next few (the
        virtual bus answers the servos' packets in between, as servos answer while they move).
        Exhausted, the move is done exactly as :meth:`move_to` does it."""
        targets = self._check(targets, "move_to")
        ctrl = self.data.ctrl
        for name, deg in targets.items():
            i = self._index[name]
            if self._real is not None:  # a goal position is a whole number of encoder steps
                deg = float(self._real.quantized(deg))
            ctrl[self._act[i]] = math.radians(min(max(deg - self._offset[i], self._lo[i]),
                                                  self._hi[i]))
        for name, deg in self._locks.items():
            ctrl[self._act[self._index[name]]] = math.radians(deg)
        self.motions += not along
        before = self.data.qpos[self._qadr].copy()
        yield from self._settling()
        # radians moved by the joint that moved furthest, at the robot's speed
        travel = float(np.abs(self.data.qpos[self._qadr] - before).max())
        self.clock_us += round(1e6 * math.degrees(travel) / ROBOT_SPEED_DEG_S)

    @property
    def clock_s(self) -> float:
        """The robot's clock: the seconds the moves since the body was made take NICO."""
        return self.clock_us / 1e6

    def change_angles(self, deltas: Mapping[str, float]) -> dict[str, float]:
        """Move joints by ``deltas`` degrees from where they are now (NICO's changeAngle)."""
        deltas = self._check(deltas, "change_angles")
        now = self.angles()
        return self.move_to({j: now[j] + d for j, d in deltas.items()})

    def _settling(self) -> Iterator[None]:
        m, d = self.model, self.data
        target = d.ctrl[self._act]
        steps = 0
        settled = False
        real = self._real
        history = None if real is None else [d.qpos.copy()]
        while steps < self.max_settle_steps:
            if self._observer is None:
                mujoco.mj_step(m, d, nstep=_STEPS_PER_CHECK)
            else:  # the same steps, one at a time: a video's frames come from each
                for _ in range(_STEPS_PER_CHECK):
                    mujoco.mj_step(m, d)
                    self._observer()
            steps += _STEPS_PER_CHECK
            if real is not None:
                history.append(d.qpos.copy())
                # a real servo's move ends when it reports no speed, wherever its load left it
                if np.abs(d.qvel[self._vadr]).max() < real.stopped_rad_s:
                    settled = True
                    break
            # ndarray.max, not np.max: this test runs after every few physics steps
            elif np.abs(d.qvel[self._vadr]).max() < _AT_REST_RAD_S and self._near(target):
                settled = True
                break
            yield
        self.last_move_settled = settled
        self.last_move_steps = steps
        self.moves += 1
        # positions computed inside mj_step are those before its last integration: refresh them
        mujoco.mj_kinematics(m, d)
        self._sync_ball()
        if real is not None:
            history[-1] = d.qpos.copy()
            real.after_move(history, _STEPS_PER_CHECK * float(m.opt.timestep))
        if not settled:
            warnings.warn(f"NicoBody: the joints did not settle within {self.max_settle_steps} "
                          "physics steps", NotSettledWarning, stacklevel=4)

    def _near(self, target: np.ndarray) -> bool:
        """Every joint close to its command (a weak servo's joint: wherever it came to rest)."""
        gap = np.abs(self.data.qpos[self._qadr] - target)
        if self._must_reach is not None:
            gap = gap[self._must_reach]
        return gap.max() < _SETTLED_RAD

    def random_angles(self, group=RIGHT_ARM, *, rng: np.random.Generator | None = None) -> dict[str, float]:
        """Uniform random angles within the practical limits of ``group``."""
        rng = self.rng if rng is None else rng
        idx = [self._index[j] for j in group]
        values = rng.uniform(self._lo[idx], self._hi[idx])
        return {j: float(v) for j, v in zip(group, values)}

    # ------------------------------------------------------------------------------- locks
    def lock_joint(self, name: str, deg: float) -> None:
        """Lock a joint at ``deg`` degrees (a damaged servo): it holds there whatever is commanded."""
        deg = self._check({name: deg}, "lock_joint")[name]
        i = self._index[name]
        if not self._lo[i] <= deg <= self._hi[i]:
            raise ValueError(f"lock_joint: {deg} degrees is outside {name}'s range "
                             f"[{self._lo[i]}, {self._hi[i]}]")
        self._locks[name] = deg
        self._apply_lock(name)
        self.move_to({})

    def _apply_lock(self, name: str) -> None:
        eq = self._eq[self._index[name]]
        self.model.eq_data[eq, :5] = (math.radians(self._locks[name]), 0, 0, 0, 0)
        self.data.eq_active[eq] = 1
        self._constrain_locks()

    def _constrain_locks(self) -> None:
        """Equality constraints (the locks) take part in the physics only while a joint is
        locked: the solver's pass over inactive ones costs a tenth of a step."""
        if self._locks:
            self.model.opt.disableflags &= ~int(mujoco.mjtDisableBit.mjDSBL_EQUALITY)
        else:
            self.model.opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_EQUALITY

    def unlock_joint(self, name: str) -> None:
        """Free a locked joint; it keeps its angle until commanded."""
        self._check({name: 0.0}, "unlock_joint")
        if self._locks.pop(name, None) is not None:
            self.data.eq_active[self._eq[self._index[name]]] = 0
            self._constrain_locks()

    def locked(self) -> dict[str, float]:
        """The locked joints and their lock angles, degrees."""
        return dict(self._locks)

    def reach_limits(self) -> dict:
        """What bounds where the hand can go, as
        :func:`~nico_life.skills.tools.reachability.ceiling` takes it: ``locked`` (the locks),
        ``tool_cm`` (a held tool's length) and ``strength`` (the weak servos' shares)."""
        return {"locked": self.locked(), "tool_cm": self.changes.tool_cm,
                "strength": dict(self.changes.strength)}

    # ------------------------------------------------------------------------------ changes
    def set_encoder_offset(self, name: str, degrees: float) -> None:
        """The joint's encoder reads ``degrees`` more than its true angle from now on, and its
        commands are in the encoder's frame (a servo horn re-mounted off its spline); 0 repairs."""
        self._check({name: degrees}, "set_encoder_offset")
        self.changes.encoder_offset_deg[name] = float(degrees)
        if not degrees:
            del self.changes.encoder_offset_deg[name]
        self._apply_changes()

    def set_camera_offset(self, eye: str, *, yaw_deg: float, pitch_deg: float) -> None:
        """Turn an eye's camera in its mount: ``yaw_deg`` to the left, ``pitch_deg`` up (in the
        camera's frame); zeros repair it."""
        self._eye_camera(eye, "set_camera_offset")
        self.changes.camera_offset_deg[eye] = [float(yaw_deg), float(pitch_deg)]
        if not yaw_deg and not pitch_deg:
            del self.changes.camera_offset_deg[eye]
        self._apply_changes()

    def set_tool(self, length_cm: float) -> None:
        """Hold a stick ``length_cm`` long in the right hand, pointing on from the wrist through
        the grasp point: its tip becomes what reaches and what holds the ball, and the eyes see
        it. 0 puts it away."""
        if not (math.isfinite(length_cm) and length_cm >= 0):
            raise ValueError(f"set_tool: length_cm must be 0 or more, got {length_cm!r}")
        self.changes.tool_cm = float(length_cm)
        self._apply_changes()

    def set_strength(self, name: str, share: float) -> None:
        """Scale the joint's servo stiffness by ``share`` in (0, 1]: under gravity the joint then
        stops short of its command (by the gravity torque over the stiffness); 1 repairs it."""
        self._check({name: share}, "set_strength")
        if not 0.0 < share <= 1.0:
            raise ValueError(f"set_strength: share must be in (0, 1], got {share!r}")
        self.changes.strength[name] = float(share)
        if share == 1.0:
            del self.changes.strength[name]
        self._apply_changes()

    def set_ball_radius(self, radius_cm: float) -> None:
        """Another ball: ``radius_cm`` (the paper's is 2.5 cm)."""
        if not (math.isfinite(radius_cm) and radius_cm > 0):
            raise ValueError(f"set_ball_radius: radius_cm must be positive, got {radius_cm!r}")
        self.changes.ball_radius_cm = float(radius_cm)
        self._apply_changes()

    def _apply_changes(self) -> None:
        """Put :attr:`changes` into the model (what a resumed body needs, too)."""
        m, c = self.model, self.changes
        self._offset[:] = self._zero + [c.encoder_offset_deg.get(j, 0.0) for j in ALL_JOINTS]
        self._offset_any = bool(self._offset.any())
        for eye, cam in self._cameras.items():
            yaw, pitch = c.camera_offset_deg.get(eye, (0.0, 0.0))
            m.cam_quat[cam] = _turned_quat(self._mount_quat[eye], yaw_deg=yaw, pitch_deg=pitch) \
                if yaw or pitch else self._mount_quat[eye]
        share = np.array([c.strength.get(j, 1.0) for j in ALL_JOINTS])
        m.actuator_gainprm[self._act, 0] = self._kp * share
        m.actuator_biasprm[self._act, 1] = -self._kp * share
        self._must_reach = None if (share == 1.0).all() else share == 1.0
        held = c.tool_cm > 0
        if held:
            half = c.tool_cm / 200.0
            m.site_pos[self._tool_site] = tool_tip_in_palm(c.tool_cm)
            m.geom_pos[self._tool_geom] = tool_tip_in_palm(c.tool_cm / 2.0)
            m.geom_size[self._tool_geom, 1] = half
            m.geom_rbound[self._tool_geom] = half + TOOL_RADIUS_M
        self._effector = self._tool_site if held else self._sites["r_grasp"]
        self._eye_option.geomgroup[TOOL_GROUP] = self._scene_option.geomgroup[TOOL_GROUP] = held
        # the paper's ball exactly as built (a resumed body renders bit for bit as before)
        m.geom_size[self._ball_geom, 0], m.geom_rbound[self._ball_geom] = self._ball_size \
            if c.ball_radius_cm == PAPER_BALL_RADIUS_CM else (c.ball_radius_cm / 100.0,) * 2
        mujoco.mj_kinematics(m, self.data)
        mujoco.mj_camlight(m, self.data)  # a turned eye's pose now, not after the next move
        self._sync_ball()

    # ---------------------------------------------------------------------------- positions
    def point_cm(self, name: str) -> np.ndarray:
        """Position of a body point in the torso frame, cm: one of :attr:`POINTS`."""
        if name not in self._sites:
            raise ValueError(f"point_cm: unknown point {name!r}; known: {', '.join(POINTS)}")
        return 100.0 * self.data.site_xpos[self._sites[name]].copy()

    def hand_position_cm(self) -> np.ndarray:
        """What reaches, cm: the grasp point in the open palm (the paper's hand position), or
        the tip of the tool the hand holds (:meth:`set_tool`)."""
        return 100.0 * self.data.site_xpos[self._effector].copy()

    # --------------------------------------------------------------------------------- ball
    def place_ball(self, position_cm) -> None:
        """Put the ball's centre at ``position_cm`` (torso frame); it stays there."""
        p = _finite_position(position_cm, "place_ball")
        self._ball_in_hand = False
        self.data.mocap_pos[self._ball] = p / 100.0
        mujoco.mj_kinematics(self.model, self.data)

    def place_ball_in_hand(self) -> None:
        """Put the ball in the open hand; from now on it follows the hand."""
        self._ball_in_hand = True
        self._sync_ball()

    def let_go_ball(self) -> None:
        """The hand opens: a ball that touches the table from above comes to rest on its top
        (the table, not the hand, holds it now); elsewhere, one pressed against it from below
        too, it stays where the hand held it (a ball on a stand, or held there for NICO, as the
        paper's experimenter puts it in the hand)."""
        if not self._ball_in_hand:
            return
        p = self.ball_position_cm()
        g = self._table_geom
        if self.touches("ball-table") and p[2] >= 100.0 * self.data.geom_xpos[g, 2]:  # above
            p[2] = 100.0 * (self.data.geom_xpos[g, 2] + self.model.geom_size[g, 2]) + \
                self.ball_radius_cm
        self.place_ball(p)

    @property
    def ball_in_hand(self) -> bool:
        return self._ball_in_hand

    def ball_position_cm(self) -> np.ndarray:
        return 100.0 * self.data.mocap_pos[self._ball].copy()

    def _sync_ball(self) -> None:
        if self._ball_in_hand:
            self.data.mocap_pos[self._ball] = self.data.site_xpos[self._effector]
            mujoco.mj_kinematics(self.model, self.data)

    # ------------------------------------------------------------------------------- touch
    def touches(self, what: str) -> bool:
        """Touch: whether two surfaces are in contact (within :data:`TOUCH_MARGIN_CM`), from
        MuJoCo's collision functions.

        Args:
            what: ``hand-ball`` (the palm, a finger or the thumb, or a held tool, against the
                ball) or ``ball-table``.
        """
        if what == "hand-ball":
            geoms = self._hand_geoms + ([self._tool_geom] if self.changes.tool_cm > 0 else [])
        elif what == "ball-table":
            if self._table_geom is None:
                return False
            geoms = [self._table_geom]
        else:
            raise ValueError(f"touches: unknown contact {what!r}; known: hand-ball, ball-table")
        margin = TOUCH_MARGIN_CM / 100.0
        # mj_geomDistance returns the distance, or distmax when they are further apart than it
        return any(mujoco.mj_geomDistance(self.model, self.data, g, self._ball_geom, 2 * margin,
                                          None) < margin for g in geoms)

    @property
    def ball_radius_cm(self) -> float:
        return self.changes.ball_radius_cm

    # ------------------------------------------------------------------------------- camera
    def render_eye(self, *, width: int = EYE_WIDTH, height: int = EYE_HEIGHT,
                   eye: str = "right") -> np.ndarray:
        """One eye's view: uint8 RGB, (height, width, 3); 640 x 480 by default.

        Args:
            eye: ``right`` (the eye every skill looks with) or ``left``.
        """
        if not (0 < width <= EYE_WIDTH and 0 < height <= EYE_HEIGHT):
            raise ValueError(f"render_eye: size {(int(width), int(height))} must lie within "
                             f"{EYE_WIDTH}x{EYE_HEIGHT}")
        camera = self._eye_camera(eye, "render_eye")
        if self._real is None:
            return self._render(camera, width, height)
        return self._real_eye(eye, camera, width, height)

    def _real_eye(self, eye: str, camera: int, width: int, height: int) -> np.ndarray:
        """What a real camera gives: the first frame after a move may show the body before the
        move ended; rendered at the image's size (multisampled: the lens's remap keeps the
        rims), then through the lens, drift, MJPG and noise."""
        real = self._real
        stale, real.stale[eye] = real.stale[eye], None
        if stale is None:
            return real.develop(eye, self._render(camera, width, height))
        d = self.data
        now, ball = d.qpos.copy(), d.mocap_pos[self._ball].copy()
        d.qpos[:] = stale
        mujoco.mj_kinematics(self.model, d)
        mujoco.mj_camlight(self.model, d)
        try:
            return real.develop(eye, self._render(camera, width, height))
        finally:
            d.qpos[:] = now
            d.mocap_pos[self._ball] = ball
            mujoco.mj_kinematics(self.model, d)
            mujoco.mj_camlight(self.model, d)

    def _eye_camera(self, eye: str, what: str) -> int:
        if eye not in self._cameras:
            raise ValueError(f"{what}: unknown eye {eye!r}; NICO's eyes are {', '.join(EYES)}")
        return self._cameras[eye]

    def _render(self, camera: int, width: int, height: int) -> np.ndarray:
        key = (camera, int(width), int(height))
        renderer = self._renderers.get(key)
        if renderer is None:
            renderer = self._renderers[key] = self._renderer(camera, key[1], key[2])
        self._sync_ball()
        option = self._eye_option if camera in self._cameras.values() else self._scene_option
        renderer.update_scene(self.data, camera=camera, scene_option=option)
        return renderer.render()

    def _renderer(self, camera: int, width: int, height: int) -> mujoco.Renderer:
        """A renderer whose offscreen buffer is the image's size (the model's is the largest
        scene image, 1280 x 960, multisampled: clearing and resolving it cost an 80 x 60 look
        more than drawing it); an eye's draws round shapes with fewer facets (the ball's
        centroid is as precise against the pinhole model). An 80 x 60 look rendered in 5.05 ms
        before both, 1.52 ms after (benchmarks/bench_body.py)."""
        vis = self.model.vis
        saved = (vis.global_.offwidth, vis.global_.offheight, vis.quality.numslices,
                 vis.quality.numstacks)
        vis.global_.offwidth, vis.global_.offheight = width, height
        if camera in self._cameras.values():
            vis.quality.numslices, vis.quality.numstacks = EYE_SLICES, EYE_STACKS
        try:
            return mujoco.Renderer(self.model, height, width)
        except mujoco.FatalError as exc:
            raise _rendering_unavailable(exc) from None
        finally:
            (vis.global_.offwidth, vis.global_.offheight, vis.quality.numslices,
             vis.quality.numstacks) = saved

    def render_scene(self, *, width: int = 640, height: int = 480) -> np.ndarray:
        """NICO, the table and the ball seen from front-right (for people): uint8 RGB."""
        if not (0 < width <= SCENE_MAX_SIZE[0] and 0 < height <= SCENE_MAX_SIZE[1]):
            raise ValueError(f"render_scene: size {width}x{height} must lie within "
                             f"{SCENE_MAX_SIZE[0]}x{SCENE_MAX_SIZE[1]}")
        return self._render(self._scene_camera, width, height)

    @property
    def observe_interval_s(self) -> float:
        """Simulated seconds between two calls of an :meth:`observed` callback."""
        return float(self.model.opt.timestep)

    @contextmanager
    def observed(self, callback: Callable[[], None]) -> Iterator[None]:
        """Call ``callback`` every :attr:`observe_interval_s` of simulated time (each physics
        step) of every move inside the block.

        The state it sees is the simulation's own; it must not change it (render, read).
        """
        if self._observer is not None:
            raise RuntimeError("NicoBody.observed: one observer at a time")
        self._observer = callback
        try:
            yield
        finally:
            self._observer = None

    def before_eye_cm(self, depth_cm: float, *, eye: str = "right") -> np.ndarray:
        """The point ``depth_cm`` before an eye on the line of sight through its image's centre
        (cm): where a ball shows at the centre. An ideal eye's optical axis; a real lens's
        principal point lies off the centre (:mod:`nico_life.body.reality`), and its line is
        the one the centre pixel sees."""
        pos, R = self.camera_pose(eye=eye)
        along = np.array([0.0, 0.0, -1.0]) if self._real is None else \
            self._real.centre_line(eye)
        return pos + R @ (along * float(depth_cm))

    def camera_pose(self, *, eye: str = "right") -> tuple[np.ndarray, np.ndarray]:
        """An eye camera's position (cm) and rotation (columns: image right, image up, backward)."""
        camera = self._eye_camera(eye, "camera_pose")
        return 100.0 * self.data.cam_xpos[camera].copy(), \
            self.data.cam_xmat[camera].reshape(3, 3).copy()

    def drawn_robot(self) -> dict | None:
        """This robot's build as its reality drew it (the truth a calibration is checked
        against: :meth:`~nico_life.body.reality.RobotDeviations.to_json`); None when ideal."""
        return None if self._real is None else self._real.deviations.to_json()

    # -------------------------------------------------------------------------------- state
    def get_state(self) -> dict:
        """Everything needed to continue bit-identically, as plain arrays and numbers."""
        size = mujoco.mj_stateSize(self.model, _STATE)
        physics = np.empty(size)
        mujoco.mj_getState(self.model, self.data, physics, _STATE)
        state = {"physics": physics, "locks": dict(self._locks),
                 "ball_in_hand": self._ball_in_hand, "changes": self.changes.to_json()}
        if self._real is not None:
            state["reality_live"] = self._real.get_state()
        return state

    def set_state(self, state: Mapping) -> None:
        """Restore a state from :meth:`get_state`."""
        physics = np.asarray(state["physics"], np.float64)
        size = mujoco.mj_stateSize(self.model, _STATE)
        if physics.shape != (size,):
            raise ValueError(f"set_state: the physics state has {physics.size} numbers, this model "
                             f"needs {size}; was it saved by another version of the body?")
        locks = self._check(dict(state.get("locks", {})), "set_state")
        mujoco.mj_setState(self.model, self.data, physics, _STATE)
        self._locks = locks
        for name in locks:
            self._apply_lock(name)
        self._constrain_locks()
        self._ball_in_hand = bool(state.get("ball_in_hand", False))
        self.changes = BodyChanges.from_json(state.get("changes"))
        if self._real is not None:
            self._real.set_state(state.get("reality_live"))
        self._apply_changes()
        self.rederive()

    def rederive(self) -> None:
        """Recompute every quantity the physics derives from the state, as :meth:`set_state`
        does: after a move they are the last physics step's (see :meth:`kept`); a memory
        checkpointed after this resumes bit for bit what the run goes on to do."""
        mujoco.mj_forward(self.model, self.data)

    @contextmanager
    def kept(self) -> Iterator[None]:
        """Whatever moves inside, the body is afterwards exactly as it was: its state
        (:meth:`set_state`) and every quantity the physics derives from it. A restored state's
        derived quantities are recomputed for its joints, where after a move they are those of
        the physics step before (a camera's pose 4e-8 m away): a ball shown before that camera
        then lands a pixel's edge elsewhere, and what the body learns next differs."""
        self.keep()
        try:
            yield
        finally:
            self.restore_kept()

    def keep(self) -> None:
        """Remember the body exactly as it is (what :meth:`kept` opens with)."""
        self._kept = (self.get_state(), copy.copy(self.data))

    def restore_kept(self) -> None:
        """Put the body back exactly as :meth:`keep` found it (what :meth:`kept` closes with)."""
        if self._kept is None:
            raise RuntimeError("restore_kept: nothing kept; call keep() first")
        (state, data), self._kept = self._kept, None
        self.set_state(state)
        mujoco.mj_copyData(self.data, self.model, data)

    # ----------------------------------------------------------------------------- lifetime
    def close(self) -> None:
        """Release the renderers (GL contexts)."""
        for renderer in self._renderers.values():
            renderer.close()
        self._renderers.clear()

    def __enter__(self) -> "NicoBody":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def __del__(self):
        try:
            self.close()
        except Exception:  # interpreter shutdown: the GL context may already be gone
            pass
