"""Behavior networks and tasks: steps, links, cycles, reachability and priorities.

A step is a use of a fusion primitive or of another network.  A name declared with
`node label = use` is one step wherever it appears; every other use in a chain is a step of
its own, so `visit(t3) -> visit(t1) -> visit(t3)` has three steps.
"""

from __future__ import annotations

from dataclasses import dataclass
from itertools import pairwise

from bnet.compiler import codes
from bnet.compiler.context import Context
from bnet.compiler.diagnostics import Location, Related, did_you_mean
from bnet.compiler.fusions import check_use
from bnet.compiler.scope import ModuleScope, Symbol
from bnet.dsl import syntax as s

ARROWS = {"->": "ordering", "=>": "enabling", "==>": "permanent"}
PRIORITIES = {"low": "low", "medium": "medium", "regular": "medium", "high": "high"}
METABEHAVIOR_KINDS = ("fusion primitive", "network")


@dataclass(frozen=True)
class Step:
    label: str
    use: s.Use
    symbol: Symbol
    named: bool = False  # declared with `node label = use`: the label is the user's name


@dataclass(frozen=True)
class NetworkShape:
    steps: tuple[Step, ...]
    links: tuple[tuple[int, int, str], ...]
    goal: s.Goal | None


@dataclass(frozen=True)
class TaskShape:
    network: NetworkShape
    priority: str
    idle: bool


def check_network_body(
    ctx: Context,
    scope: ModuleScope,
    owner: s.Name,
    items: tuple,
    params: dict[str, str | None],
) -> NetworkShape | None:
    labels: dict[str, int] = {}
    label_spans: dict[str, s.Span] = {}
    steps: list[Step | None] = []
    used_labels: set[str] = set()
    links: list[tuple[int, int, str]] = []
    goals = [item for item in items if isinstance(item, s.Goal)]
    ok = True

    def add_step(label: str, use: s.Use, *, named: bool = False) -> int:
        symbol = check_use(
            ctx, scope, use, params, METABEHAVIOR_KINDS, "a fusion primitive or network"
        )
        steps.append(None if symbol is None else Step(label, use, symbol, named))
        return len(steps) - 1

    for item in items:
        if isinstance(item, s.NodeDecl):
            if item.label.text in labels:
                ctx.error(
                    scope,
                    codes.DUPLICATE_NAME,
                    f"node '{item.label.text}' is declared twice",
                    item.label.span,
                    related=[
                        Related(Location(scope.path, label_spans[item.label.text]), "first here")
                    ],
                )
                ok = False
                continue
            labels[item.label.text] = add_step(item.label.text, item.use, named=True)
            label_spans[item.label.text] = item.label.span
    for item in items:
        if not isinstance(item, s.Chain):
            continue
        indices = []
        for use in item.steps:
            if isinstance(use, s.Ref) and len(use.parts) == 1 and use.parts[0].text in labels:
                used_labels.add(use.parts[0].text)
                indices.append(labels[use.parts[0].text])
            else:
                indices.append(add_step(_label_of(use, len(steps) + 1), use))
        for link, source, target in zip(item.links, indices, indices[1:], strict=False):
            kind = ARROWS.get(link.arrow)
            if kind is None:
                ok = False
                continue
            if source == target:
                ctx.error(
                    scope,
                    codes.NETWORK_CYCLE,
                    "a step cannot depend on itself",
                    link.span,
                )
                ok = False
                continue
            links.append((source, target, kind))
    for extra in goals[1:]:
        ctx.error(
            scope,
            codes.TASK_SHAPE,
            f"a second `goal` in '{owner.text}'",
            extra.span,
            related=[Related(Location(scope.path, goals[0].span), "the first one")],
        )
        ok = False
    if goals:
        ctx.expressions.expect(goals[0].condition, ctx.env(scope, params), "bool", "a goal")
    if not steps:
        ctx.error(
            scope,
            codes.EMPTY_NETWORK,
            f"'{owner.text}' has no steps",
            owner.span,
            hint="list its steps, e.g. visit(target1) -> visit(target2)",
        )
        return None
    if len(steps) > 1:
        for label in labels:
            if label not in used_labels:
                ctx.error(
                    scope,
                    codes.UNREACHABLE_NODE,
                    f"node '{label}' is declared but never linked to the other steps",
                    label_spans[label],
                    hint=f"link it in a chain, e.g. {label} -> ...",
                )
                ok = False
    cycle = _find_cycle(len(steps), links)
    if cycle is not None:
        names = [steps[i].label if steps[i] else f"step {i + 1}" for i in cycle]
        ctx.error(
            scope,
            codes.NETWORK_CYCLE,
            f"the steps of '{owner.text}' depend on each other in a cycle",
            owner.span,
            notes=[" -> ".join([*names, names[0]])],
            hint="a network's links must form a graph without cycles",
        )
        ok = False
    if not ok or any(step is None for step in steps):
        return None
    unique_links = tuple(dict.fromkeys(links))
    return NetworkShape(tuple(steps), unique_links, goals[0] if goals else None)


