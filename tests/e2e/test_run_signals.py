"""`bnet run` stopped from outside: SIGTERM, SIGHUP and Ctrl-C write up what ran and exit
128+signum; after `kill -9` the trace still holds every event decided before the kill, and
`bnet report` says the run never finished.  A corrupt cached model is refused with the
way to fix it, which `bnet train --retrain` then does."""

from __future__ import annotations

import json
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from bnet.runtime.trace import TraceEvent

ERRAND = Path(__file__).with_name("errand.bnet")


def bnet(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "bnet", *args], capture_output=True, text=True, timeout=600
    )


@pytest.fixture(scope="module")
def slow_errand(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The errand with Ann's request 40 s in: a run long enough to be stopped midway, with
    the errand's users (and so its trained models)."""
    text = ERRAND.read_text(encoding="utf-8")
    assert "at 1 s: ann" in text
    path = tmp_path_factory.mktemp("programs") / "slow_errand.bnet"
    path.write_text(text.replace("at 1 s: ann", "at 40 s: ann"), encoding="utf-8")
    return path


def start_run(program: Path, models: Path, out: Path) -> subprocess.Popen[str]:
    return subprocess.Popen(
        [sys.executable, "-m", "bnet", "run", str(program), "--models", str(models),
         "--out", str(out), "--quiet"],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )  # fmt: skip


def complete_lines(path: Path) -> list[str]:
    if not path.is_file():
        return []
    text = path.read_text(encoding="utf-8")
    return text.split("\n")[:-1]  # the part after the last newline may be mid-write


def wait_for_trace(process: subprocess.Popen[str], trace: Path, lines: int = 1) -> list[str]:
    deadline = time.monotonic() + 300
    while time.monotonic() < deadline:
        found = complete_lines(trace)
        if len(found) >= lines:
            return found
        assert process.poll() is None, process.communicate()[1]
        time.sleep(0.1)
    process.kill()
    raise AssertionError(f"no trace lines in {trace} after 300 s")


def parsed(lines: list[str]) -> list[TraceEvent]:
    return [TraceEvent.from_json(line) for line in lines]


@pytest.mark.parametrize(
    ("signum", "name"),
    [(signal.SIGTERM, "SIGTERM"), (signal.SIGHUP, "SIGHUP"), (signal.SIGINT, "SIGINT")],
)
def test_a_stopped_run_writes_up_what_ran(
    slow_errand: Path, errand_models: Path, tmp_path: Path, signum: int, name: str
) -> None:
    out = tmp_path / "run"
    process = start_run(slow_errand, errand_models, out)
    wait_for_trace(process, out / "trace.jsonl")
    process.send_signal(signum)
    _, stderr = process.communicate(timeout=300)
    assert process.returncode == 128 + signum, stderr
    assert "Traceback" not in stderr
    assert f"stopped by {name}" in stderr
    events = parsed((out / "trace.jsonl").read_text(encoding="utf-8").splitlines())
    assert events and events[0].event == "run_started"
    meta = json.loads((out / "run.json").read_text(encoding="utf-8"))
    assert meta["status"] == "interrupted" and meta["signal"] == name
    assert 0.0 <= events[-1].t <= meta["ended_at"] < meta["until"]
    assert (out / "frames.jsonl").is_file() and (out / "timeline.png").is_file()
    table = (out / "table.md").read_text(encoding="utf-8")
    assert "Robot starts off wandering" in table
    assert f"**Incomplete**: the run was stopped by {name} at t=" in table
    assert "expected row(s) not reached" in table
    report = bnet("report", str(out), "--check")
    assert report.returncode == 1, report.stderr
    assert f"stopped by {name}" in report.stdout and "Traceback" not in report.stderr
    assert bnet("report", str(out)).returncode == 0  # without --check it only says so


def test_kill_9_loses_no_event_already_decided(
    slow_errand: Path, errand_models: Path, tmp_path: Path
) -> None:
    out = tmp_path / "run"
    process = start_run(slow_errand, errand_models, out)
    wait_for_trace(process, out / "trace.jsonl")
    time.sleep(3.0)  # a few more simulated seconds
    before = complete_lines(out / "trace.jsonl")
    process.send_signal(signal.SIGKILL)
    process.communicate(timeout=60)
    after = (out / "trace.jsonl").read_text(encoding="utf-8")
    assert after.endswith("\n")  # whole lines only: each is written in one go
    lines = after.splitlines()
    assert lines[: len(before)] == before
    assert parsed(lines)[0].event == "run_started"
    assert json.loads((out / "run.json").read_text(encoding="utf-8"))["status"] == "running"
    report = bnet("report", str(out), "--check")
    assert report.returncode == 1, report.stderr
    assert "never finished" in report.stdout and "Traceback" not in report.stderr


def test_a_corrupt_model_is_refused_with_the_fix_which_retrain_applies(
    errand_models: Path, tmp_path: Path
) -> None:
    models = tmp_path / "models"
    shutil.copytree(errand_models, models)
    victim = sorted(models.rglob("*.npz"))[0]
    victim.write_bytes(bytes(range(256)) * 8)
    result = bnet("run", str(ERRAND), "--models", str(models), "--out", str(tmp_path / "run"))
    assert result.returncode == 1
    assert f"{victim}: not a readable bnet posture model" in result.stderr
    assert "--retrain" in result.stderr and "pickle" not in result.stderr
    assert "Traceback" not in result.stderr
    retrained = bnet("train", str(ERRAND), "--models", str(models), "--retrain")
    assert retrained.returncode == 0, retrained.stderr
    assert victim.read_bytes()[:2] == b"PK"
    assert bnet("train", str(ERRAND), "--models", str(models)).returncode == 0
