"""Fixtures the end-to-end tests share: the short errand's posture models, trained once per
session (about a minute) and read by every test that runs it."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

ERRAND = Path(__file__).with_name("errand.bnet")


@pytest.fixture(scope="session")
def errand_models(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A model cache holding every posture model errand.bnet needs.  Tests must not change
    it; one that damages models works on a copy."""
    folder = tmp_path_factory.mktemp("errand-models")
    result = subprocess.run(
        [sys.executable, "-m", "bnet", "train", str(ERRAND), "--models", str(folder)],
        capture_output=True,
        text=True,
        timeout=900,
    )
    assert result.returncode == 0, result.stderr
    assert "Traceback" not in result.stderr
    return folder
