"""Checking one document in-process: completion in import lists, and a compiler bug that
must not take the server down."""

from __future__ import annotations

from pathlib import Path

from bnet.dsl import syntax as s
from bnet.lsp.analysis import analyse
from bnet.lsp.completion import complete

OFFICE = Path(__file__).resolve().parents[2] / "tasks" / "office.bnet"


TOUR = """\
import std
from std import nearest_obstacle, visible, near, kneeling

target a, b

behavior avoid = std.laser_avoid(safe_distance: 0.6 m)  when nearest_obstacle < 0.9 m
behavior seek(t: target) = std.goal_attraction(goal: t)  when visible(t)

fusion visit(t: target) {
    uses avoid, seek(t)
    weights {
        1x: 0.6, 0.4
        01: 0.0, 1.0
        default: 1.0, 0.0
    }
    goal near(t, 1.0 m)
}

network tour(first: target, second: target) {
    visit(first) -> visit(second)
}

task T0 "Wait" {
    priority low
    idle
    visit(a)
}

task T1 "Tour" {
    priority high
    tour(a, b) -> tour(b, a)
}

user u {
    clothing { hair: black, skin: tan, shirt: red, trousers: navy, shoes: black }
    kneeling -> T1
}
"""


def read_nothing(path: str) -> str:
    raise OSError(2, "No such file or directory")


def test_an_import_list_completes_with_what_the_module_declares() -> None:
    text = OFFICE.read_text(encoding="utf-8")
    analysis = analyse("file:///office.bnet", str(OFFICE), text, 1, read_nothing)
    # The import list's continuation line that names object_in_reach (bnet fmt refills it).
    line = next(
        number
        for number, content in enumerate(text.split("\n"), 1)
        if content.startswith("                ") and "object_in_reach," in content
    )
    labels = {
        item.label for item in complete(analysis.index, str(OFFICE), "                ", line)
    }
    assert {"laser_avoid", "open_space", "bearing_to", "standing", "requester"} <= labels
    assert "visit" not in labels and "t" not in labels  # not std's, nor a parameter


def test_a_compiler_bug_is_reported_not_raised() -> None:
    def broken_parse(text: str, path: str) -> s.Module:
        raise RuntimeError("the parser fell over")

    analysis = analyse("file:///x.bnet", "x.bnet", "task T0 {}", 3, read_nothing, broken_parse)
    assert analysis.failure is not None
    assert "RuntimeError: the parser fell over" in analysis.failure
    assert "bug in bnet" in analysis.failure
    assert analysis.index is None and analysis.diagnostics == []


def test_networks_qualified_names_and_named_arguments_are_indexed() -> None:
    analysis = analyse("file:///tour.bnet", "tour.bnet", TOUR, 1, read_nothing)
    assert analysis.diagnostics == [] and analysis.index is not None
    index = analysis.index
    lines = TOUR.split("\n")

    def uses(name: str, kind: str) -> list[tuple[int, str]]:
        declaration = next(d for d in index.declarations if d.name == name and d.kind == kind)
        return [
            (ref.span.line, lines[ref.span.line - 1][ref.span.column - 1 : ref.span.end_column - 1])
            for ref in index.uses_of(declaration)
        ]

    assert uses("tour", "network") == [(31, "tour"), (31, "tour")]
    assert uses("laser_avoid", "schema") == [(6, "laser_avoid")]  # written std.laser_avoid
    assert uses("first", "parameter") == [(20, "first")]
    assert uses("goal", "parameter") == [(7, "goal")]  # the named argument of std's schema
    assert uses("a", "target") == [(26, "a"), (31, "a"), (31, "a")]
    assert uses("T1", "task") == [(36, "T1")]  # the binding
