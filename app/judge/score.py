"""The judge's figures for one run, and their two files: score.json (flat keys first, then the
details) and score.md (for people)."""

from __future__ import annotations

import json
import statistics
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from bnet.app.judge.handling import TaskHandling, handling
from bnet.app.judge.records import RunRecords, read_run
from bnet.app.judge.requests import Matching, match, percentile
from bnet.app.judge.rules import Decisions, judge_decisions

SCORE_JSON = "score.json"
SCORE_MD = "score.md"
# The figures `bnet judge --check` (and a sweep's judged run) fails on when not zero.
JUDGE_FAILURES = (
    "decision_errors",
    "duplicates_unacknowledged",
    "requests_lost",
    "tasks_failed",
    "tasks_unfinished",
)


@dataclass(slots=True)
class TaskOutcomes:
    completed: list[dict[str, Any]]
    failed: list[dict[str, Any]]
    unfinished: list[str]


def _outcomes(trace: list[dict[str, Any]], idle: str | None) -> TaskOutcomes:
    completed, failed = [], []
    current: str | None = None
    queue: list[str] = []
    for event in trace:
        kind = event.get("event")
        if kind == "task_completed":
            completed.append({"t": event["t"], "task": event.get("task")})
        elif kind == "task_failed":
            failed.append(
                {"t": event["t"], "task": event.get("task"), "reason": event.get("reason")}
            )
        if "current" in event and kind != "run_started":
            current = event.get("current")
        if "queue" in event:
            queue = list(event.get("queue") or [])
    unfinished = [task for task in [current, *queue] if task is not None and task != idle]
    return TaskOutcomes(completed, failed, unfinished)


@dataclass(slots=True)
class Score:
    records: RunRecords
    matching: Matching
    decisions: Decisions
    outcomes: TaskOutcomes
    objects: list[TaskHandling]
    crashed: str | None

    def figures(self) -> dict[str, Any]:
        latencies = self.matching.latencies()
        hours = max(self.records.until, 1e-9) / 3600.0
        return {
            "requests_made": len(self.matching.requests),
            "requests_recognised": len(self.matching.recognised),
            "misrecognised": len(self.matching.misrecognised),
            "missed": len(self.matching.missed),
            "requests_lost": len(self.matching.lost()),
            "false_requests": len(self.matching.false_requests),
            "false_requests_per_hour": round(len(self.matching.false_requests) / hours, 3),
            "duplicates_ignored": self.decisions.duplicates_ignored,
            "duplicates_unacknowledged": len(self.decisions.unacknowledged),
            "decisions_checked": self.decisions.checked,
            "decision_errors": len(self.decisions.errors),
            "tasks_completed": len(self.outcomes.completed),
            "tasks_failed": len(self.outcomes.failed),
            "tasks_unfinished": len(self.outcomes.unfinished),
            "latency_median_s": _round(statistics.median(latencies) if latencies else None),
            "latency_p95_s": _round(percentile(latencies, 0.95)),
            "objects_handed_to_someone_else": sum(
                1 for run in self.objects for hand in run.handed if hand["to_someone_else"]
            ),
            "simulated_s": self.records.until,
            "crashed": self.crashed,
        }

    def failures(self) -> list[str]:
        """What `bnet judge --check` fails on: decision errors, a crash, a lost or unserved
        request, a duplicate left without its sound."""
        figures = self.figures()
        reasons = []
        if self.crashed:
            reasons.append(f"the run did not end normally ({self.crashed})")
        for key in JUDGE_FAILURES:
            if figures[key]:
                reasons.append(f"{key.replace('_', ' ')}: {figures[key]}")
        return reasons

    def to_dict(self) -> dict[str, Any]:
        return {
            **self.figures(),
            "requests": [request.to_dict() for request in self.matching.requests],
            "false_request_details": self.matching.false_requests,
            "decision_error_details": [error.to_dict() for error in self.decisions.errors],
            "duplicates_unacknowledged_details": self.decisions.unacknowledged,
            "tasks_completed_details": self.outcomes.completed,
            "tasks_failed_details": self.outcomes.failed,
            "tasks_unfinished_details": self.outcomes.unfinished,
            "objects": [run.to_dict() for run in self.objects],
        }


