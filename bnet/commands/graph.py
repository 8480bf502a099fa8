"""`bnet graph FILE -o graph.svg`: the program's tasks, users and fusion tables drawn by
Graphviz (the text it draws is `bnet compile FILE --emit dot`)."""

from __future__ import annotations

import argparse
import shutil
import subprocess
import sys
from pathlib import Path

from bnet.commands.diagnose import add_format_option, print_diagnostics
from bnet.common.errors import BnetError, UsageError

FORMATS = ("svg", "png", "pdf")
INSTALL_HINT = (
    "install Graphviz (Debian/Ubuntu: apt-get install graphviz; macOS: brew install graphviz; "
    "Windows: winget install graphviz), or write the dot text with "
    "`bnet compile FILE --emit dot` and draw it elsewhere"
)


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "graph",
        help="draw a program's tasks, users and fusion tables with Graphviz",
        description="Compile FILE and draw it with Graphviz's dot: the users and their "
        "posture bindings, the tasks T0 ... Tn with their steps and links, and each fusion "
        "primitive's behaviors, preconditions, BAC table and goal. The format follows the "
        "output's suffix (.svg, .png or .pdf). Exit codes: 0 drawn, 1 errors in FILE or no "
        "Graphviz, 2 usage.",
    )
    parser.add_argument("file", help="the .bnet program")
    parser.add_argument(
        "-o", "--output", type=Path, default=Path("graph.svg"), help="the picture (graph.svg)"
    )
    parser.add_argument("--force", action="store_true", help="overwrite OUTPUT if it exists")
    add_format_option(parser)
    parser.set_defaults(handler=run)


def run(args: argparse.Namespace) -> int:
    from bnet.compiler import compile_file
    from bnet.compiler.emit_dot import emit_dot

    kind = args.output.suffix.lstrip(".").lower()
    if kind not in FORMATS:
        raise UsageError(
            f"cannot tell the picture's format from '{args.output}'; end it with "
            + ", ".join(f".{name}" for name in FORMATS)
        )
    if args.output.exists() and not args.force:
        raise BnetError(
            "the output exists; bnet does not overwrite it unasked",
            path=args.output,
            hint="name another file, or pass --force to replace it",
        )
    result = compile_file(args.file)
    if not result.ok or result.program is None:
        print_diagnostics(result, args.format)
        return 1
    dot = shutil.which("dot")
    if dot is None:
        raise BnetError("Graphviz's `dot` is not installed here", hint=INSTALL_HINT)
    drawn = subprocess.run(
        [dot, f"-T{kind}", "-o", str(args.output)],
        input=emit_dot(result.program),
        capture_output=True,
        text=True,
        timeout=120,
    )
    if drawn.returncode != 0:
        raise BnetError(f"Graphviz could not draw the graph: {drawn.stderr.strip()}")
    print(f"wrote {args.output}", file=sys.stderr)
    return 0
