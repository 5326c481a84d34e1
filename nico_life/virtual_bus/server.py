"""``nico-life virtual-bus``: a pseudo-terminal that answers protocol 1.0 as NICO's servos would,
with the MuJoCo NICO's joints behind it, and its eyes as the cameras.

The serial side is the real wire: the backend (:mod:`nico_life.physical`) opens the terminal as
it would open NICO's USB2Dynamixel adapter, through ``dynamixel-sdk``. Beside it, on the loopback
interface, a side channel (:mod:`nico_life.physical.rpc`) serves what a physical NICO has instead
of a simulator (a Unix socket beside the registry's entry):

| target | what | on a physical NICO |
|---|---|---|
| ``camera`` (``right``, ``left``) | an eye's frame, at the cameras' size (BMP) | a USB camera (OpenCV) |
| ``world`` (:data:`WORLD_CALLS`) | the experimenter's acts (put the ball in the hand, ...), touch, and the scorer's truth (the hand's and the ball's places, the physics state, the body's changes) | a person; no truth |
| ``bus`` | the servos' torque and packet counts, faults on demand | - |

One thread serves the terminal and the channel's connections alike (the renderer's GL context
lives on it), and a move under way advances between their messages.
"""

from __future__ import annotations

import logging
import os
import select
import socket
import time
import tty

import cv2
import numpy as np

from nico_life.body import NicoBody
from nico_life.physical import rpc
from nico_life.physical.motors import load_motor_table
from nico_life.physical.protocol import read_packets
from nico_life.virtual_bus.servos import Fault, VirtualServos

__all__ = ["VirtualBus", "WORLD_CALLS"]

log = logging.getLogger("nico_life")

AWAKE_S = 0.002  # how long the server polls awake after a message before it sleeps

# what the side channel's world target may call on the simulated body (the acts and the truth)
WORLD_CALLS = frozenset({
    "get_state", "set_state", "place_ball", "place_ball_in_hand", "let_go_ball", "touches",
    "ball_position_cm", "hand_position_cm", "point_cm", "camera_pose", "reach_limits", "locked",
    "lock_joint", "unlock_joint", "set_encoder_offset", "set_camera_offset", "set_tool",
    "set_strength", "set_ball_radius", "ball_in_hand", "ball_radius_cm", "angles", "keep",
    "restore_kept", "rederive", "drawn_robot", "before_eye_cm"})


