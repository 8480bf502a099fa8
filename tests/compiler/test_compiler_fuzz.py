"""The compiler never raises: any text gives either an IR or diagnostics inside the source.

Inputs are tasks/office.bnet mutated token- and line-wise (deleted, duplicated, swapped,
random characters inserted) and random text over the language's own vocabulary.  Each
compile also renders its diagnostics, as `bnet lint` would.
"""

from __future__ import annotations

import re
from pathlib import Path

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from bnet import ir
from bnet.compiler import compile_source
from bnet.compiler.render import render_json, render_text

REPO = Path(__file__).resolve().parents[2]
OFFICE = (REPO / "tasks" / "office.bnet").read_text(encoding="utf-8")
# Words, numbers with units, arrows and single punctuation marks, each with the spaces after it.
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
    "0", "1", "not not not not",
    "{", "}", "(", ")", "[", "]", ":", ",", ".", "=", "->", "=>", "==>", "<", "<=", ">", "==",
    "+", "-", "*", "/", "#", "@", ";", "'", '"', "\\", "\n", "\n", "\n", " ", "\t",
    "# bnet: allow W101", "# bnet: allow-file E201",
]  # fmt: skip


MUTATIONS = [
    "delete", "duplicate", "swap", "delete_line", "duplicate_line", "swap_lines",
    "insert_char", "insert_word",
]  # fmt: skip


def _mutate(text: str, data: st.DataObject) -> str:
    """Apply one random token-, line- or character-level edit."""
    kind = data.draw(st.sampled_from(MUTATIONS), label="mutation")
    if kind in ("delete", "duplicate", "swap"):
        spans = [match.span() for match in TOKEN.finditer(text)] or [(0, 0)]
        index = data.draw(st.integers(0, len(spans) - 1), label="token")
        start, end = spans[index]
        if kind == "delete":
            return text[:start] + text[end:]
        if kind == "duplicate":
            return text[:end] + " " + text[start:end] + text[end:]
        other = data.draw(st.integers(0, len(spans) - 1), label="other token")
        (a0, a1), (b0, b1) = sorted([spans[index], spans[other]])
        if a1 > b0:
            return text
        return text[:a0] + text[b0:b1] + text[a1:b0] + text[a0:a1] + text[b1:]
    if kind in ("delete_line", "duplicate_line", "swap_lines"):
        lines = text.split("\n")
        index = data.draw(st.integers(0, len(lines) - 1), label="line")
        if kind == "delete_line":
            del lines[index]
        elif kind == "duplicate_line":
            lines.insert(index, lines[index])
        else:
            other = data.draw(st.integers(0, len(lines) - 1), label="other line")
            lines[index], lines[other] = lines[other], lines[index]
        return "\n".join(lines)
    position = data.draw(st.integers(0, len(text)), label="position")
    if kind == "insert_char":
        inserted = data.draw(st.characters(codec="utf-8"), label="character")
    else:
        inserted = " " + data.draw(st.sampled_from(VOCABULARY), label="word") + " "
    return text[:position] + inserted + text[position:]


def _check(text: str) -> None:
    """The property: no exception, and every diagnostic points inside its own source."""
    result = compile_source(text, "office.bnet", lint=True)
    assert result.ok == (result.program is not None)
    if result.ok:
        assert not [item for item in result.diagnostics if item.severity.value == "error"]
        ir.parse_json(ir.dump_json(result.program))
    else:
        assert any(item.severity.value == "error" for item in result.diagnostics)
    for diagnostic in result.diagnostics:
        for location in [diagnostic.location, *(rel.location for rel in diagnostic.related)]:
            source = result.source_of(location.path)
            assert source is not None, location.path
            span = location.span
            assert 1 <= span.line <= source.count("\n") + 1, (diagnostic, span)
            assert span.column >= 1, (diagnostic, span)
            assert (span.end_line, span.end_column) >= (span.line, span.column), diagnostic
    render_text(result.diagnostics, result.source_of)
    render_json(result.diagnostics)


FUZZ = settings(
    max_examples=150,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)


@FUZZ
@given(data=st.data())
def test_mutated_office_program_never_crashes_the_compiler(data: st.DataObject) -> None:
    text = OFFICE
    for _ in range(data.draw(st.integers(1, 4), label="edits")):
        text = _mutate(text, data)
    _check(text)


@FUZZ
@given(words=st.lists(st.sampled_from(VOCABULARY), max_size=80))
def test_random_text_over_the_vocabulary_never_crashes_the_compiler(words: list[str]) -> None:
    _check(" ".join(words))


@FUZZ
@given(text=st.text(max_size=200))
def test_arbitrary_text_never_crashes_the_compiler(text: str) -> None:
    _check(text)


def test_the_unmutated_program_passes_the_property() -> None:
    result = compile_source(OFFICE, "office.bnet", lint=True)
    assert result.ok
    assert result.diagnostics == []
    _check(OFFICE)
