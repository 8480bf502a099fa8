"""Diagnostics for people (rustc-style source excerpts) and for tools (JSON)."""

from __future__ import annotations

import json
from collections.abc import Callable, Sequence

from bnet.compiler.diagnostics import Diagnostic, Location
from bnet.dsl.lines import printable, split_lines

SourceLookup = Callable[[str], str | None]


# A longer line is shown as this many columns around the place, with "..." for the rest.
EXCERPT_WIDTH = 160


def _excerpt(location: Location, label: str, lines: list[str] | None, gutter: int) -> list[str]:
    if lines is None:
        return []
    span = location.span
    if not 1 <= span.line <= len(lines):
        return []
    line = lines[span.line - 1]
    start = max(span.column, 1)
    end = span.end_column if span.end_line == span.line else len(line) + 1
    first = 0
    if len(line) > EXCERPT_WIDTH:
        first = max(0, min(start - 1 - EXCERPT_WIDTH // 4, len(line) - EXCERPT_WIDTH))
        line = line[first : first + EXCERPT_WIDTH]
        start, end = start - first, min(end - first, EXCERPT_WIDTH + 1)
    text = printable(line)
    if first:
        text, start, end = "..." + text, start + 3, end + 3
    if first + EXCERPT_WIDTH < len(lines[span.line - 1]):
        text += "..."
    width = max(end - start, 1)
    pad = " " * gutter
    underline = " " * (start - 1) + "^" * width + (f" {label}" if label else "")
    return [f"{pad} |", f"{span.line:>{gutter}} | {text}", f"{pad} | {underline}"]


def render_text(diagnostics: Sequence[Diagnostic], sources: SourceLookup) -> str:
    """Each diagnostic as `file:line:col: error[CODE]: message`, its source, notes and hints."""
    split: dict[str, list[str] | None] = {}  # each source split once, however many diagnostics

    def lines_of(path: str) -> list[str] | None:
        if path not in split:
            source = sources(path)
            split[path] = None if source is None else split_lines(source)
        return split[path]

    blocks = []
    for diagnostic in diagnostics:
        where = diagnostic.location
        gutter = len(
            str(max([where.span.line] + [rel.location.span.line for rel in diagnostic.related]))
        )
        lines = [
            f"{where.path}:{where.span.line}:{where.span.column}: "
            f"{diagnostic.severity.value}[{diagnostic.code.code}]: {diagnostic.message}"
        ]
        lines += _excerpt(where, "", lines_of(where.path), gutter)
        for related in diagnostic.related:
            place = related.location
            lines.append(
                f"{' ' * gutter} = note: {related.label} "
                f"({place.path}:{place.span.line}:{place.span.column})"
            )
            lines += _excerpt(place, "", lines_of(place.path), gutter)
        lines += [f"{' ' * gutter} = note: {note}" for note in diagnostic.notes]
        if diagnostic.hint:
            lines.append(f"{' ' * gutter} = help: {diagnostic.hint}")
        blocks.append("\n".join(lines))
    return "\n\n".join(blocks) + ("\n" if blocks else "")


def summary(diagnostics: Sequence[Diagnostic]) -> str:
    errors = sum(1 for item in diagnostics if item.severity.value == "error")
    warnings = len(diagnostics) - errors
    parts = []
    if errors:
        parts.append(f"{errors} error{'s' * (errors != 1)}")
    if warnings:
        parts.append(f"{warnings} warning{'s' * (warnings != 1)}")
    return ", ".join(parts) if parts else "no problems"


def _location_json(location: Location) -> dict:
    span = location.span
    return {
        "file": location.path,
        "line": span.line,
        "column": span.column,
        "end_line": span.end_line,
        "end_column": span.end_column,
    }


def render_json(diagnostics: Sequence[Diagnostic]) -> str:
    """One JSON document: a list of diagnostics for editors and CI."""
    records = [
        {
            "severity": item.severity.value,
            "code": item.code.code,
            "title": item.code.title,
            "message": item.message,
            **_location_json(item.location),
            "related": [
                {"label": rel.label, **_location_json(rel.location)} for rel in item.related
            ],
            "notes": list(item.notes),
            "hint": item.hint,
        }
        for item in diagnostics
    ]
    return json.dumps(records, indent=2) + "\n"
