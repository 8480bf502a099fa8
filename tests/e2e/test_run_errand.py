"""`bnet run` end to end on a shortened scenario: the detector reads rendered frames, the
runtime serves the request, the run folder holds the paper-style report."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

PROGRAM = Path(__file__).with_name("errand.bnet")


def bnet(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "bnet", *args], capture_output=True, text=True, timeout=600
    )


@pytest.fixture(scope="module")
def models(errand_models: Path) -> Path:
    return errand_models


@pytest.fixture(scope="module")
def first_run(models, tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("runs") / "errand"
    result = bnet("run", str(PROGRAM), "--models", str(models), "--out", str(out), "--check",
                  "--quiet")  # fmt: skip
    assert result.returncode == 0, result.stderr
    assert "Traceback" not in result.stderr
    assert "every row matches" in result.stderr
    return out


def test_the_request_is_seen_served_and_reported(first_run: Path) -> None:
    for name in ("run.json", "trace.jsonl", "truth.jsonl", "frames.jsonl", "table.md",
                 "recognition.md", "timeline.png"):  # fmt: skip
        assert (first_run / name).is_file(), name
    events = [json.loads(line) for line in (first_run / "trace.jsonl").read_text().splitlines()]
    received = [e for e in events if e["event"] == "request_received"]
    assert [(e["user"], e["posture"], e["request"]) for e in received] == [
        ("ann", "kneeling", "T1")
    ]
    assert any(e["event"] == "task_completed" and e["task"] == "T1" for e in events)
    # Ann hears the robot's sound for her: her `on robot beeps for ann + 1 s` cue fires then.
    truth = [json.loads(line) for line in (first_run / "truth.jsonl").read_text().splitlines()]
    fired = [r for r in truth if r["kind"] == "cue_fired" and "request_received" in r["trigger"]]
    assert [r["t"] for r in fired] == [pytest.approx(received[0]["t"] + 1.0, abs=0.05)]
    table = (first_run / "table.md").read_text()
    assert "| ann kneeling | T1 | Switch to T1 | T1 | T0 |" in table
    assert (first_run / "timeline.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_the_run_is_judged_against_what_the_person_did(first_run: Path) -> None:
    score = json.loads((first_run / "score.json").read_text())
    assert (score["requests_made"], score["requests_recognised"], score["missed"]) == (1, 1, 0)
    assert (score["false_requests"], score["decision_errors"]) == (0, 0)
    assert (score["tasks_completed"], score["tasks_failed"], score["tasks_unfinished"]) == (1, 0, 0)
    assert score["decisions_checked"] >= 2  # the request and the task's completion
    assert 1.0 < score["latency_median_s"] < 10.0
    assert "judge" in json.loads((first_run / "run.json").read_text())


def test_the_request_comes_from_camera_frames(first_run: Path) -> None:
    frames = [json.loads(line) for line in (first_run / "frames.jsonl").read_text().splitlines()]
    kneeling = [d for f in frames for d in f["detections"] if d["posture"] == "kneeling"]
    assert len(kneeling) >= 10  # request_after 1.5 s at 10 frames/s, and more
    assert all(d["user"] == "ann" for d in kneeling)


def test_report_remakes_the_table_from_the_folder(first_run: Path) -> None:
    before = (first_run / "table.md").read_text()
    (first_run / "table.md").unlink()
    result = bnet("report", str(first_run), "--check")
    assert result.returncode == 0, result.stderr
    assert (first_run / "table.md").read_text() == before


def test_same_seed_same_trace(first_run: Path, models: Path, tmp_path: Path) -> None:
    again = tmp_path / "again"
    result = bnet("run", str(PROGRAM), "--models", str(models), "--out", str(again), "--quiet")
    assert result.returncode == 0, result.stderr
    assert (again / "trace.jsonl").read_bytes() == (first_run / "trace.jsonl").read_bytes()
    assert (again / "truth.jsonl").read_bytes() == (first_run / "truth.jsonl").read_bytes()


def test_a_run_never_overwrites_an_earlier_one(first_run: Path, models: Path) -> None:
    result = bnet("run", str(PROGRAM), "--models", str(models), "--out", str(first_run))
    assert result.returncode == 1
    assert "never overwrites" in result.stderr
    assert "Traceback" not in result.stderr


def test_run_takes_a_compiled_ir_file_and_refuses_a_foreign_one(tmp_path: Path) -> None:
    foreign = tmp_path / "future.json"
    foreign.write_text('{"schema_version": 7}')
    result = bnet("run", str(foreign))
    assert result.returncode == 1
    assert "IR schema version 7" in result.stderr and "Traceback" not in result.stderr
    broken = tmp_path / "broken.bnet"
    broken.write_text("task T1 {\n")
    result = bnet("run", str(broken))
    assert result.returncode == 1
    assert f"{broken}:2:1: error[E001]" in result.stderr
