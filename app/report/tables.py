"""A run's report, as the paper reports it: the Table IV/V rows, how they compare with the
scenario's expected rows, per-frame recognition rates, and a Fig. 8-style timeline.

Everything here works from a saved run folder (`run_folder.load_run`), so `bnet report DIR`
re-makes it later; the ground truth is read only for this, for evaluation.
"""

from __future__ import annotations

import bisect
from collections import defaultdict
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from bnet.app.report.run_folder import (
    NUMBER,
    STATUS_COMPLETE,
    STATUS_FAILED,
    STATUS_INTERRUPTED,
    STATUS_RUNNING,
    SavedRun,
)
from bnet.common.errors import BnetError
from bnet.runtime.trace import EventKind, TableRow, TraceEvent, table_rows

TABLE = "table.md"
RECOGNITION = "recognition.md"
TIMELINE = "timeline.png"


# ---------------------------------------------------------------------------- the table


def _user_label(name: str | None) -> str:
    return (name or "").replace("user", "User") if name else "None"


def _posture_label(posture: str | None) -> str:
    return {"kneeling_with_object": "w/ object", "arms_up": "arms up"}.get(
        posture or "", posture or ""
    )


def row_cells(row: TableRow) -> tuple[str, str, str, str, str]:
    """A row in the paper's words: posture detected, request, robot action, current, queue."""
    queue = ", ".join(row.queue) if row.queue else "NULL"
    if row.event == "start":
        return ("None", "None", "Robot starts off wandering", row.current, queue)
    if row.event == "request":
        detected = f"{_user_label(row.user)} {_posture_label(row.posture)}"
        action = (
            f"Switch to {row.request}"
            if row.action == "switch"
            else f"No switch, continues with {row.current}"
        )
        return (detected, row.request or "", action, row.current, queue)
    verb = "finishes" if row.event == "finish" else "gives up"
    return (
        "None",
        "None",
        f"Robot {verb} {row.task}, switches to {row.current}",
        row.current,
        queue,
    )


HEADERS = ("Posture detected", "Request", "Robot action", "Current task", "Task queue")


def table_markdown(rows: Sequence[TableRow]) -> str:
    lines = ["| " + " | ".join(HEADERS) + " |", "|" + "---|" * len(HEADERS)]
    lines += ["| " + " | ".join(row_cells(row)) + " |" for row in rows]
    return "\n".join(lines) + "\n"


def _key(row: dict | TableRow) -> tuple:
    get = row.get if isinstance(row, dict) else lambda name: getattr(row, name)
    return (
        get("event"),
        get("user"),
        get("posture"),
        get("request"),
        get("action"),
        get("task"),
        get("current"),
        tuple(get("queue") or ()),
    )


def compare_rows(expected: Sequence[dict], actual: Sequence[TableRow]) -> list[str]:
    """Plain sentences naming each expected row the run did not produce, and each extra."""
    import difflib

    want = [_key(row) for row in expected]
    got = [_key(row) for row in actual]
    differences = []
    matcher = difflib.SequenceMatcher(a=want, b=got, autojunk=False)
    for tag, a0, a1, b0, b1 in matcher.get_opcodes():
        if tag == "equal":
            continue
        for index in range(a0, a1):
            differences.append(f"expected row {index + 1} is missing: {_sentence(want[index])}")
        for index in range(b0, b1):
            differences.append(
                f"the run has an unexpected row {index + 1}: {_sentence(got[index])}"
            )
    return differences


def _sentence(key: tuple) -> str:
    event, user, posture, request, action, task, current, queue = key
    waiting = ", ".join(queue) or "nothing"
    if event == "request":
        return f"{user} {posture} requests {request}, {action} -> {current} [{waiting}]"
    if event == "start":
        return f"start -> {current} [{waiting}]"
    return f"{event} {task} -> {current} [{waiting}]"


# ---------------------------------------------------------------------------- recognition


