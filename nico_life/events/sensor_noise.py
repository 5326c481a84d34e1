"""``sensor_noise: {pixels}``: Gaussian noise on every centroid the eye measures."""

from __future__ import annotations

from nico_life.events.base import EventKind, number_label
from nico_life.yaml_checks import Checker, required_fields

__all__ = ["SensorNoise"]


class SensorNoise(EventKind):
    kind = "sensor_noise"
    arguments = "``pixels``"
    does = "Gaussian noise (standard deviation) on each centroid the eye measures"
    on_ceiling = "none"

    def parse(self, ck: Checker, node, where: str) -> dict | None:
        f = required_fields(ck, node, where, ("pixels",))
        px = ck.number(f["pixels"], f"{where}.pixels", minimum=0.0) if "pixels" in f else None
        return None if px is None else {"pixels": px}

    def label(self, args: dict) -> str:
        return f"eye noise {number_label(args['pixels'])} px"

    def apply(self, args: dict, subject) -> None:
        subject.eye.noise_px = args["pixels"]
