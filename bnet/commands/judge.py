"""`bnet judge DIR`: score a run from its ground truth and its trace alone."""

from __future__ import annotations

import argparse
from pathlib import Path


def register(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    parser = subparsers.add_parser(
        "judge",
        help="score a saved run against what people actually did",
        description="Read a folder written by `bnet run` (its truth.jsonl and trace.jsonl) and "
        "score it: requests made, recognised, misrecognised, missed and lost; false requests; "
        "decisions that differ from the control module's rules; tasks completed, failed and "
        "left unfinished; latency from a posture shown to its acknowledgement. Writes "
        "score.json and score.md in the folder. Exit codes: 0 done (1 with --check on any "
        "decision error, crash, lost or unserved request), 1 unreadable records, 2 usage.",
    )
    parser.add_argument("folder", type=Path, help="a folder written by bnet run")
    parser.add_argument(
        "--check",
        action="store_true",
        help="exit 1 on a decision error, a crash, or a lost or unserved request",
    )
    parser.set_defaults(handler=run)


def run(args: argparse.Namespace) -> int:
    from rich.console import Console

    from bnet.app.judge import judge_folder, write_score

    console = Console(stderr=True)
    score = judge_folder(args.folder)
    write_score(score, args.folder)
    figures = score.figures()
    width = max(len(key) for key in figures)
    for key, value in figures.items():
        console.print(f"{key:<{width}}  {value}", highlight=False)
    failures = score.failures()
    for failure in failures:
        console.print(f"[bold red]{failure}")
    console.print(f"score in {args.folder}/score.json and score.md")
    return 1 if args.check and failures else 0