def recognition_rates(frames: Sequence[dict], truth: Sequence[dict]) -> dict:
    """Per frame, did the detector name each known person in view with the right posture?

    Returns counts per (user, posture) and the frames in which somebody was recognised who
    was not in view (or an unknown person was taken for a user).
    """
    snapshots = [record for record in truth if record.get("kind") == "truth"]
    times = [record["t"] for record in snapshots]
    correct: dict[tuple[str, str], int] = defaultdict(int)
    seen: dict[tuple[str, str], int] = defaultdict(int)
    false_frames = 0
    for frame in frames:
        if not snapshots:
            break
        index = min(bisect.bisect_left(times, frame["time"]), len(times) - 1)
        people = snapshots[index]["people"]
        in_view = {p["name"]: p for p in people if p["in_view"] and p["known"]}
        reported = {(d["user"], d["posture"]) for d in frame["detections"]}
        for name, person in in_view.items():
            key = (name, person["posture"])
            seen[key] += 1
            correct[key] += key in reported
        if any(user not in in_view for user, _ in reported):
            false_frames += 1
    return {
        "cells": {f"{u}/{p}": [correct[(u, p)], seen[(u, p)]] for (u, p) in sorted(seen)},
        "frames": len(frames),
        "false_frames": false_frames,
    }


def recognition_markdown(rates: dict) -> str:
    lines = ["| user / posture | frames in view | recognised | rate |", "|---|---|---|---|"]
    for cell, (correct, total) in rates["cells"].items():
        rate = f"{100 * correct / total:.1f} %" if total else "-"
        lines.append(f"| {cell} | {total} | {correct} | {rate} |")
    frames = rates["frames"]
    share = 100 * rates["false_frames"] / frames if frames else 0.0
    lines.append("")
    lines.append(
        f"Frames in which a user was reported who was not in view: {rates['false_frames']} of "
        f"{frames} ({share:.1f} %)."
    )
    return "\n".join(lines) + "\n"


# ---------------------------------------------------------------------------- timeline


# Runs shorter than this are drawn in seconds, longer ones in minutes.
SECONDS_AXIS_UNTIL = 120.0
# A step triangle sits this far (in rows) above its task's line, so that a step achieved
# with its task's completion is not hidden under the completion's square.
STEP_LIFT = 0.22
_MARKERS: dict[str, dict[str, Any]] = {
    "request": {"marker": "s", "color": "red", "markersize": 8},
    "finish": {"marker": "s", "color": "green", "markersize": 8},
    "fail": {"marker": "x", "color": "black", "markersize": 9},
    "step": {"marker": "^", "color": "royalblue", "markersize": 7},
}
_LEGEND = {"request": "request", "finish": "finished", "fail": "failed", "step": "step achieved"}


def time_unit(end: float) -> tuple[float, str]:
    """The timeline's unit for a run ending at `end` s: seconds for short runs."""
    return (1.0, "s") if end < SECONDS_AXIS_UNTIL else (60.0, "min")


def _top(event: TraceEvent) -> bool:
    """A top-level step of its task (not one inside a sub-network)."""
    return event.path is not None and len(event.path) == 1


def timeline_marks(
    events: Sequence[TraceEvent], rows: dict[str, int]
) -> tuple[list[tuple[str, float, float]], list[tuple[str, float, int, int | None]]]:
    """The task lines (task, start, end) and the marks (kind, time, row, step number)."""
    segments: list[tuple[str, float, float]] = []
    marks: list[tuple[str, float, int, int | None]] = []
    running: tuple[str, float] | None = None
    ends = (EventKind.TASK_SUSPENDED, EventKind.TASK_COMPLETED, EventKind.TASK_FAILED)
    kinds = {EventKind.TASK_COMPLETED: "finish", EventKind.TASK_FAILED: "fail"}
    for event in events:
        starts = event.event is EventKind.TASK_STARTED and event.task is not None
        if starts or event.event in ends:
            if running is not None:
                segments.append((running[0], running[1], event.t))
            running = (event.task, event.t) if starts and event.task else None
        if event.event in kinds and event.task in rows:
            marks.append((kinds[event.event], event.t, rows[event.task], None))
        elif event.event is EventKind.REQUEST_RECEIVED and event.request in rows:
            marks.append(("request", event.t, rows[event.request], None))
        elif event.event is EventKind.STEP_ACHIEVED and event.task in rows and _top(event):
            marks.append(("step", event.t, rows[event.task], event.step))
    if running is not None and events:
        segments.append((running[0], running[1], events[-1].t))
    return [s for s in segments if s[0] in rows], marks


