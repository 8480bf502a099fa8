"""The runtime's whole state as versioned JSON, and back.

What is saved: the scheduler (current task, waiting queue with request times and arrival
numbers), each task's metabehavior statuses (latched goals, active and started nodes) and
stall timer, the attention state and its ignore timers, the posture filter's tracks, the
people's last known positions and when they were placed there, and the sim time.  The trace
is not state: a restored runtime writes the remaining events to whatever trace it is given.
Restoring into a runtime built from another program, or from a document of another version,
is refused.
"""

from __future__ import annotations

import json
import math
from typing import Any

from .errors import StateError
from .postures import PostureTrack
from .runtime import Runtime
from .scheduler import TaskRequest
from .status import AttentionMode, TaskStatus

STATE_FORMAT = "bnet.runtime.state"
STATE_VERSION = 5


def _request(request: TaskRequest | None) -> dict[str, Any] | None:
    if request is None:
        return None
    return {
        "task": request.task, "requested_at": request.requested_at, "user": request.user,
        "arrival": request.arrival, "runs": request.runs,
    }  # fmt: skip


def _track(track: PostureTrack) -> dict[str, Any]:
    document = {name: getattr(track, name) for name in PostureTrack.__slots__}
    if not math.isfinite(document["distance"]):
        document["distance"] = None  # JSON has no infinity: an unranged person
    return document


def to_state(runtime: Runtime) -> dict[str, Any]:
    scheduler = runtime.scheduler.state
    attention = runtime.attention.state
    return {
        "format": STATE_FORMAT,
        "version": STATE_VERSION,
        "program_sha256": runtime.program.source_sha256,
        "time": runtime.time,
        "scheduler": {
            "current": _request(scheduler.current),
            "waiting": [_request(r) for r in scheduler.waiting],
            "arrivals": scheduler.arrivals,
        },
        "active_task": runtime.active_task,
        "tasks": {
            task: {**progress.to_state(), "stall": runtime.stall[task]}
            for task, progress in runtime.progress.items()
        },
        "attention": {
            "mode": attention.mode.value,
            "user": attention.user,
            "since": attention.since,
            "arrived": attention.arrived,
            "passerby_until": dict(sorted(attention.passerby_until.items())),
            "requester_until": dict(sorted(attention.requester_until.items())),
        },
        "tracks": [_track(t) for _, t in sorted(runtime.postures.tracks.items())],
        "people": {user: list(xy) for user, xy in sorted(runtime.people.items())},
        "placed_at": dict(sorted(runtime.placed_at.items())),
        "outcomes": {task: status.value for task, status in sorted(runtime.outcomes.items())},
        "coming_about": runtime.coming_about,
        "was_holding": runtime.was_holding,
        "moved_at": None if runtime.moved_at is None else list(runtime.moved_at),
        "backing_out_until": (
            None if runtime.backing_out_until == -math.inf else runtime.backing_out_until
        ),
    }


def dump_state(runtime: Runtime) -> str:
    """The state as JSON text: same state, same bytes."""
    return json.dumps(to_state(runtime), indent=1, allow_nan=False) + "\n"


def load_state(runtime: Runtime, text: str, *, source: str = "<state>") -> None:
    """Restore `runtime` (freshly built from the same program) from `dump_state` text."""
    try:
        document = json.loads(text)
    except json.JSONDecodeError as error:
        raise StateError(
            f"not a bnet runtime state (invalid JSON at line {error.lineno}: {error.msg})",
            path=source,
        ) from None
    restore_state(runtime, document, source=source)


def restore_state(runtime: Runtime, document: Any, *, source: str = "<state>") -> None:
    if not isinstance(document, dict) or document.get("format") != STATE_FORMAT:
        raise StateError("not a bnet runtime state (no 'format' field)", path=source)
    version = document.get("version")
    if version != STATE_VERSION:
        raise StateError(
            f"runtime state version {version!r}, but this bnet reads version {STATE_VERSION}",
            path=source,
            hint="states do not carry across bnet versions; restart the run",
        )
    if document.get("program_sha256") != runtime.program.source_sha256:
        raise StateError(
            "this state was saved by a run of another program (source hash differs)",
            path=source,
        )
    try:
        _apply(runtime, document)
    except (KeyError, TypeError, ValueError, AttributeError) as error:
        raise StateError(f"corrupt runtime state: {type(error).__name__}: {error}",
                         path=source) from None  # fmt: skip


