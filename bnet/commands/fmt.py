"""`bnet fmt FILE...`: rewrite .bnet files in the canonical layout (docs/language.md, "Layout").

A file is written only when formatting provably changed nothing but its layout: the same
tokens and comments, and (when it compiles) the same IR.  A file with a syntax error, or one
that would fail that check, is left as it was and the command exits 1.
"""

from __future__ import annotations

import argparse
import difflib
import json
import os
import sys
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

from bnet.common.errors import BnetError

if TYPE_CHECKING:
    from bnet.compiler.pipeline import CompileResult

STDIN = "-"


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "fmt",
        help="rewrite .bnet files in the canonical layout",
        description="Rewrite .bnet files in one canonical layout; folders are searched for "
        "*.bnet, and `-` formats standard input to standard output. Exit codes: 0 done (or, "
        "with --check/--diff, nothing to change), 1 files that would change, syntax errors "
        "or a failed self-check, 2 usage.",
    )
    parser.add_argument("paths", nargs="+", metavar="FILE", help=".bnet files or folders")
    mode = parser.add_mutually_exclusive_group()
    mode.add_argument(
        "--check", action="store_true", help="write nothing; list the files that would change"
    )
    mode.add_argument(
        "--diff", action="store_true", help="write nothing; show what would change as a diff"
    )
    parser.set_defaults(handler=run)


@dataclass
class _Outcome:
    path: str
    original: str
    formatted: str | None  # None: not formatted (the error was reported)

    @property
    def changed(self) -> bool:
        return self.formatted is not None and self.formatted != self.original


def run(args: argparse.Namespace) -> int:
    if args.paths == [STDIN]:
        return _run_stdin(args)
    outcomes = [_format_file(path) for path in _bnet_files(args.paths)]
    failed = sum(outcome.formatted is None for outcome in outcomes)
    changed = [outcome for outcome in outcomes if outcome.changed]
    for outcome in changed:
        if args.diff:
            sys.stdout.write(_diff(outcome))
        elif args.check:
            print(f"would reformat {outcome.path}")
        else:
            _write(Path(outcome.path), str(outcome.formatted))
    verb = "would be reformatted" if args.check or args.diff else "reformatted"
    unchanged = len(outcomes) - len(changed) - failed
    report = f"{len(changed)} file(s) {verb}, {unchanged} unchanged"
    print(report + (f", {failed} not formatted" if failed else ""), file=sys.stderr)
    if failed or (changed and (args.check or args.diff)):
        return 1
    return 0


def _run_stdin(args: argparse.Namespace) -> int:
    outcome = _format_text(sys.stdin.read(), "<stdin>")
    if outcome.formatted is None:
        return 1
    if args.diff:
        sys.stdout.write(_diff(outcome))
    elif not args.check:
        sys.stdout.write(outcome.formatted)
    return 1 if outcome.changed and (args.check or args.diff) else 0


def _bnet_files(paths: list[str]) -> list[str]:
    """The named files, and every *.bnet under the named folders (hidden folders skipped)."""
    files: list[str] = []
    for name in paths:
        path = Path(name)
        if path.is_dir():
            found = sorted(
                found
                for found in path.rglob("*.bnet")
                if not any(part.startswith(".") for part in found.relative_to(path).parts)
            )
            files += [str(item) for item in found]
        elif path.exists():
            files.append(name)
        else:
            raise BnetError("no such file or folder", path=name)
    return files


def _format_file(path: str) -> _Outcome:
    try:
        text = Path(path).read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as error:
        reason = error.strerror if isinstance(error, OSError) else "it is not UTF-8 text"
        print(f"{path}: error[E002]: cannot read the file: {reason}", file=sys.stderr)
        return _Outcome(path, "", None)
    return _format_text(text, path)


def _format_text(text: str, path: str) -> _Outcome:
    from bnet.compiler.pipeline import compile_source
    from bnet.compiler.render import render_text
    from bnet.dsl.format import LayoutChangedTokens, check_same_tokens, format_source

    before = compile_source(text, path, lint=True)
    syntax = [
        item
        for item in before.diagnostics
        if item.code.code == "E001" and item.location.path == path
    ]
    if syntax:
        sys.stderr.write(render_text(syntax, before.source_of))
        print(f"{path}: not formatted: fix the syntax error first", file=sys.stderr)
        return _Outcome(path, text, None)
    formatted = format_source(text)
    if formatted == text:
        return _Outcome(path, text, formatted)
    try:
        check_same_tokens(text, formatted)
    except LayoutChangedTokens as error:
        return _refused(path, text, str(error))
    after = compile_source(formatted, path, lint=True)
    if _meaning(before) != _meaning(after):
        return _refused(path, text, "the compiled program would differ")
    return _Outcome(path, text, formatted)


def _meaning(result: CompileResult) -> object:
    """What a layout must not change: the IR (without the source's hash) and which codes are
    reported, warnings and what `# bnet: allow` silences included."""
    from bnet import ir

    codes = sorted(item.code.code for item in result.diagnostics)
    if result.program is None:
        return codes
    document = json.loads(ir.dump_json(result.program))
    document.pop("source_sha256", None)
    return codes, document


def _refused(path: str, text: str, reason: str) -> _Outcome:
    print(
        f"{path}: not formatted: {reason} (a bug in bnet fmt; the file is untouched, "
        "please report it with the file)",
        file=sys.stderr,
    )
    return _Outcome(path, text, None)


def _diff(outcome: _Outcome) -> str:
    return "".join(
        difflib.unified_diff(
            outcome.original.splitlines(keepends=True),
            str(outcome.formatted).splitlines(keepends=True),
            fromfile=f"{outcome.path} (original)",
            tofile=f"{outcome.path} (formatted)",
        )
    )


def _write(path: Path, text: str) -> None:
    """Replace the file in one step: a crash mid-write never leaves half a program.  A link
    stays a link: the file it points to is the one replaced."""
    target = path.resolve()
    try:
        mode = target.stat().st_mode & 0o7777
        handle, temporary = tempfile.mkstemp(
            dir=target.parent, prefix=f".{target.name}.", text=True
        )
        try:
            with os.fdopen(handle, "w", encoding="utf-8", newline="") as stream:
                stream.write(text)
            os.chmod(temporary, mode)
            os.replace(temporary, target)
        except BaseException:
            os.unlink(temporary)
            raise
    except OSError as error:
        raise BnetError(f"cannot write the formatted file: {error.strerror}", path=path) from None
    print(f"reformatted {path}", file=sys.stderr)
