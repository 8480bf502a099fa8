"""The structured trace: every decision of the runtime as one event, serialised as JSON Lines.

One schema for every event (`TraceEvent`): sim time and kind always, the other fields when
they apply.  Keys are written in the dataclass's field order and unset fields are left out,
so the same run gives the same bytes.
"""

from __future__ import annotations

import json
from collections.abc import Callable, Iterable, Iterator, Sequence
from dataclasses import dataclass, fields
from enum import StrEnum
from pathlib import Path
from typing import Any, TextIO

from .errors import RuntimeInputError


class EventKind(StrEnum):
    """The kinds of trace event."""

    RUN_STARTED = "run_started"
    """The runtime starts; `current` is the task it starts with (the idle task)."""
    REQUEST_RECEIVED = "request_received"
    """A persistent posture became a request; `action` says whether the robot switched."""
    REQUEST_IGNORED = "request_ignored"
    """A persistent posture was not acted on; `reason` says why."""
    SWITCH = "switch"
    """The current task changed from `detail` to `task`."""
    QUEUE = "queue"
    """The waiting queue changed; `queue` lists it in service order."""
    TASK_STARTED = "task_started"
    """A task became current (`reason` "resumed" when it had run before)."""
    TASK_SUSPENDED = "task_suspended"
    """A task was interrupted by a higher-priority request and went back to the queue."""
    TASK_COMPLETED = "task_completed"
    """A task's top network achieved its goal; `current`/`queue` are after the switch."""
    TASK_FAILED = "task_failed"
    """A task made no progress for too long; `reason` says which step stalled."""
    STEP_STARTED = "step_started"
    """A metabehavior became active."""
    STEP_ACHIEVED = "step_achieved"
    """A metabehavior's goal was achieved in context (latched)."""
    STEP_UNDONE = "step_undone"
    """A latched goal stopped holding while a later step depended on it: it will run again."""
    ATTENTION_STARTED = "attention_started"
    """The robot attends to `user` (`reason`: "standing" or the non-standing posture)."""
    ATTENTION_ENDED = "attention_ended"
    """Attention to `user` ended (`reason`: "request", "timeout" or "lost")."""
    SOUND_CUE = "sound_cue"
    """The robot plays the sound `cue` for `user`: `request_received` (a request taken),
    `already_requested` (a request for a task already running or queued), `calling` (its
    requester, unseen), `task_done`, or `excuse_me` (blocked ahead; `user` the person in
    the way if recognised, else none)."""
    BACKING_OUT = "backing_out"
    """Wedged (driving forward without moving) or blocked ahead, the robot backs out straight
    (`detail` says which, and for how long) before `task`'s behaviors drive again."""


@dataclass(frozen=True, slots=True)
class TraceEvent:
    """One trace line.  `path` locates a step inside nested networks (IR node indices from
    the top network down); `step` numbers the step within its own network from 1, as a
    .bnet scenario says it (`on T3 step 2` is the step event with path (1,))."""

    t: float
    event: EventKind
    task: str | None = None
    step: int | None = None
    path: tuple[int, ...] | None = None
    label: str | None = None
    user: str | None = None
    posture: str | None = None
    request: str | None = None
    action: str | None = None
    reason: str | None = None
    current: str | None = None
    queue: tuple[str, ...] | None = None
    cue: str | None = None
    detail: str | None = None

    def to_json(self) -> str:
        document: dict[str, Any] = {}
        for field in fields(self):
            value = getattr(self, field.name)
            if value is None:
                continue
            document[field.name] = list(value) if isinstance(value, tuple) else value
        return json.dumps(document, separators=(",", ":"), allow_nan=False)

    @classmethod
    def from_json(cls, line: str) -> TraceEvent:
        document = json.loads(line)
        known = {field.name for field in fields(cls)}
        unknown = set(document) - known
        if unknown or "t" not in document or "event" not in document:
            raise RuntimeInputError(f"not a bnet trace line: {line[:80]!r}")
        for key in ("path", "queue"):
            if key in document:
                document[key] = tuple(document[key])
        document["event"] = EventKind(document["event"])
        return cls(**document)


Listener = Callable[[TraceEvent], None]


