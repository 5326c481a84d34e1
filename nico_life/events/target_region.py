"""``target_region: {center_cm, radius_cm}``: reach targets drawn within a ball of the workspace."""

from __future__ import annotations

import yaml

from nico_life.events.base import EventKind, number_label
from nico_life.yaml_checks import Checker, describe, required_fields

__all__ = ["TargetRegion"]


class TargetRegion(EventKind):
    kind = "target_region"
    arguments = "``center_cm`` [x, y, z], ``radius_cm``"
    does = "reach targets drawn within that ball of the workspace"
    on_ceiling = "none (the probe's targets stay)"

    def parse(self, ck: Checker, node, where: str) -> dict | None:
        f = required_fields(ck, node, where, ("center_cm", "radius_cm"))
        center = None
        if "center_cm" in f:
            c = f["center_cm"]
            if not isinstance(c, yaml.SequenceNode) or len(c.value) != 3:
                ck.error(c, f"{where}.center_cm", f"expected [x, y, z] in cm, got {describe(c)}")
            else:
                center = [ck.number(v, f"{where}.center_cm[{i}]") for i, v in enumerate(c.value)]
                center = None if None in center else center
        radius = ck.number(f["radius_cm"], f"{where}.radius_cm", positive=True) \
            if "radius_cm" in f else None
        return None if center is None or radius is None else \
            {"center_cm": center, "radius_cm": radius}

    def label(self, args: dict) -> str:
        centre = ", ".join(number_label(c) for c in args["center_cm"])
        return f"targets within {number_label(args['radius_cm'])} cm of ({centre})"

    def apply(self, args: dict, subject) -> None:
        subject.target_region = {"center_cm": list(args["center_cm"]),
                                 "radius_cm": args["radius_cm"]}
