"""`bnet lsp`: the language server for editors, over standard input and output."""

from __future__ import annotations

import argparse

from bnet.common.errors import UsageError


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "lsp",
        help="run the language server an editor starts (stdio)",
        description="Run a Language Server Protocol server on standard input and output: "
        "diagnostics, hover, definition, references, rename, completion, outline and quick "
        "fixes for .bnet files. Editors start it; see docs/lsp.md. Exit codes: 0 after the "
        "editor's exit, 2 usage.",
    )
    parser.add_argument(
        "--stdio", action="store_true", help="accepted for editors that pass it (the default)"
    )
    parser.add_argument(
        "--debounce",
        type=float,
        default=None,
        metavar="SECONDS",
        help="how long edits must pause before a file is checked again (default 0.01)",
    )
    parser.set_defaults(handler=run)


def run(args: argparse.Namespace) -> int:
    from bnet.lsp.server import DEFAULT_DEBOUNCE_S, serve

    debounce = DEFAULT_DEBOUNCE_S if args.debounce is None else args.debounce
    if not 0 <= debounce <= 10:
        raise UsageError("--debounce takes seconds between 0 and 10")
    serve(debounce)
    return 0
