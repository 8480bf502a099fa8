"""Behavior primitives and fusion primitives: their checks and the BAC weight tables.

A table row's pattern has one character per behavior, in `uses` order: 1 the behavior is
applicable, 0 it is not, x either.  The dense table has 2**n rows; row i holds the weights
for the applicability vector whose binary value is i, the first behavior being the most
significant bit.  Patterns may not overlap, and every vector must be covered by a pattern
or by the `default` row.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from bnet.compiler import codes
from bnet.compiler.context import Context
from bnet.compiler.diagnostics import Location, Related
from bnet.compiler.scope import ModuleScope, Symbol
from bnet.dsl import syntax as s
from bnet.ir import MAX_FUSION_BEHAVIORS

PATTERN_BITS = {"0": "0", "1": "1", "x": "x", "X": "x"}
# A table with thousands of overlapping rows would bury everything else under its reports.
MAX_OVERLAPS_REPORTED = 20


@dataclass(frozen=True)
class TableRow:
    pattern: str | None  # normalised to 0/1/x; None for the default row
    weights: tuple[float, ...]
    row: s.WeightRow


@dataclass(frozen=True)
class FusionShape:
    uses: s.Uses
    rows: tuple[TableRow, ...]
    goal: s.Goal
    behaviors: tuple[Symbol | None, ...]


def check_behavior(ctx: Context, scope: ModuleScope, decl: s.BehaviorDecl) -> None:
    params = ctx.expressions.check_params(ctx.env(scope), decl.params)
    env = ctx.env(scope, params)
    schema = ctx.lookup(scope, decl.call.callee, ("schema",), "a motor schema")
    if schema is not None:
        schema_decl: s.SchemaDecl = schema.decl
        ctx.expressions.check_params(ctx.env(schema.module), schema_decl.params)
        bound = ctx.expressions.bind_arguments(
            decl.call, schema_decl.params, env, f"schema '{decl.call.callee.text}'", schema
        )
        for name, value in (bound or {}).items():
            ctx.expressions.require_constant(value, env, f"argument '{name}'")
    if decl.when is not None:
        ctx.expressions.expect(decl.when, env, "bool", "a behavior's precondition")


def check_use(
    ctx: Context,
    scope: ModuleScope,
    use: s.Use,
    params: dict[str, str | None],
    kinds: tuple[str, ...],
    wanted: str,
) -> Symbol | None:
    """Check one use of a parameterised declaration, `name` or `name(args)`."""
    callee = use.callee if isinstance(use, s.Call) else use
    symbol = ctx.lookup(scope, callee, kinds, wanted)
    if symbol is None:
        return None
    declared = symbol.decl.params
    call = use if isinstance(use, s.Call) else s.Call(callee, (), use.span)
    env = ctx.env(scope, params)
    bound = ctx.expressions.bind_arguments(
        call, declared, env, f"{symbol.kind} '{callee.text}'", symbol
    )
    if bound is None:
        return None
    # Arguments are bound when the program compiles: each use is its own instance.
    constant = [
        ctx.expressions.require_constant(value, env, f"argument '{name}'")
        for name, value in bound.items()
    ]
    return symbol if all(constant) else None


def check_fusion(ctx: Context, scope: ModuleScope, decl: s.FusionDecl) -> FusionShape | None:
    params = ctx.expressions.check_params(ctx.env(scope), decl.params)
    sections: dict[type, list] = {s.Uses: [], s.Weights: [], s.Goal: []}
    for section in decl.sections:
        sections[type(section)].append(section)
    words = {s.Uses: "uses", s.Weights: "weights", s.Goal: "goal"}
    for kind, found in sections.items():
        if not found:
            ctx.error(
                scope,
                codes.FUSION_SHAPE,
                f"fusion primitive '{decl.name.text}' has no `{words[kind]}` section",
                decl.name.span,
                hint={
                    s.Uses: "list its behaviors: uses avoid, seek(t)",
                    s.Weights: "give its BAC table: weights { default: 1.0, 0.0 }",
                    s.Goal: "say what it achieves: goal near(t, 1 m)",
                }[kind],
            )
        for extra in found[1:]:
            ctx.error(
                scope,
                codes.FUSION_SHAPE,
                f"a second `{words[kind]}` section in '{decl.name.text}'",
                extra.span,
                related=[Related(Location(scope.path, found[0].span), "the first one")],
            )
    env = ctx.env(scope, params)
    goal: s.Goal | None = sections[s.Goal][0] if sections[s.Goal] else None
    if goal is not None:
        ctx.expressions.expect(goal.condition, env, "bool", "a goal")
    if not sections[s.Uses]:
        return None
    uses: s.Uses = sections[s.Uses][0]
    behaviors = tuple(
        check_use(ctx, scope, use, params, ("behavior",), "a behavior primitive")
        for use in uses.items
    )
    width = len(uses.items)
    if width > MAX_FUSION_BEHAVIORS:
        ctx.error(
            scope,
            codes.TOO_MANY_BEHAVIORS,
            f"'{decl.name.text}' fuses {width} behaviors; the most is {MAX_FUSION_BEHAVIORS}",
            uses.span,
            notes=[f"its dense BAC table would need 2^{width} rows"],
            hint="split it into several fusion primitives linked in a network",
        )
        return None
    if not sections[s.Weights]:
        return None
    rows = _check_rows(ctx, scope, sections[s.Weights][0], width)
    if rows is None or goal is None:
        return None
    _check_coverage(ctx, scope, decl, rows, width)
    return FusionShape(uses, rows, goal, behaviors)


def _check_rows(
    ctx: Context, scope: ModuleScope, weights: s.Weights, width: int
) -> tuple[TableRow, ...] | None:
    rows: list[TableRow] = []
    ok = True
    default: s.WeightRow | None = None
    for row in weights.rows:
        pattern = None
        if row.pattern is None:
            if default is not None:
                ctx.error(
                    scope,
                    codes.PATTERN_OVERLAP,
                    "a second default row",
                    row.pattern_span,
                    related=[
                        Related(Location(scope.path, default.pattern_span), "the first default row")
                    ],
                    hint="a table has at most one default row; remove one of them",
                )
                ok = False
                continue
            default = row
        else:
            pattern = _normalise_pattern(ctx, scope, row, width)
            ok &= pattern is not None
        values = tuple(weight.value for weight in row.weights)
        if len(values) != width:
            ctx.error(
                scope,
                codes.WEIGHT_COUNT,
                f"this row has {len(values)} weight(s), but the fusion primitive uses "
                f"{width} behavior(s)",
                row.span,
                hint="give one weight per behavior, in `uses` order",
            )
            ok = False
        for weight in row.weights:
            if not math.isfinite(weight.value) or weight.value < 0:
                ctx.error(
                    scope,
                    codes.BAD_WEIGHT,
                    f"weight {weight.value:g} is not a finite, non-negative number",
                    weight.span,
                    notes=["weights scale each behavior's vector before they are added (eq. 1)"],
                )
                ok = False
        if pattern is not None or row.pattern is None:
            rows.append(TableRow(pattern, values, row))
    # Overlaps are checked even when other rows have errors: every mistake in one run.
    ok &= _check_overlaps(ctx, scope, [row for row in rows if row.pattern is not None])
    return tuple(rows) if ok else None


def _check_overlaps(ctx: Context, scope: ModuleScope, explicit: list[TableRow]) -> bool:
    """Report each pattern that matches a vector an earlier one matches; True if none does.

    The vectors the earlier patterns match are kept as one bitset, so finding out whether a
    row overlaps costs a few operations on a 2**width-bit integer, not a pass over every
    earlier row.  Only the rows reported one by one are compared pair by pair, and after
    MAX_OVERLAPS_REPORTED overlaps the rest are counted in one summary."""
    covered = 0
    reported = 0
    unreported: list[TableRow] = []  # rows with overlaps beyond the cap
    for index, row in enumerate(explicit):
        assert row.pattern is not None
        vectors = _vector_set(row.pattern)
        if covered & vectors:
            if reported < MAX_OVERLAPS_REPORTED:
                reported, complete = _report_overlaps(ctx, scope, row, explicit[:index], reported)
                if not complete:
                    unreported.append(row)
            else:
                unreported.append(row)
        covered |= vectors
    if unreported:
        first = unreported[0]
        ctx.error(  # "the table ..." sorts after "pattern ..." reported at the same place
            scope,
            codes.PATTERN_OVERLAP,
            f"the table has {len(unreported)} more row(s) that overlap earlier patterns, "
            f"from pattern {first.pattern} on",
            first.row.pattern_span,
            notes=[f"only the first {MAX_OVERLAPS_REPORTED} overlaps are reported one by one"],
            hint="make the patterns more specific by replacing an x with 0 or 1",
        )
    return reported == 0


def _report_overlaps(
    ctx: Context, scope: ModuleScope, row: TableRow, earlier_rows: list[TableRow], reported: int
) -> tuple[int, bool]:
    """Report `row`'s overlaps with earlier rows up to the cap: the new count of reported
    overlaps, and whether every overlap of this row was reported."""
    assert row.pattern is not None
    for earlier in earlier_rows:
        assert earlier.pattern is not None
        if not _overlap(row.pattern, earlier.pattern):
            continue
        if reported == MAX_OVERLAPS_REPORTED:
            return reported, False
        example = _common_vector(row.pattern, earlier.pattern)
        ctx.error(
            scope,
            codes.PATTERN_OVERLAP,
            f"pattern {row.pattern} overlaps pattern {earlier.pattern}: both match {example}",
            row.row.pattern_span,
            related=[Related(Location(scope.path, earlier.row.pattern_span), "this pattern")],
            hint="make one of them more specific by replacing an x with 0 or 1",
        )
        reported += 1
    return reported, True


def _vector_set(pattern: str) -> int:
    """The applicability vectors a pattern matches, as a bitset: bit i is vector i."""
    width = len(pattern)
    vectors = 1 << sum(1 << (width - 1 - i) for i, bit in enumerate(pattern) if bit == "1")
    for i, bit in enumerate(pattern):
        if bit == "x":
            vectors |= vectors << (1 << (width - 1 - i))
    return vectors


def _normalise_pattern(
    ctx: Context, scope: ModuleScope, row: s.WeightRow, width: int
) -> str | None:
    text = row.pattern or ""
    bad = [character for character in text if character not in PATTERN_BITS]
    if bad:
        ctx.error(
            scope,
            codes.PATTERN_CHARACTER,
            f"'{bad[0]}' cannot appear in an applicability pattern",
            row.pattern_span,
            hint="write 1 (applicable), 0 (not applicable) or x (either) for each behavior",
        )
        return None
    if len(text) != width:
        ctx.error(
            scope,
            codes.PATTERN_WIDTH,
            f"pattern {text} has {len(text)} bit(s), but the fusion primitive uses "
            f"{width} behavior(s)",
            row.pattern_span,
            hint="write one bit per behavior, in `uses` order",
        )
        return None
    return "".join(PATTERN_BITS[character] for character in text)


def _overlap(first: str, second: str) -> bool:
    return all(a == b or "x" in (a, b) for a, b in zip(first, second, strict=True))


def _common_vector(first: str, second: str) -> str:
    return "".join(
        a if a != "x" else (b if b != "x" else "0") for a, b in zip(first, second, strict=True)
    )


def matching_indices(pattern: str) -> list[int]:
    """Every applicability vector (as its row index) that a pattern matches."""
    width = len(pattern)
    base = sum(1 << (width - 1 - i) for i, bit in enumerate(pattern) if bit == "1")
    free = [1 << (width - 1 - i) for i, bit in enumerate(pattern) if bit == "x"]
    indices = [base]
    for mask in free:
        indices += [index | mask for index in indices]
    return indices


def _check_coverage(
    ctx: Context, scope: ModuleScope, decl: s.FusionDecl, rows: tuple[TableRow, ...], width: int
) -> None:
    patterns = [row.pattern for row in rows if row.pattern is not None]
    if len(patterns) < len(rows):
        return  # a default row covers the rest
    covered = sum(2 ** pattern.count("x") for pattern in patterns)
    total = 2**width
    if covered == total:
        return
    seen: set[int] = set()
    for pattern in patterns:
        seen.update(matching_indices(pattern))
    missing = [format(index, f"0{width}b") for index in range(total) if index not in seen]
    shown = ", ".join(missing[:4]) + (f" and {len(missing) - 4} more" if len(missing) > 4 else "")
    ctx.error(
        scope,
        codes.UNCOVERED_CONDITIONS,
        f"{len(missing)} applicability vector(s) of '{decl.name.text}' have no weights: {shown}",
        decl.name.span,
        hint="add rows for them, or a `default:` row for every vector no pattern matches",
    )


def dense_table(rows: tuple[TableRow, ...], width: int) -> tuple[tuple[float, ...], ...]:
    """The 2**width rows of the BAC table, indexed by the applicability vector's value."""
    default = next((row.weights for row in rows if row.pattern is None), None)
    table: list[tuple[float, ...] | None] = [default] * (2**width)
    for row in rows:
        if row.pattern is not None:
            for index in matching_indices(row.pattern):
                table[index] = row.weights
    assert all(row is not None for row in table)
    return tuple(table)  # type: ignore[arg-type]


