"""A saved run folder read back, every file checked: what `bnet run` wrote (run.json, the
trace, the ground truth, the detector's frames) and how the run ended.

A damaged file is one BnetError naming it, with the line for JSON Lines; a run that was
killed (run.json still says "running") may end in a half-written line, which is left out.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from bnet.common.errors import BnetError
from bnet.runtime.trace import TraceEvent

TRACE = "trace.jsonl"
TRUTH = "truth.jsonl"
FRAMES = "frames.jsonl"
RUN = "run.json"


STATUS_COMPLETE = "complete"
STATUS_INTERRUPTED = "interrupted"
STATUS_FAILED = "failed"
STATUS_RUNNING = "running"  # what run.json says until the run is written up
STATUSES = (STATUS_COMPLETE, STATUS_INTERRUPTED, STATUS_FAILED, STATUS_RUNNING)


@dataclass(frozen=True)
class SavedRun:
    folder: Path
    meta: dict[str, Any]
    events: list[TraceEvent]
    truth: list[dict[str, Any]]
    frames: list[dict[str, Any]]


# A JSON value's accepted Python types, by what a field must hold.
NUMBER = (int, float)
_TEXT_OR_NONE = (str, type(None))
_FRAME_FIELDS: dict[str, tuple[type, ...]] = {"time": NUMBER, "detections": (list,)}
_DETECTION_FIELDS: dict[str, tuple[type, ...]] = {"user": _TEXT_OR_NONE, "posture": _TEXT_OR_NONE}
_TRUTH_FIELDS: dict[str, tuple[type, ...]] = {"t": NUMBER, "people": (list,)}
_PERSON_FIELDS: dict[str, tuple[type, ...]] = {
    "name": (str,),
    "in_view": (bool,),
    "known": (bool,),
    "posture": (str,),
}
_META_FIELDS: dict[str, tuple[type, ...]] = {
    "title": (str,),
    "tasks": (list,),
    "expected": (list,),
    "until": NUMBER,
    "ended_at": NUMBER,
    "status": (str,),
    "signal": (str,),
    "reason": (str,),
}


def _read_text(path: Path, *, whole_lines: bool = False) -> str:
    """The file's text; a folder, an unreadable file or bytes that are not UTF-8 are one
    BnetError naming the file (and the line and column of the first bad byte).  With
    `whole_lines`, what follows the last newline is left out: a killed run's writers were
    cut short there."""
    try:
        data = path.read_bytes()
    except OSError as error:
        raise BnetError(f"cannot read the file: {error.strerror or error}", path=path) from None
    if whole_lines:
        data = data[: data.rfind(b"\n") + 1]
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as error:
        line_start = data.rfind(b"\n", 0, error.start) + 1
        raise BnetError(
            f"not UTF-8 text (byte 0x{data[error.start]:02x})",
            path=path,
            line=data.count(b"\n", 0, error.start) + 1,
            column=error.start - line_start + 1,
        ) from None


def _mistyped(record: dict[str, Any], fields: dict[str, tuple[type, ...]]) -> str | None:
    """The first field of `record` that is present with a value of the wrong JSON type."""
    for name, types in fields.items():
        if name in record:
            value = record[name]
            if not isinstance(value, types) or (isinstance(value, bool) and bool not in types):
                return name
    return None


def _shape_problem(record: dict[str, Any], fields: dict[str, tuple[type, ...]]) -> str | None:
    missing = [name for name in fields if name not in record]
    if missing:
        return f"the record has no '{missing[0]}'"
    wrong = _mistyped(record, fields)
    return None if wrong is None else f"the record's '{wrong}' has the wrong type"


def _list_problem(items: list[Any], fields: dict[str, tuple[type, ...]], what: str) -> str | None:
    for index, item in enumerate(items, start=1):
        problem = _shape_problem(item, fields) if isinstance(item, dict) else "not an object"
        if problem is not None:
            return f"{what} {index}: {problem}"
    return None


def _frame_problem(record: dict[str, Any]) -> str | None:
    return _shape_problem(record, _FRAME_FIELDS) or _list_problem(
        record["detections"], _DETECTION_FIELDS, "detection"
    )


def _truth_problem(record: dict[str, Any]) -> str | None:
    if record.get("kind") != "truth":
        return None  # events (cues fired, objects moved) are kept but not read
    return _shape_problem(record, _TRUTH_FIELDS) or _list_problem(
        record["people"], _PERSON_FIELDS, "person"
    )


def _read_jsonl(
    path: Path, problem: Callable[[dict[str, Any]], str | None], *, killed: bool
) -> list[dict[str, Any]]:
    """One JSON object per line (blank lines skipped), each checked by `problem`."""
    records = []
    for number, line in enumerate(_read_text(path, whole_lines=killed).split("\n"), start=1):
        if not line.strip():
            continue
        try:
            record = json.loads(line)
        except json.JSONDecodeError as error:
            raise BnetError(f"not JSON Lines: {error.msg}", path=path, line=number) from None
        reason = "the line is not a JSON object" if not isinstance(record, dict) else None
        reason = reason or problem(record)
        if reason is not None:
            raise BnetError(reason, path=path, line=number)
        records.append(record)
    return records


def _read_trace(path: Path, *, killed: bool) -> list[TraceEvent]:
    events = []
    for number, line in enumerate(_read_text(path, whole_lines=killed).split("\n"), start=1):
        if not line.strip():
            continue
        try:
            event = TraceEvent.from_json(line)
        except (ValueError, TypeError, BnetError) as error:
            reason = error.message if isinstance(error, BnetError) else str(error)
            raise BnetError(f"not a bnet trace: {reason}", path=path, line=number) from None
        if not isinstance(event.t, NUMBER) or isinstance(event.t, bool):
            raise BnetError(
                "not a bnet trace: its time 't' is not a number", path=path, line=number
            )
        events.append(event)
    return events


def _read_meta(path: Path) -> dict[str, Any]:
    try:
        meta = json.loads(_read_text(path))
    except json.JSONDecodeError as error:
        raise BnetError(
            f"corrupt run description: {error.msg}",
            path=path,
            line=error.lineno,
            column=error.colno,
        ) from None
    if not isinstance(meta, dict):
        raise BnetError("corrupt run description: not a JSON object", path=path)
    wrong = _mistyped(meta, _META_FIELDS)
    if wrong is not None:
        raise BnetError(f"corrupt run description: '{wrong}' has the wrong type", path=path)
    if meta.get("status", STATUS_COMPLETE) not in STATUSES:
        raise BnetError(f"corrupt run description: unknown status {meta['status']!r}", path=path)
    if not all(isinstance(task, str) for task in meta.get("tasks", [])):
        raise BnetError("corrupt run description: 'tasks' must list task names", path=path)
    meta["expected"] = [_expected_row(row, index, path) for index, row in
                        enumerate(meta.get("expected", []), start=1)]  # fmt: skip
    return meta


def _expected_row(row: object, index: int, path: Path) -> dict[str, Any]:
    """An expected row checked as the IR checks it (`ExpectedRow`), as a plain dict."""
    from dataclasses import asdict

    from pydantic import TypeAdapter, ValidationError

    from bnet import ir

    try:
        return asdict(TypeAdapter(ir.ExpectedRow).validate_python(row))
    except ValidationError as error:
        first = error.errors()[0]
        where = ".".join(str(part) for part in first["loc"]) or "the row"
        raise BnetError(
            f"corrupt run description: expected row {index}: {where}: {first['msg']}", path=path
        ) from None


def load_run(folder: str | Path) -> SavedRun:
    """A saved run folder, every file checked: a damaged one is a BnetError naming it."""
    folder = Path(folder)
    if not folder.is_dir():
        raise BnetError("not a bnet run folder: no such folder", path=folder)
    for name in (RUN, TRACE):
        if not (folder / name).exists():
            raise BnetError(f"not a bnet run folder: it has no {name}", path=folder)
    meta = _read_meta(folder / RUN)
    killed = meta.get("status") == STATUS_RUNNING
    truth, frames = [], []
    if (folder / TRUTH).exists():
        truth = _read_jsonl(folder / TRUTH, _truth_problem, killed=killed)
    if (folder / FRAMES).exists():
        frames = _read_jsonl(folder / FRAMES, _frame_problem, killed=killed)
    return SavedRun(folder, meta, _read_trace(folder / TRACE, killed=killed), truth, frames)