def _apply(runtime: Runtime, document: dict[str, Any]) -> None:
    tasks = set(runtime.graphs)

    def request(data: dict[str, Any] | None) -> TaskRequest | None:
        if data is None:
            return None
        if data["task"] not in tasks:
            raise ValueError(f"unknown task {data['task']!r}")
        return TaskRequest(
            str(data["task"]), float(data["requested_at"]),
            None if data["user"] is None else str(data["user"]), int(data["arrival"]),
            int(data["runs"]),
        )  # fmt: skip

    time = document["time"]
    scheduler = document["scheduler"]
    current = request(scheduler["current"])
    waiting = [request(r) for r in scheduler["waiting"]]
    active_task = document["active_task"]
    if active_task is not None and active_task not in tasks:
        raise ValueError(f"unknown active task {active_task!r}")
    saved_tasks = document["tasks"]
    if set(saved_tasks) != tasks:
        raise ValueError("the saved tasks are not this program's tasks")
    for task, progress in runtime.progress.items():
        progress.check_state(saved_tasks[task])
        float(saved_tasks[task]["stall"])
    attention = document["attention"]
    mode = AttentionMode(attention["mode"])
    tracks = {}
    for data in document["tracks"]:
        fields = {name: data[name] for name in PostureTrack.__slots__}
        if fields["distance"] is None:
            fields["distance"] = math.inf
        track = PostureTrack(**fields)
        tracks[track.user] = track
    people = {str(u): (float(xy[0]), float(xy[1])) for u, xy in document["people"].items()}
    placed_at = {str(u): float(t) for u, t in document["placed_at"].items()}
    if set(placed_at) != set(people):
        raise ValueError("placed_at and people name different users")
    outcomes = {str(t): TaskStatus(s) for t, s in document["outcomes"].items()}
    if not set(outcomes) <= tasks:
        raise ValueError("outcomes name tasks this program does not have")
    arrived = attention["arrived"]
    if not isinstance(arrived, bool):
        raise ValueError("attention.arrived is not true or false")
    about = document["coming_about"]
    if not isinstance(about, bool):
        raise ValueError("coming_about is not true or false")
    was_holding = document["was_holding"]
    if not isinstance(was_holding, bool):
        raise ValueError("was_holding is not true or false")
    moved = document["moved_at"]
    moved_at = None if moved is None else tuple(float(v) for v in moved)
    if moved_at is not None and len(moved_at) != 4:
        raise ValueError("moved_at is not [t, x, y, yaw]")
    until = document["backing_out_until"]
    backing_out_until = -math.inf if until is None else float(until)

    # Everything parsed: only now change the runtime, so a corrupt state changes nothing.
    for task, progress in runtime.progress.items():
        progress.restore(saved_tasks[task])
        runtime.stall[task] = float(saved_tasks[task]["stall"])
    runtime.time = None if time is None else float(time)
    runtime.scheduler.state.current = current
    runtime.scheduler.state.waiting = [r for r in waiting if r is not None]
    runtime.scheduler.state.arrivals = int(scheduler["arrivals"])
    runtime.active_task = active_task
    state = runtime.attention.state
    state.mode = mode
    state.user = attention["user"]
    state.since = float(attention["since"])
    state.arrived = arrived
    state.passerby_until = {str(u): float(t) for u, t in attention["passerby_until"].items()}
    state.requester_until = {str(u): float(t) for u, t in attention["requester_until"].items()}
    runtime.postures.tracks = tracks
    runtime.people = people
    runtime.placed_at = placed_at
    runtime.outcomes = outcomes
    runtime.coming_about = about
    runtime.was_holding = was_holding
    runtime.moved_at = moved_at  # type: ignore[assignment]
    runtime.backing_out_until = backing_out_until
