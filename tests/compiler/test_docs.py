"""docs/language.md: every ```bnet example parses, and its code table lists every code."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from bnet.compiler import codes
from bnet.dsl.parser import ParseError, parse

DOC = (Path(__file__).resolve().parents[2] / "docs" / "language.md").read_text(encoding="utf-8")
EXAMPLES = re.findall(r"```bnet\n(.*?)```", DOC, re.S)


def test_the_reference_has_examples() -> None:
    assert len(EXAMPLES) >= 12


@pytest.mark.parametrize("example", EXAMPLES, ids=lambda text: text.split()[0])
def test_every_example_parses(example: str) -> None:
    try:
        parse(example, "docs/language.md")
    except ParseError as error:  # pragma: no cover - the message is the point
        pytest.fail(f"{error}\n{example}")


def test_the_code_table_lists_every_code_with_its_title() -> None:
    rows = dict(re.findall(r"^\| ([EW]\d{3}) \| ([^|]+?) \|", DOC, re.M))
    assert rows == {code: value.title for code, value in codes.ALL_CODES.items()}
