"""The viewer's first layout of a recording: NICO's world in 3D, the eyes, the maps in their own
spaces, the probe's curves, the reaches' errors and the events (every view can be rearranged)."""

from __future__ import annotations

from nico_life.recording import entities as E
from nico_life.recording.sdk import rerun

__all__ = ["blueprint"]


def blueprint(own_space: dict[str, int]):
    """The layout, with a view for each map drawn in its own space (``own_space``: each map's
    dimensions; 2: a 2D view, more: a 3D view of its first three)."""
    rr = rerun()
    rrb = rr.blueprint
    eyes = [rrb.Spatial2DView(name=f"{eye} eye", origin=E.eye(eye)) for eye in ("right", "left")]
    maps = [(rrb.Spatial2DView if dim == 2 else rrb.Spatial3DView)(name=name, origin=E.map_2d(name))
            for name, dim in own_space.items()]
    curves = [rrb.TimeSeriesView(name="the probe", origin=E.metric("probe:")[:-1]),
              rrb.TimeSeriesView(name="reach errors (cm)", origin=E.metric("reach_error_cm")),
              rrb.TimeSeriesView(name="neurons", origin=E.metric("neurons:")[:-1])]
    return rrb.Blueprint(
        rrb.Horizontal(
            rrb.Vertical(rrb.Spatial3DView(name="NICO, its reaches and its arm's maps",
                                           origin="world"),
                         rrb.Horizontal(*eyes), row_shares=[3, 1]),
            rrb.Vertical(rrb.Horizontal(*maps) if maps else rrb.TextLogView(origin=E.EVENTS),
                         *curves, rrb.TextLogView(name="events", origin=E.EVENTS)),
            column_shares=[3, 2]),
        collapse_panels=True)
