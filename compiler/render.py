"""Diagnostics for people (rustc-style source excerpts) and for tools (JSON)."""

from __future__ import annotations

import json
from collections.abc import Callable, Sequence

from bnet.compiler.diagnostics import Diagnostic, Location
from bnet.dsl.lines import printable, split_lines

SourceLookup = Callable[[str], str | None]


def _excerpt(location: Location, label: str, source: str | None, gutter: int) -> list[str]:
    if source is None:
        return []
    lines = split_lines(source)
    span = location.span
    if not 1 <= span.line <= len(lines):
        return []
    text = printable(lines[span.line - 1])
    start = max(span.column, 1)
    end = span.end_column if span.end_line == span.line else len(text) + 1
    width = max(end - start, 1)
    pad = " " * gutter
    underline = " " * (start - 1) + "^" * width + (f" {label}" if label else "")
    return [f"{pad} |", f"{span.line:>{gutter}} | {text}", f"{pad} | {underline}"]


def render_text(diagnostics: Sequence[Diagnostic], sources: SourceLookup) -> str:
    """Each diagnostic as `file:line:col: error[CODE]: message`, its source, notes and hints."""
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
        lines += _excerpt(where, "", sources(where.path), gutter)
        for related in diagnostic.related:
            place = related.location
            lines.append(
                f"{' ' * gutter} = note: {related.label} "
                f"({place.path}:{place.span.line}:{place.span.column})"
            )
            lines += _excerpt(place, "", sources(place.path), gutter)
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
