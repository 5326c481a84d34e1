"""Where a recording puts each thing: its entity paths, one table, read by the loggers and by
whoever reads a recording back (tests, notebooks). Positions are metres in NICO's torso frame
(MuJoCo's world; the memory's centimetres / 100); the timelines are ``step`` (the agent's
steps) and ``reach_s`` (simulated seconds of the reaches a recording replays).

=================================  ===================  ====================================
entity                             archetype            what
=================================  ===================  ====================================
``world/nico/<body>``              Transform3D          a body of NICO's model, posed
``world/nico/<body>/<geom>``       Boxes3D, ...         its geoms (capsules, boxes, ...)
``world/scene/<geom>``             Boxes3D              the table and the seat
``world/ball``                     Ellipsoids3D         the ball
``world/eyes/<eye>``               Transform3D, Pinhole an eye camera where it looks from
``world/eyes/<eye>/image``         Image                what the eye sees
``world/eyes/<eye>/ball``          Points2D             where vision found the ball
``world/reaches/targets``          Points3D             the replayed reaches' balls
``world/reaches/hands``            Points3D             where the hand landed (green: within
                                                        3 cm, red: not)
``world/reaches/misses``           LineStrips3D         each target to its landing
``world/maps/<map>``               Points3D             a map in the hand's space (the arm's
                                                        sensory map; the motor map at the
                                                        hands its models predict)
``world/maps/<map>/edges``         LineStrips3D         the GWR's edges
``maps/<map>``                     Points2D / 3D        a map in its own space (pixels,
                                                        head degrees)
``maps/<map>/edges``               LineStrips2D / 3D    its edges
``metrics/<name>``                 Scalars              a metric, ``:`` as ``/``
                                                        (``metrics/probe/success_rate``)
``events``                         TextLog              every scenario event, at its step
=================================  ===================  ====================================
"""

from __future__ import annotations

__all__ = ["BALL", "EVENTS", "STEP", "REACH_S", "ball_seen", "body", "eye", "eye_image", "geom",
           "map_2d", "map_3d", "metric", "REACH_HANDS", "REACH_MISSES", "REACH_TARGETS"]

STEP = "step"
REACH_S = "reach_s"
BALL = "world/ball"
EVENTS = "events"
REACH_TARGETS = "world/reaches/targets"
REACH_HANDS = "world/reaches/hands"
REACH_MISSES = "world/reaches/misses"


def _part(name: str) -> str:
    return name.replace("nico/", "").replace("/", "_")


def body(name: str) -> str:
    return f"world/nico/{_part(name)}"


def geom(body_name: str | None, name: str) -> str:
    """A geom of NICO's body ``body_name``, or of the scene (None)."""
    return f"world/scene/{_part(name)}" if body_name is None else f"{body(body_name)}/{_part(name)}"


def eye(name: str) -> str:
    return f"world/eyes/{name}"


def eye_image(name: str) -> str:
    return f"{eye(name)}/image"


def ball_seen(name: str) -> str:
    return f"{eye(name)}/ball"


def map_3d(name: str) -> str:
    return f"world/maps/{name}"


def map_2d(name: str) -> str:
    return f"maps/{name}"


def metric(name: str) -> str:
    return "metrics/" + name.replace(":", "/")
