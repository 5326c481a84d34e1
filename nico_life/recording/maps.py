"""The maps in a recording, in the space each covers: the arm's sensory map and the arm's motor
map (placed at the hands its neurons' forward models predict) among NICO's body; the gaze and
eye-hand maps in their own spaces (pixels, head degrees). Neurons are coloured by habituation
(new: yellow, habituated: dark blue) or by the Hebbian links they carry."""

from __future__ import annotations

import numpy as np

from nico_life.map_view import MapView
from nico_life.recording import entities as E
from nico_life.recording.sdk import rerun

__all__ = ["COLOURINGS", "log_map", "predicts_hand"]

COLOURINGS = ("habituation", "links")
HAND_SPACE = {"arm_sensory"}  # maps whose weights are the hand's place, cm in the torso frame
POINT_RADIUS = {2: 0.6, 3: 0.004}  # pixels/degrees in a map's own space; metres among the body
EDGE_RADIUS = {2: 0.15, 3: 0.001}
EDGE_COLOUR = (160, 160, 160, 110)  # grey, see-through: the neurons stay readable


# matplotlib's viridis at nine stops (dark blue to yellow), interpolated: no matplotlib import
VIRIDIS = np.array([[68, 1, 84], [71, 45, 123], [59, 82, 139], [44, 114, 142], [33, 145, 140],
                    [40, 174, 128], [94, 201, 98], [173, 220, 48], [253, 231, 37]], np.float64)


def viridis(value: np.ndarray) -> np.ndarray:
    """RGB (uint8) of values in [0, 1] on the viridis scale."""
    x = np.clip(np.asarray(value, np.float64), 0, 1) * (len(VIRIDIS) - 1)
    lo = np.minimum(x.astype(np.int64), len(VIRIDIS) - 2)
    t = (x - lo)[:, None]
    return np.round(VIRIDIS[lo] * (1 - t) + VIRIDIS[lo + 1] * t).astype(np.uint8)


def _colours(view: MapView, rows: np.ndarray, colour_by: str) -> np.ndarray:
    if colour_by == "links":
        links = view.links[rows].astype(float)
        return viridis(np.log1p(links) / np.log1p(max(1.0, links.max(initial=0.0))))
    return viridis(view.habituation[rows])  # from 1 (new) down towards 1 - 1/kappa


def predicts_hand(models) -> bool:
    """Whether a map's neuron models predict the hand (cm, 3 outputs: the arm's motor map, the
    eye-hand maps), so that the map can be drawn at those hands among the body."""
    return models is not None and models.outputs == 3 and models.n_models > 0


def log_map(rec, view: MapView, *, colour_by: str = "habituation",
            hands_cm: tuple[np.ndarray, np.ndarray] | None = None) -> None:
    """One map as points and edges at the stream's current time.

    Args:
        rec: the recording stream.
        view: the map.
        colour_by: ``habituation`` or ``links``.
        hands_cm: for a motor map, (neuron ids, the hand each one's model predicts, cm): the
            map is drawn among the body at those hands, its modelled neurons only (ids
            ascending).
    """
    rr = rerun()
    if hands_cm is not None:
        ids, points, path, space = hands_cm[0], hands_cm[1] / 100.0, E.map_3d(view.name), 3
    elif view.name in HAND_SPACE:
        ids, points, path, space = view.ids, view.weights / 100.0, E.map_3d(view.name), 3
    else:
        space = 2 if view.dim == 2 else 3
        ids, points, path = view.ids, view.weights[:, :space], E.map_2d(view.name)
    rows = np.searchsorted(view.ids, ids)  # ids: ascending, all in the map
    edges = view.edges[np.isin(view.edges, ids).all(axis=1)] if len(view.edges) else view.edges
    strips = points[np.searchsorted(ids, edges.reshape(-1))].reshape(-1, 2, space)
    Points = rr.Points3D if space == 3 else rr.Points2D
    Strips = rr.LineStrips3D if space == 3 else rr.LineStrips2D
    rec.log(path, Points(points, colors=_colours(view, rows, colour_by), radii=POINT_RADIUS[space]),
            rr.AnyValues(neuron_id=ids, habituation=view.habituation[rows],
                         links=view.links[rows]))
    rec.log(f"{path}/edges", Strips(strips, radii=EDGE_RADIUS[space], colors=[EDGE_COLOUR]))
