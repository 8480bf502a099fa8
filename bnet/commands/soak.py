"""`bnet soak FILE --world W --hours H`: hours of people on their own timing, judged, with the
process's resident memory sampled through the run."""

from __future__ import annotations

import argparse
import math
import os
from pathlib import Path
from typing import TextIO

from bnet.commands.diagnose import add_format_option
from bnet.commands.shared import MAX_SEED, add_renderer_option, models_for, results_folder, seed
from bnet.common.errors import UsageError

MAX_HOURS = 1000.0


def hours(text: str) -> float:
    """An argparse type for --hours: simulated hours above zero."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"'{text}' is not a number of hours") from None
    if not (0.0 < value <= MAX_HOURS) or not math.isfinite(value):
        raise argparse.ArgumentTypeError(
            f"'{text}': the hours must be above 0 and at most {MAX_HOURS:g}"
        )
    return value


def register(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    parser = subparsers.add_parser(
        "soak",
        help="run a world's people on their own timing for hours, judged, memory sampled",
        description="Compile FILE and run, for H simulated hours in world W, its population "
        "scenario for that world (or, where it declares none, one made from the world's users "
        "asking about every 6 min and one passer-by about every 10 min) through the same closed "
        "loop as `bnet run`. The run is judged (score.json, score.md) and the process's "
        "resident memory is sampled through it (memory.json; start, end and growth in the "
        "score). Exit codes: 0 done, 1 errors in the input, 2 usage, 128+N stopped by signal N.",
    )
    parser.add_argument("file", help="the .bnet program, or an IR file bnet compile wrote")
    parser.add_argument("--world", required=True, help="the world to soak in")
    parser.add_argument("--hours", type=hours, required=True, help="simulated hours (e.g. 1)")
    parser.add_argument(
        "--seed", type=seed, default=0, help=f"fixes people and noise, 0..{MAX_SEED} (0)"
    )
    parser.add_argument("--out", type=Path, help="new folder for the results (default: runs/...)")
    parser.add_argument("--models", type=Path, help="posture model cache folder")
    parser.add_argument("--quiet", action="store_true", help="no live status line")
    parser.add_argument(
        "--record",
        choices=("none", "light", "full"),
        default="none",
        help="what run.mcap keeps (default none: an hour in full is about 90 MB)",
    )
    add_renderer_option(parser)
    add_format_option(parser)
    parser.set_defaults(handler=run, check=False)


def run(args: argparse.Namespace) -> int:
    from bnet.commands.termination import terminating_signals_raise
    from bnet.common.quiet import native_stdout_silenced

    with (
        os.fdopen(os.dup(1), "w", encoding="utf-8") as stdout,
        terminating_signals_raise(),
        native_stdout_silenced(),
    ):
        return _soak(args, stdout)


def _soak(args: argparse.Namespace, stdout: TextIO) -> int:

    from rich.console import Console

    from bnet.app.judge.memory import RssSampler
    from bnet.app.program import soak_scenario
    from bnet.app.training.models import CameraSetup, default_cache_dir
    from bnet.commands.run import (
        RunSetting,
        _run_in_folder,
        load_or_report,
        refuse_early,
        run_meta,
    )

    console = Console(stderr=True)
    program = load_or_report(args, stdout)
    if program is None:
        return 1
    worlds = {world.name: world for world in program.worlds}
    if args.world not in worlds:
        raise UsageError(
            f"no world '{args.world}' in {args.file}; it has: {', '.join(worlds) or 'none'}"
        )
    world = worlds[args.world]
    scenario = soak_scenario(program, world, args.hours)
    refuse_early(args, program, scenario, world)
    camera = CameraSetup(renderer=args.renderer)
    models = models_for(console, program, args.models or default_cache_dir(), camera)
    label = f"soak-{scenario.name}-{world.name}-seed{args.seed}"
    folder = results_folder(args.out, label)
    until = args.hours * 3600.0
    console.print(
        f"soaking {scenario.name} in {world.name} for {args.hours:g} h of simulated time "
        f"(seed {args.seed})"
    )
    what = f"{world.name}, seed {args.seed}, {args.hours:g} h"
    meta = {**run_meta(program, scenario, world, args.seed, until, what), "soak_hours": args.hours}
    sampler = RssSampler(folder)
    setting = RunSetting(
        program,
        scenario,
        world,
        models,
        camera,
        args.seed,
        until,
        False,
        args.record,
        observers=(sampler,),
        to_the_end=True,
    )
    code = _run_in_folder(console, folder, meta, setting, args)
    figures = sampler.figures()
    if figures:
        console.print(
            f"resident memory: {figures['rss_start_mb']:.1f} MiB once running, "
            f"{figures['rss_end_mb']:.1f} MiB at the end ({figures['rss_growth_mb']:+.1f} MiB; "
            "memory.json)",
            highlight=False,
        )
    return code
