"""`bnet lint FILE...`: every compile check plus warnings for what is likely wrong."""

from __future__ import annotations

import argparse
import json
import sys

from bnet.commands.diagnose import CI_FORMATS, add_format_option, render_github, render_sarif


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "lint",
        help="check .bnet files and warn about likely mistakes",
        description="Check .bnet files. Warnings can be silenced in the file with "
        "`# bnet: allow W101` (that line or the next) or `# bnet: allow-file W101`. "
        "Exit codes: 0 no errors (warnings allowed unless --strict), 1 errors, 2 usage.",
    )
    parser.add_argument("files", nargs="+", metavar="FILE", help=".bnet files to check")
    parser.add_argument("--strict", action="store_true", help="exit 1 on warnings too")
    add_format_option(parser, ci_formats=True)
    parser.set_defaults(handler=run)


def run(args: argparse.Namespace) -> int:
    from bnet.compiler.pipeline import compile_file
    from bnet.compiler.render import render_text, summary

    results = [compile_file(path, lint=True, lower=False) for path in args.files]
    diagnostics = [item for result in results for item in result.diagnostics]
    if args.format in CI_FORMATS:
        render = render_sarif if args.format == "sarif" else render_github
        sys.stdout.write(render(diagnostics))
    elif args.format == "json":
        from bnet.compiler.render import render_json

        records = [json.loads(render_json(result.diagnostics)) for result in results]
        sys.stdout.write(json.dumps([item for group in records for item in group], indent=2) + "\n")
    else:
        for result in results:
            if result.diagnostics:
                sys.stderr.write(render_text(result.diagnostics, result.source_of) + "\n")
        print(f"{len(args.files)} file(s) checked: {summary(diagnostics)}", file=sys.stderr)
    has_errors = any(item.severity.value == "error" for item in diagnostics)
    if has_errors or (args.strict and diagnostics):
        return 1
    return 0
