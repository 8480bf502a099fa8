"""The one place where bnet's positions meet the protocol's.

bnet spans are 1-based lines and columns counted in characters; LSP positions are 0-based
lines and columns counted in UTF-16 code units, so a character outside the Basic
Multilingual Plane (an emoji in a comment or a title) counts two.
"""

from __future__ import annotations

from lsprotocol import types as lsp

from bnet.dsl.syntax import Span


class Lines:
    """A text's lines, for converting positions within it."""

    def __init__(self, text: str) -> None:
        self.lines = text.split("\n")

    def line(self, number: int) -> str:
        """The 1-based line `number`, empty past the end."""
        return self.lines[number - 1] if 1 <= number <= len(self.lines) else ""

    def to_position(self, line: int, column: int) -> lsp.Position:
        text = self.line(line)
        prefix = text[: max(column - 1, 0)]
        return lsp.Position(line=max(line - 1, 0), character=_utf16_length(prefix))

    def to_range(self, span: Span) -> lsp.Range:
        return lsp.Range(
            start=self.to_position(span.line, span.column),
            end=self.to_position(span.end_line, span.end_column),
        )

    def from_position(self, position: lsp.Position) -> tuple[int, int]:
        """The 1-based line and character column of a protocol position."""
        text = self.line(position.line + 1)
        units = 0
        for index, character in enumerate(text):
            if units >= position.character:
                return position.line + 1, index + 1
            units += 2 if ord(character) > 0xFFFF else 1
        return position.line + 1, len(text) + 1

    def text_of(self, span: Span) -> str:
        """The source text a single-line span covers ('' for one over several lines)."""
        if span.line != span.end_line:
            return ""
        return self.line(span.line)[span.column - 1 : span.end_column - 1]


def _utf16_length(text: str) -> int:
    return len(text.encode("utf-16-le")) // 2
