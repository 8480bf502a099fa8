"""The Fig. 8 timeline picture: seconds on short runs, minutes on long ones, and a step
achieved with its task's completion drawn above the completion's square, not under it."""

from __future__ import annotations

from pathlib import Path

from bnet.app.report.tables import STEP_LIFT, time_unit, timeline_marks, timeline_png
from bnet.runtime.trace import EventKind, TraceEvent


def _events() -> list[TraceEvent]:
    return [
        TraceEvent(0.0, EventKind.TASK_STARTED, task="T0"),
        TraceEvent(2.0, EventKind.REQUEST_RECEIVED, request="T1", user="ann", posture="kneeling"),
        TraceEvent(2.0, EventKind.TASK_SUSPENDED, task="T0"),
        TraceEvent(2.0, EventKind.TASK_STARTED, task="T1"),
        TraceEvent(9.0, EventKind.STEP_ACHIEVED, task="T1", step=1, path=(0,)),
        TraceEvent(9.0, EventKind.STEP_ACHIEVED, task="T1", step=1, path=(0, 2)),  # nested
        TraceEvent(9.0, EventKind.TASK_COMPLETED, task="T1"),
        TraceEvent(9.0, EventKind.TASK_STARTED, task="T0"),
        TraceEvent(12.0, EventKind.QUEUE, queue=()),
    ]


def test_marks_and_lines() -> None:
    segments, marks = timeline_marks(_events(), {"T0": 0, "T1": 1})
    assert segments == [("T0", 0.0, 2.0), ("T1", 2.0, 9.0), ("T0", 9.0, 12.0)]
    assert sorted(marks) == sorted(
        [("request", 2.0, 1, None), ("step", 9.0, 1, 1), ("finish", 9.0, 1, None)]
    )
    assert STEP_LIFT > 0.1  # a marker's half height in rows: the triangle clears the square


def test_seconds_on_short_runs_minutes_on_long_ones(tmp_path: Path) -> None:
    assert time_unit(90.0) == (1.0, "s")
    assert time_unit(1800.0) == (60.0, "min")
    path = tmp_path / "timeline.png"
    timeline_png(_events(), ["T0", "T1"], path, "short")
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
