"""Behavior networks and tasks: steps, links, cycles, reachability and priorities.

A step is a use of a fusion primitive or of another network.  A name declared with
`node label = use` is one step wherever it appears; every other use in a chain is a step of
its own, so `visit(t3) -> visit(t1) -> visit(t3)` has three steps.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from itertools import pairwise
from typing import TYPE_CHECKING, Any

from bnet.compiler import codes
from bnet.compiler.context import Context
from bnet.compiler.diagnostics import Location, Related, did_you_mean
from bnet.compiler.fusions import check_use
from bnet.compiler.scope import ModuleScope, Symbol
from bnet.compiler.walks import cyclic_components
from bnet.dsl import syntax as s

if TYPE_CHECKING:
    from bnet.ir import LinkKind, Priority

ARROWS: dict[str, LinkKind] = {"->": "ordering", "=>": "enabling", "==>": "permanent"}
PRIORITIES: dict[str, Priority] = {
    "low": "low",
    "medium": "medium",
    "regular": "medium",
    "high": "high",
}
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
    links: tuple[tuple[int, int, LinkKind], ...]
    goal: s.Goal | None


@dataclass(frozen=True)
class TaskShape:
    network: NetworkShape
    priority: Priority
    idle: bool


def check_network_body(
    ctx: Context,
    scope: ModuleScope,
    owner: s.Name,
    items: tuple[Any, ...],
    params: dict[str, str | None],
) -> NetworkShape | None:
    return _BodyChecker(ctx, scope, owner, params).check(items)


class _BodyChecker:
    """The steps, links and goal of one network or task body.

    Each kind of body item has its handler: `node` declarations first (a chain may use a
    node declared below it), then chains, then the goal; the shape of the whole (steps,
    unlinked nodes, cycles) is checked last."""

    def __init__(
        self, ctx: Context, scope: ModuleScope, owner: s.Name, params: dict[str, str | None]
    ) -> None:
        self.ctx = ctx
        self.scope = scope
        self.owner = owner
        self.params = params
        self.labels: dict[str, int] = {}
        self.label_spans: dict[str, s.Span] = {}
        self.used_labels: set[str] = set()
        self.steps: list[Step | None] = []
        self.links: list[tuple[int, int, LinkKind]] = []
        self.ok = True

    def error(self, code: codes.Code, message: str, span: s.Span, **extra: Any) -> None:
        self.ctx.error(self.scope, code, message, span, **extra)
        self.ok = False

    def check(self, items: tuple[Any, ...]) -> NetworkShape | None:
        handlers: tuple[tuple[type, Callable[[Any], None]], ...] = (
            (s.NodeDecl, self.declare_node),
            (s.Chain, self.link_chain),
        )
        for kind, handler in handlers:
            for item in items:
                if isinstance(item, kind):
                    handler(item)
        goal = self.check_goals([item for item in items if isinstance(item, s.Goal)])
        if not self.steps:
            self.error(
                codes.EMPTY_NETWORK,
                f"'{self.owner.text}' has no steps",
                self.owner.span,
                hint="list its steps, e.g. visit(target1) -> visit(target2)",
            )
            return None
        self.check_unlinked_nodes()
        self.check_cycle()
        steps = [step for step in self.steps if step is not None]
        if not self.ok or len(steps) < len(self.steps):
            return None
        return NetworkShape(tuple(steps), tuple(dict.fromkeys(self.links)), goal)

    def add_step(self, label: str, use: s.Use, *, named: bool = False) -> int:
        symbol = check_use(
            self.ctx,
            self.scope,
            use,
            self.params,
            METABEHAVIOR_KINDS,
            "a fusion primitive or network",
        )
        self.steps.append(None if symbol is None else Step(label, use, symbol, named))
        return len(self.steps) - 1

    def declare_node(self, item: s.NodeDecl) -> None:
        label = item.label.text
        if label in self.labels:
            self.error(
                codes.DUPLICATE_NAME,
                f"node '{label}' is declared twice",
                item.label.span,
                related=[Related(Location(self.scope.path, self.label_spans[label]), "first here")],
            )
            return
        self.labels[label] = self.add_step(label, item.use, named=True)
        self.label_spans[label] = item.label.span

    def link_chain(self, item: s.Chain) -> None:
        indices = []
        for use in item.steps:
            if isinstance(use, s.Ref) and len(use.parts) == 1 and use.parts[0].text in self.labels:
                self.used_labels.add(use.parts[0].text)
                indices.append(self.labels[use.parts[0].text])
            else:
                indices.append(self.add_step(_label_of(use, len(self.steps) + 1), use))
        for link, source, target in zip(item.links, indices, indices[1:], strict=False):
            kind = ARROWS.get(link.arrow)
            if kind is None:
                self.ok = False  # reported by check_arrows
            elif source == target:
                self.error(codes.NETWORK_CYCLE, "a step cannot depend on itself", link.span)
            else:
                self.links.append((source, target, kind))

    def check_goals(self, goals: list[s.Goal]) -> s.Goal | None:
        for extra in goals[1:]:
            self.error(
                codes.TASK_SHAPE,
                f"a second `goal` in '{self.owner.text}'",
                extra.span,
                related=[Related(Location(self.scope.path, goals[0].span), "the first one")],
            )
        if not goals:
            return None
        env = self.ctx.env(self.scope, self.params)
        self.ctx.expressions.expect(goals[0].condition, env, "bool", "a goal")
        return goals[0]

    def check_unlinked_nodes(self) -> None:
        if len(self.steps) <= 1:
            return
        for label in self.labels:
            if label not in self.used_labels:
                self.error(
                    codes.UNREACHABLE_NODE,
                    f"node '{label}' is declared but never linked to the other steps",
                    self.label_spans[label],
                    hint=f"link it in a chain, e.g. {label} -> ...",
                )

    def check_cycle(self) -> None:
        cycle = _find_cycle(len(self.steps), self.links)
        if cycle is None:
            return
        names = []
        for index in cycle:
            step = self.steps[index]
            names.append(step.label if step is not None else f"step {index + 1}")
        self.error(
            codes.NETWORK_CYCLE,
            f"the steps of '{self.owner.text}' depend on each other in a cycle",
            self.owner.span,
            notes=[" -> ".join([*names, names[0]])],
            hint="a network's links must form a graph without cycles",
        )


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


def _find_cycle(count: int, links: list[tuple[int, int, LinkKind]]) -> list[int] | None:
    """The first cycle a depth-first search in step order meets, as the steps along it.

    Iterative: a chain of thousands of steps is as deep as it is long."""
    successors: list[list[int]] = [[] for _ in range(count)]
    for source, target, _ in links:
        successors[source].append(target)
    state = [0] * count  # 0 new, 1 on the path, 2 done
    for root in range(count):
        if state[root] != 0:
            continue
        path = [root]
        pending = [iter(successors[root])]
        state[root] = 1
        while pending:
            successor = next(pending[-1], None)
            if successor is None:
                state[path.pop()] = 2
                pending.pop()
            elif state[successor] == 1:
                return path[path.index(successor) :]
            elif state[successor] == 0:
                state[successor] = 1
                path.append(successor)
                pending.append(iter(successors[successor]))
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
    contains = {
        symbol: [step.symbol for step in shape.steps if step.symbol in networks]
        for symbol, shape in networks.items()
    }
    ok = True
    for start, component in cyclic_components(contains).items():
        path = _path_back(start, contains, component)
        ctx.error(
            start.module,
            codes.RECURSIVE_NETWORK,
            f"network '{start.name}' contains itself",
            start.span,
            notes=[" contains ".join(symbol.name for symbol in path)],
            hint="a behavior network is a finite hierarchy: break the loop",
        )
        ok = False
    return ok


def _path_back(
    start: Symbol, contains: dict[Symbol, list[Symbol]], component: set[Symbol]
) -> list[Symbol]:
    """The path by which `start` contains itself that a last-in-first-out search meets first.

    Only the networks of `start`'s component can lead back to it, so the search stays there."""
    entries: list[tuple[Symbol, int]] = []  # (network, index of the entry it was reached from)
    stack = [(child, -1) for child in contains[start] if child in component]
    seen: set[Symbol] = set()
    while stack:
        symbol, parent = stack.pop()
        entries.append((symbol, parent))
        if symbol is start:
            path = []
            index = len(entries) - 1
            while index >= 0:
                path.append(entries[index][0])
                index = entries[index][1]
            return [start, *reversed(path)]
        if symbol in seen:
            continue
        seen.add(symbol)
        here = len(entries) - 1
        stack.extend((child, here) for child in contains[symbol] if child in component)
    raise AssertionError(f"{start.name} is in a cycle but no path leads back to it")
