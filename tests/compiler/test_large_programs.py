"""Large generated programs: the right diagnostics, and the cap on overlap reports (E403).

Speed itself is measured by benchmarks/compile.py; these check what large inputs produce.
"""

from __future__ import annotations

import pytest
from stress_programs import PRELUDE

from bnet.compiler import codes, compile_source
from bnet.compiler.fusions import MAX_OVERLAPS_REPORTED

WIDTH = 16
# After the prelude, `target t0`, the behaviors, `fusion`, `uses` and `weights`.
FIRST_ROW_LINE = PRELUDE.count("\n") + 1 + WIDTH + 4


def table(patterns: list[str], *, default: bool = True) -> str:
    behaviors = "".join(
        f"behavior b{index} = goal_attraction(goal: t0) when visible(t0)\n"
        for index in range(WIDTH)
    )
    weights = ", ".join(["0.1"] * WIDTH)
    rows = "".join(f"{pattern}: {weights}\n" for pattern in patterns)
    if default:
        rows += f"default: {weights}\n"
    uses = ", ".join(f"b{index}" for index in range(WIDTH))
    return (
        PRELUDE
        + "target t0\n"
        + behaviors
        + f"fusion f {{\nuses {uses}\nweights {{\n{rows}}}\ngoal near(t0, 1 m)\n}}\n"
        + "task T1 { priority high f }\n"
    )


def overlaps(text: str) -> list[tuple[str, int, int]]:
    result = compile_source(text, "table.bnet", lower=False)
    assert all(d.code == codes.PATTERN_OVERLAP for d in result.diagnostics), [
        d.message for d in result.diagnostics
    ]
    return [(d.message, d.location.span.line, d.location.span.column) for d in result.diagnostics]


def distinct(count: int) -> list[str]:
    return ["xxxxx" + format(index, f"0{WIDTH - 5}b") for index in range(count)]


def test_two_thousand_distinct_rows_compile_without_a_diagnostic() -> None:
    result = compile_source(table(distinct(2000)), "table.bnet")
    assert result.ok, [d.message for d in result.diagnostics[:3]]
    fusion = next(fusion for fusion in result.program.fusions if fusion.id == "f")
    assert len(fusion.weights) == 2**WIDTH


def test_every_overlap_is_reported_up_to_the_cap() -> None:
    # Row k has k fewer x's than row 0, each fixed to 0: it overlaps each of the k rows before.
    rows = ["x" * (WIDTH - k) + "0" * k for k in range(6)]
    reported = overlaps(table(rows))
    assert len(reported) == 1 + 2 + 3 + 4 + 5 == 15
    assert reported[0] == (
        f"pattern {rows[1]} overlaps pattern {rows[0]}: both match {'0' * WIDTH}",
        FIRST_ROW_LINE + 1,
        1,
    )
    last_row = {
        message.split(":")[0] for message, line, _ in reported if line == FIRST_ROW_LINE + 5
    }
    assert last_row == {f"pattern {rows[5]} overlaps pattern {earlier}" for earlier in rows[:5]}


def test_overlaps_beyond_the_cap_are_counted_in_one_summary() -> None:
    # Each pair of rows 2k, 2k + 1 shares one pattern and overlaps no other row.
    rows = ["xxxxx" + format(index // 2, f"0{WIDTH - 5}b") for index in range(2000)]
    reported = overlaps(table(rows))
    singles, summary = reported[:-1], reported[-1]
    assert len(singles) == MAX_OVERLAPS_REPORTED
    assert [line for _, line, _ in singles] == [
        FIRST_ROW_LINE + 2 * pair + 1 for pair in range(MAX_OVERLAPS_REPORTED)
    ]
    first = 2 * MAX_OVERLAPS_REPORTED + 1  # the first odd row not reported one by one
    assert summary == (
        f"the table has {1000 - MAX_OVERLAPS_REPORTED} more row(s) that overlap earlier "
        f"patterns, from pattern {rows[first]} on",
        FIRST_ROW_LINE + first,
        1,
    )


@pytest.mark.parametrize(("overlapping_rows", "summary"), [(20, False), (21, True)])
def test_the_summary_appears_only_past_the_cap(overlapping_rows: int, summary: bool) -> None:
    rows = distinct(40)
    rows += [rows[index] for index in range(overlapping_rows)]  # each repeats one row
    reported = overlaps(table(rows))
    assert len(reported) == MAX_OVERLAPS_REPORTED + summary
    assert reported[-1][0].startswith("the table has 1 more row(s)") is summary


def test_a_row_cut_short_by_the_cap_is_counted_in_the_summary() -> None:
    # The last row overlaps all 30 before it; only the first 20 of its overlaps are shown.
    rows = [*distinct(30), "x" * WIDTH]
    reported = overlaps(table(rows))
    assert len(reported) == MAX_OVERLAPS_REPORTED + 1
    assert {line for _, line, _ in reported} == {FIRST_ROW_LINE + 30}
    assert reported[-1][0] == (
        f"the table has 1 more row(s) that overlap earlier patterns, from pattern {'x' * WIDTH} on"
    )


def test_sixty_thousand_targets_are_each_in_the_program_once() -> None:
    names = [f"t{index}" for index in range(61_000)]
    text = PRELUDE + f"target {', '.join(names)}\ntask T1 {{ priority high visit(t0) }}\n"
    result = compile_source(text, "targets.bnet")
    assert result.ok, [d.message for d in result.diagnostics[:3]]
    assert list(result.program.targets[: len(names)]) == names  # the file's order, then std's
    assert len(set(result.program.targets)) == len(result.program.targets)
