"""The LALR driver against lark: the stored tables are what lark makes of the grammar now,
and the driver builds the same tree as lark's own parse, or rejects what lark rejects.
"""

from __future__ import annotations

import random
import re
from pathlib import Path

import pytest

from bnet.dsl import lalr
from bnet.dsl.lark_frontend import parse_with_lark
from bnet.dsl.parser import ParseError, _driver, parse

REPO = Path(__file__).resolve().parents[2]
PROGRAMS = sorted(
    [
        *(REPO / "tasks").glob("*.bnet"),
        *(REPO / "dsl" / "stdlib").glob("*.bnet"),
        *(REPO / "tests" / "golden").rglob("*.bnet"),
    ]
)
TOKEN = re.compile(r"==>|=>|->|\w+|\S")


def test_stored_tables_are_the_grammars() -> None:
    fresh = lalr.tables_json(lalr.tables_from_grammar())
    stored = lalr.TABLES_FILE.read_text(encoding="utf-8")
    assert stored == fresh, "the grammar changed: run `python -m bnet.dsl.lalr`"


def _outcome(parser, text: str) -> tuple:
    try:
        return ("tree", parser(text))
    except ParseError as error:
        return ("error", type(error).__name__, error.message, error.span, error.hint)


def _driver_outcome(text: str) -> tuple:
    try:
        return _outcome(lambda text: _driver().parse(text), text)
    except lalr.Rejected:
        return ("rejected",)


@pytest.mark.parametrize("path", PROGRAMS, ids=lambda path: str(path.relative_to(REPO)))
def test_driver_builds_larks_tree(path: Path) -> None:
    text = path.read_text(encoding="utf-8")
    reference = _outcome(parse_with_lark, text)
    driven = _driver_outcome(text)
    # A tree, or too deep a nesting, which the tree builder reports in both.
    if reference[0] == "tree" or reference[1] == "NestingTooDeep":
        assert driven == reference
    else:
        assert driven == ("rejected",)
        assert reference in _parse_outcomes(text)


def _parse_outcomes(text: str) -> list[tuple]:
    """What `parse` makes of `text`: its tree, or each of its errors as `_outcome` shows
    one.  Besides lark's first error, `parse` reports those after it and unknown units."""
    try:
        return [("tree", parse(text).items)]
    except ParseError as failure:
        return [_outcome(_raiser(error), text) for error in failure.all_errors]


def _raiser(error: ParseError):
    def parser(text: str) -> tuple:
        raise error

    return parser


def _unknown_units_only(outcomes: list[tuple]) -> bool:
    return all(
        outcome[0] == "error" and outcome[2].startswith("unknown unit") for outcome in outcomes
    )


def _mutated(text: str, rng: random.Random) -> str:
    """One token deleted, duplicated or moved, or a stray character inserted."""
    spans = [match.span() for match in TOKEN.finditer(text)]
    start, end = rng.choice(spans)
    kind = rng.randrange(4)
    if kind == 0:
        return text[:start] + text[end:]
    if kind == 1:
        return text[:end] + " " + text[start:end] + text[end:]
    if kind == 2:
        other = rng.randrange(len(text))
        return text[:other] + text[start:end] + " " + text[other:]
    return text[:start] + rng.choice("{}()[]:,.=-<>+*/#@;'\"\n") + text[start:]


def test_parse_agrees_with_lark_on_edited_programs() -> None:
    """Whatever an edit leaves, `parse` gives lark's tree or lark's error."""
    rng = random.Random(2)
    sources = [path.read_text(encoding="utf-8") for path in PROGRAMS]
    for _ in range(150):
        text = _mutated(rng.choice(sources), rng)
        expected = _outcome(parse_with_lark, text)
        outcomes = _parse_outcomes(text)
        if expected[0] == "tree":
            # The grammar takes any name after a number for a unit; `parse` refuses those
            # it does not know.
            assert outcomes == [expected] or _unknown_units_only(outcomes), text
        else:
            assert expected in outcomes, text