def timeline_png(
    events: Sequence[TraceEvent], tasks: Sequence[str], path: Path, title: str
) -> None:
    """Fig. 8: one line per task while it runs, red squares for requests, green squares
    for completions, blue triangles numbered with the step achieved (just above the line, so
    that a completion's square never hides them), and a legend; in seconds for short runs."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.lines import Line2D

    rows = {task: index for index, task in enumerate(tasks)}
    end = events[-1].t if events else 0.0
    unit, unit_name = time_unit(end)
    figure, axes = plt.subplots(figsize=(11, 0.55 * len(tasks) + 2.0), dpi=120)
    segments, marks = timeline_marks(events, rows)
    for task, start, stop in segments:
        axes.plot([start / unit, stop / unit], [rows[task]] * 2, color="black", linewidth=2)
    for kind, t, row, step in marks:
        lifted = row + STEP_LIFT if kind == "step" else row
        axes.plot(t / unit, lifted, linestyle="none", zorder=3 if kind == "step" else 2,
                  **_MARKERS[kind])  # fmt: skip
        if step is not None:
            axes.annotate(str(step), (t / unit, lifted), textcoords="offset points",
                          xytext=(0, 6), ha="center", fontsize=8, color="royalblue")  # fmt: skip
    axes.set_yticks(
        range(len(tasks)),
        [f"Task {task.lstrip('T')}" if task.startswith("T") else task for task in tasks],
    )
    axes.set_ylim(-0.7, len(tasks) - 0.1)
    axes.set_xlim(left=0)
    axes.set_xlabel(f"time ({unit_name})")
    axes.set_title(title)
    axes.grid(axis="x", alpha=0.3)
    handles = [Line2D([], [], linestyle="none", **style) for style in _MARKERS.values()]
    handles.append(Line2D([], [], color="black", linewidth=2))
    labels = [*_LEGEND.values(), "task running"]
    figure.legend(handles, labels, loc="lower center", ncol=len(labels), frameon=False,
                  fontsize=9)  # fmt: skip
    figure.tight_layout(rect=(0, 0.09 if len(tasks) > 3 else 0.14, 1, 1))
    figure.savefig(path)
    plt.close(figure)


# ---------------------------------------------------------------------------- writing


@dataclass(frozen=True)
class Report:
    rows: list[TableRow]
    differences: list[str]
    rates: dict[str, Any]
    # Why the table is short, in a sentence (interrupted, failed, killed), or None.
    incomplete: str | None = None


def incompleteness(meta: dict[str, Any], events: Sequence[TraceEvent]) -> str | None:
    """What run.json says of a run that did not reach its end, as a sentence, or None.
    Folders written before runs recorded their status are taken as complete."""
    status = meta.get("status", STATUS_COMPLETE)
    last = events[-1].t if events else 0.0
    until = meta.get("until")
    of = f" of {until:g} s" if isinstance(until, NUMBER) else ""
    if status == STATUS_INTERRUPTED:
        ended = meta.get("ended_at", last)
        by = meta.get("signal", "a signal")
        return f"the run was stopped by {by} at t={ended:.1f} s{of}"
    if status == STATUS_FAILED:
        return f"the run failed: {meta.get('reason', 'no reason recorded')}"
    if status == STATUS_RUNNING:
        return (
            "the run never finished (it was killed, or is still running): its trace ends "
            f"at t={last:.1f} s{of}"
        )
    return None


def _not_reached(expected: Sequence[dict[str, Any]], rows: Sequence[TableRow]) -> int:
    """How many expected rows lie past the last one the run produced (by count)."""
    return max(0, len(expected) - len(rows))


def _write(path: Path, write: Callable[[Path], object]) -> None:
    try:
        write(path)
    except OSError as error:
        raise BnetError(f"cannot write the report: {error.strerror or error}", path=path) from None


def write_report(run: SavedRun) -> Report:
    rows = table_rows(run.events)
    expected = run.meta.get("expected", [])
    differences = compare_rows(expected, rows) if expected else []
    incomplete = incompleteness(run.meta, run.events)
    if incomplete is not None and expected:
        incomplete += (
            f"; {_not_reached(expected, rows)} of {len(expected)} expected row(s) not reached"
        )
    table = table_markdown(rows)
    if incomplete is not None:
        table += f"\n**Incomplete**: {incomplete}.\n"
    _write(run.folder / TABLE, lambda path: path.write_text(table, encoding="utf-8"))
    rates = recognition_rates(run.frames, run.truth)
    recognition = recognition_markdown(rates)
    _write(run.folder / RECOGNITION, lambda path: path.write_text(recognition, encoding="utf-8"))
    tasks = run.meta.get("tasks") or sorted({e.task for e in run.events if e.task})
    title = run.meta.get("title", "bnet run")
    _write(run.folder / TIMELINE, lambda path: timeline_png(run.events, tasks, path, title))
    return Report(rows, differences, rates, incomplete)
