"""Who acts on NICO's world and tells it what it touches: a person beside the physical robot, or
the virtual bus's simulated world.

The paper's learning needs a few acts NICO cannot do itself: the experimenter puts the ball in
its open hand (eye-hand babbling), holds it before its eye (gaze babbling), and takes it when
the hand lets go; and NICO's standard hand has no touch sensor, so the experimenter says when the
hand touches the ball. :class:`PersonAtTerminal` asks a person at the terminal;
:class:`SimulatedExperimenter` does the acts in the virtual bus's world (its side channel).
"""

from __future__ import annotations

import sys
from typing import Callable, Protocol

import numpy as np

from nico_life.physical.rpc import RpcClient

__all__ = ["Experimenter", "PersonAtTerminal", "SimulatedExperimenter"]


class Experimenter(Protocol):
    def touching_ball(self) -> bool: ...

    def ball_on_table(self) -> bool: ...

    def ball_in_hand(self) -> bool: ...

    def place_ball_in_hand(self) -> None: ...

    def release_ball(self) -> None: ...

    def show_ball(self, depth_cm: float) -> None: ...

    def present_ball(self, target_cm: np.ndarray) -> None: ...


class SimulatedExperimenter:
    """The experimenter of the virtual bus's world.

    Args:
        client: the virtual bus's side channel.
    """

    def __init__(self, client: RpcClient):
        self._call = lambda method, *args, **kw: client.call("world", method, *args, **kw)

    def touching_ball(self) -> bool:
        return bool(self._call("touches", "hand-ball"))

    def ball_on_table(self) -> bool:
        return bool(self._call("touches", "ball-table"))

    def ball_in_hand(self) -> bool:
        return bool(self._call("ball_in_hand"))

    def place_ball_in_hand(self) -> None:
        self._call("place_ball_in_hand")

    def release_ball(self) -> None:
        self._call("let_go_ball")

    def show_ball(self, depth_cm: float) -> None:
        self._call("place_ball", self._call("before_eye_cm", float(depth_cm), eye="right"))

    def present_ball(self, target_cm: np.ndarray) -> None:
        self._call("place_ball", target_cm)


class PersonAtTerminal:
    """A person beside the robot, asked at the terminal (answers: y or n, or Enter when done).

    Args:
        ask: reads one answer to a prompt (default: ``input``).
        say: prints a line (default: to standard error).
    """

    def __init__(self, *, ask: Callable[[str], str] = input,
                 say: Callable[[str], None] = lambda s: print(s, file=sys.stderr)):
        self._ask, self._say = ask, say
        self._holding = False

    def _yes(self, question: str) -> bool:
        while True:
            answer = self._ask(f"{question} [y/n] ").strip().lower()
            if answer in ("y", "yes", "n", "no"):
                return answer.startswith("y")
            self._say("answer y or n")

    def _do(self, act: str) -> None:
        self._ask(f"{act}; press Enter when done ")

    def touching_ball(self) -> bool:
        return self._yes("Does NICO's right hand touch the ball?")

    def ball_on_table(self) -> bool:
        return self._yes("Does the ball in NICO's hand press on the table?")

    def ball_in_hand(self) -> bool:
        return self._holding

    def place_ball_in_hand(self) -> None:
        self._do("Put the ball in NICO's open right hand")
        self._holding = True

    def release_ball(self) -> None:
        self._do("Take the ball from NICO's hand where it is (leave it on the table if it "
                 "rests there)")
        self._holding = False

    def show_ball(self, depth_cm: float) -> None:
        self._do(f"Hold the ball {depth_cm:.0f} cm in front of NICO's right eye, at the centre "
                 "of its view")

    def present_ball(self, target_cm: np.ndarray) -> None:
        x, y, z = target_cm
        self._do(f"Put the ball out for NICO to reach, about {x:.0f} cm ahead, {y:.0f} cm to "
                 f"its left and {z:.0f} cm up from its torso's origin")
        self._holding = False
