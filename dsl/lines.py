"""What a line of a .bnet file is, for every place that maps positions to lines.

A line ends at "\\n", "\\r\\n" or a lone "\\r", and nowhere else: form feed, vertical tab,
the information separators \\x1c-\\x1e, NEL (U+0085) and the Unicode line and paragraph
separators (U+2028, U+2029), all of which `str.splitlines` treats as line ends, are ordinary
characters here (whitespace or an error, as the grammar says).  The parser, the diagnostic
excerpt and `# bnet: allow` comments all count lines through this module, so a diagnostic's
line number and the line it shows are always the same line.
"""

from __future__ import annotations

import re

LINE_BREAK = re.compile(r"\r\n|\r|\n")
_LONE_CR = re.compile(r"\r(?!\n)")

# Characters that other tools take for line ends but bnet does not; shown as a space in an
# excerpt, so that the terminal does not break the quoted line or shift the underline.
NOT_LINE_BREAKS = "\x0b\x0c\x1c\x1d\x1e\x85\u2028\u2029"
_SHOWN_AS_SPACE = str.maketrans(dict.fromkeys(NOT_LINE_BREAKS, " "))


def split_lines(text: str) -> list[str]:
    """The lines of `text` without their ends; like `splitlines()`, a final line end does
    not start another line."""
    lines = LINE_BREAK.split(text)
    if len(lines) > 1 and lines[-1] == "":
        lines.pop()
    return lines


def line_count(text: str) -> int:
    """How many lines a position in `text` can be on: an empty last line counts, so that
    the end of a file that ends with a line break has a line of its own."""
    return len(LINE_BREAK.findall(text)) + 1


def with_newlines_only(text: str) -> str:
    """`text` with each lone "\\r" made "\\n": the same length, so every offset and column
    stays, for lexers that count only "\\n"."""
    return _LONE_CR.sub("\n", text) if "\r" in text else text


def printable(line: str) -> str:
    """One line as an excerpt shows it: tabs and the characters above one column each."""
    return line.expandtabs(1).translate(_SHOWN_AS_SPACE)


def line_starts(text: str) -> list[int]:
    """The offset at which each line begins."""
    return [0, *(match.end() for match in LINE_BREAK.finditer(text))]


def offset_of(starts: list[int], line: int, column: int) -> int:
    """The offset of a 1-based line and column, given `line_starts` of the text."""
    return starts[min(max(line, 1), len(starts)) - 1] + max(column, 1) - 1
