"""`bnet soak` end to end on a very short soak: the population's people, the closed loop, the
judge's score with the resident-memory figures; the same seed gives the same trace; bad
arguments are refused with one message."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

ERRAND = Path(__file__).with_name("errand.bnet")
DAY = """
scenario day "Ann on her own timing" {
    world room
    population {
        ann asks every 20 s
    }
}
"""
JUDGE_KEYS = (
    "requests_made", "requests_recognised", "misrecognised", "missed", "false_requests",
    "duplicates_ignored", "decision_errors", "tasks_completed", "tasks_failed",
    "tasks_unfinished", "latency_median_s", "latency_p95_s",
)  # fmt: skip
MEMORY_KEYS = ("rss_start_mb", "rss_end_mb", "rss_growth_mb", "rss_peak_mb", "memory_samples")


def bnet(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "bnet", *args], capture_output=True, text=True, timeout=600
    )


@pytest.fixture(scope="module")
def program(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("soak") / "errand_day.bnet"
    path.write_text(ERRAND.read_text(encoding="utf-8") + DAY, encoding="utf-8")
    return path


def soak(program: Path, models: Path, out: Path) -> subprocess.CompletedProcess[str]:
    return bnet("soak", str(program), "--world", "room", "--hours", "0.01", "--seed", "0",
                "--models", str(models), "--out", str(out), "--quiet")  # fmt: skip


def test_a_short_soak_is_run_judged_and_measured(program, errand_models, tmp_path) -> None:
    first = soak(program, errand_models, tmp_path / "a")
    assert first.returncode == 0, first.stderr
    assert "Traceback" not in first.stderr
    assert "resident memory:" in first.stderr
    folder = tmp_path / "a"
    run = json.loads((folder / "run.json").read_text())
    assert run["status"] == "complete" and run["scenario"] == "day" and run["until"] == 36.0
    score = json.loads((folder / "score.json").read_text())
    assert set(JUDGE_KEYS + MEMORY_KEYS) <= score.keys()
    assert score["requests_made"] >= 1  # ann asked, on her own timing
    assert score["memory_samples"] >= 3 and 10.0 < score["rss_start_mb"] < 10_000.0
    assert score["rss_growth_mb"] == pytest.approx(score["rss_end_mb"] - score["rss_start_mb"])
    assert "## Resident memory" in (folder / "score.md").read_text()
    memory = json.loads((folder / "memory.json").read_text())
    assert len(memory["samples"]) == score["memory_samples"]
    # Re-judging the folder keeps the memory figures in the score.
    assert bnet("judge", str(folder)).returncode == 0
    assert set(MEMORY_KEYS) <= json.loads((folder / "score.json").read_text()).keys()
    # The same file, scenario and seed: the same trace, byte for byte.
    second = soak(program, errand_models, tmp_path / "b")
    assert second.returncode == 0, second.stderr
    assert (tmp_path / "b" / "trace.jsonl").read_bytes() == (folder / "trace.jsonl").read_bytes()
    # The folder holds results: never overwritten.
    again = soak(program, errand_models, folder)
    assert again.returncode == 1 and "Traceback" not in again.stderr
    assert "not empty" in again.stderr


@pytest.mark.parametrize(
    ("args", "said"),
    [
        (["--world", "room", "--hours", "0"], "above 0"),
        (["--world", "room", "--hours", "soon"], "not a number of hours"),
        (["--world", "room", "--hours", "nan"], "above 0"),
        (["--world", "attic", "--hours", "1"], "no world 'attic'"),
        (["--hours", "1"], "--world"),
        (["--world", "room", "--hours", "1", "--seed", "-1"], "not a seed"),
    ],
)
def test_bad_arguments_are_refused_in_one_message(program, args, said) -> None:
    result = bnet("soak", str(program), *args)
    assert result.returncode == 2, result.stderr
    assert said in result.stderr and "Traceback" not in result.stderr
