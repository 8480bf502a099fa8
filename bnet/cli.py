"""The `bnet` command: one entry point, subcommands in `bnet.commands`, errors caught once.

Exit codes: 0 success, 1 errors in the input (diagnostics, bad files, failed checks),
2 usage errors, 3 internal errors (a bug in bnet; `--debug` shows the traceback), 128+N
stopped by signal N (130 Ctrl-C, 129 SIGHUP, 143 SIGTERM).
"""

from __future__ import annotations

import argparse
import importlib
import os
import sys
import traceback
from collections.abc import Sequence

from bnet import __version__
from bnet.commands.termination import Terminated
from bnet.common.errors import BnetError

# Subcommand name -> module under bnet.commands. Modules are imported only when their command
# runs, so `bnet lint` never pays for numpy, OpenCV or pybullet.
COMMANDS: dict[str, str] = {
    "compile": "compile",
    "lint": "lint",
    "fmt": "fmt",
    "explain": "explain",
    "run": "run",
    "report": "report",
    "train": "train",
    "eval-perception": "eval_perception",
    "judge": "judge",
    "sweep": "sweep",
    "soak": "soak",
    "view": "view",
    "graph": "graph",
    "lsp": "lsp",
}

EXIT_INTERNAL_ERROR = 3
EXIT_BROKEN_PIPE = 128 + 13  # as a shell reports a process ended by SIGPIPE


def build_parser(selected: str | None) -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="bnet",
        description="Compile, check and run behavior-network tasks for service robots.",
    )
    parser.add_argument("--version", action="version", version=f"bnet {__version__}")
    parser.add_argument("--debug", action="store_true", help="show a traceback for internal errors")
    subparsers = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name, module_name in COMMANDS.items():
        if selected is not None and name != selected:
            # A cheap placeholder keeps `bnet --help` complete without importing every command.
            subparsers.add_parser(name, add_help=False)
            continue
        module = importlib.import_module(f"bnet.commands.{module_name}")
        module.register(subparsers)
    return parser


def _selected_command(argv: Sequence[str]) -> str | None:
    for arg in argv:
        if arg in COMMANDS:
            return arg
        if not arg.startswith("-"):
            return None
    return None


def main(argv: Sequence[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    debug = "--debug" in argv
    selected = _selected_command(argv)
    try:
        parser = build_parser(selected)
        args = parser.parse_args(argv)
        if args.command is None:
            parser.print_help()
            return 2
        if selected is None:
            # Only the placeholder was registered: rebuild with the real subparser.
            args = build_parser(args.command).parse_args(argv)
        return int(args.handler(args))
    except BnetError as error:
        print(f"error: {error}" if not error.location() else str(error), file=sys.stderr)
        return error.exit_code
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        # The reader of our output went away (`bnet explain | head`): stop quietly, as
        # command-line tools do, and keep Python from failing again on flushing at exit.
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return EXIT_BROKEN_PIPE
    except Terminated as stop:
        print(f"terminated by {stop.name}", file=sys.stderr)
        return stop.exit_code
    except SystemExit as exit_request:
        return exit_request.code if isinstance(exit_request.code, int) else 2
    except Exception as bug:  # the one place where a bug becomes a clean report
        if debug:
            traceback.print_exc()
        else:
            print(
                f"internal error: {type(bug).__name__}: {bug}\n"
                "This is a bug in bnet; run again with --debug for the traceback.",
                file=sys.stderr,
            )
        return EXIT_INTERNAL_ERROR
