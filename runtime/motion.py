"""The motion chain: from the current step's fusion to this tick's wheel command.

The command is built by a fixed, ordered chain of arbiters (`arbiters.motion_chain` names
them and their order).  Each arbiter gets the tick's facts (`MotionInput`) and the command
proposed so far (`Proposal`) and either passes it through or overrides it, in the manner of
subsumption: an arbiter later in the chain can take the wheels from the ones before it.  One
that has taken them for good this tick marks the proposal `settled`; the arbiters after it
still watch (their state records follow the robot) but no longer override.

An arbiter with memory keeps it in one small dataclass, its `state` record, which is all of
it the runtime's state snapshot saves (see `state.py`).
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Sequence
from typing import Any, ClassVar, NamedTuple

import numpy as np

from .fusion import FusionPrimitive
from .postures import PostureTrack
from .sensors import SensorView
from .snapshot import MotionCommand, SensorSnapshot
from .status import AttentionMode, GripperCommand


class Proposal(NamedTuple):
    """The command under construction: what the robot would do, so far.  (Named tuples, this
    and `MotionInput`: made several times a tick, they cost a fraction of a frozen
    dataclass.)"""

    heading: tuple[float, float]
    """The unit heading (robot frame) the speeds are made from; (0, 0) for none."""
    forward: float
    """m/s."""
    turn: float
    """rad/s, left positive."""
    gripper: GripperCommand
    settled: bool = False
    """An arbiter has taken the wheels for good: later ones watch but do not override."""


STANDING_STILL = Proposal((0.0, 0.0), 0.0, 0.0, GripperCommand.HOLD)
"""Where the chain starts: no heading, no motion, the gripper left as it is."""


class MotionInput(NamedTuple):
    """What the arbiters know of this tick (read-only)."""

    time: float
    snapshot: SensorSnapshot
    view: SensorView
    conditions: np.ndarray
    """Every condition of the program, evaluated on this tick's sensors."""
    task: str | None
    """The current task (after this tick's monitoring)."""
    fusion: FusionPrimitive | None
    """The current step's fusion primitive: the first active leaf of the current task."""
    attention: AttentionMode
    attended: PostureTrack | None
    """The person attention is on (their filtered posture, bearing and distance)."""
    people: tuple[tuple[str, float, float], ...] = ()
    """(user, distance m, bearing rad) of every user the camera placed within the last
    `RuntimeConfig.posture_gap` seconds, seen from this tick's pose; by user name."""


class Arbiter(ABC):
    """One link of the motion chain."""

    name: ClassVar[str]
    """The arbiter's key in the state snapshot."""
    state: Any = None
    """Its memory across ticks, a dataclass record; None for an arbiter without memory."""

    @abstractmethod
    def update(self, tick: MotionInput, proposal: Proposal) -> Proposal:
        """The command after this arbiter: `proposal` itself, or one it overrides."""


class MotionChain:
    """The arbiters in their order; `command` runs them all, once per tick."""

    def __init__(self, arbiters: Sequence[Arbiter]) -> None:
        names = [arbiter.name for arbiter in arbiters]
        if len(set(names)) != len(names):
            raise ValueError(f"two arbiters of the motion chain share a name: {names}")
        self.arbiters = tuple(arbiters)

    def command(self, tick: MotionInput) -> MotionCommand:
        proposal = STANDING_STILL
        for arbiter in self.arbiters:
            proposal = arbiter.update(tick, proposal)
        return MotionCommand(
            proposal.forward, proposal.turn, proposal.gripper, proposal.heading, tick.attention
        )

    def records(self) -> dict[str, Any]:
        """Every arbiter's state record, by arbiter name (those without memory left out)."""
        return {a.name: a.state for a in self.arbiters if a.state is not None}
