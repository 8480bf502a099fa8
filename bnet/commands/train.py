"""`bnet train FILE`: train every declared user's posture models in the simulator."""

from __future__ import annotations

import argparse
from pathlib import Path

from bnet.commands.shared import add_renderer_option


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "train",
        help="train the posture models of a program's users in the simulator",
        description="Train one model per user and posture (section V.C of the paper) and keep "
        "it in the model cache, where `bnet run` finds it. Models already there are kept "
        "unless --retrain. Exit codes: 0 done, 1 errors, 2 usage.",
    )
    parser.add_argument("file", help="the .bnet program whose users to train")
    parser.add_argument("--models", type=Path, help="posture model cache folder")
    parser.add_argument("--retrain", action="store_true", help="replace models already trained")
    add_renderer_option(parser)
    parser.set_defaults(handler=run)


def run(args: argparse.Namespace) -> int:
    from bnet.commands.termination import terminating_signals_raise
    from bnet.common.quiet import native_stdout_silenced

    # SIGTERM unwinds like Ctrl-C: simulators close and renderer processes stop with them.
    with terminating_signals_raise(), native_stdout_silenced():
        return _run(args)


def _run(args: argparse.Namespace) -> int:
    from rich.console import Console

    from bnet.app.training.models import (
        CameraSetup,
        default_cache_dir,
        ensure_models,
        trained_postures,
    )
    from bnet.commands.diagnose import print_diagnostics
    from bnet.commands.shared import check_models_folder
    from bnet.compiler import compile_file

    console = Console(stderr=True)
    result = compile_file(args.file)
    program = result.program
    if program is None:
        print_diagnostics(result, "text")
        return 1
    cache = args.models or default_cache_dir()
    check_models_folder(cache)
    with console.status("training posture models in the simulator") as status:

        def progress(name: str, fraction: float) -> None:
            status.update(f"training {name} ({100 * fraction:.0f} %)")

        models = ensure_models(
            program,
            cache,
            CameraSetup(renderer=args.renderer),
            progress=progress,
            retrain=args.retrain,
        )
    postures = trained_postures(program)
    console.print(
        f"{len(models)} posture model(s) ready in {cache}: "
        f"{len(program.users)} user(s) x {', '.join(postures)}"
    )
    return 0
