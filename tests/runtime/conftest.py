"""Fixtures for the runtime tests; the IR builders live in runtime_builders.py."""

from __future__ import annotations

import pytest
from runtime_builders import office_program

from bnet import ir


@pytest.fixture(scope="session")
def office() -> ir.Program:
    """tasks/office.bnet's IR, built by hand (frozen, so one per session is safe)."""
    return office_program()
