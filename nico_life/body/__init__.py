"""The simulated NICO: MJCF model (entity and arena), motor API in degrees, joint locks."""

from nico_life.body.kinematics import HEAD, JOINTS, RIGHT_ARM, forward_cm

__all__ = ["HEAD", "JOINTS", "RIGHT_ARM", "NicoBody", "RenderingUnavailable", "forward_cm"]


def __getattr__(name):
    # NicoBody pulls in MuJoCo and its renderer; import it only when asked for
    if name in ("NicoBody", "RenderingUnavailable"):
        from nico_life.body import nico_body

        return getattr(nico_body, name)
    raise AttributeError(f"module 'nico_life.body' has no attribute {name!r}")
