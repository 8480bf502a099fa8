"""What the robot did with objects: for each task run that took or handed one over, what its
gripper held through the task's steps, and whose object went to whom.

Said plainly rather than hidden: in the paper's Table V, T4 (a hand-over to user 2)
interrupts T3 (carrying user 1's object), so user 1's object is handed to user 2.
"""

from __future__ import annotations

import bisect
from dataclasses import dataclass, field
from typing import Any

from bnet.app.judge.records import Truth


@dataclass(slots=True)
class TaskHandling:
    task: str
    started: float
    ended: float | None
    held_through_steps: list[dict[str, Any]] = field(default_factory=list)
    taken: list[dict[str, Any]] = field(default_factory=list)
    handed: list[dict[str, Any]] = field(default_factory=list)

    def to_dict(self) -> dict[str, Any]:
        return {
            "task": self.task,
            "started": self.started,
            "ended": self.ended,
            "held_through_steps": self.held_through_steps,
            "taken": self.taken,
            "handed": self.handed,
        }


class _Gripper:
    def __init__(self, held: list[tuple[float, str | None]]) -> None:
        self.times = [time for time, _ in held]
        self.objects = [item for _, item in held]

    def at(self, time: float) -> str | None:
        index = bisect.bisect_right(self.times, time) - 1
        return self.objects[index] if index >= 0 else None


def _runs(trace: list[dict[str, Any]]) -> list[TaskHandling]:
    runs: list[TaskHandling] = []
    open_runs: dict[str, TaskHandling] = {}
    for event in trace:
        kind, task, time = event.get("event"), event.get("task"), float(event["t"])
        if not isinstance(task, str):
            continue
        if kind == "task_started":
            for other in open_runs.values():  # one task runs at a time
                other.ended = time
            open_runs = {task: TaskHandling(task, time, None)}
            runs.append(open_runs[task])
        elif kind in ("task_completed", "task_failed", "task_suspended") and task in open_runs:
            open_runs.pop(task).ended = time
    return runs


def handling(trace: list[dict[str, Any]], truth: Truth) -> list[TaskHandling]:
    """The task runs during which an object was taken or handed over."""
    gripper = _Gripper(truth.held)
    runs = _runs(trace)

    def run_at(time: float) -> TaskHandling | None:
        for run in runs:
            if run.started <= time and (run.ended is None or time <= run.ended):
                return run
        return None

    for event in truth.events:
        time = float(event["t"])
        run = run_at(time)
        if run is None:
            continue
        item = str(event.get("object"))
        owner = truth.owners.get(item)
        if event.get("kind") == "picked_up":
            run.taken.append({"t": time, "object": item, "from": event.get("from")})
        elif event.get("kind") == "handed_over":
            to = event.get("to")
            run.handed.append(
                {"t": time, "object": item, "owner": owner, "to": to,
                 "to_someone_else": owner is not None and to != owner}
            )  # fmt: skip
    touched = [run for run in runs if run.taken or run.handed]
    steps = [e for e in trace if e.get("event") in ("step_started", "step_achieved")]
    for run in touched:
        for event in steps:
            time = float(event["t"])
            within = run.started <= time and (run.ended is None or time <= run.ended)
            if event.get("task") == run.task and within:
                run.held_through_steps.append(
                    {"t": time, "event": event["event"], "step": event.get("label"),
                     "holding": gripper.at(time)}
                )  # fmt: skip
    return touched