def _round(value: float | None) -> float | None:
    return None if value is None else round(value, 2)


def judge_folder(folder: Path) -> Score:
    """Score the run in `folder` from its records alone."""
    records = read_run(folder)
    crashed = records.status if records.status not in (None, "complete") else None
    return Score(
        records=records,
        matching=match(records.spec, records.truth.episodes, records.trace),
        decisions=judge_decisions(records.spec, records.trace),
        outcomes=_outcomes(records.trace, records.spec.idle),
        objects=handling(records.trace, records.truth),
        crashed=crashed,
    )


def _markdown(score: Score) -> str:
    f = score.figures()
    lines = [
        f"# Judged: {score.records.folder.name}",
        "",
        f"{f['simulated_s']:.0f} s simulated.",
        "",
        "| figure | value |",
        "|---|---:|",
    ]
    lines += [
        f"| {key.replace('_', ' ')} | {value} |" for key, value in f.items() if key != "crashed"
    ]
    if score.crashed:
        lines += ["", f"**The run did not end normally: {score.crashed}.**"]
    if score.matching.misrecognised or score.matching.missed:
        lines += ["", "## Requests not recognised as made", ""]
        for request in score.matching.misrecognised + score.matching.missed:
            seen = ", ".join(request.recognised_as) or "nothing"
            lines.append(
                f"- {request.episode.person} showed {request.episode.posture} for "
                f"{request.task} at {request.episode.start:.1f}-{request.episode.end:.1f} s: "
                f"recognised as {seen}"
            )
    if score.matching.false_requests:
        lines += ["", "## False requests (nobody asked)", ""]
        lines += [
            f"- {item['t']:.1f} s: {item['user']} {item['posture']} -> {item['request']}"
            for item in score.matching.false_requests
        ]
    if score.decisions.errors:
        lines += ["", "## Decisions that differ from the rules", ""]
        lines += [
            f"- {error.time:.1f} s {error.event} ({error.rule}): the rules say {error.expected}; "
            f"the robot did {error.actual}"
            for error in score.decisions.errors
        ]
    if score.decisions.unacknowledged:
        lines += ["", "## Duplicates ignored without a sound (the person heard nothing)", ""]
        lines += [
            f"- {item['t']:.1f} s: {item['user']} asked again for {item['request']} "
            f"({item['reason']})"
            for item in score.decisions.unacknowledged
        ]
    if score.outcomes.failed:
        lines += ["", "## Failed tasks", ""]
        lines += [
            f"- {item['task']} at {item['t']:.1f} s: {item['reason']}"
            for item in score.outcomes.failed
        ]
    if score.objects:
        lines += ["", "## Objects", ""]
        for run in score.objects:
            for hand in run.handed:
                whose = f"{hand['owner']}'s " if hand["owner"] else ""
                note = " (not its owner)" if hand["to_someone_else"] else ""
                lines.append(
                    f"- {run.task} handed {whose}{hand['object']} to {hand['to']} at "
                    f"{hand['t']:.1f} s{note}"
                )
            for taken in run.taken:
                what = f"{taken['object']} from {taken['from']}"
                lines.append(f"- {run.task} took {what} at {taken['t']:.1f} s")
    return "\n".join(lines) + "\n"


def write_score(score: Score, folder: Path) -> None:
    """score.json and score.md in `folder` (the judge's own files: rewritten each time).  A
    run whose resident memory was sampled (memory.json, `bnet soak`) has its figures too."""
    from bnet.app.judge.memory import memory_markdown, read_memory

    document = score.to_dict()
    text = _markdown(score)
    memory = read_memory(folder)
    if memory is not None:
        figures = score.figures()
        details = {key: value for key, value in document.items() if key not in figures}
        document = {**figures, **memory, **details}
        text += memory_markdown(memory)
    (folder / SCORE_JSON).write_text(json.dumps(document, indent=2) + "\n", encoding="utf-8")
    (folder / SCORE_MD).write_text(text, encoding="utf-8")