def lint_fusion(ctx: Context, scope: ModuleScope, shape: FusionShape) -> None:
    """Warnings for tables that compile but are likely wrong."""
    width = len(shape.uses.items)
    always = [symbol is not None and symbol.decl.when is None for symbol in shape.behaviors]
    covered: set[int] = set()
    for row in shape.rows:
        span = row.row.pattern_span
        if all(weight == 0 for weight in row.weights):
            ctx.error(
                scope,
                codes.ZERO_ROW,
                "every weight of this row is zero: the robot gets no heading from it",
                row.row.span,
                hint="give the behaviors that should steer here a positive weight",
            )
        if row.pattern is None:
            continue
        covered.update(matching_indices(row.pattern))
        for position, (bit, weight) in enumerate(zip(row.pattern, row.weights, strict=True)):
            use = shape.uses.items[position]
            name = f"'{(use.callee if isinstance(use, s.Call) else use).text}'"
            if bit == "0" and weight != 0:
                ctx.error(
                    scope,
                    codes.WEIGHT_ON_INAPPLICABLE,
                    f"weight {weight:g} is given to {name} (behavior {position + 1}), which "
                    "this row marks inapplicable",
                    row.row.weights[position].span,
                    related=[Related(Location(scope.path, use.span), "that behavior")],
                    notes=["an inapplicable behavior contributes no vector, whatever its weight"],
                )
            if bit == "0" and always[position]:
                ctx.error(
                    scope,
                    codes.UNREACHABLE_ROW,
                    f"pattern {row.pattern} needs {name} (behavior {position + 1}) "
                    "inapplicable, but it has no precondition and is always applicable",
                    span,
                    hint="write x for an always applicable behavior, or give it a `when` "
                    "precondition",
                )
    for row in shape.rows:
        if row.pattern is None and len(covered) == 2**width:
            ctx.error(
                scope,
                codes.UNREACHABLE_ROW,
                "the patterns cover every applicability vector, so the default row is never used",
                row.row.span,
            )