class Trace:
    """An append-only list of events, optionally streamed to a text file as they happen."""

    def __init__(self, stream: TextIO | None = None) -> None:
        self.events: list[TraceEvent] = []
        self._stream = stream
        self._listeners: list[Listener] = []

    def subscribe(self, listener: Listener) -> None:
        """Call `listener` with every future event (the simulator's scenario cues use it)."""
        self._listeners.append(listener)

    def emit(self, event: TraceEvent) -> None:
        self.events.append(event)
        if self._stream is not None:
            self._stream.write(event.to_json() + "\n")
        for listener in self._listeners:
            listener(event)

    def __iter__(self) -> Iterator[TraceEvent]:
        return iter(self.events)

    def __len__(self) -> int:
        return len(self.events)

    def to_jsonl(self) -> str:
        return "".join(event.to_json() + "\n" for event in self.events)


def read_jsonl(path: str | Path) -> list[TraceEvent]:
    path = Path(path)
    events = []
    for number, line in enumerate(path.read_text(encoding="utf-8").splitlines(), start=1):
        if not line.strip():
            continue
        try:
            events.append(TraceEvent.from_json(line))
        except (ValueError, TypeError) as error:
            raise RuntimeInputError(f"not a bnet trace: {error}", path=path, line=number) from None
    return events


@dataclass(frozen=True, slots=True)
class TableRow:
    """One row of a Table IV/V-style table; the same fields as the IR's `ExpectedRow`."""

    event: str
    current: str
    queue: tuple[str, ...]
    user: str | None = None
    posture: str | None = None
    request: str | None = None
    action: str | None = None
    task: str | None = None

    def as_expected_row_fields(self) -> dict[str, Any]:
        """Keyword arguments for `bnet.ir.ExpectedRow(**...)`."""
        return {
            "event": self.event,
            "user": self.user,
            "posture": self.posture,
            "request": self.request,
            "action": self.action,
            "task": self.task,
            "current": self.current,
            "queue": self.queue,
        }


def table_mismatches(events: Iterable[TraceEvent], expected: Sequence[Any]) -> list[str]:
    """How the trace's table differs from `expected` (IR `ExpectedRow`s, or anything with the
    same fields), one sentence per differing row; empty when they agree."""
    got = table_rows(events)
    problems = []
    for number, (row, want) in enumerate(zip(got, expected, strict=False), start=1):
        want_fields = {name: getattr(want, name) for name in row.as_expected_row_fields()}
        want_fields["queue"] = tuple(want_fields["queue"])
        if row.as_expected_row_fields() != want_fields:
            problems.append(f"row {number}: expected {_describe(want_fields)}, "
                            f"the run gave {_describe(row.as_expected_row_fields())}")  # fmt: skip
    for number, row in enumerate(got[len(expected) :], start=len(expected) + 1):
        problems.append(f"row {number}: not expected, the run gave "
                        f"{_describe(row.as_expected_row_fields())}")  # fmt: skip
    for number, want in enumerate(expected[len(got) :], start=len(got) + 1):
        fields_ = {name: getattr(want, name) for name in TableRow.__slots__}
        problems.append(f"row {number}: expected {_describe(fields_)}, the run ended first")
    return problems


def _describe(row: dict[str, Any]) -> str:
    queue = ", ".join(row["queue"]) or "empty queue"
    if row["event"] == "request":
        head = f"{row['user']} {row['posture']} requests {row['request']}: {row['action']}"
    elif row["event"] in ("finish", "fail"):
        head = f"{row['event']} {row['task']}"
    else:
        head = "start"
    return f"'{head} -> {row['current']} [{queue}]'"


def table_rows(events: Iterable[TraceEvent]) -> list[TableRow]:
    """The trace as Table IV/V rows: the start, each request acted on, each finish or failure.

    The queue column lists the waiting tasks in service order with the idle task last
    whenever it is not current — exactly as the paper prints it ("T4, T3, T0").
    """
    rows: list[TableRow] = []
    idle: str | None = None

    def shown(current: str, queue: tuple[str, ...] | None) -> tuple[str, ...]:
        waiting = tuple(queue or ())
        return (*waiting, idle) if idle is not None and current != idle else waiting

    for event in events:
        if event.event is EventKind.RUN_STARTED:
            idle = event.detail
            rows.append(TableRow("start", event.current or "", shown(event.current or "", ())))
        elif event.event is EventKind.REQUEST_RECEIVED:
            current = event.current or ""
            rows.append(
                TableRow(
                    "request",
                    current,
                    shown(current, event.queue),
                    user=event.user,
                    posture=event.posture,
                    request=event.request,
                    action=event.action,
                )
            )
        elif event.event in (EventKind.TASK_COMPLETED, EventKind.TASK_FAILED):
            current = event.current or ""
            kind = "finish" if event.event is EventKind.TASK_COMPLETED else "fail"
            rows.append(TableRow(kind, current, shown(current, event.queue), task=event.task))
    return rows
