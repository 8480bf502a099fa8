"""The compiler never raises: any text gives either an IR or diagnostics inside the source.

The fast slice of the fuzzing in benchmarks/fuzz.py, a few hundred inputs with fixed seeds:
programs derived from the grammar (hypothesis's `from_lark` over dsl/bnet.lark), token- and
byte-level mutants of every valid golden program, random text over the language's own
vocabulary, and arbitrary text.  Each compile also renders its diagnostics, as `bnet lint`
would (see fuzz_inputs.check).
"""

from __future__ import annotations

import random
from pathlib import Path

import pytest
from fuzz_inputs import (
    GENERATORS,
    REPO,
    VOCABULARY,
    _grammar,
    check,
    decoded,
    grammar_program,
    inputs,
    mutate_bytes,
    mutate_tokens,
    seed_programs,
    terminal_choices,
)
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from hypothesis.extra.lark import from_lark
from lark import Lark

from bnet.compiler import compile_source

FUZZ = settings(
    max_examples=60,
    deadline=None,
    derandomize=True,  # the same inputs in every run: a CI failure can be repeated
    database=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)


def _assert_holds(text: str, path: str = "fuzz.bnet") -> None:
    outcome = check(text, path)
    assert outcome.internal_error is None, f"{outcome.internal_error}\ninput:\n{text!r}"
    assert not outcome.unplaced, f"{outcome.unplaced}\ninput:\n{text!r}"


def _grammar_strategy() -> st.SearchStrategy[str]:
    """Programs from the grammar's rules; every terminal drawn from fuzz_inputs' samples,
    followed by a space so that neighbouring tokens stay apart."""
    _, _, terminals = _grammar()
    explicit = {
        name: st.sampled_from(terminal_choices(name)).map(lambda text: text + " ")
        for name in terminals
    }
    explicit["WS"] = st.sampled_from([" ", "\n", "\t"])
    explicit["COMMENT"] = st.sampled_from(["# a comment\n", "# bnet: allow W101\n"])
    lark = Lark.open(str(REPO / "dsl" / "bnet.lark"), parser="lalr", maybe_placeholders=True)
    return from_lark(lark, explicit=explicit)


@settings(FUZZ, max_examples=30)  # hypothesis draws these slowly: half the module's time
@given(text=_grammar_strategy())
def test_programs_from_the_grammar_never_crash_the_compiler(text: str) -> None:
    _assert_holds(text)


def test_most_programs_from_the_grammar_parse() -> None:
    """The generator follows the grammar: most of what it writes has no syntax error (the
    rest meets a keyword where a name was drawn, or a unit after a name)."""
    texts = [grammar_program(random.Random(seed), budget=40) for seed in range(60)]
    parsed = [
        text
        for text in texts
        if not any(item.code.code == "E001" for item in compile_source(text, "g.bnet").diagnostics)
    ]
    assert len(parsed) >= len(texts) // 2


@pytest.mark.parametrize("kind", sorted(GENERATORS))
def test_seeded_inputs_never_crash_the_compiler(kind: str) -> None:
    """Inputs as benchmarks/fuzz.py makes them, 30 of each kind."""
    for index, (_, path, text) in enumerate(inputs(90, seed=2026)):
        if index % len(GENERATORS) == sorted(GENERATORS).index(kind) and text:
            _assert_holds(text, path)


@FUZZ
@given(data=st.data())
def test_mutated_golden_programs_never_crash_the_compiler(data: st.DataObject) -> None:
    path, text = data.draw(st.sampled_from(seed_programs()), label="program")
    rng = random.Random(data.draw(st.integers(0, 2**32), label="seed"))
    if data.draw(st.booleans(), label="bytes"):
        raw = text.encode("utf-8")
        for _ in range(data.draw(st.integers(1, 4), label="edits")):
            raw = mutate_bytes(raw, rng)
        text = decoded(raw)
    else:
        for _ in range(data.draw(st.integers(1, 4), label="edits")):
            text = mutate_tokens(text, rng)
    _assert_holds(text, str(path))


@FUZZ
@given(words=st.lists(st.sampled_from(VOCABULARY), max_size=80))
def test_random_text_over_the_vocabulary_never_crashes_the_compiler(words: list[str]) -> None:
    _assert_holds(" ".join(words))


@FUZZ
@given(text=st.text(max_size=200))
def test_arbitrary_text_never_crashes_the_compiler(text: str) -> None:
    _assert_holds(text)


@pytest.mark.parametrize("path", [path for path, _ in seed_programs()], ids=lambda path: path.name)
def test_the_unmutated_programs_pass_the_property(path: Path) -> None:
    text = path.read_text(encoding="utf-8")
    result = compile_source(text, str(path), lint=True)
    assert result.ok, result.diagnostics
    _assert_holds(text, str(path))


# ---------------------------------------------------------------------------- found by fuzzing


@pytest.mark.parametrize(
    "text",
    [
        'import "lib\x00.bnet" as lib\n',  # a NUL in an import path (ValueError from open)
        'from "\x00" import a\n',
    ],
    ids=["import-as", "from-import"],
)
def test_regressions_found_by_fuzzing(text: str) -> None:
    _assert_holds(text)
    (diagnostic,) = compile_source(text, "nul.bnet").diagnostics
    assert diagnostic.code.code == "E101"
    assert "no file can have that name" in diagnostic.message
