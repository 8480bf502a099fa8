"""The control module's task scheduler (section III and VI.B of King et al.).

Rules, exactly as the paper states them:
- a new request preempts the current task only if its priority is strictly higher;
  otherwise it is queued and the current task continues;
- an interrupted task goes back into the queue with its *original* request time;
- the queue is served by the policy keys (priority, then FIFO or LIFO by request time);
- the idle task runs whenever nothing else is waiting, and yields to any request;
- a request for a task that is running or already queued is ignored.

Time is passed in; the scheduler owns no clock.  It reports every decision to the trace.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

from bnet.ir import PRIORITY_RANK, QueuePolicy, Task

from .status import IgnoreReason, RequestAction
from .trace import EventKind, Trace, TraceEvent


@dataclass(slots=True)
class TaskRequest:
    """A request for a task: who asked, when, and its arrival number (breaks time ties)."""

    task: str
    requested_at: float
    user: str | None
    arrival: int
    runs: int = 0
    """How many times it became current (more than once: it was interrupted and resumed)."""


@dataclass(frozen=True, slots=True)
class RequestOutcome:
    """What `Scheduler.request` decided: an action, or the reason it ignored the request."""

    action: RequestAction | None
    ignored: IgnoreReason | None = None
    preempted: str | None = None


@dataclass(slots=True)
class SchedulerState:
    """Everything the scheduler remembers; plain data so it serialises."""

    current: TaskRequest | None = None
    waiting: list[TaskRequest] = field(default_factory=list)
    arrivals: int = 0


class Scheduler:
    def __init__(
        self, tasks: Sequence[Task], policy: QueuePolicy, trace: Trace, idle: str | None
    ) -> None:
        self._rank = {task.id: PRIORITY_RANK[task.priority] for task in tasks}
        self._policy = policy
        self._trace = trace
        self.idle = idle
        self.state = SchedulerState()

    # ------------------------------------------------------------------ queries

    @property
    def policy(self) -> QueuePolicy:
        """The queue's keys, most significant first."""
        return self._policy

    @property
    def current(self) -> str | None:
        """The task being executed: a requested one, else the idle task (None if none)."""
        return self.state.current.task if self.state.current is not None else self.idle

    @property
    def current_request(self) -> TaskRequest | None:
        return self.state.current

    def waiting(self) -> tuple[str, ...]:
        """Queued tasks in the order they will be served."""
        return tuple(request.task for request in self._ordered())

    def is_pending(self, task: str) -> bool:
        return task == self.current or any(r.task == task for r in self.state.waiting)

    def _service_key(self, request: TaskRequest) -> tuple[float, ...]:
        key: list[float] = []
        for item in self._policy.keys:
            if item == "priority":
                key.append(-self._rank[request.task])
            elif item == "fifo":
                key.append(request.requested_at)
            else:
                key.append(-request.requested_at)
        # Equal request times: keep the same direction as the time key, by arrival number.
        lifo = "lifo" in self._policy.keys and (
            "fifo" not in self._policy.keys
            or self._policy.keys.index("lifo") < self._policy.keys.index("fifo")
        )
        key.append(-request.arrival if lifo else request.arrival)
        return tuple(key)

    def _ordered(self) -> list[TaskRequest]:
        return sorted(self.state.waiting, key=self._service_key)

    # ------------------------------------------------------------------ decisions

    def start(self, time: float) -> None:
        self._trace.emit(
            TraceEvent(time, EventKind.RUN_STARTED, current=self.current, detail=self.idle)
        )
        if self.current is not None:
            self._trace.emit(TraceEvent(time, EventKind.TASK_STARTED, task=self.current))

    def request(
        self, task: str, user: str | None, posture: str | None, time: float
    ) -> RequestOutcome:
        if task not in self._rank:
            raise KeyError(task)  # the program's bindings are checked when the runtime is built
        reason: IgnoreReason | None = None
        if task == self.idle:
            reason = IgnoreReason.IDLE_TASK
        elif task == self.current:
            reason = IgnoreReason.ALREADY_RUNNING
        elif any(r.task == task for r in self.state.waiting):
            reason = IgnoreReason.ALREADY_QUEUED
        if reason is not None:
            self._trace.emit(
                TraceEvent(
                    time, EventKind.REQUEST_IGNORED, user=user, posture=posture, request=task,
                    reason=reason.value, current=self.current, queue=self.waiting(),
                )
            )  # fmt: skip
            return RequestOutcome(None, ignored=reason)

        self.state.arrivals += 1
        incoming = TaskRequest(task, time, user, self.state.arrivals)
        running = self.state.current
        preempts = running is None or self._rank[task] > self._rank[running.task]
        if preempts:
            previous = self.current
            if running is not None:
                self.state.waiting.append(running)  # keeps its original request time
            self.state.current = incoming
            action = RequestAction.SWITCH
        else:
            self.state.waiting.append(incoming)
            action = RequestAction.CONTINUE
        self._trace.emit(
            TraceEvent(
                time, EventKind.REQUEST_RECEIVED, user=user, posture=posture, request=task,
                action=action.value, current=self.current, queue=self.waiting(),
            )
        )  # fmt: skip
        if preempts:
            if previous is not None:
                self._trace.emit(TraceEvent(time, EventKind.TASK_SUSPENDED, task=previous))
            self._switch(previous, time, reason="request")
        else:
            self._trace.emit(TraceEvent(time, EventKind.QUEUE, queue=self.waiting()))
        return RequestOutcome(action, preempted=previous if preempts else None)

    def finish(self, time: float, *, failed: str | None = None) -> str | None:
        """The current task completed (or failed with reason `failed`): serve the queue."""
        finished = self.current
        if finished is None or finished == self.idle:
            raise RuntimeError("finish() called while no requested task is running")
        ordered = self._ordered()
        self.state.current = ordered[0] if ordered else None
        if ordered:
            self.state.waiting.remove(ordered[0])
        kind = EventKind.TASK_FAILED if failed is not None else EventKind.TASK_COMPLETED
        self._trace.emit(
            TraceEvent(
                time, kind, task=finished, reason=failed, current=self.current,
                queue=self.waiting(),
            )
        )  # fmt: skip
        self._switch(finished, time, reason="failed" if failed is not None else "completed")
        return self.current

    def _switch(self, previous: str | None, time: float, *, reason: str) -> None:
        self._trace.emit(
            TraceEvent(time, EventKind.SWITCH, task=self.current, detail=previous, reason=reason)
        )
        self._trace.emit(TraceEvent(time, EventKind.QUEUE, queue=self.waiting()))
        running = self.state.current
        if running is not None:
            running.runs += 1
        if self.current is not None:
            resumed = running is not None and running.runs > 1
            self._trace.emit(
                TraceEvent(
                    time, EventKind.TASK_STARTED, task=self.current,
                    reason="resumed" if resumed else None,
                )
            )  # fmt: skip
