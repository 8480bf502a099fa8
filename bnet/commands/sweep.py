"""`bnet sweep FILE`: scenarios × worlds × seeds, each run a Ray task."""

from __future__ import annotations

import argparse
import os
from pathlib import Path

from bnet.commands.run import parse_duration
from bnet.commands.soak import hours


def register(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    parser = subparsers.add_parser(
        "sweep",
        help="run many (scenario, world, seed) runs as Ray tasks and summarise them",
        description="Run every (scenario, world, seed) of FILE as its own `bnet run`, as Ray "
        "tasks: on a local Ray started in-process by default, on an existing cluster with "
        "--address; with --soak-hours, a `bnet soak` of every (world, seed) instead. Posture "
        "models are trained once and shared with the workers. Each run's folder goes under "
        "DIR/runs/; DIR/summary.md, summary.json and summary.png aggregate them. A second "
        "call with the same DIR skips the runs already done; a run that crashes or whose "
        "worker is lost is retried once. Exit codes: 0 every run passed its check, 1 a run "
        "failed or crashed (or bad input), 2 usage.",
    )
    parser.add_argument("file", help="the .bnet program, or an IR file bnet compile wrote")
    parser.add_argument("--scenario", help="scenarios to run, comma-separated (default: all)")
    parser.add_argument("--world", help="worlds to run them in, comma-separated (default: each "
                        "scenario's own)")  # fmt: skip
    parser.add_argument("--seeds", default="1", help="seeds: 1-8, 1,3,5 or 1-3,9 (default 1)")
    parser.add_argument("--until", type=parse_duration, help="stop each run at this sim time")
    parser.add_argument(
        "--soak-hours",
        type=hours,
        help="instead of scenarios, a `bnet soak` of this many simulated hours per (world, "
        "seed), judged (worlds default to all the file's)",
    )
    parser.add_argument(
        "--address",
        help="an existing Ray cluster: auto, or ray://HOST:PORT (default: a local Ray)",
    )
    parser.add_argument(
        "--workers", type=int, default=os.cpu_count() or 1, help="runs at once (default: cores)"
    )
    parser.add_argument("--models", type=Path, help="posture model cache folder")
    parser.add_argument("--out", type=Path, required=True, help="the sweep's folder")
    parser.set_defaults(handler=run)


def run(args: argparse.Namespace) -> int:
    from bnet.common.quiet import native_stdout_silenced

    with native_stdout_silenced():
        return _run(args)


def _run(args: argparse.Namespace) -> int:
    from rich.console import Console

    from bnet import ir
    from bnet.app.program import ProgramNotCompiled, load_program
    from bnet.app.sweep.driver import Sweep, prepare_folder
    from bnet.app.sweep.plan import parse_seeds, plan_runs
    from bnet.app.sweep.summary import SUMMARY_MD, write_summary
    from bnet.app.sweep.worker import model_files
    from bnet.app.training.models import CameraSetup, default_cache_dir
    from bnet.commands.diagnose import print_diagnostics
    from bnet.commands.shared import models_for
    from bnet.common.errors import UsageError

    if args.workers < 1:
        raise UsageError(f"--workers must be at least 1, not {args.workers}")
    console = Console(stderr=True)
    try:
        program = load_program(args.file)
    except ProgramNotCompiled as failure:
        print_diagnostics(failure.result, "text")
        return 1
    runs = plan_runs(
        program,
        scenarios=args.scenario,
        worlds=args.world,
        seeds=parse_seeds(args.seeds),
        until=args.until,
        soak_hours=args.soak_hours,
    )
    plan = {"program": program.source, "source_sha256": program.source_sha256,
            "runs": [run.to_dict() for run in runs]}  # fmt: skip
    prepare_folder(args.out, plan)
    camera = CameraSetup()
    cache = args.models or default_cache_dir()
    models_for(console, program, cache, camera)
    sweep = Sweep(
        runs,
        args.out,
        ir.dump_json(program),
        model_files(program, cache, camera),
        workers=args.workers,
        address=args.address,
        console=console,
    )
    outcomes = sweep.run()
    summary = write_summary(args.out, outcomes)
    console.print((args.out / SUMMARY_MD).read_text(encoding="utf-8"), markup=False)
    console.print(f"summary in {args.out}/")
    return 1 if summary["failed"] else 0
