"""Inputs for fuzzing the compiler, and the property every one of them must keep.

Shared by the fast CI slice (tests/compiler/test_compiler_fuzz.py) and the long run
(benchmarks/fuzz.py).  Three sources of inputs:

- programs generated from the grammar's own rules (dsl/bnet.lark as lark compiles it), with
  each terminal drawn from `TERMINAL_SAMPLES`: a random walk here, and
  `hypothesis.extra.lark.from_lark` over the same samples in the CI slice;
- every valid golden program (tests/golden/valid) and tasks/office.bnet, mutated token by
  token (deleted, duplicated, swapped, a word of the language inserted);
- the same programs mutated byte by byte (bytes flipped, inserted, deleted, a run of bytes
  copied elsewhere), decoded as `bnet` decodes a file.

`check` compiles one input in-process, as `bnet lint` and `bnet compile` would, renders its
diagnostics and returns what went wrong, if anything.
"""

from __future__ import annotations

import random
import re
import traceback
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from functools import cache
from pathlib import Path

from bnet import ir
from bnet.compiler import compile_source
from bnet.compiler.render import render_json, render_text
from bnet.dsl.lines import line_count, split_lines

REPO = Path(__file__).resolve().parents[2]
GOLDEN_VALID = REPO / "tests" / "golden" / "valid"


@cache
def seed_programs() -> tuple[tuple[Path, str], ...]:
    """Every valid golden program and the paper's experiment, with their paths (imports
    are found beside them)."""
    paths = [*sorted(GOLDEN_VALID.glob("*.bnet")), REPO / "tasks" / "office.bnet"]
    return tuple((path, path.read_text(encoding="utf-8")) for path in paths)


# ---------------------------------------------------------------------------- the property


@dataclass(frozen=True)
class Outcome:
    """What one input did: an internal error (its traceback), diagnostics whose position
    is missing or outside the source, or nothing wrong."""

    internal_error: str | None = None
    unplaced: tuple[str, ...] = ()

    @property
    def ok(self) -> bool:
        return self.internal_error is None and not self.unplaced


def _unplaced(result: object) -> list[str]:
    from bnet.compiler.pipeline import CompileResult

    assert isinstance(result, CompileResult)
    found = []
    split: dict[str, tuple[list[str], int]] = {}  # each source split once
    for diagnostic in result.diagnostics:
        for location in [diagnostic.location, *(rel.location for rel in diagnostic.related)]:
            source = result.source_of(location.path)
            span = location.span
            if source is None:
                found.append(f"{diagnostic.code.code} in {location.path}, whose source is unknown")
                continue
            if location.path not in split:
                split[location.path] = (split_lines(source), line_count(source))
            lines, last = split[location.path]
            placed = 1 <= span.line <= last and span.column >= 1
            if placed and span.line <= len(lines):
                placed = span.column <= len(lines[span.line - 1]) + 1
            # A span that is all ones is the placeholder for "no position"; in a source that
            # is not empty, a real mistake at 1:1 covers at least one character.
            if span == (1, 1, 1, 1) and source.strip():
                placed = False
            if not placed or (span.end_line, span.end_column) < (span.line, span.column):
                found.append(f"{diagnostic.code.code} {diagnostic.message!r} at {tuple(span)}")
    return found


def check(text: str, path: str = "fuzz.bnet") -> Outcome:
    """Compile `text` (lint, then lower as `bnet compile` would), render the diagnostics,
    and read the IR back; any exception is an internal error."""
    try:
        result = compile_source(text, path, lint=True)
        if result.ok:
            assert result.program is not None
            ir.parse_json(ir.dump_json(result.program))
            errors = [item for item in result.diagnostics if item.severity.value == "error"]
            assert not errors, "a program was built despite errors"
        else:
            assert any(item.severity.value == "error" for item in result.diagnostics), (
                "no program and no error"
            )
        render_text(result.diagnostics, result.source_of)
        render_json(result.diagnostics)
    except Exception:  # the property is that nothing but a diagnostic comes out
        return Outcome(internal_error=traceback.format_exc())
    return Outcome(unplaced=tuple(_unplaced(result)))


