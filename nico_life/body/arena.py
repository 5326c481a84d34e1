"""The scene NICO sits in: a room (floor, light walls and ceiling), a 25 cm seat, even lighting, an
optional table and the red ball.

The arena's frame is NICO's torso frame (the robot is attached at its origin): a position in the
world is a position relative to NICO's torso, and the seat top lies 0.405 m above that origin.
"""

from __future__ import annotations

from dm_control import mjcf

import numpy as np

from nico_life.body.entity import EYE_HEIGHT, EYE_WIDTH, OUT_OF_SIGHT_GROUP, NicoEntity

__all__ = ["Arena", "BALL_RADIUS_M", "SCENE_CAMERA", "SCENE_MAX_SIZE", "SEAT_TOP_Z", "TABLE_TOP_Z",
           "TIMESTEP_S"]

BALL_RADIUS_M = 0.025
# NICO sits on a 25 cm cuboid (as in the paper); r_shoulder_z's anchor is 0.749 m above the torso
# origin (URDF) and 0.344 m above the seat (the robot's seated dimensions)
SEAT_TOP_Z = 0.749 - 0.344
SEAT_HEIGHT = 0.25
FLOOR_Z = SEAT_TOP_Z - SEAT_HEIGHT
# The table of the table workspace. Its height maximises the area where the right hand can put
# the ball and the eye can still centre it (head_y looks down 25 degrees at most): with the
# ball's centre 0.80 m above the torso origin that area is about 2300 cm^2 (measured with
# nico_life.skills.tools.workspace over 200,000 random arm poses; 460 cm^2 at 0.68 m, 2200 at 0.89 m).
TABLE_TOP_Z = 0.80 - BALL_RADIUS_M
TABLE_CENTER = (0.34, -0.125)
TABLE_HALF = (0.18, 0.38, 0.01)
# A third-person camera for people (videos, stills): front-right of NICO, looking at the space
# between its right hand and the table, with the head, the arm and the table in view.
SCENE_CAMERA = "scene"
SCENE_POS = (0.75, -1.05, 1.45)
SCENE_LOOK_AT = (0.19, -0.11, 0.86)
SCENE_FOVY_DEG = 36.0
TIMESTEP_S = 0.008
SCENE_MAX_SIZE = (1280, 960)  # the offscreen buffer: the largest scene image
# The room: walls this far from the torso origin and this high above the floor. What the eye sees
# behind the ball is a light blue-grey (the ball's rim blends with it, and the red weight of a rim
# pixel follows how much ball it holds). Walls rather than a skybox: MuJoCo's skybox cost 40 % of
# an 80 x 60 look on the software rasteriser (1.10 -> 0.70 ms a render with the walls).
ROOM_HALF_M = 2.5
ROOM_HEIGHT_M = 2.5
WALL_RGB = (0.78, 0.8, 0.84)  # the colour a wall shows the eye, lit
_WALL_EMISSION = 0.6
# even light: a strong ambient headlight, no specular highlights to bias the ball's centroid
HEADLIGHT_AMBIENT, HEADLIGHT_DIFFUSE = 0.55, 0.35


def _look_at(pos, target) -> list[float]:
    """MuJoCo ``xyaxes`` (image right, image up) of a camera at ``pos`` looking at ``target``."""
    forward = np.subtract(target, pos)
    forward /= np.linalg.norm(forward)
    right = np.cross(forward, (0.0, 0.0, 1.0))
    right /= np.linalg.norm(right)
    up = np.cross(right, forward)
    return [*right.tolist(), *up.tolist()]


