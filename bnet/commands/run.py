"""`bnet run FILE`: the paper's experiment end to end, with the detector in the loop."""

from __future__ import annotations

import argparse
import contextlib
import json
import math
import os
import re
import signal
import time
from collections.abc import Sequence
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any, TextIO

from bnet.commands.diagnose import add_format_option, print_diagnostics
from bnet.commands.shared import (
    MAX_SEED,
    add_renderer_option,
    check_results_folder,
    models_for,
    results_folder,
    seed,
)
from bnet.common.errors import BnetError, UsageError

if TYPE_CHECKING:
    from rich.console import Console

    from bnet import ir
    from bnet.app.loop.closed_loop import ClosedLoop, LoopObserver
    from bnet.app.record.recorder import RunRecorder
    from bnet.app.training.models import CameraSetup
    from bnet.perception.model import PostureModel

_DURATION = re.compile(r"^\s*(\d+(?:\.\d*)?)\s*(ms|s|min|h)?\s*$")
DEFAULT_UNTIL = 1800.0  # s, for a scenario that gives no duration


def parse_duration(text: str) -> float:
    match = _DURATION.match(text)
    if match is None:
        raise UsageError(f"'{text}' is not a duration; write for example 90s, 20min or 1200")
    factor = {"ms": 0.001, "s": 1.0, "min": 60.0, "h": 3600.0, None: 1.0}[match[2]]
    return float(match[1]) * factor


def stop_time(text: str) -> float:
    """An argparse type for --until: a duration above zero and finite."""
    try:
        value = parse_duration(text)
    except BnetError as error:
        raise argparse.ArgumentTypeError(error.message) from None
    if not (0.0 < value < math.inf):
        raise argparse.ArgumentTypeError(f"'{text}': the stop time must be above 0 and finite")
    return value


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "run",
        help="run a program's scenario in the simulator, the posture detector in the loop",
        description="Compile FILE, train any posture model it lacks, build the world and run "
        "the scenario. Writes the trace, the ground truth, the Table IV/V rows, recognition "
        "rates and a Fig. 8-style timeline to a new folder. Exit codes: 0 done, 1 errors "
        "(or, with --check, rows that differ from the scenario's expected rows), 2 usage, "
        "128+N stopped by signal N (130 Ctrl-C, 143 SIGTERM) with what ran written up.",
    )
    parser.add_argument("file", help="the .bnet program, or an IR file bnet compile wrote")
    parser.add_argument("--scenario", help="scenario to run (default: the file's first)")
    parser.add_argument("--world", help="run the scenario in this world instead of its own")
    parser.add_argument(
        "--seed", type=seed, default=0, help=f"fixes every noise source, 0..{MAX_SEED} (0)"
    )
    parser.add_argument("--gui", action="store_true", help="open the pybullet window")
    parser.add_argument(
        "--until", type=stop_time, help="stop at this sim time, above 0 (e.g. 5min)"
    )
    parser.add_argument("--out", type=Path, help="new folder for the results (default: runs/...)")
    parser.add_argument("--models", type=Path, help="posture model cache folder")
    parser.add_argument("--check", action="store_true", help="exit 1 if rows differ from expected")
    parser.add_argument("--quiet", action="store_true", help="no live status line")
    parser.add_argument(
        "--record",
        choices=("none", "light", "full"),
        default="full",
        help="what run.mcap keeps: full (camera frames too; the default), light (no frames), "
        "none (no run.mcap); docs/watching.md",
    )
    add_renderer_option(parser)
    add_format_option(parser)
    parser.set_defaults(handler=run)


def _choose(program: ir.Program, args: argparse.Namespace) -> tuple[ir.Scenario, ir.World]:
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


def load_or_report(args: argparse.Namespace, stdout: TextIO) -> ir.Program | None:
    """The program of `args.file`, or None once its diagnostics are printed."""
    from bnet.app.program import ProgramNotCompiled, load_program

    try:
        return load_program(args.file)
    except ProgramNotCompiled as failure:
        with contextlib.redirect_stdout(stdout):
            print_diagnostics(failure.result, args.format)
        return None


def refuse_early(
    args: argparse.Namespace, program: ir.Program, scenario: ir.Scenario, world: ir.World
) -> None:
    """Everything that can be refused is refused before minutes of training and before a
    run folder exists: a refused run leaves nothing behind."""
    from bnet.app.program import check_runnable

    try:
        check_runnable(program, scenario, world)
    except BnetError as error:
        error.path = error.path or str(args.file)  # a hand-edited IR: the file to look at
        raise
    check_results_folder(args.out)