def decoded(data: bytes) -> str:
    """Bytes as a `bnet` command would read them: UTF-8 text; what is not UTF-8 is refused
    whole (E002) before the compiler sees it, so the rest of such an input is read with
    replacement characters to still reach the parser."""
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError:
        return data.decode("utf-8", errors="replace")


# ---------------------------------------------------------------------------- terminals

NAMES = [
    "a", "b", "c", "t", "x", "seek", "visit", "wander", "explore", "avoid", "T0", "T1", "ann",
    "home", "lab", "demo", "std", "laser_avoid", "goal_attraction", "space_attraction",
    "nearest_obstacle", "visible", "near", "holding", "kneeling", "standing", "arms_up",
    "target", "length", "time", "bool", "number", "low", "medium", "high", "fifo",
    "priority", "bounds", "robot", "box", "person", "wall", "desk", "hair", "skin", "shirt",
    "trousers", "shoes", "red", "black", "navy", "tan", "height", "size", "step", "started",
    "finished", "requested", "start", "finish", "switch", "show", "walk", "wait", "leave",
    "approach", "request_after", "approach_distance", "safe_distance", "goal", "t_1",
]  # fmt: skip

# What each terminal of the grammar may be written as; keywords are their own text.
# fmt: off
TERMINAL_SAMPLES: dict[str, list[str]] = {
    "NAME": NAMES,
    "QUANTITY": [
        "0.8 m", "1 m", "20 s", "2 min", "90 deg", "1.5 rad", "0.3 m/s", "5 cm", "10 mm",
        "250 ms", ".5 m", "1e3 s", "2.m", "1e400 m", "0 s", "0.9 km", "3 sec", "1e9 m",
    ],
    "NUMBER": ["0", "1", "2", "0.5", "1.0", "3.25", ".5", "1e3", "1e400", "10", "255"],
    "SIGNED_NUMBER": ["0", "1", "0.5", "-0.5", "+1", "1.0", "0.25", "1e400", "-1e-9", "2"],
    "INT": ["0", "1", "2", "3", "10"],
    "STRING": ['"Wander"', '"lib.bnet"', '""', '"a \\"quoted\\" word"', '"modules/std.bnet"'],
    "BAC_PATTERN": ["1", "0", "x", "1x", "01", "x1", "10x", "xx1", "1?", "11x0"],
    "LINK": ["->", "=>", "==>"],
    "COMPARE": ["<", "<=", ">", ">=", "==", "!="],
    "MUL_OP": ["*", "/"],
}
# fmt: on


@cache
def _grammar() -> tuple[dict[str, list[tuple[str, ...]]], dict[str, str], frozenset[str]]:
    """The grammar as lark compiles it: each rule's expansions as symbol names, the literal
    text of each keyword and punctuation terminal, and the set of terminal names."""
    from lark import Lark
    from lark.grammar import Terminal
    from lark.lexer import PatternStr

    lark = Lark.open(str(REPO / "dsl" / "bnet.lark"), parser="lalr", maybe_placeholders=True)
    terminals, rules, _ = lark.grammar.compile(["start"], ())
    literals = {
        str(terminal.name): str(terminal.pattern.value)
        for terminal in terminals
        if isinstance(terminal.pattern, PatternStr)
    }
    expansions: dict[str, list[tuple[str, ...]]] = {}
    for rule in rules:
        names = tuple(str(symbol.name) for symbol in rule.expansion)
        expansions.setdefault(str(rule.origin.name), []).append(names)
    used = frozenset(
        str(symbol.name)
        for rule in rules
        for symbol in rule.expansion
        if isinstance(symbol, Terminal)
    )
    missing = sorted(used - set(literals) - set(TERMINAL_SAMPLES))
    assert not missing, f"TERMINAL_SAMPLES lacks terminals of the grammar: {missing}"
    return expansions, literals, used


