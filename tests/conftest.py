"""Options and fixtures shared by every test folder.

`pytest --update-golden` rewrites the expected files under tests/golden/ from the compiler's
current output instead of comparing with them (see tests/compiler/test_golden.py).
"""

from __future__ import annotations

import pytest


def pytest_addoption(parser: pytest.Parser) -> None:
    parser.addoption(
        "--update-golden",
        action="store_true",
        default=False,
        help="rewrite the expected files of tests/golden/ instead of comparing with them",
    )


@pytest.fixture
def update_golden(request: pytest.FixtureRequest) -> bool:
    """Whether golden tests should write their expected files rather than check them."""
    return bool(request.config.getoption("--update-golden"))
