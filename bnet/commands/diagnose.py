"""Printing diagnostics the same way for every command that compiles, and for CI: SARIF 2.1.0
for code-scanning tools, GitHub workflow commands for annotations on a pull request."""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any, TextIO
from urllib.parse import quote

if TYPE_CHECKING:
    from bnet.compiler.diagnostics import Diagnostic, Location
    from bnet.compiler.pipeline import CompileResult

SARIF_SCHEMA = "https://json.schemastore.org/sarif-2.1.0.json"
CI_FORMATS = ("sarif", "github")


def add_format_option(parser: argparse.ArgumentParser, *, ci_formats: bool = False) -> None:
    choices = ("text", "json", *CI_FORMATS) if ci_formats else ("text", "json")
    ci_help = "; sarif: SARIF 2.1.0 for code scanning; github: workflow annotations"
    parser.add_argument(
        "--format",
        choices=choices,
        default="text",
        help="text: source excerpts for people (default); json: records for editors and CI"
        + (ci_help if ci_formats else ""),
    )


def print_diagnostics(
    result: CompileResult, output_format: str, *, stream: TextIO | None = None
) -> None:
    from bnet.compiler.render import render_json, render_text, summary

    stream = stream or sys.stderr
    if output_format == "json":
        sys.stdout.write(render_json(result.diagnostics))
        return
    if result.diagnostics:
        stream.write(render_text(result.diagnostics, result.source_of))
        stream.write(f"\n{summary(result.diagnostics)}\n")


# ---------------------------------------------------------------------------- SARIF


def render_sarif(diagnostics: Sequence[Diagnostic]) -> str:
    """One SARIF 2.1.0 log: a rule per diagnostic code, a result per diagnostic."""
    from bnet import __version__
    from bnet.compiler.codes import ALL_CODES
    from bnet.compiler.explanations import explanation

    rule_index = {code: index for index, code in enumerate(ALL_CODES)}
    rules = []
    for code, value in ALL_CODES.items():
        explained = explanation(code)
        rule: dict[str, Any] = {
            "id": code,
            "shortDescription": {"text": value.title},
            "defaultConfiguration": {"level": value.severity.value},
            "help": {"text": f"See `bnet explain {code}`."},
        }
        if explained is not None:
            rule["fullDescription"] = {"text": explained.summary}
            rule["help"] = {"text": f"{explained.summary} See `bnet explain {code}`."}
        rules.append(rule)
    results = [_sarif_result(item, rule_index[item.code.code]) for item in diagnostics]
    log = {
        "$schema": SARIF_SCHEMA,
        "version": "2.1.0",
        "runs": [
            {
                "tool": {
                    "driver": {
                        "name": "bnet",
                        "version": __version__,
                        "semanticVersion": __version__,
                        "rules": rules,
                    }
                },
                "columnKind": "unicodeCodePoints",
                "results": results,
            }
        ],
    }
    return json.dumps(log, indent=2) + "\n"


def _sarif_result(item: Diagnostic, rule_index: int) -> dict[str, Any]:
    result: dict[str, Any] = {
        "ruleId": item.code.code,
        "ruleIndex": rule_index,
        "level": item.severity.value,
        "message": {"text": _full_message(item)},
        "locations": [{"physicalLocation": _physical_location(item.location)}],
    }
    if item.related:
        result["relatedLocations"] = [
            {
                "id": number,
                "physicalLocation": _physical_location(related.location),
                "message": {"text": related.label},
            }
            for number, related in enumerate(item.related)
        ]
    return result


def _full_message(item: Diagnostic) -> str:
    """The message, then its notes and hint on lines of their own, as the text output has."""
    notes = [f"note: {note}" for note in item.notes]
    return "\n".join([item.message, *notes, *([f"help: {item.hint}"] if item.hint else [])])


def _physical_location(location: Location) -> dict[str, Any]:
    span = location.span
    # SARIF's end column is the one after the region, as the span's is; an empty span (the
    # end of a file) is widened to one character so that viewers show where it is.
    empty = (span.end_line, span.end_column) <= (span.line, span.column)
    return {
        "artifactLocation": {"uri": _uri(location.path)},
        "region": {
            "startLine": span.line,
            "startColumn": span.column,
            "endLine": span.line if empty else span.end_line,
            "endColumn": span.column + 1 if empty else span.end_column,
        },
    }


def _uri(path: str) -> str:
    """A relative path stays relative (code scanning resolves it against the checkout)."""
    if path.startswith("<"):
        return quote(path.strip("<>"))
    candidate = Path(path)
    return candidate.as_uri() if candidate.is_absolute() else quote(candidate.as_posix())


# ---------------------------------------------------------------------------- GitHub


def render_github(diagnostics: Sequence[Diagnostic]) -> str:
    """`::error file=…,line=…,col=…,endLine=…,endColumn=…,title=CODE::message` per diagnostic,
    which a GitHub Actions log turns into annotations on the lines."""
    lines = []
    for item in diagnostics:
        span = item.location.span
        properties = {
            "file": item.location.path,
            "line": span.line,
            "col": span.column,
            "endLine": span.end_line,
            "endColumn": span.end_column,
            "title": item.code.code,
        }
        fields = ",".join(
            f"{key}={_escape_property(str(value))}" for key, value in properties.items()
        )
        lines.append(f"::{item.severity.value} {fields}::{_escape_data(_full_message(item))}")
    return "".join(line + "\n" for line in lines)


def _escape_data(text: str) -> str:
    return text.replace("%", "%25").replace("\r", "%0D").replace("\n", "%0A")


def _escape_property(text: str) -> str:
    return _escape_data(text).replace(":", "%3A").replace(",", "%2C")
