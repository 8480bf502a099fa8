"""`bnet sweep` end to end on a local Ray: two short errand runs on two workers, then the
same call again, which finds both done."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

PROGRAM = Path(__file__).with_name("errand.bnet")


def bnet(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "bnet", *args], capture_output=True, text=True, timeout=900
    )


@pytest.fixture(scope="module")
def sweep(errand_models: Path, tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("sweep") / "errand"
    result = bnet("sweep", str(PROGRAM), "--seeds", "1-2", "--workers", "2",
                  "--models", str(errand_models), "--out", str(out))  # fmt: skip
    assert result.returncode == 0, result.stderr
    assert "Traceback" not in result.stderr
    return out


def test_each_run_gets_its_folder_and_the_summary_aggregates_them(sweep: Path) -> None:
    for seed in (1, 2):
        folder = sweep / "runs" / f"errand-room-seed{seed}"
        for name in ("run.json", "trace.jsonl", "truth.jsonl", "score.json", "sweep-run.json"):
            assert (folder / name).is_file(), (folder, name)
        assert json.loads((folder / "run.json").read_text())["seed"] == seed
    summary = json.loads((sweep / "summary.json").read_text())
    assert [r["status"] for r in summary["runs"]] == ["passed", "passed"]
    assert [r["rows_differing"] for r in summary["runs"]] == [0, 0]
    group = summary["groups"]["errand / room"]
    assert (group["runs"], group["passed"], group["requests_recognised"]) == (2, 2, 2)
    assert all(r["real_time_factor"] > 0 for r in summary["runs"])
    assert (sweep / "summary.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "| errand / room | 2 | 2 |" in (sweep / "summary.md").read_text()


def test_the_same_call_again_skips_the_runs_already_done(sweep: Path, errand_models: Path) -> None:
    before = {p: p.stat().st_mtime_ns for p in (sweep / "runs").rglob("*") if p.is_file()}
    result = bnet("sweep", str(PROGRAM), "--seeds", "1-2", "--workers", "2",
                  "--models", str(errand_models), "--out", str(sweep))  # fmt: skip
    assert result.returncode == 0, result.stderr
    after = {p: p.stat().st_mtime_ns for p in (sweep / "runs").rglob("*") if p.is_file()}
    assert after == before
    summary = json.loads((sweep / "summary.json").read_text())
    assert [r["status"] for r in summary["runs"]] == ["passed", "passed"]
