"""Where the eyes see the ball: what NICO's world knows of where its hand is (the world asks
them: :meth:`~nico_life.skills.world.World.holding_hand_cm` and
:meth:`~nico_life.skills.world.World.resting_ball_cm`).

What reaches is the grasp point, or a held tool's tip; the ball sits there when the hand holds
it. Under ``senses`` the eyes locate it: both eyes see the ball's outline and the body schema's
cameras triangulate it (:func:`~nico_life.body.schema.triangulate_cm`); one eye knows only a line
of sight, which gives a place only for a ball resting on the table (the plane of its centre).
A ball the eyes do not see well enough gives None: no row, never a guess. That is a ball out of
view, one with too little outline to fit, and a held one mostly hidden: less than
:data:`MIN_VISIBLE` of the disc the ball's size would cover at the depth it was placed at (the
fingers hide part of a held ball, and the outline of what is left pulls its centre). Measured
by ``python benchmarks/bench_sight.py`` (150 free-space poses, two eyes): a held ball 0.54 cm from
the grasp point at the median, 2.11 at the 90th percentile; the 71 of those with half the disc in
view, 0.35 and 0.64. The agent's rows come from balls the hand has let go, seen whole: 0.23 cm
at the median, 0.41 at the 90th percentile.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from nico_life.body.kinematics import HEAD
from nico_life.body.schema import FOCAL_PX, eye_rays, on_plane_cm, triangulate_cm
from nico_life.skills.tools.workspace import TABLE_BALL_Z_CM

if TYPE_CHECKING:
    from nico_life.skills.base import World

__all__ = ["MIN_VISIBLE", "seen_ball_cm"]

MIN_VISIBLE = 0.5  # of the ball's disc, in each eye that places it
# the ball's radius as the learner knows it (the paper's ball: a prior, like the URDF)
_KNOWN_RADIUS_CM = 2.5


def seen_ball_cm(world: "World", *, eyes: int, fresh: bool, on_table: bool = False,
                 whole: bool = False) -> np.ndarray | None:
    """Where the eyes see the ball (cm, torso frame, by the body schema), or None.

    Args:
        eyes: 2 triangulates the two eyes' outline centres; 1 puts the right eye's line of
            sight on the plane of a resting ball's centre (only with ``on_table``).
        fresh: look now (renders); False reads the eyes' last images (taken with the head as it
            is now, e.g. right after centring).
        on_table: the ball rests on the table (touch said so).
        whole: nothing but the image's edge can hide it (a ball the hand has let go): no
            :data:`MIN_VISIBLE` test, which knows the ball's size only as the paper's (a
            smaller ball, as the ``ball`` event makes, would fail it).
    """
    eye, head = world.eye, world.body.angles_of(HEAD)
    names = ("right", "left") if eyes == 2 else ("right",)
    if eyes != 2 and not on_table:
        return None  # one line of sight: no depth off the table
    px = {}
    for name in names:
        if fresh and eye.look(eye=name) is None:
            return None
        px[name] = eye.outline(eye=name)
        if px[name] is None:
            return None
    where = triangulate_cm(head, px["right"], px["left"]) if eyes == 2 else \
        on_plane_cm(head, px["right"], z_cm=TABLE_BALL_Z_CM)
    if where is None or whole:
        return where
    for name, (centre, _) in eye_rays(head, {n: px[n] for n in names}).items():
        disc = np.pi * (FOCAL_PX * _KNOWN_RADIUS_CM / np.linalg.norm(where - centre)) ** 2
        if eye.area_px(eye=name) < MIN_VISIBLE * disc:
            return None
    return where
