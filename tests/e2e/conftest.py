"""Fixtures the end-to-end tests share."""

from __future__ import annotations

from pathlib import Path

import pytest


@pytest.fixture(scope="session")
def errand_models(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """One posture-model cache for every test that runs tests/e2e/errand.bnet: the first
    such run trains the models (about a minute), the others reuse them."""
    return tmp_path_factory.mktemp("errand-models")
