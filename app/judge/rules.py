"""The control module's rules (section III and VI.B of King et al.), replayed over a trace.

Written from the paper's rules, not from `bnet.runtime`: the judge would otherwise share the
runtime's bugs and agree with them.  The rules:

- a request preempts the current task only if its priority is strictly higher (the idle task
  yields to any request); otherwise it is queued and the current task continues;
- an interrupted task goes back into the queue with its original request time;
- the queue is served by the policy's keys: priority, then FIFO or LIFO by request time;
- a request for the running task, a queued task or the idle task is ignored;
- a user who just made a request is not heard for `ignore_requester` seconds;
- a standing person the robot waited for in vain is not waited for again for
  `ignore_passerby` seconds;
- a request ignored as a duplicate (its task running or queued) is answered with the sound
  `already_requested` for its user in the same tick: heard but not acknowledged, a person
  asks again and again.

`judge_decisions` walks the trace: for each decision the robot made (a request taken or
ignored, a task finished and the next one chosen, a person attended to) it asks the model
what the rules say, records any difference, and carries on from the robot's own state so one
mistake is counted once, not in every later decision.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, field
from typing import Any

from bnet.app.judge.spec import JudgeSpec

# Trace times are rounded to the control tick; a window is honoured within one tick.
TOLERANCE = 0.051
DUPLICATE = ("already_running", "already_queued")
DUPLICATE_SOUND = "already_requested"


@dataclass(slots=True)
class Pending:
    task: str
    requested_at: float
    arrival: int


@dataclass(frozen=True, slots=True)
class DecisionError:
    time: float
    event: str
    rule: str
    expected: str
    actual: str

    def to_dict(self) -> dict[str, Any]:
        return {
            "t": self.time,
            "event": self.event,
            "rule": self.rule,
            "expected": self.expected,
            "actual": self.actual,
        }


@dataclass(slots=True)
class Decisions:
    checked: int = 0
    duplicates_ignored: int = 0
    errors: list[DecisionError] = field(default_factory=list)
    unacknowledged: list[dict[str, Any]] = field(default_factory=list)
    """Duplicates the robot ignored without its `already_requested` sound."""


class ControlModel:
    """The queue and the ignore windows, as the rules keep them."""

    def __init__(self, spec: JudgeSpec) -> None:
        self.spec = spec
        self.current: Pending | None = None
        self.waiting: list[Pending] = []
        self.arrivals = 0
        self.requested_at: dict[str, float] = {}
        self.requester_until: dict[str, float] = {}
        self.passerby_until: dict[str, float] = {}

    @property
    def current_task(self) -> str | None:
        return self.current.task if self.current is not None else self.spec.idle

    def _key(self, pending: Pending) -> tuple[float, ...]:
        key: list[float] = []
        for item in self.spec.queue_keys:
            if item == "priority":
                key.append(-self.spec.priorities.get(pending.task, 0))
            elif item == "fifo":
                key.append(pending.requested_at)
            else:
                key.append(-pending.requested_at)
        times = [k for k in self.spec.queue_keys if k in ("fifo", "lifo")]
        key.append(-pending.arrival if times[:1] == ["lifo"] else pending.arrival)
        return tuple(key)

    def queue(self) -> list[str]:
        return [pending.task for pending in sorted(self.waiting, key=self._key)]

    def ignore_reason(self, user: str, posture: str, time: float) -> str | None:
        """Why the rules ignore this request, or None if they take it."""
        if self.requester_until.get(user, -1.0) > time + TOLERANCE:
            return "requester_cooldown"
        bound = self.spec.bindings.get(user, {}).get(posture)
        if bound is None:
            return "unbound_posture"
        if bound == self.spec.idle:
            return "idle_task"
        if bound == self.current_task:
            return "already_running"
        if any(pending.task == bound for pending in self.waiting):
            return "already_queued"
        return None

    def preempts(self, task: str) -> bool:
        if self.current is None:
            return True
        rank = self.spec.priorities
        return rank.get(task, 0) > rank.get(self.current.task, 0)

    def take(self, task: str, time: float) -> str:
        self.arrivals += 1
        incoming = Pending(task, time, self.arrivals)
        self.requested_at[task] = time
        if self.preempts(task):
            if self.current is not None:
                self.waiting.append(self.current)
            self.current = incoming
            return "switch"
        self.waiting.append(incoming)
        return "continue"

    def finish(self) -> None:
        ordered = sorted(self.waiting, key=self._key)
        self.current = ordered[0] if ordered else None
        if ordered:
            self.waiting.remove(ordered[0])

    def adopt(self, current: str | None, queue: Iterable[str], time: float) -> None:
        """Take the robot's state as it is, after a decision that differed from the rules."""

        def pending(task: str) -> Pending:
            self.arrivals += 1
            return Pending(task, self.requested_at.get(task, time), self.arrivals)

        self.current = None if current in (None, self.spec.idle) else pending(str(current))
        self.waiting = [pending(task) for task in queue]


