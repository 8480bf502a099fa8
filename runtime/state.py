"""The runtime's whole state as versioned JSON, and back.

What the runtime remembers across ticks lives in dataclass records, and the document is
those records, each written field by field from its type hints (`records.py`):

- `runtime`: the sim time, the active task, the people's last known positions and when they
  were placed there, each task's stall timer and last outcome (`RuntimeState`);
- `scheduler`: the current request, the waiting queue with request times and arrival
  numbers (`SchedulerState`);
- `attention`: the mode, the user attended to, the ignore timers (`AttentionState`);
- `postures`: the posture filter's tracks (`FilterState`);
- `motion`: each arbiter's record, by arbiter name (`arbiters.py`);
- `tasks`: each task's latched, active and started metabehaviors (`TaskProgress`).

A record that gains a field changes the document: `STATE_VERSION` says which one this bnet
reads.  The trace is not state: a restored runtime writes the remaining events to whatever
trace it is given.  Restoring into a runtime built from another program, or from a document
of another version, is refused.
"""

from __future__ import annotations

import json
from typing import Any

from .errors import StateError
from .records import Json, assign, decode, encode
from .runtime import Runtime, RuntimeState
from .scheduler import SchedulerState

STATE_FORMAT = "bnet.runtime.state"
STATE_VERSION = 7


def _records(runtime: Runtime) -> dict[str, Any]:
    """Every record of the runtime's state but the tasks' progress, by document key."""
    return {
        "runtime": runtime.state,
        "scheduler": runtime.scheduler.state,
        "attention": runtime.attention.state,
        "postures": runtime.postures.state,
    }


def to_state(runtime: Runtime) -> dict[str, Json]:
    return {
        "format": STATE_FORMAT,
        "version": STATE_VERSION,
        "program_sha256": runtime.program.source_sha256,
        **{key: encode(record) for key, record in _records(runtime).items()},
        "motion": encode(runtime.motion.records()),
        "tasks": {task: encode(p.to_state()) for task, p in runtime.progress.items()},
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
    records = _records(runtime)
    restored = {key: decode(type(r), document[key], key) for key, r in records.items()}
    motion = runtime.motion.records()
    saved_motion = document["motion"]
    if not isinstance(saved_motion, dict) or set(saved_motion) != set(motion):
        raise ValueError("the saved motion records are not this runtime's arbiters")
    restored_motion = {
        name: decode(type(r), saved_motion[name], f"motion.{name}") for name, r in motion.items()
    }
    saved_tasks = document["tasks"]
    if not isinstance(saved_tasks, dict) or set(saved_tasks) != set(runtime.progress):
        raise ValueError("the saved tasks are not this program's tasks")
    for task, progress in runtime.progress.items():
        progress.check_state(saved_tasks[task])
    _check_names(runtime, restored["runtime"], restored["scheduler"])
    if any(user != track.user for user, track in restored["postures"].tracks.items()):
        raise ValueError("a posture track is filed under another user's name")

    # Everything parsed and checked: only now change the runtime, so a corrupt state
    # changes nothing.
    for task, progress in runtime.progress.items():
        progress.restore(saved_tasks[task])
    for key, record in records.items():
        assign(record, restored[key])
    for name, record in motion.items():
        assign(record, restored_motion[name])


def _check_names(runtime: Runtime, state: RuntimeState, scheduler: SchedulerState) -> None:
    """The tasks and users the records name are this program's, and agree."""
    tasks = set(runtime.graphs)
    requests = [scheduler.current, *scheduler.waiting]
    unknown = {r.task for r in requests if r is not None} - tasks
    if state.active_task is not None:
        unknown |= {state.active_task} - tasks
    unknown |= set(state.outcomes) - tasks
    if unknown:
        raise ValueError(f"unknown task(s) {sorted(unknown)}")
    if set(state.stall) != tasks:
        raise ValueError("the stall timers are not this program's tasks")
    if set(state.placed_at) != set(state.people):
        raise ValueError("placed_at and people name different users")
