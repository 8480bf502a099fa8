"""`bnet run FILE`: the paper's experiment end to end, with the detector in the loop."""

from __future__ import annotations

import argparse
import json
import re
import time
from dataclasses import asdict
from pathlib import Path

from bnet.commands.diagnose import add_format_option, print_diagnostics
from bnet.common.errors import BnetError, UsageError

_DURATION = re.compile(r"^\s*(\d+(?:\.\d*)?)\s*(ms|s|min|h)?\s*$")


def parse_duration(text: str) -> float:
    match = _DURATION.match(text)
    if match is None:
        raise UsageError(f"'{text}' is not a duration; write for example 90s, 20min or 1200")
    factor = {"ms": 0.001, "s": 1.0, "min": 60.0, "h": 3600.0, None: 1.0}[match[2]]
    return float(match[1]) * factor


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "run",
        help="run a program's scenario in the simulator, the posture detector in the loop",
        description="Compile FILE, train any posture model it lacks, build the world and run "
        "the scenario. Writes the trace, the ground truth, the Table IV/V rows, recognition "
        "rates and a Fig. 8-style timeline to a new folder. Exit codes: 0 done, 1 errors "
        "(or, with --check, rows that differ from the scenario's expected rows), 2 usage.",
    )
    parser.add_argument("file", help="the .bnet program, or an IR file bnet compile wrote")
    parser.add_argument("--scenario", help="scenario to run (default: the file's first)")
    parser.add_argument("--world", help="run the scenario in this world instead of its own")
    parser.add_argument("--seed", type=int, default=0, help="fixes every noise source (0)")
    parser.add_argument("--gui", action="store_true", help="open the pybullet window")
    parser.add_argument("--until", type=parse_duration, help="stop at this sim time (e.g. 5min)")
    parser.add_argument("--out", type=Path, help="new folder for the results (default: runs/...)")
    parser.add_argument("--models", type=Path, help="posture model cache folder")
    parser.add_argument("--check", action="store_true", help="exit 1 if rows differ from expected")
    parser.add_argument("--quiet", action="store_true", help="no live status line")
    add_format_option(parser)
    parser.set_defaults(handler=run)


def _choose(program, args):
    scenarios = {scenario.name: scenario for scenario in program.scenarios}
    if not scenarios:
        raise BnetError(f"{args.file} declares no scenario to run")
    name = args.scenario or program.default_scenario
    if name not in scenarios:
        raise UsageError(f"no scenario '{name}' in {args.file}; it has: {', '.join(scenarios)}")
    scenario = scenarios[name]
    worlds = {world.name: world for world in program.worlds}
    world_name = args.world or scenario.world
    if world_name not in worlds:
        raise UsageError(f"no world '{world_name}' in {args.file}; it has: {', '.join(worlds)}")
    return scenario, worlds[world_name]


def run(args: argparse.Namespace) -> int:
    from bnet.common.quiet import native_stdout_silenced

    with native_stdout_silenced():
        return _run(args)


def _run(args: argparse.Namespace) -> int:
    from rich.console import Console
    from rich.markup import escape

    from bnet.app.program import ProgramNotCompiled, load_program

    console = Console(stderr=True)
    try:
        program = load_program(args.file)
    except ProgramNotCompiled as failure:
        print_diagnostics(failure.result, args.format)
        return 1
    scenario, world = _choose(program, args)

    from bnet.app.loop.closed_loop import ClosedLoop
    from bnet.app.report.tables import FRAMES, RUN, TRACE, TRUTH, load_run, row_cells, write_report
    from bnet.app.training.models import CameraSetup, default_cache_dir
    from bnet.commands.shared import models_for, results_folder
    from bnet.runtime.trace import Trace

    camera = CameraSetup()
    models = models_for(console, program, args.models or default_cache_dir(), camera)
    folder = results_folder(args.out, f"{scenario.name}-{world.name}-seed{args.seed}")
    until = args.until if args.until is not None else (scenario.duration or 1800.0)
    meta = {
        "source": program.source,
        "source_sha256": program.source_sha256,
        "scenario": scenario.name,
        "title": f"{scenario.title} ({world.name}, seed {args.seed})",
        "world": world.name,
        "seed": args.seed,
        "until": until,
        "tasks": [task.id for task in program.tasks],
        "expected": [asdict(row) for row in scenario.expected],
    }
    (folder / RUN).write_text(json.dumps(meta, indent=2) + "\n", encoding="utf-8")
    with (folder / TRACE).open("w", encoding="utf-8") as trace_file:
        loop = ClosedLoop(
            program,
            scenario,
            world,
            models,
            seed=args.seed,
            camera=camera,
            trace=Trace(trace_file),
            truth_path=folder / TRUTH,
            gui=args.gui,
        )
        try:
            _drive(console, loop, until, quiet=args.quiet)
        finally:
            loop.close()
    with (folder / FRAMES).open("w", encoding="utf-8") as frames_file:
        for frame in loop.frames:
            frames_file.write(
                json.dumps({"time": frame.time, "detections": frame.detections}) + "\n"
            )
    report = write_report(load_run(folder))
    _print_table(console, [row_cells(row) for row in report.rows])
    console.print(f"results in {folder}/")
    if scenario.expected:
        if report.differences:
            console.print(
                f"[bold red]{len(report.differences)} row(s) differ from the expected table:"
            )
            for difference in report.differences:
                console.print(f"  - {escape(difference)}")
            return 1 if args.check else 0
        console.print("[bold green]every row matches the scenario's expected table")
    return 0


def _status_text(loop, started: float) -> str:
    status = loop.status()
    elapsed = max(time.perf_counter() - started, 1e-9)
    people = ", ".join(f"{user} {posture}" for user, posture in status.people) or "nobody"
    queue = ", ".join(status.queue) or "-"
    return (
        f"t={status.time:7.1f} s  x{status.time / elapsed:4.1f} real time  "
        f"task {status.current or '-'}"
        f"{f' step {status.step}' if status.step else ''}  queue [{queue}]  sees {people}"
    )


def _drive(console, loop, until: float, *, quiet: bool) -> None:
    from rich.live import Live

    started = time.perf_counter()
    if quiet or not console.is_terminal:
        loop.run(until)
        console.print(_status_text(loop, started))
        return
    with Live(console=console, refresh_per_second=4, transient=False) as live:

        def show(current) -> None:
            live.update(_status_text(current, started))

        loop.run(until, show)


def _print_table(console, cells) -> None:
    from rich.table import Table

    from bnet.app.report.tables import HEADERS

    table = Table(*HEADERS, title="Sequence of task requests")
    for row in cells:
        table.add_row(*row)
    console.print(table)