def _state(event: dict[str, Any]) -> tuple[str | None, list[str]]:
    return event.get("current"), list(event.get("queue") or [])


class _Judge:
    def __init__(self, spec: JudgeSpec) -> None:
        self.model = ControlModel(spec)
        self.result = Decisions()
        self.duplicates: list[dict[str, Any]] = []
        self.sounds: list[dict[str, Any]] = []

    def error(self, event: dict[str, Any], rule: str, expected: str, actual: str) -> None:
        self.result.errors.append(
            DecisionError(float(event["t"]), str(event["event"]), rule, expected, actual)
        )

    def compare_state(self, event: dict[str, Any], rule: str) -> None:
        current, queue = _state(event)
        model = self.model
        if current != model.current_task or queue != model.queue():
            self.error(
                event,
                rule,
                f"current {model.current_task}, queue {model.queue()}",
                f"current {current}, queue {queue}",
            )
            model.adopt(current, queue, float(event["t"]))

    def received(self, event: dict[str, Any]) -> None:
        model, time = self.model, float(event["t"])
        user, posture, task = str(event["user"]), str(event["posture"]), str(event["request"])
        self.result.checked += 1
        reason = model.ignore_reason(user, posture, time)
        model.requester_until[user] = time + model.spec.ignore_requester
        bound = model.spec.bindings.get(user, {}).get(posture)
        if reason is None and bound != task:
            reason = "binding"
        if reason is not None:
            self.error(event, reason, f"ignore ({reason})", f"take {task}")
            model.adopt(*_state(event), time)
            return
        action = model.take(task, time)
        if event.get("action") != action:
            self.error(event, "preemption", action, str(event.get("action")))
        self.compare_state(event, "queue order")

    def ignored(self, event: dict[str, Any]) -> None:
        model, time = self.model, float(event["t"])
        user, posture = str(event["user"]), str(event["posture"])
        actual = str(event.get("reason"))
        self.result.checked += 1
        reason = model.ignore_reason(user, posture, time)
        if reason != actual:
            expected = f"ignore ({reason})" if reason else f"take {event.get('request')}"
            self.error(event, actual, expected, f"ignore ({actual})")
            return
        if reason in ("already_running", "already_queued", "idle_task"):
            model.requester_until[user] = time + model.spec.ignore_requester
        if reason in DUPLICATE:
            self.result.duplicates_ignored += 1
            self.duplicates.append(event)

    def sound(self, event: dict[str, Any]) -> None:
        if event.get("cue") == DUPLICATE_SOUND:
            self.sounds.append(event)

    def acknowledgements(self) -> None:
        """Each duplicate needs its own sound: one for its user, at its time within a tick."""
        unused = list(self.sounds)
        for duplicate in self.duplicates:
            time = float(duplicate["t"])
            answer = next(
                (s for s in unused if s.get("user") == duplicate.get("user")
                 and time - TOLERANCE <= float(s["t"]) <= time + TOLERANCE),
                None,
            )  # fmt: skip
            if answer is not None:
                unused.remove(answer)
                continue
            self.result.unacknowledged.append(
                {"t": time, "user": duplicate.get("user"), "request": duplicate.get("request"),
                 "reason": duplicate.get("reason")}
            )  # fmt: skip

    def finished(self, event: dict[str, Any]) -> None:
        model = self.model
        self.result.checked += 1
        if event.get("task") != model.current_task:
            self.error(event, "finish", f"{model.current_task} running", f"{event.get('task')}")
        model.finish()
        self.compare_state(event, "queue service")

    def attention(self, event: dict[str, Any]) -> None:
        model, time = self.model, float(event["t"])
        user = str(event.get("user"))
        if event.get("event") == "attention_ended":
            if event.get("reason") == "timeout":
                model.passerby_until[user] = time + model.spec.ignore_passerby
            return
        self.result.checked += 1
        if model.requester_until.get(user, -1.0) > time + TOLERANCE:
            self.error(event, "requester window", "not attended", f"attended to {user}")
        elif (
            event.get("reason") == "standing"
            and model.passerby_until.get(user, -1.0) > time + TOLERANCE
        ):
            self.error(event, "passer-by window", "not attended", f"waited for {user}")


def judge_decisions(spec: JudgeSpec, trace: Iterable[dict[str, Any]]) -> Decisions:
    """Every decision in `trace` checked against the rules."""
    judge = _Judge(spec)
    handlers = {
        "request_received": judge.received,
        "request_ignored": judge.ignored,
        "task_completed": judge.finished,
        "task_failed": judge.finished,
        "attention_started": judge.attention,
        "attention_ended": judge.attention,
        "sound_cue": judge.sound,
    }
    for event in trace:
        handler = handlers.get(str(event.get("event")))
        if handler is not None:
            handler(event)
    judge.acknowledgements()
    return judge.result
