"""Printing diagnostics the same way for every command that compiles."""

from __future__ import annotations

import argparse
import sys
from typing import TYPE_CHECKING, TextIO

if TYPE_CHECKING:
    from bnet.compiler import CompileResult


def add_format_option(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--format",
        choices=("text", "json"),
        default="text",
        help="text: source excerpts for people (default); json: records for editors and CI",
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