class Arena:
    """The scene, with NICO attached.

    Args:
        table: add the table in front of NICO (its top at :data:`TABLE_TOP_Z`).
        servos: a reality's servos for NICO (:class:`~nico_life.body.entity.NicoEntity`).
    """

    def __init__(self, *, table: bool = True, servos=None):
        self.mjcf_model = mjcf.RootElement(model="nico_arena")
        root = self.mjcf_model
        root.compiler.angle = "radian"
        # 8 ms: a move settles in a quarter of the steps of 2 ms (the servos settle in simulated
        # time, 0.3 s); the joints end as close to their commands as at 4 or 6 ms (1000 random
        # moves: median 0.03, p99 0.21 deg; a move settles within 0.5 deg by definition)
        root.option.timestep = TIMESTEP_S
        root.option.integrator = "implicitfast"
        root.option.gravity = [0, 0, -9.81]
        glob = getattr(root.visual, "global")
        glob.offwidth, glob.offheight = max(EYE_WIDTH, SCENE_MAX_SIZE[0]), max(EYE_HEIGHT, SCENE_MAX_SIZE[1])
        root.visual.quality.shadowsize = 0
        root.visual.headlight.ambient = [HEADLIGHT_AMBIENT] * 3
        root.visual.headlight.diffuse = [HEADLIGHT_DIFFUSE] * 3
        root.visual.headlight.specular = [0, 0, 0]
        root.visual.map.znear = 0.005
        # emissive, so a wall looks nearly the same whichever way it faces the lights
        root.asset.add("material", name="wall", specular=0, shininess=0, reflectance=0,
                       emission=_WALL_EMISSION)
        root.asset.add("material", name="ball", specular=0, shininess=0, reflectance=0,
                       rgba=[0.85, 0.05, 0.05, 1])
        root.asset.add("material", name="matte", specular=0, shininess=0, reflectance=0)
        wb = root.worldbody
        for pos, direction in (((0.5, -1.0, 2.0), (-0.25, 0.5, -1)), ((0.5, 1.0, 2.0), (-0.25, -0.5, -1))):
            wb.add("light", pos=pos, dir=direction, directional=True, castshadow=False,
                   diffuse=[0.25, 0.25, 0.25], specular=[0, 0, 0])
        # a slab, not a plane: MuJoCo draws a plane as a grid of quads (here 3600 of them, a
        # third of a look's render), and with only directional lights one face shades the same
        wb.add("geom", name="floor", type="box", size=[ROOM_HALF_M, ROOM_HALF_M, 0.01],
               pos=[0, 0, FLOOR_Z - 0.01], rgba=[0.55, 0.56, 0.58, 1], material="matte",
               contype=0, conaffinity=0)
        self._add_room(wb)
        wb.add("geom", name="seat", type="box", size=[0.15, 0.15, SEAT_HEIGHT / 2],
               pos=[0.0, 0.0, FLOOR_Z + SEAT_HEIGHT / 2], rgba=[0.3, 0.32, 0.36, 1],
               material="matte", contype=0, conaffinity=0, group=OUT_OF_SIGHT_GROUP)
        if table:
            cx, cy = TABLE_CENTER
            wb.add("geom", name="table", type="box", size=TABLE_HALF,
                   pos=[cx, cy, TABLE_TOP_Z - TABLE_HALF[2]], rgba=[0.62, 0.68, 0.74, 1],
                   material="matte", contype=0, conaffinity=0)
        wb.add("camera", name=SCENE_CAMERA, pos=SCENE_POS, xyaxes=_look_at(SCENE_POS, SCENE_LOOK_AT),
               fovy=SCENE_FOVY_DEG)
        # The ball is a mocap body: it goes exactly where it is put (or follows the open hand).
        ball = wb.add("body", name="ball", mocap=True, pos=[0.35, -0.15, SEAT_TOP_Z + 0.3])
        ball.add("geom", name="ball", type="sphere", size=[BALL_RADIUS_M], material="ball",
                 contype=0, conaffinity=0)
        self.nico = NicoEntity(servos=servos)
        wb.attach(self.nico.mjcf_model)

    @staticmethod
    def _add_room(worldbody) -> None:
        """Four walls and a ceiling around NICO (thin boxes; their inner faces face it)."""
        r, half_h, t = ROOM_HALF_M, ROOM_HEIGHT_M / 2, 0.01
        z = FLOOR_Z + half_h
        # a wall facing the eye is lit by its emission and the headlight (the sun lights miss it)
        lit = _WALL_EMISSION + HEADLIGHT_AMBIENT + HEADLIGHT_DIFFUSE
        rgba = [*(np.asarray(WALL_RGB) / lit), 1]
        for name, pos, size in (("wall_front", (r, 0, z), (t, r, half_h)),
                                ("wall_back", (-r, 0, z), (t, r, half_h)),  # behind NICO
                                ("wall_left", (0, r, z), (r, t, half_h)),
                                ("wall_right", (0, -r, z), (r, t, half_h)),
                                ("ceiling", (0, 0, FLOOR_Z + ROOM_HEIGHT_M), (r, r, t))):
            worldbody.add("geom", name=name, type="box", pos=pos, size=size, rgba=rgba,
                          material="wall", contype=0, conaffinity=0,
                          group=OUT_OF_SIGHT_GROUP if name == "wall_back" else 0)

    def to_xml(self) -> str:
        return self.mjcf_model.to_xml_string()
