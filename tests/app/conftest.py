"""Short recorded runs of tests/e2e/errand.bnet, shared by the recording and view tests."""

from __future__ import annotations

import subprocess
import sys
from collections.abc import Callable
from pathlib import Path

import pytest

Bnet = Callable[..., subprocess.CompletedProcess[str]]

ERRAND = Path(__file__).parents[1] / "e2e" / "errand.bnet"


def bnet(*args: str, timeout: float = 600) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "bnet", *args], capture_output=True, text=True, timeout=timeout
    )


@pytest.fixture(scope="session")
def errand() -> Path:
    return ERRAND


@pytest.fixture(scope="session")
def run_bnet() -> Bnet:
    """`bnet ARGS...` in a subprocess."""
    return bnet


@pytest.fixture(scope="session")
def posture_models(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return tmp_path_factory.mktemp("models")


def _recorded_run(folder: Path, models: Path, level: str, until: str) -> Path:
    result = bnet("run", str(ERRAND), "--models", str(models), "--out", str(folder), "--quiet",
                  "--record", level, "--until", until)  # fmt: skip
    assert result.returncode == 0, result.stderr
    assert "Traceback" not in result.stderr
    return folder


@pytest.fixture(scope="session")
def full_run(posture_models: Path, tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The errand to its end (about 18 s of sim time), camera frames recorded."""
    return _recorded_run(tmp_path_factory.mktemp("runs") / "full", posture_models, "full", "60s")


@pytest.fixture(scope="session")
def light_run(posture_models: Path, tmp_path_factory: pytest.TempPathFactory) -> Path:
    return _recorded_run(tmp_path_factory.mktemp("runs") / "light", posture_models, "light", "8s")
