"""`bnet report DIR`: re-make a saved run's table, recognition rates and timeline."""

from __future__ import annotations

import argparse
from pathlib import Path


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "report",
        help="re-make the table, recognition rates and timeline of a saved run",
        description="Read a folder written by `bnet run` and write its table.md, "
        "recognition.md and timeline.png again, saying so when the run did not reach its end "
        "(interrupted, failed or killed). Exit codes: 0 done (1 with --check if rows differ "
        "from the expected ones or the run is incomplete), 1 a damaged folder, 2 usage.",
    )
    parser.add_argument("folder", type=Path, help="a folder written by bnet run")
    parser.add_argument(
        "--check",
        action="store_true",
        help="exit 1 if rows differ from expected or the run is incomplete",
    )
    parser.set_defaults(handler=run)


def run(args: argparse.Namespace) -> int:
    from rich.console import Console
    from rich.markup import escape

    from bnet.app.report.run_folder import load_run
    from bnet.app.report.tables import table_markdown, write_report

    console = Console()
    report = write_report(load_run(args.folder))
    console.print(escape(table_markdown(report.rows)))
    # Sentences are not wrapped: a log or a test reads each on one line.
    for difference in report.differences:
        console.print(f"- {escape(difference)}", soft_wrap=True)
    if report.differences:
        console.print(f"{len(report.differences)} row(s) differ from the expected table")
    if report.incomplete is not None:
        console.print(f"[bold red]{escape(report.incomplete)}", soft_wrap=True)
    failed = bool(report.differences) or report.incomplete is not None
    return 1 if args.check and failed else 0