def terminal_choices(name: str) -> list[str]:
    _, literals, _ = _grammar()
    return [literals[name]] if name in literals else TERMINAL_SAMPLES[name]


@cache
def _heights() -> dict[str, int]:
    """For each rule, the fewest nested rules any of its derivations needs: the walk takes
    the expansion that ends soonest once its budget is spent."""
    expansions, _, terminals = _grammar()
    height = {name: 0 for name in terminals}
    changed = True
    while changed:
        changed = False
        for rule, options in expansions.items():
            best = min(
                (1 + max((height.get(symbol, 10**9) for symbol in option), default=0))
                for option in options
            )
            if best < height.get(rule, 10**9):
                height[rule] = best
                changed = True
    return height


def grammar_program(rng: random.Random, budget: int = 120) -> str:
    """A program derived from the grammar's rules, about `budget` terminals long."""
    expansions, _, terminals = _grammar()
    heights = _heights()
    out: list[str] = []
    stack = ["start"]
    while stack:
        symbol = stack.pop()
        if symbol in terminals:
            out.append(rng.choice(terminal_choices(symbol)))
            out.append("\n" if out[-1] in ("}", "{") or rng.random() < 0.08 else " ")
            continue
        options = expansions[symbol]
        if len(out) < 2 * budget:
            # Lark's repetitions (`__name_star_0: x | __name_star_0 x`) and optional parts
            # would end after a few items if every expansion were as likely.
            if symbol == "start" or (symbol.startswith("__") and rng.random() < 0.75):
                options = [max(options, key=len)]
        else:
            cheapest = min(max((heights[part] for part in option), default=0) for option in options)
            options = [
                option
                for option in options
                if max((heights[part] for part in option), default=0) == cheapest
            ]
        stack.extend(reversed(rng.choice(options)))
    return "".join(out)


# ---------------------------------------------------------------------------- mutations

# Words, numbers with units, arrows and single punctuation marks.
TOKEN = re.compile(r"==>|=>|->|\d+(?:\.\d+)?\s*(?:m/s|min|deg|rad|cm|mm|ms|m|s)\b|\w+|\S")

VOCABULARY = [
    "import", "from", "as", "std", '"lib.bnet"', "schema", "sensor", "predicate", "posture",
    "target", "behavior", "fusion", "network", "task", "user", "interaction", "queue", "world",
    "scenario", "uses", "weights", "goal", "default", "node", "priority", "idle", "low",
    "medium", "high", "when", "and", "or", "not", "true", "false", "clothing", "bounds", "room",
    "box", "robot", "person", "wall", "at", "on", "step", "started", "completed", "expect",
    "requests", "switch", "to", "for", "within", "approach", "show", "leave", "walk", "wait",
    "laser_avoid", "goal_attraction", "visible", "near", "holding", "kneeling", "standing",
    "T0", "T1", "x", "t", "length", "number", "bool", "rgb", "red",
    "0.5 m", "2 s", "90 deg", "1.2", "-3", "1e9", "1e400 m", "1e308", "10", "1x0", "xx", "01",
    "0", "1", "0.9 km", "3 sec", "not not not not",
    "{", "}", "(", ")", "[", "]", ":", ",", ".", "=", "->", "=>", "==>", "<", "<=", ">", "==",
    "+", "-", "*", "/", "#", "@", ";", "'", '"', "\\", "\n", "\n", "\n", " ", "\t",
    "\r", "\r\n", "\f", "\v", "\x1c", "\x85", "\u2028", "\u2029", "\ufeff", "\x00",
    "# bnet: allow W101", "# bnet: allow-file E201",
]  # fmt: skip


