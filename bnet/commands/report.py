"""`bnet report DIR`: re-make a saved run's table, recognition rates and timeline."""

from __future__ import annotations

import argparse
from pathlib import Path


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "report",
        help="re-make the table, recognition rates and timeline of a saved run",
        description="Read a folder written by `bnet run` and write its table.md, "
        "recognition.md and timeline.png again. Exit codes: 0 done (1 with --check if rows "
        "differ from the expected ones), 2 usage.",
    )
    parser.add_argument("folder", type=Path, help="a folder written by bnet run")
    parser.add_argument("--check", action="store_true", help="exit 1 if rows differ from expected")
    parser.set_defaults(handler=run)


def run(args: argparse.Namespace) -> int:
    from rich.console import Console
    from rich.markup import escape

    from bnet.app.report.tables import TABLE, load_run, write_report

    console = Console()
    report = write_report(load_run(args.folder))
    console.print((args.folder / TABLE).read_text(encoding="utf-8"))
    for difference in report.differences:
        console.print(f"- {escape(difference)}")
    if report.differences:
        console.print(f"{len(report.differences)} row(s) differ from the expected table")
        return 1 if args.check else 0
    return 0
