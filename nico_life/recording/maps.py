"""The maps in a recording, in the space each covers: the arm's sensory map and the arm's motor
map (placed at the hands its neurons' forward models predict) among NICO's body; the gaze and
eye-hand maps in their own spaces (pixels, head degrees). Neurons are coloured by habituation
(new: yellow, habituated: dark blue) or by the Hebbian links they carry."""

from __future__ import annotations

import numpy as np

from nico_life.map_view import MapView
from nico_life.recording import entities as E
from nico_life.recording.sdk import rerun

__all__ = ["COLOURINGS", "log_map"]

COLOURINGS = ("habituation", "links")
HAND_SPACE = {"arm_sensory"}  # maps whose weights are the hand's place, cm in the torso frame
POINT_RADIUS = {2: 0.6, 3: 0.004}  # pixels/degrees in a map's own space; metres among the body
EDGE_RADIUS = {2: 0.15, 3: 0.001}


def _colours(view: MapView, ids: np.ndarray, colour_by: str) -> np.ndarray:
    from matplotlib import colormaps

    rows = np.searchsorted(view.ids, ids)
    if colour_by == "links":
        links = view.links[rows].astype(float)
        value = np.log1p(links) / np.log1p(max(1.0, links.max(initial=0.0)))
    else:  # habituation runs from 1 (new) down towards 1 - 1/kappa
        value = view.habituation[rows]
    return np.round(255 * colormaps["viridis"](np.clip(value, 0, 1))).astype(np.uint8)


def log_map(rec, view: MapView, *, colour_by: str = "habituation",
            hands_cm: tuple[np.ndarray, np.ndarray] | None = None) -> None:
    """One map as points and edges at the stream's current time.

    Args:
        rec: the recording stream.
        view: the map.
        colour_by: ``habituation`` or ``links``.
        hands_cm: for a motor map, (neuron ids, the hand each one's model predicts, cm): the
            map is drawn among the body at those hands, its modelled neurons only.
    """
    rr = rerun()
    if hands_cm is not None:
        ids, points, path, space = hands_cm[0], hands_cm[1] / 100.0, E.map_3d(view.name), 3
    elif view.name in HAND_SPACE:
        ids, points, path, space = view.ids, view.weights / 100.0, E.map_3d(view.name), 3
    else:
        space = 2 if view.dim == 2 else 3
        ids, points, path = view.ids, view.weights[:, :space], E.map_2d(view.name)
    shown = np.isin(view.edges, ids).all(axis=1) if len(view.edges) else np.zeros(0, bool)
    edges = view.edges[shown]
    at = {int(i): k for k, i in enumerate(ids)}
    strips = points[[at[int(i)] for i in edges.reshape(-1)]].reshape(-1, 2, space)
    rows = np.searchsorted(view.ids, ids)
    Points = rr.Points3D if space == 3 else rr.Points2D
    Strips = rr.LineStrips3D if space == 3 else rr.LineStrips2D
    rec.log(path, Points(points, colors=_colours(view, ids, colour_by), radii=POINT_RADIUS[space]),
            rr.AnyValues(neuron_id=ids, habituation=view.habituation[rows],
                         links=view.links[rows]))
    rec.log(f"{path}/edges", Strips(strips, radii=EDGE_RADIUS[space], colors=[(160, 160, 160, 110)]))
