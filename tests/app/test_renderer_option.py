"""`--renderer`: runs and training pick who draws the frames, and models are cached per renderer."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

from bnet.app.program import load_program
from bnet.app.training.models import CameraSetup, model_key

OFFICE = Path(__file__).parents[2] / "tasks" / "office.bnet"


def test_models_are_cached_per_renderer_and_raster_is_the_default() -> None:
    user = load_program(OFFICE).users[0]
    raster = model_key(user, "kneeling", CameraSetup(renderer="raster"))
    assert model_key(user, "kneeling", CameraSetup()) == raster
    assert model_key(user, "kneeling", CameraSetup(renderer="tiny")) != raster


def test_an_unknown_renderer_is_a_usage_error() -> None:
    result = subprocess.run(
        [sys.executable, "-m", "bnet", "run", str(OFFICE), "--renderer", "povray"],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert result.returncode == 2
    assert "invalid choice: 'povray'" in result.stderr and "Traceback" not in result.stderr
