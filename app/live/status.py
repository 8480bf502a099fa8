"""The live status line of `bnet run`: progress against the run's length with an estimate of
the time left, the task, its step, the queue as the table prints it, the BAC row in use, and
who the detector sees."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

from .facts import bac_text, table_queue

if TYPE_CHECKING:
    from bnet.app.loop.closed_loop import ClosedLoop


@dataclass(frozen=True)
class Progress:
    sim_time: float
    until: float
    """the sim time the run stops at, at the latest (the scenario's duration or --until)"""
    wall_seconds: float

    @property
    def fraction(self) -> float:
        return min(1.0, self.sim_time / self.until) if self.until > 0 else 1.0

    @property
    def speed(self) -> float:
        """Sim seconds per wall second so far."""
        return self.sim_time / max(self.wall_seconds, 1e-9)

    @property
    def eta(self) -> float | None:
        """Wall seconds left at the speed so far (an upper bound: a scenario that is over
        ends the run early), or None before the first sim second."""
        if self.sim_time < 1.0:
            return None
        return max(0.0, self.until - self.sim_time) / self.speed


def clock(seconds: float) -> str:
    minutes, rest = divmod(round(seconds), 60)
    return f"{minutes}:{rest:02d}"


def status_line(loop: ClosedLoop, progress: Progress) -> str:
    status = loop.status()
    runtime = loop.runtime
    queue = ", ".join(table_queue(status.current, status.queue, runtime.idle_task)) or "-"
    people = ", ".join(f"{user} {posture}" for user, posture in status.people) or "nobody"
    eta = progress.eta
    parts = [
        f"t={progress.sim_time:6.1f}/{progress.until:.0f} s {progress.fraction:4.0%}",
        f"ETA {clock(eta)}" if eta is not None else "ETA -",
        f"x{progress.speed:4.1f}",
        f"task {status.current or '-'}" + (f" step {status.step}" if status.step else ""),
        f"queue [{queue}]",
        f"BAC {bac_text(loop) or '-'}",
        f"sees {people}",
    ]
    return "  ".join(parts)
