"""The world rules the simulator also keeps are the compiler's: a compiled world passes them.

Each case edits the valid golden world and expects the one diagnostic the rule gives, at the
property that breaks it.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import pytest

from bnet.compiler import codes, compile_source
from bnet.robots import CarryObject, WorldError, office_world, validate_world

WORLD = Path(__file__).resolve().parents[1] / "golden" / "valid" / "world.bnet"
CUP = "object cup  (2 m, 1 m) { color: rgb(250, 250, 250), size: 8 cm }"
BALL = "object ball (3 m, 6 m) { color: orange }"


def compile_with(old: str, new: str) -> list[tuple[str, int, int]]:
    text = WORLD.read_text(encoding="utf-8")
    assert old in text
    result = compile_source(text.replace(old, new), "world.bnet")
    return [
        (d.message, d.location.span.line, d.location.span.column)
        for d in result.diagnostics
        if d.code == codes.BAD_ELEMENT
    ]


@pytest.mark.parametrize("size", ["30 cm", "0.3 m", "1 cm", "8 cm"])
def test_objects_the_gripper_can_hold_compile(size: str) -> None:
    assert compile_with(CUP, CUP.replace("8 cm", size)) == []


@pytest.mark.parametrize("size", ["31 cm", "5 mm", "2 m"])
def test_an_object_the_gripper_cannot_hold_is_refused_where_its_size_is(size: str) -> None:
    line = WORLD.read_text(encoding="utf-8").splitlines().index(f"    {CUP}") + 1
    column = len("    " + CUP[: CUP.index("8 cm")]) + 1
    assert compile_with(CUP, CUP.replace("8 cm", size)) == [
        ("'size' must lie in [0.01 m, 0.3 m] to fit the gripper", line, column)
    ]


def test_a_person_may_hold_several_objects_at_the_start() -> None:
    held_cup = CUP.replace("size: 8 cm", "size: 8 cm, held_by: ann")
    held_ball = BALL.replace("orange", "orange, held_by: ann")
    text = WORLD.read_text(encoding="utf-8").replace(CUP, held_cup).replace(BALL, held_ball)
    result = compile_source(text, "world.bnet")
    assert [d.message for d in result.diagnostics] == []
    assert result.program is not None
    objects = result.program.worlds[0].objects
    assert [o.name for o in objects if o.held_by == "ann"] == ["cup", "ball"]


def test_the_simulator_words_the_same_rule() -> None:
    crate = CarryObject("crate", (8.0, 1.0), "pink", size=0.5)
    with pytest.raises(WorldError, match=r"size 0.5 m must lie in \[0.01 m, 0.3 m\] to fit"):
        validate_world(replace(office_world(), objects=(crate,)))