class VirtualBus:
    """The virtual bus: a simulated NICO, its servos on a pseudo-terminal, its side channel.

    Args:
        seed: the simulated body's seed (as ``nico-life run`` gives its in-process body).
        workspace: ``table`` or ``free`` (the scenario's).
        motors: the motor table the servos are configured by (a shipped name or a file).
        faults: faults to serve (:class:`~nico_life.virtual_bus.servos.Fault`).
        camera_size: the cameras' frames, (width, height) pixels.
        reality: how the simulated NICO differs from its URDF
            (:class:`~nico_life.body.reality.Reality`, its robot drawn from ``seed``; None:
            ideal). The servos serve what its servos do, in their own units: encoder steps,
            the sag, a move that ends when they report no speed.
    """

    def __init__(self, *, seed: int = 0, workspace: str = "table", motors: str = "simulated_nico",
                 faults: list[Fault] = (), camera_size: tuple[int, int] = (80, 60),
                 reality=None):
        self.seed, self.workspace, self.camera_size = int(seed), workspace, camera_size
        self.table = load_motor_table(motors)
        self.body = NicoBody(seed=seed, table=workspace == "table", reality=reality)
        self.servos = VirtualServos(self.body, self.table, faults=list(faults))
        self._master, self._slave = os.openpty()
        tty.setraw(self._slave)
        self.port = os.ttyname(self._slave)
        self._socket_path = rpc.socket_path(self.port)
        self._socket_path.unlink(missing_ok=True)
        self._listener = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
        self._listener.bind(str(self._socket_path))
        self._listener.listen()
        self.url = f"unix://{self._socket_path}"
        self._clients: dict[socket.socket, bytearray] = {}
        self._stop_r, self._stop_w = os.pipe()
        self._stopped = False
        rpc.announce(self.port, {"url": self.url, "motors": motors, "seed": self.seed,
                                 "workspace": workspace, "reality": self.body.reality.name})

    # ------------------------------------------------------------------------ the one thread
    def serve(self) -> None:
        """Answer packets and calls until :meth:`stop`; a move under way advances in between."""
        buffer = bytearray()
        last = time.monotonic()
        while not self._stopped:
            waiting = [self._master, self._listener, self._stop_r, *self._clients]
            # awake for a moment after each message (the next comes within a fraction of a
            # millisecond while a run goes on), then asleep until one comes
            awake = self.servos.moving or time.monotonic() - last < AWAKE_S
            ready, _, _ = select.select(waiting, [], [], 0 if awake else None)
            if not ready:
                if self.servos.moving:
                    self.servos.advance()
                continue
            last = time.monotonic()
            for source in ready:
                if source == self._master:
                    buffer += os.read(self._master, 4096)
                    for packet in read_packets(buffer):
                        reply = self.servos.handle(packet)
                        if reply is not None:
                            os.write(self._master, reply)
                elif source == self._listener:
                    client, _ = self._listener.accept()
                    self._clients[client] = bytearray()
                elif source == self._stop_r:
                    self._stopped = True
                else:
                    self._serve_client(source)

    def _serve_client(self, client: socket.socket) -> None:
        try:
            chunk = client.recv(1 << 20)
        except OSError:
            chunk = b""
        if not chunk:  # the run ended (or died): its connection goes
            client.close()
            del self._clients[client]
            return
        buffer = self._clients[client]
        buffer += chunk
        while (message := rpc.take_message(buffer)) is not None:
            self.servos.finish()  # the world is seen, and acted on, at rest
            try:
                answer = self._answer(rpc.loads(message))
            except Exception as exc:  # the caller gets it as its error
                answer = rpc.ERROR + f"{type(exc).__name__}: {exc}".encode()
            try:
                rpc.send_message(client, answer)
            except OSError:
                pass

    def _answer(self, call: dict) -> bytes:
        target, name = call["target"], call["method"]
        if target == "camera":
            if name not in ("right", "left"):
                raise ValueError(f"camera {name!r}: the cameras are right and left")
            return rpc.RAW + self.frame(name)
        if target not in ("world", "bus"):
            raise ValueError(f"{target!r}: the side channel serves camera, world and bus")
        what = self.world_call if target == "world" else self.bus_call
        return rpc.OK + rpc.dumps(what(name, call["args"], call["kwargs"]))

    def stop(self) -> None:
        """End :meth:`serve` (safe from a signal handler)."""
        os.write(self._stop_w, b"x")

    def close(self) -> None:
        rpc.withdraw(self.port)
        for client in self._clients:
            client.close()
        self._listener.close()
        self._socket_path.unlink(missing_ok=True)
        for fd in (self._master, self._slave, self._stop_r, self._stop_w):
            os.close(fd)
        self.body.close()

    def __enter__(self) -> "VirtualBus":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    # ------------------------------------------------------------------ what the calls do
    def frame(self, eye: str) -> bytes:
        """One eye's frame at the cameras' size, a BMP (lossless, and the cheapest to encode)."""
        width, height = self.camera_size
        rgb = self.body.render_eye(width=width, height=height, eye=eye)
        ok, bmp = cv2.imencode(".bmp", np.ascontiguousarray(rgb[:, :, ::-1]))
        return bmp.tobytes()

    def world_call(self, name: str, args: list, kwargs: dict):
        if name not in WORLD_CALLS:
            raise ValueError(f"world.{name}: not an act or truth the virtual bus serves "
                             f"(it serves {', '.join(sorted(WORLD_CALLS))})")
        value = getattr(self.body, name)
        result = value(*args, **kwargs) if callable(value) else value
        self.servos.resync()  # a state set, an offset, a lock: the servos read afresh
        return result

    def bus_call(self, name: str, args: list, kwargs: dict):
        servos = self.servos
        if name == "info":
            return {"seed": self.seed, "workspace": self.workspace, "port": self.port,
                    "motors": self.table.source}
        if name == "torque":
            return {str(k): v for k, v in servos.torque.items()}
        if name == "packets":
            return {str(k): v for k, v in servos.packets.items()}
        if name == "set_fault":
            fault = Fault.parse(args[0])
            servos.faults[fault.id] = fault
            return None
        if name == "clear_faults":
            servos.faults.clear()
            return None
        raise ValueError(f"bus.{name}: unknown; the bus serves info, torque, packets, "
                         "set_fault, clear_faults")


def parse_size(text: str) -> tuple[int, int]:
    """``WIDTHxHEIGHT`` pixels."""
    try:
        w, h = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise ValueError(f"camera size {text!r}: expected WIDTHxHEIGHT, e.g. 640x480") from None
    if not (8 <= w <= 1920 and 6 <= h <= 1080):
        raise ValueError(f"camera size {text!r}: 8x6 to 1920x1080 pixels")
    return w, h