def check_arrows(ctx: Context, scope: ModuleScope, items: tuple) -> None:
    for item in items:
        if isinstance(item, s.Chain):
            for link in item.links:
                if link.arrow not in ARROWS:
                    ctx.error(scope, codes.BAD_ARROW, f"'{link.arrow}' is not a link", link.span)


def _label_of(use: s.Use, number: int) -> str:
    if isinstance(use, s.Ref):
        return use.text
    return f"{use.callee.text}({', '.join(_arg_text(arg.value) for arg in use.args)})"


def _arg_text(value: s.Expr) -> str:
    if isinstance(value, s.Ref):
        return value.text
    if isinstance(value, s.Quantity):
        return f"{value.value:g} {value.unit}"
    if isinstance(value, s.Number):
        return f"{value.value:g}"
    return "..."


def _find_cycle(count: int, links: list[tuple[int, int, str]]) -> list[int] | None:
    successors: dict[int, list[int]] = {index: [] for index in range(count)}
    for source, target, _ in links:
        successors[source].append(target)
    state = dict.fromkeys(range(count), 0)  # 0 new, 1 on the path, 2 done
    path: list[int] = []

    def visit(node: int) -> list[int] | None:
        state[node] = 1
        path.append(node)
        for successor in successors[node]:
            if state[successor] == 1:
                return path[path.index(successor) :]
            if state[successor] == 0:
                found = visit(successor)
                if found is not None:
                    return found
        path.pop()
        state[node] = 2
        return None

    for node in range(count):
        if state[node] == 0:
            found = visit(node)
            if found is not None:
                return found
    return None


def lint_chains(ctx: Context, scope: ModuleScope, items: tuple) -> None:
    """Warn where two chains share a line: `visit(a) visit(b)` is two independent steps,
    which is legal (parallel branches) but far more often a forgotten arrow."""
    chains = [item for item in items if isinstance(item, s.Chain)]
    for before, after in pairwise(chains):
        if before.span.end_line == after.span.line:
            ctx.error(
                scope,
                codes.MISSING_LINK,
                f"'{_label_of(after.steps[0], 0)}' follows '{_label_of(before.steps[-1], 0)}' on "
                "the same line without a link, so the two run independently",
                after.steps[0].span,
                hint="join them with ->, => or ==>, or put independent branches on lines "
                "of their own",
            )


def check_network(ctx: Context, scope: ModuleScope, decl: s.NetworkDecl) -> NetworkShape | None:
    params = ctx.expressions.check_params(ctx.env(scope), decl.params)
    check_arrows(ctx, scope, decl.items)
    return check_network_body(ctx, scope, decl.name, decl.items, params)


def check_task(ctx: Context, scope: ModuleScope, decl: s.TaskDecl) -> TaskShape | None:
    priorities = [item for item in decl.items if isinstance(item, s.PriorityItem)]
    idles = [item for item in decl.items if isinstance(item, s.IdleItem)]
    body = tuple(item for item in decl.items if isinstance(item, (s.NodeDecl, s.Chain, s.Goal)))
    check_arrows(ctx, scope, body)
    network = check_network_body(ctx, scope, decl.name, body, {})
    priority = None
    if not priorities:
        ctx.error(
            scope,
            codes.TASK_SHAPE,
            f"task '{decl.name.text}' has no priority",
            decl.name.span,
            hint="add `priority low`, `priority medium` or `priority high`",
        )
    for found, word in ((priorities, "priority"), (idles, "idle")):
        for extra in found[1:]:
            ctx.error(
                scope,
                codes.TASK_SHAPE,
                f"`{word}` is given twice in task '{decl.name.text}'",
                extra.span,
                related=[Related(Location(scope.path, found[0].span), "the first one")],
                hint="remove one of them",
            )
    if priorities:
        level = priorities[0].level
        priority = PRIORITIES.get(level.text)
        if priority is None:
            ctx.error(
                scope,
                codes.UNKNOWN_PRIORITY,
                f"'{level.text}' is not a priority",
                level.span,
                hint=did_you_mean(level.text, PRIORITIES)
                or "priorities are low, medium (or regular) and high",
            )
    if network is None or priority is None:
        return None
    return TaskShape(network, priority, bool(idles))


def check_recursion(ctx: Context, networks: dict[Symbol, NetworkShape]) -> bool:
    """Report networks that contain themselves through their steps; True if none do."""
    ok = True
    for start, shape in networks.items():
        stack = [(step.symbol, [start.name, step.symbol.name]) for step in shape.steps]
        seen: set[int] = set()
        while stack:
            symbol, path = stack.pop()
            if symbol is start:
                ctx.error(
                    start.module,
                    codes.RECURSIVE_NETWORK,
                    f"network '{start.name}' contains itself",
                    start.span,
                    notes=[" contains ".join(path)],
                    hint="a behavior network is a finite hierarchy: break the loop",
                )
                ok = False
                break
            if id(symbol) in seen or symbol not in networks:
                continue
            seen.add(id(symbol))
            stack.extend(
                (step.symbol, [*path, step.symbol.name]) for step in networks[symbol].steps
            )
    return ok
