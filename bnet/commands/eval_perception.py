"""`bnet eval-perception [FILE]`: Table II measured on simulated footage of a program's users."""

from __future__ import annotations

import argparse
import math
from dataclasses import replace
from pathlib import Path
from typing import TYPE_CHECKING

from bnet.commands.shared import MAX_SEED, add_renderer_option, seed
from bnet.common.errors import BnetError, UsageError

if TYPE_CHECKING:
    from rich.console import Console

    from bnet import ir
    from bnet.app.evaluation.results import Result

DEFAULT_PROGRAM = Path("tasks") / "posture_eval.bnet"


def _positive_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"'{text}' is not a whole number") from None
    if value <= 0:
        raise argparse.ArgumentTypeError(f"{value} is not a positive number of frames")
    return value


def _seconds(text: str) -> float:
    from bnet.commands.run import parse_duration

    try:
        value = parse_duration(text)
    except BnetError as error:
        raise argparse.ArgumentTypeError(error.message) from None
    if not 0 < value < math.inf:
        raise argparse.ArgumentTypeError("the time per posture must be positive and finite")
    return value


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "eval-perception",
        help="measure the posture detector on simulated footage (Table II)",
        description="Train the program's posture models if needed, film each user showing "
        "each posture while moving through the view of a stationary (or, with --moving, "
        "a slowly driving) robot, the unknown people passing by, and measure the detector "
        "with the paper's protocol: Table II, the confusions, the unknown people's "
        "false-recognition rate and the distance error against the truth and the laser. "
        "Writes results.json, results.md, frames.jsonl and fig6.png to a new folder. Exit codes: 0 "
        "done, 1 errors (or, with --check, a target missed), 2 usage.",
    )
    parser.add_argument("file", nargs="?", help=f"the .bnet program (default: {DEFAULT_PROGRAM})")
    parser.add_argument(
        "--world", help="film in this world (default: the first that has every user)"
    )
    parser.add_argument(
        "--seed", type=seed, default=0, help=f"fixes the script and noise, 0..{MAX_SEED} (0)"
    )
    parser.add_argument("--models", type=Path, help="posture model cache folder")
    parser.add_argument(
        "--moving",
        action="store_true",
        help="the robot drives slowly back and forth while people pose",
    )
    parser.add_argument(
        "--lighting",
        default="default",
        help="film under this light: default, dim, bright or warm_side (the "
        "models are trained in the default one)",
    )
    add_renderer_option(parser)
    parser.add_argument(
        "--out", type=Path, help="new folder for the results (default: runs/eval-perception-...)"
    )
    parser.add_argument("--users", help="comma-separated users to film (default: all)")
    parser.add_argument(
        "--seconds", type=_seconds, default=30.0, help="sim time per posture (default 30 s)"
    )
    parser.add_argument(
        "--frames",
        type=_positive_int,
        default=200,
        help="frames measured per posture change (default 200)",
    )
    parser.add_argument(
        "--settle", type=int, default=10, help="frames skipped after a posture change (default 10)"
    )
    parser.add_argument(
        "--check", action="store_true", help="exit 1 if a target of the issue is missed"
    )
    parser.set_defaults(handler=run)


def run(args: argparse.Namespace) -> int:
    from bnet.commands.termination import terminating_signals_raise
    from bnet.common.quiet import native_stdout_silenced

    # SIGTERM unwinds like Ctrl-C: simulators close and renderer processes stop with them.
    with terminating_signals_raise(), native_stdout_silenced():
        return _run(args)


def _program_path(args: argparse.Namespace) -> Path:
    if args.file is not None:
        return Path(args.file)
    if not DEFAULT_PROGRAM.exists():
        raise UsageError(
            f"no program named and there is no {DEFAULT_PROGRAM} here",
            hint="run from the bnet folder, or name the .bnet file to evaluate",
        )
    return DEFAULT_PROGRAM