def run_meta(
    program: ir.Program,
    scenario: ir.Scenario,
    world: ir.World,
    seed: int,
    until: float,
    what: str,
) -> dict[str, object]:
    """run.json's fields: what ran, where, for how long, and what the judge must know."""
    from bnet.app.judge.spec import JudgeSpec

    return {
        "source": program.source,
        "source_sha256": program.source_sha256,
        "scenario": scenario.name,
        "title": f"{scenario.title} ({what})",
        "world": world.name,
        "seed": seed,
        "until": until,
        "tasks": [task.id for task in program.tasks],
        "expected": [asdict(row) for row in scenario.expected],
        "judge": JudgeSpec.from_program(program, scenario).to_dict(),
    }


def run(args: argparse.Namespace) -> int:
    from bnet.commands.termination import terminating_signals_raise
    from bnet.common.quiet import native_stdout_silenced

    # Descriptor 1 is silenced for pybullet; `--format json` diagnostics go to a copy of it.
    with (
        os.fdopen(os.dup(1), "w", encoding="utf-8") as stdout,
        terminating_signals_raise(),
        native_stdout_silenced(),
    ):
        return _run(args, stdout)


def _run(args: argparse.Namespace, stdout: TextIO) -> int:
    from rich.console import Console

    console = Console(stderr=True)
    program = load_or_report(args, stdout)
    if program is None:
        return 1
    scenario, world = _choose(program, args)
    refuse_early(args, program, scenario, world)

    from bnet.app.training.models import CameraSetup, default_cache_dir

    camera = CameraSetup(renderer=args.renderer)
    models = models_for(console, program, args.models or default_cache_dir(), camera)
    folder = results_folder(args.out, f"{scenario.name}-{world.name}-seed{args.seed}")
    until = args.until if args.until is not None else (scenario.duration or DEFAULT_UNTIL)
    meta = run_meta(program, scenario, world, args.seed, until, f"{world.name}, seed {args.seed}")
    setting = RunSetting(
        program, scenario, world, models, camera, args.seed, until, args.gui, args.record
    )
    return _run_in_folder(console, folder, meta, setting, args)


@dataclass(frozen=True)
class RunSetting:
    program: ir.Program
    scenario: ir.Scenario
    world: ir.World
    models: list[PostureModel]
    camera: CameraSetup
    seed: int
    until: float
    gui: bool
    record: str
    """What run.mcap keeps: "full", "light" or "none"."""
    observers: tuple[LoopObserver, ...] = ()
    """Watch the loop as it runs (`bnet soak`'s memory sampler)."""
    to_the_end: bool = False
    """Run until `until` even once every cue has played and the robot is idle (a soak)."""


def _write_meta(folder: Path, meta: dict[str, object]) -> None:
    from bnet.app.report.run_folder import RUN

    (folder / RUN).write_text(json.dumps(meta, indent=2) + "\n", encoding="utf-8")


def _run_in_folder(
    console: Console,
    folder: Path,
    meta: dict[str, object],
    setting: RunSetting,
    args: argparse.Namespace,
) -> int:
    """Run the loop, its trace written line by line, then write up what ran: complete,
    interrupted by a signal (then exit 128+signum), or failed (run.json says why)."""
    from bnet.app.report.run_folder import (
        STATUS_COMPLETE,
        STATUS_FAILED,
        STATUS_INTERRUPTED,
        STATUS_RUNNING,
    )
    from bnet.commands.termination import Terminated, stop_signal

    # "running" until the end: a folder left so was killed (SIGKILL, power loss).
    _write_meta(folder, {**meta, "status": STATUS_RUNNING})
    try:
        loop, stop = _simulate(console, folder, setting, meta, quiet=args.quiet)
        ended_at = 0.0 if loop is None else loop.sim.time
        status: dict[str, object] = {"status": STATUS_COMPLETE, "ended_at": ended_at}
        signum = None if stop is None else stop_signal(stop)
        if signum is not None:
            status.update(status=STATUS_INTERRUPTED, signal=signal.Signals(signum).name)
        _write_frames(folder, loop)
        _write_meta(folder, {**meta, **status})
    except (KeyboardInterrupt, Terminated):
        raise  # a second signal while writing up: stop at once
    except BaseException as error:
        reason = error.message if isinstance(error, BnetError) else f"internal error: {error!r}"
        _write_meta(folder, {**meta, "status": STATUS_FAILED, "reason": reason})
        raise
    code = _report(console, folder, setting.scenario, check=args.check)
    if signum is not None:
        console.print(
            f"[bold red]stopped by {signal.Signals(signum).name} at t={ended_at:.1f} s of "
            f"{setting.until:g} s; the folder holds what ran until then"
        )
        return 128 + signum
    return code


