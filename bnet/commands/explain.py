"""`bnet explain CODE`: a diagnostic code's long explanation, with a wrong and a right example."""

from __future__ import annotations

import argparse
import textwrap

from bnet.common.errors import UsageError


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "explain",
        help="explain a diagnostic code, with a wrong and a right example",
        description="Print what a diagnostic code (like E201 or W101) means and how to fix it; "
        "without a code, list every code. Exit codes: 0 explained, 2 unknown code.",
    )
    parser.add_argument("code", nargs="?", help="the code, as in error[E201]")
    parser.set_defaults(handler=run)


def run(args: argparse.Namespace) -> int:
    from bnet.compiler.codes import ALL_CODES
    from bnet.compiler.diagnostics import did_you_mean
    from bnet.compiler.explanations import explanation

    if args.code is None:
        for code, value in ALL_CODES.items():
            print(f"{code}  {value.severity.value:<7}  {value.title}")
        return 0
    found = explanation(args.code)
    if found is None:
        raise UsageError(
            f"there is no diagnostic code {args.code!r}",
            hint=did_you_mean(args.code.upper(), ALL_CODES)
            or "run `bnet explain` without a code to list them all",
        )
    severity = ALL_CODES[found.code].severity.value
    parts = [f"{found.code}: {found.title} ({severity})", found.text]
    for label, example in (("Wrong", found.wrong), ("Right", found.right)):
        if example is not None:
            parts.append(f"{label}:\n\n{textwrap.indent(example.rstrip(), '    ')}")
    print("\n\n".join(parts))
    return 0
