"""Reparsing only the edited declarations gives the tree a whole parse gives, whatever the
text: every golden program, valid or not, and random edits of the paper's program."""

from __future__ import annotations

import random
from pathlib import Path

import pytest

from bnet.dsl.parser import ParseError, parse
from bnet.lsp.reparse import IncrementalParser, split

REPO = Path(__file__).resolve().parents[2]
PROGRAMS = sorted((REPO / "tests" / "golden").rglob("*.bnet")) + sorted(
    (REPO / "tasks").glob("*.bnet")
)
OFFICE = REPO / "tasks" / "office.bnet"


def outcome(parser, text: str) -> object:
    """The tree, or the error's position and message."""
    try:
        return parser(text, "file.bnet")
    except ParseError as error:
        return (error.span, error.message)


@pytest.mark.parametrize("path", PROGRAMS, ids=lambda path: path.name)
def test_a_whole_file_parses_as_dsl_parses_it(path: Path) -> None:
    text = path.read_text(encoding="utf-8")
    assert outcome(IncrementalParser(), text) == outcome(parse, text)
    assert "".join(chunk for _, chunk in split(text)) == text


def test_edits_reparse_only_what_changed_and_match_a_whole_parse() -> None:
    text = OFFICE.read_text(encoding="utf-8")
    parser = IncrementalParser()
    parser(text, "file.bnet")
    whole = parser.parsed_parts
    assert whole == len(split(text))
    # Within one line: one declaration parsed again.
    edited = text.replace("safe_distance: 0.45 m", "safe_distance: 0.46 m")
    assert outcome(parser, edited) == outcome(parse, edited)
    assert parser.parsed_parts == whole + 1
    chooser = random.Random(7)
    for _ in range(40):
        start = chooser.randrange(len(text))
        end = min(len(text), start + chooser.randrange(6))
        insert = chooser.choice(["", "x", " ", "\n", "}", "0.5 m", "task T9 {\n", "#"])
        edited = text[:start] + insert + text[end:]
        assert outcome(parser, edited) == outcome(parse, edited), (start, end, insert)
        assert outcome(parser, text) == outcome(parse, text)
