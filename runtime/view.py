"""`RuntimeView`: what the runtime is doing, for those who only watch it.

`Runtime.view()` copies it out after a tick; nothing in it is the runtime's own state, so
whatever the caller does with it cannot change a run.  The closed loop points the camera
and prints its status line from it.
"""

from __future__ import annotations

from dataclasses import dataclass

from .fusion import FusionOutput
from .network import StepInfo
from .snapshot import MotionCommand
from .status import AttentionMode


@dataclass(frozen=True, slots=True)
class RuntimeView:
    """The runtime as of its last tick (a read-only copy)."""

    time: float | None
    """Sim time of the last tick; None before the first."""
    task: str | None
    """The current task: a requested one, else the idle task (None if the program has none)."""
    idle_task: str | None
    requester: str | None
    """The user the current task serves (None for the idle task)."""
    step: StepInfo | None
    """The current task's step that drives the robot: its first active leaf."""
    queue: tuple[str, ...]
    """The waiting tasks, in the order they will be served (never the idle task)."""
    attention: AttentionMode
    attended: str | None
    """The user attention is on."""
    attended_bearing: float | None
    """Their last bearing (rad, robot frame, left positive) as the posture filter keeps it;
    None when attention is on nobody or their track has gone."""
    command: MotionCommand | None
    """The last tick's answer (None before the first)."""
    fusion: FusionOutput | None
    """The last tick's fusion step (BAC row, vectors, gripper); None if no step drove."""

    @property
    def idle(self) -> bool:
        """The idle task (or nothing) runs and nothing waits."""
        return self.task == self.idle_task and not self.queue
