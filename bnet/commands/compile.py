"""`bnet compile FILE [-o OUT] [--emit ir|schema|dot]`: the IR, its JSON Schema, or a graph."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from bnet.commands.diagnose import add_format_option, print_diagnostics
from bnet.common.errors import BnetError, UsageError


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "compile",
        help="compile a .bnet file into its runtime graph (IR)",
        description="Compile a .bnet file. Exit codes: 0 compiled, 1 errors, 2 usage.",
    )
    parser.add_argument("file", nargs="?", help="the .bnet file (not needed for --emit schema)")
    parser.add_argument("-o", "--output", help="write here instead of standard output")
    parser.add_argument(
        "--emit",
        choices=("ir", "schema", "dot"),
        default="ir",
        help="ir: the program as JSON (default); schema: the IR's JSON Schema; "
        "dot: a Graphviz view of the behavior networks",
    )
    parser.add_argument(
        "--force", action="store_true", help="overwrite OUT even if it is not a bnet IR file"
    )
    add_format_option(parser)
    parser.set_defaults(handler=run)


def run(args: argparse.Namespace) -> int:
    from bnet import ir
    from bnet.compiler import compile_file

    if args.emit == "schema":
        return _write(ir.json_schema(), args)
    if args.file is None:
        raise UsageError("bnet compile needs a .bnet file (only --emit schema works without one)")
    result = compile_file(args.file)
    if result.program is None:
        print_diagnostics(result, args.format)
        return 1
    if args.emit == "dot":
        from bnet.compiler.emit_dot import emit_dot

        return _write(emit_dot(result.program), args)
    return _write(ir.dump_json(result.program), args)


def _write(text: str, args: argparse.Namespace) -> int:
    if args.output is None:
        sys.stdout.write(text)
        return 0
    path = Path(args.output)
    if path.exists() and not args.force and not _is_generated(path, args.emit):
        raise BnetError(
            "refusing to overwrite a file that bnet did not write",
            path=path,
            hint="choose another output path, or pass --force to replace it",
        )
    try:
        path.write_text(text, encoding="utf-8")
    except OSError as error:
        raise BnetError(f"cannot write the output: {error.strerror}", path=path) from None
    return 0


def _is_generated(path: Path, emit: str) -> bool:
    """Whether an existing file looks like an earlier output of the same kind."""
    try:
        head = path.read_text(encoding="utf-8")[:4096]
    except (OSError, UnicodeDecodeError):
        return False
    if emit == "dot":
        return head.startswith("digraph bnet {")
    try:
        document = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError):
        return False
    if emit == "schema":
        return isinstance(document, dict) and document.get("title") == "Program"
    return isinstance(document, dict) and "schema_version" in document
