"""The scorer's truth over the virtual bus: the simulated body behind the wire, as the agent's
world acts (placing targets, applying a scenario's events), its probe and its checkpoints use a
:class:`~nico_life.body.nico_body.NicoBody`.

It exists only for a virtual bus: a physical NICO has no truth, and there the agent runs without
one (no probe, no ceilings; success is what the senses judge). The learner never gets this
object: it moves the robot over the bus and sees through the cameras.
"""

from __future__ import annotations

from contextlib import contextmanager
from typing import Iterator

from nico_life.physical.rpc import RpcClient

__all__ = ["SimulatedTruth"]

# the body's methods the agent's world acts, probe and checkpoints call (the server's allow-list
# is nico_life.virtual_bus.server.WORLD_CALLS)
_METHODS = ("get_state", "set_state", "place_ball", "place_ball_in_hand", "let_go_ball",
            "touches", "ball_position_cm", "hand_position_cm", "point_cm", "camera_pose",
            "reach_limits", "locked", "lock_joint", "unlock_joint", "set_encoder_offset",
            "set_camera_offset", "set_tool", "set_strength", "set_ball_radius", "angles",
            "keep", "restore_kept", "rederive", "drawn_robot")


# those that change nothing the robot's encoders read
_READS = frozenset({"ball_position_cm", "hand_position_cm", "point_cm", "camera_pose",
                    "reach_limits", "locked", "touches", "angles", "get_state", "keep",
                    "rederive", "drawn_robot"})


class SimulatedTruth:
    """The virtual bus's simulated NICO, called over its side channel.

    Args:
        client: the side channel.
        on_change: called after each call that may move the joints or change their readings
            (the robot's :meth:`~nico_life.physical.body.PhysicalNico.forget_readings`).
    """

    def __init__(self, client: RpcClient, *, on_change=None):
        self._client = client
        self._on_change = on_change

    def __getattr__(self, name: str):
        if name not in _METHODS:
            raise AttributeError(f"the virtual bus's truth has no {name!r} (it serves "
                                 f"{', '.join(_METHODS)})")
        if name in _READS or self._on_change is None:
            return lambda *args, **kwargs: self._client.call("world", name, *args, **kwargs)

        def change(*args, **kwargs):
            try:
                return self._client.call("world", name, *args, **kwargs)
            finally:  # the joints may have moved (a state set, a lock, an encoder's offset)
                self._on_change()
        return change

    @contextmanager
    def kept(self) -> Iterator[None]:
        """:meth:`~nico_life.body.nico_body.NicoBody.kept` behind the wire (the probe's)."""
        self.keep()
        try:
            yield
        finally:
            self.restore_kept()

    @property
    def ball_in_hand(self) -> bool:
        return bool(self._client.call("world", "ball_in_hand"))

    @property
    def ball_radius_cm(self) -> float:
        return float(self._client.call("world", "ball_radius_cm"))

    def close(self) -> None:
        self._client.close()
