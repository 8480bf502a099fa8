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


def timeline_png(
    events: Sequence[TraceEvent], tasks: Sequence[str], path: Path, title: str
) -> None:
    """Fig. 8: one line per task while it runs, red squares for requests, green squares
    for completions, blue triangles numbered with the step achieved."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows = {task: index for index, task in enumerate(tasks)}
    figure, axes = plt.subplots(figsize=(11, 0.55 * len(tasks) + 1.6), dpi=120)
    running: tuple[str, float] | None = None
    end = events[-1].t if events else 0.0

    def close_segment(until: float) -> None:
        if running is not None and running[0] in rows:
            y = rows[running[0]]
            axes.plot([running[1] / 60, until / 60], [y, y], color="black", linewidth=2)

    for event in events:
        if event.event is EventKind.TASK_STARTED and event.task:
            close_segment(event.t)
            running = (event.task, event.t)
        elif event.event in (
            EventKind.TASK_SUSPENDED,
            EventKind.TASK_COMPLETED,
            EventKind.TASK_FAILED,
        ):
            close_segment(event.t)
            running = None
            if event.event is EventKind.TASK_COMPLETED and event.task in rows:
                axes.plot(event.t / 60, rows[event.task], "s", color="green", markersize=8)
            if event.event is EventKind.TASK_FAILED and event.task in rows:
                axes.plot(event.t / 60, rows[event.task], "x", color="black", markersize=9)
        elif event.event is EventKind.REQUEST_RECEIVED and event.request in rows:
            axes.plot(event.t / 60, rows[event.request], "s", color="red", markersize=8)
        elif (
            event.event is EventKind.STEP_ACHIEVED
            and event.task in rows
            and event.path is not None
            and len(event.path) == 1
        ):
            y = rows[event.task]
            axes.plot(event.t / 60, y, "^", color="royalblue", markersize=7)
            axes.annotate(
                str(event.step),
                (event.t / 60, y),
                textcoords="offset points",
                xytext=(0, 7),
                ha="center",
                fontsize=8,
                color="royalblue",
            )
    close_segment(end)
    axes.set_yticks(
        range(len(tasks)),
        [f"Task {task.lstrip('T')}" if task.startswith("T") else task for task in tasks],
    )
    axes.set_ylim(-0.7, len(tasks) - 0.3)
    axes.set_xlabel("time (min)")
    axes.set_title(title)
    axes.grid(axis="x", alpha=0.3)
    figure.tight_layout()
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