def _simulate(
    console: Console,
    folder: Path,
    setting: RunSetting,
    meta: dict[str, object],
    *,
    quiet: bool,
) -> tuple[ClosedLoop | None, BaseException | None]:
    """The closed loop run to its end, or to a terminating signal (returned, not raised);
    no loop if the signal came while it was being built."""
    from bnet.app.loop.closed_loop import ClosedLoop
    from bnet.app.report.run_folder import TRACE, TRUTH
    from bnet.commands.termination import Terminated
    from bnet.runtime.trace import Trace

    loop: ClosedLoop | None = None
    recorder: RunRecorder | None = None
    stop: BaseException | None = None
    # Line-buffered: every event is on disk as it happens, so even `kill -9` loses nothing
    # the runtime decided.
    with (folder / TRACE).open("w", encoding="utf-8", buffering=1) as trace_file:
        try:
            loop = ClosedLoop(
                setting.program,
                setting.scenario,
                setting.world,
                setting.models,
                seed=setting.seed,
                camera=setting.camera,
                trace=Trace(trace_file),
                truth_path=folder / TRUTH,
                gui=setting.gui,
            )
            recorder = _recorder(folder, setting.record, loop, meta)
            loop.observers.extend(setting.observers)
            if setting.gui:
                from bnet.app.live.gui import GuiOverlay

                loop.observers.append(GuiOverlay(loop.sim.client))
            _drive(console, loop, setting.until, quiet=quiet, to_the_end=setting.to_the_end)
        except (KeyboardInterrupt, Terminated) as signalled:
            stop = signalled
        finally:
            if recorder is not None:
                recorder.finish()  # an interrupted run keeps what was recorded
            if loop is not None:
                loop.close()
    return loop, stop


def _write_frames(folder: Path, loop: ClosedLoop | None) -> None:
    from bnet.app.report.run_folder import FRAMES

    with (folder / FRAMES).open("w", encoding="utf-8") as frames_file:
        for frame in [] if loop is None else loop.frames:
            frames_file.write(
                json.dumps({"time": frame.time, "detections": frame.detections}) + "\n"
            )


def _report(console: Console, folder: Path, scenario: ir.Scenario, *, check: bool) -> int:
    from rich.markup import escape

    from bnet.app.judge import judge_folder, write_score
    from bnet.app.report.run_folder import load_run
    from bnet.app.report.tables import row_cells, write_report

    report = write_report(load_run(folder))
    _print_table(console, [row_cells(row) for row in report.rows])
    score = judge_folder(folder)
    write_score(score, folder)
    console.print(_judged(score.figures()))
    console.print(f"results in {folder}/")
    if report.incomplete:
        console.print(f"[bold red]{escape(report.incomplete)}")
    if scenario.expected:
        if report.differences:
            console.print(
                f"[bold red]{len(report.differences)} row(s) differ from the expected table:"
            )
            for difference in report.differences:
                console.print(f"  - {escape(difference)}")
            return 1 if check else 0
        console.print("[bold green]every row matches the scenario's expected table")
    return 0


def _judged(figures: dict[str, Any]) -> str:
    return (
        f"judged: {figures['requests_recognised']} of {figures['requests_made']} requests "
        f"recognised, {figures['false_requests']} false, {figures['decision_errors']} decision "
        f"errors, {figures['tasks_completed']} tasks completed, {figures['tasks_failed']} "
        f"failed, {figures['tasks_unfinished']} unfinished (score.md)"
    )


def _recorder(
    folder: Path, level: str, loop: ClosedLoop, meta: dict[str, Any]
) -> RunRecorder | None:
    """The run's recorder, attached to the loop (None for --record none)."""
    from bnet.app.record.channels import RECORDING, RecordLevel
    from bnet.app.record.recorder import RunRecorder

    if RecordLevel(level) is RecordLevel.NONE:
        return None
    recorder = RunRecorder(folder / RECORDING, RecordLevel(level), loop, meta)
    loop.observers.append(recorder)
    return recorder


def _status_text(loop: ClosedLoop, started: float, until: float) -> str:
    from bnet.app.live.status import Progress, status_line

    return status_line(loop, Progress(loop.sim.time, until, time.perf_counter() - started))


def _drive(
    console: Console, loop: ClosedLoop, until: float, *, quiet: bool, to_the_end: bool = False
) -> None:
    from rich.live import Live

    started = time.perf_counter()
    if quiet or not console.is_terminal:
        loop.run(until, to_the_end=to_the_end)
        console.print(_status_text(loop, started, until))
        return
    with Live(console=console, refresh_per_second=4, transient=False) as live:

        def show(current: ClosedLoop) -> None:
            live.update(_status_text(current, started, until))

        loop.run(until, show, to_the_end=to_the_end)


def _print_table(console: Console, cells: Sequence[Sequence[str]]) -> None:
    from rich.table import Table

    from bnet.app.report.tables import HEADERS

    table = Table(*HEADERS, title="Sequence of task requests")
    for row in cells:
        table.add_row(*row)
    console.print(table)
