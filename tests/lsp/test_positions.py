"""bnet's 1-based character positions and the protocol's 0-based UTF-16 ones, both ways."""

from __future__ import annotations

from lsprotocol import types as lsp

from bnet.dsl.syntax import Span
from bnet.lsp.positions import Lines

TEXT = 'task T0 "é😀x" {\n    idle\n}'


def test_a_span_after_astral_characters_counts_two_units_for_each() -> None:
    lines = Lines(TEXT)
    x_column = TEXT.index("x") + 1  # 1-based, in characters
    converted = lines.to_range(Span(1, x_column, 1, x_column + 1))
    assert converted.start == lsp.Position(line=0, character=x_column - 1 + 1)
    assert converted.end.character == converted.start.character + 1


def test_positions_round_trip_on_every_character() -> None:
    lines = Lines(TEXT)
    for number, line in enumerate(TEXT.split("\n"), start=1):
        for column in range(1, len(line) + 2):
            position = lines.to_position(number, column)
            assert lines.from_position(position) == (number, column)


def test_positions_past_the_end_are_clamped() -> None:
    lines = Lines(TEXT)
    assert lines.from_position(lsp.Position(line=1, character=99)) == (2, len("    idle") + 1)
    assert lines.from_position(lsp.Position(line=7, character=0)) == (8, 1)
    assert lines.text_of(Span(2, 5, 2, 9)) == "idle"