def mutate_tokens(text: str, rng: random.Random) -> str:
    """One token deleted, duplicated, swapped with another, or a word inserted; or a line
    deleted, duplicated or swapped; now and then a run of tokens repeated hundreds of
    times (long chains, deep nesting, many declarations: what recursion and quadratic
    loops fail on)."""
    if rng.random() < 0.02:
        return _repeated_run(text, rng)
    kind = rng.randrange(7)
    if kind < 3:
        spans = [match.span() for match in TOKEN.finditer(text)] or [(0, 0)]
        start, end = rng.choice(spans)
        if kind == 0:
            return text[:start] + text[end:]
        if kind == 1:
            return text[:end] + " " + text[start:end] + text[end:]
        (a0, a1), (b0, b1) = sorted([(start, end), rng.choice(spans)])
        if a1 > b0:
            return text
        return text[:a0] + text[b0:b1] + text[a1:b0] + text[a0:a1] + text[b1:]
    if kind < 6:
        lines = text.split("\n")
        index = rng.randrange(len(lines))
        if kind == 3:
            del lines[index]
        elif kind == 4:
            lines.insert(index, lines[index])
        else:
            other = rng.randrange(len(lines))
            lines[index], lines[other] = lines[other], lines[index]
        return "\n".join(lines)
    position = rng.randrange(len(text) + 1)
    return text[:position] + " " + rng.choice(VOCABULARY) + " " + text[position:]


def _repeated_run(text: str, rng: random.Random) -> str:
    spans = [match.span() for match in TOKEN.finditer(text)] or [(0, 0)]
    first = rng.randrange(len(spans))
    last = min(first + rng.randrange(6), len(spans) - 1)
    start, end = spans[first][0], spans[last][1]
    run = text[start:end] + rng.choice([" ", "\n"])
    return text[:end] + " " + run * rng.randint(100, 1500) + text[end:]


def mutate_bytes(data: bytes, rng: random.Random) -> bytes:
    """One byte flipped, inserted or deleted, or a run of bytes copied elsewhere."""
    kind = rng.randrange(4)
    position = rng.randrange(len(data) + 1)
    if kind == 0 and position < len(data):
        flipped = data[position] ^ (1 << rng.randrange(8))
        return data[:position] + bytes([flipped]) + data[position + 1 :]
    if kind == 1:
        return data[:position] + bytes([rng.randrange(256)]) + data[position:]
    if kind == 2:
        return data[:position] + data[position + 1 :]
    start = rng.randrange(len(data) + 1)
    run = data[start : start + rng.randrange(1, 40)]
    return data[:position] + run + data[position:]


# ---------------------------------------------------------------------------- streams

Generator = Callable[[random.Random], tuple[str, str]]


def _from_grammar(rng: random.Random) -> tuple[str, str]:
    return str(REPO / "fuzz.bnet"), grammar_program(rng, budget=rng.choice([20, 60, 150]))


def _token_mutant(rng: random.Random) -> tuple[str, str]:
    path, text = rng.choice(seed_programs())
    for _ in range(rng.randint(1, 4)):
        text = mutate_tokens(text, rng)
    return str(path), text


def _byte_mutant(rng: random.Random) -> tuple[str, str]:
    path, text = rng.choice(seed_programs())
    data = text.encode("utf-8")
    for _ in range(rng.randint(1, 4)):
        data = mutate_bytes(data, rng)
    return str(path), decoded(data)


GENERATORS: dict[str, Generator] = {
    "grammar": _from_grammar,
    "tokens": _token_mutant,
    "bytes": _byte_mutant,
}


def inputs(count: int, seed: int) -> Iterator[tuple[str, str, str]]:
    """`count` inputs as (kind, path, text), the same ones for the same seed: each drawn from
    its own generator with a random state made from the seed and its index."""
    kinds = list(GENERATORS)
    for index in range(count):
        rng = random.Random(f"{seed}:{index}")
        kind = kinds[index % len(kinds)]
        path, text = GENERATORS[kind](rng)
        yield kind, path, text
