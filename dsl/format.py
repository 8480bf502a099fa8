"""The canonical layout of .bnet source, as `bnet fmt` writes it.

    format_source(text) -> str

A pretty printer over the token stream (format_tokens.py), never over the syntax tree, so
that every comment stays where it was written.  Where lines break is the writer's choice and
is kept (except in `from M import ...` lists, which are refilled); everything else is
recomputed from the tokens alone:

- indentation: four spaces for each earlier line that left a bracket (`{`, `(` or `[`) open; a
  line that continues a statement without a bracket of its own hangs eight spaces deeper, and
  an import list continues under its first name;
- spacing: one space between tokens, none inside brackets, before `,` `:` `)` `]`, around
  `.`, before a call's `(` or after a unary `-`; a quantity's number and unit one space apart;
- alignment: consecutive one-line statements of a kind line up their columns (a behavior's
  `=`, a BAC row's weights, a world element's position and properties, an expected row's
  arrow, a population's verbs and `every`s), and trailing comments on consecutive lines
  line up two spaces after the longest;
- blank lines: none after `{` or before `}`, at most one anywhere, and exactly one between
  top-level declarations, except between one-line declarations of one kind (behaviors,
  targets, one-line tasks), which may stay together as the writer grouped them.

The output depends only on the tokens and on where lines break, so formatting is idempotent,
and `check_same_tokens` confirms that a layout changed nothing but whitespace.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from itertools import pairwise

from bnet.dsl.format_tokens import COMMENT, Lexeme, TokenStream, lex

INDENT = 4
HANGING_INDENT = 8
WIDTH = 100
COMMENT_GAP = 2

_OPENERS = frozenset("{([")
_CLOSERS = frozenset("})]")


class LayoutChangedTokens(Exception):
    """The layout would change more than whitespace: a bug in the formatter, never written."""


@dataclass
class _Row:
    """One output line: its code lexemes and its comment, if any."""

    code: list[Lexeme]
    comment: Lexeme | None
    blank_before: int
    indent: int | None = None
    text: str = ""
    cells: list[str] = field(default_factory=list)
    cell_key: tuple[object, ...] | None = None


def format_source(text: str) -> str:
    """`text` (syntactically valid bnet) in the canonical layout."""
    stream = lex(text)
    rows = _rows(stream.lexemes)
    rows = _refill_imports(rows)
    _indent(rows)
    for row in rows:
        row.text = _join(row.code)
    _align_columns(rows)
    _blank_lines(rows, stream)
    return _assemble(rows)


def check_same_tokens(original: str, formatted: str) -> None:
    """Raise LayoutChangedTokens unless both texts are the same tokens and comments."""
    before = [lexeme.comparable for lexeme in lex(original).lexemes]
    after = [lexeme.comparable for lexeme in lex(formatted).lexemes]
    if before != after:
        index = next(
            (i for i, pair in enumerate(zip(before, after, strict=False)) if pair[0] != pair[1]),
            min(len(before), len(after)),
        )
        raise LayoutChangedTokens(f"token {index + 1} would change")


# ---------------------------------------------------------------------------- rows


def _rows(lexemes: list[Lexeme]) -> list[_Row]:
    rows: list[_Row] = []
    line = 0
    for lexeme in lexemes:
        if not rows or lexeme.line != line or rows[-1].comment is not None:
            rows.append(_Row([], None, max(lexeme.line - line - 1, 0) if rows else 0))
            line = lexeme.line
        if lexeme.type == COMMENT:
            rows[-1].comment = lexeme
        else:
            rows[-1].code.append(lexeme)
    return rows


def _refill_imports(rows: list[_Row]) -> list[_Row]:
    """Each `from M import a, b, ...` list filled up to the width, continued under `a`.

    A list with a comment on any of its lines, or under a `# bnet: allow` line, keeps its
    lines: which names share a line with a comment is the writer's choice (and decides what
    an allow comment silences)."""
    result: list[_Row] = []
    index = 0
    while index < len(rows):
        row = rows[index]
        last = _import_rows_end(rows, index)
        if last is None:
            result.append(row)
            index += 1
            continue
        lexemes = [lexeme for part in rows[index : last + 1] for lexeme in part.code]
        result += _filled(lexemes, row.blank_before)
        index = last + 1
    return result


def _import_rows_end(rows: list[_Row], index: int) -> int | None:
    """The last row of the refillable import list that row `index` starts, if it does."""
    first = rows[index].code[0] if rows[index].code else None
    if first is None or first.starts != "import_names":
        return None
    above = rows[index - 1] if index else None
    if above is not None and not above.code and above.comment and "bnet:" in above.comment.text:
        return None
    last = index
    while True:
        if rows[last].comment is not None or rows[last].code[0].starts not in (
            None,
            "import_names",
        ):
            return None
        if rows[last].code[-1].end >= first.statement_end:
            return last if rows[last].code[-1].end == first.statement_end else None
        last += 1
        if last == len(rows) or not rows[last].code:
            return None


def _filled(lexemes: list[Lexeme], blank_before: int) -> list[_Row]:
    keyword = next(index for index, lexeme in enumerate(lexemes) if lexeme.text == "import")
    head = lexemes[: keyword + 1]
    names = lexemes[keyword + 1 :]
    column = len(_join(head)) + 1
    rows = [_Row(list(head), None, blank_before, indent=0)]
    width = column - 1
    # A name and its comma are one unit: a line never starts with a comma.
    units: list[list[Lexeme]] = []
    for lexeme in names:
        if lexeme.text == "," and units:
            units[-1].append(lexeme)
        else:
            units.append([lexeme])
    for position, unit in enumerate(units):
        unit_width = len(_join(unit))
        if position > 0 and width + 1 + unit_width > WIDTH:
            rows.append(_Row([], None, 0, indent=column))
            width = column - 1
        rows[-1].code += unit
        width += 1 + unit_width
    return rows


# ---------------------------------------------------------------------------- spacing


def _space_between(left: Lexeme, right: Lexeme) -> bool:
    if left.unary:
        # `- -x` must not become `--x`, which reads as one token.
        return right.text.startswith("-")
    if left.text in ("(", "[", "."):
        return False
    if right.text in (")", "]", ",", ":", ".") or right.call_paren:
        return False
    return not (left.text == "{" and right.text == "}")


def _join(lexemes: list[Lexeme]) -> str:
    parts: list[str] = []
    for index, lexeme in enumerate(lexemes):
        if index and _space_between(lexemes[index - 1], lexeme):
            parts.append(" ")
        parts.append(lexeme.text)
    return "".join(parts)


# ---------------------------------------------------------------------------- indentation


def _indent(rows: list[_Row]) -> None:
    """One level per earlier line that left a bracket open (however many it opened); a line
    that continues a statement without a bracket of its own hangs deeper."""
    opened_on: list[int] = []  # for each bracket still open, the row that opened it
    statement_row = 0
    for index, row in enumerate(rows):
        if not row.code:
            continue
        first = row.code[0]
        leading = next(
            (i for i, lexeme in enumerate(row.code) if lexeme.text not in _CLOSERS), len(row.code)
        )
        still_open = opened_on[: len(opened_on) - leading]
        if row.indent is None:
            row.indent = _code_indent(first, still_open, statement_row, leading > 0)
        if first.starts is not None:
            statement_row = index
        for lexeme in row.code:
            if lexeme.text in _OPENERS:
                opened_on.append(index)
            elif lexeme.text in _CLOSERS:
                opened_on.pop()
    # A comment line belongs with the code under it, unless that code closes the block.
    following = 0
    for row in reversed(rows):
        if row.code:
            assert row.indent is not None
            following = row.indent + INDENT if row.code[0].text == "}" else row.indent
        else:
            row.indent = following


def _code_indent(first: Lexeme, still_open: list[int], statement_row: int, closes: bool) -> int:
    level = INDENT * len(set(still_open))
    if first.starts is not None or closes:
        return level
    if first.import_column is not None:
        return first.import_column
    if not still_open or still_open[-1] < statement_row:
        return level + HANGING_INDENT  # no bracket of its own: the statement goes on
    return level


# ---------------------------------------------------------------------------- alignment


def _cells(row: _Row) -> tuple[tuple[object, ...], list[str]] | None:
    """A one-statement row cut where its columns begin, with what it aligns with."""
    first = row.code[0] if row.code else None
    if first is None or not first.columns or row.code[-1].end != first.statement_end:
        return None
    cuts = [0]
    for index, lexeme in enumerate(row.code):
        if lexeme.start in first.columns:
            cuts.append(index)
    cuts.append(len(row.code))
    cells = [_join(row.code[a:b]) for a, b in pairwise(cuts) if a < b]
    kind: tuple[object, ...] = (first.starts, len(cells), row.indent)
    if first.starts == "world_element":
        kind += (first.text,)
    return kind, cells


def _align_columns(rows: list[_Row]) -> None:
    group: list[_Row] = []
    for row in [*rows, None]:
        if row is not None and not row.code and row.blank_before == 0:
            continue  # comment lines do not part a group
        shape = None if row is None else _cells(row)
        if row is not None and shape is not None:
            row.cell_key, row.cells = shape
            if not group or (group[0].cell_key == row.cell_key and row.blank_before == 0):
                group.append(row)
                continue
        _align(group)
        group = [row] if row is not None and shape is not None else []


def _align(group: list[_Row]) -> None:
    if len(group) < 2:
        return
    widths = [max(len(row.cells[i]) for row in group) for i in range(len(group[0].cells))]
    for row in group:
        padded = [cell.ljust(width) for cell, width in zip(row.cells[:-1], widths, strict=False)]
        row.text = " ".join([*padded, row.cells[-1]])


# ---------------------------------------------------------------------------- blank lines


def _item_kind(stream: TokenStream, index: int) -> str:
    kind = stream.items[index].kind
    return "import" if kind in ("import_module", "import_names") else kind


def _blank_lines(rows: list[_Row], stream: TokenStream) -> None:
    item_rows: dict[int, int] = {}
    for row in rows:
        for item in {lexeme.top_level_item for lexeme in row.code}:
            item_rows[item] = item_rows.get(item, 0) + 1
    for index, row in enumerate(rows):
        if index == 0:
            row.blank_before = 0
            continue
        before = rows[index - 1]
        opens = bool(before.code) and before.code[-1].text == "{"
        closes = bool(row.code) and row.code[0].text == "}"
        row.blank_before = 0 if opens or closes else min(row.blank_before, 1)
        ends_item = bool(before.code) and before.code[-1].end == _item_end(stream, before)
        if ends_item:
            previous = before.code[-1].top_level_item
            following = _next_item(rows, index)
            if following is not None and not _grouped(stream, item_rows, previous, following):
                row.blank_before = 1


def _item_end(stream: TokenStream, row: _Row) -> int:
    item = row.code[-1].top_level_item
    return stream.items[item].end if item >= 0 else -1


def _next_item(rows: list[_Row], index: int) -> int | None:
    for row in rows[index:]:
        if row.code:
            return row.code[0].top_level_item
    return None


def _grouped(stream: TokenStream, item_rows: dict[int, int], first: int, second: int) -> bool:
    kind = _item_kind(stream, first)
    return (
        kind == _item_kind(stream, second)
        and item_rows.get(first) == 1
        and item_rows.get(second) == 1
    )


# ---------------------------------------------------------------------------- output


def _assemble(rows: list[_Row]) -> str:
    lines: list[str] = []
    trailing: list[str | None] = []
    for row in rows:
        lines += [""] * row.blank_before
        trailing += [None] * row.blank_before
        pad = " " * (row.indent or 0)
        comment = None if row.comment is None else row.comment.text
        lines.append(pad + row.text if row.code else pad + (comment or ""))
        trailing.append(comment if row.code else None)
    start = 0
    while start < len(lines):
        end = start
        while end < len(lines) and trailing[end] is not None:
            end += 1
        if end > start:
            column = max(len(line) for line in lines[start:end]) + COMMENT_GAP
            for index in range(start, end):
                lines[index] = lines[index].ljust(column) + str(trailing[index])
        start = end + 1
    return "\n".join(lines) + "\n" if lines else ""