def _choose_users(program: ir.Program, wanted: str | None) -> list[str]:
    names = [user.name for user in program.users]
    if not names:
        raise BnetError(f"{program.source} declares no user to film")
    if wanted is None:
        return names
    chosen = [name.strip() for name in wanted.split(",") if name.strip()]
    unknown = [name for name in chosen if name not in names]
    if unknown or not chosen:
        raise UsageError(
            f"no user {', '.join(unknown) or '(none named)'} in the program",
            hint=f"its users are: {', '.join(names)}",
        )
    return chosen


def _run(args: argparse.Namespace) -> int:
    from rich.console import Console
    from rich.progress import Progress

    from bnet.app.program import ProgramNotCompiled, load_program
    from bnet.commands.diagnose import print_diagnostics
    from bnet.commands.shared import check_results_folder, models_for, results_folder

    if args.settle < 0:
        raise UsageError("--settle cannot be negative")
    from bnet.robots.errors import WorldError
    from bnet.robots.lighting import resolve_lighting

    try:
        resolve_lighting(args.lighting)
    except WorldError as error:
        raise UsageError(f"--lighting: {error}") from None
    console = Console(stderr=True)
    if not console.is_terminal:  # a log file: wide enough for the 15-model confusion matrix
        console = Console(stderr=True, width=160)
    path = _program_path(args)
    try:
        program = load_program(path)
    except ProgramNotCompiled as failure:
        print_diagnostics(failure.result, "text")
        return 1
    users = _choose_users(program, args.users)

    from bnet.app.evaluation.results import Plan, write_results
    from bnet.app.evaluation.runner import film_and_measure
    from bnet.app.evaluation.script import check_world, choose_world
    from bnet.app.training.models import CameraSetup, default_cache_dir, trained_postures
    from bnet.perception.evaluation import render_evaluation

    world = choose_world(program, users, args.world)
    check_world(world)
    filmed = replace(program, users=tuple(u for u in program.users if u.name in users))
    postures = trained_postures(filmed)
    # Standing first: the user walks in standing, then shows the others.
    order = sorted(postures, key=lambda p: (p != program.interaction.attention_posture, p))
    camera = CameraSetup(renderer=args.renderer)
    check_results_folder(args.out)
    cache = args.models or default_cache_dir()
    models = models_for(console, filmed, cache, camera)
    label = (
        f"eval-perception-seed{args.seed}"
        + ("-moving" if args.moving else "")
        + ("" if args.lighting == "default" else f"-{args.lighting}")
    )
    folder = results_folder(args.out, label)
    plan = Plan(
        users=tuple(users),
        postures=tuple(order),
        seconds=args.seconds,
        moving=args.moving,
        lighting=args.lighting,
        seed=args.seed,
        settle_frames=args.settle,
        measure_frames=args.frames,
    )
    with Progress(console=console, transient=True) as progress:
        bar = progress.add_task("filming", total=1.0)
        result = film_and_measure(
            program,
            world,
            models,
            plan,
            camera=camera,
            progress=lambda fraction: progress.update(bar, completed=fraction),
        )
    write_results(result, folder)
    render_evaluation(result.evaluation, console)
    _print_extra(console, result)
    console.print(f"results in {folder}/")
    missed = [name for name, item in result.targets().items() if not item["met"]]
    if missed:
        console.print(f"[bold red]target(s) missed: {', '.join(missed)}")
        return 1 if args.check else 0
    console.print("[bold green]every target met")
    return 0


def _print_extra(console: Console, result: Result) -> None:
    dist = result.distances.summary()
    for key, what in (("vs_truth", "the true distance"), ("vs_laser", "the laser's range")):
        value = dist[f"{key}_relative"]
        text = (
            "-"
            if value is None
            else (
                f"{100 * value:.1f}% of range (mean {dist[key + '_m']:.2f} m, bias "
                f"{dist[key + '_bias_m']:+.2f} m, {dist[key + '_frames']} frames)"
            )
        )
        console.print(f"distance error against {what}: {text}")
    console.print(
        f"user frames left out (figure cut by the image border): "
        f"{result.footage.users_cut_by_border}"
    )
