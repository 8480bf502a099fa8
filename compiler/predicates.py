"""Predicates that use predicates: none may use itself, and none may nest too deeply inlined.

Lowering inlines a predicate's body wherever it is used, recursing through the expression.
A predicate that uses itself, directly or through others, would be inlined without end, and
a chain of thousands of predicates each using the one before makes an expression thousands
deep although each body is shallow.  Both are reported here, as over-deep expressions
(E307), before lowering is reached.
"""

from __future__ import annotations

from bnet.compiler import codes
from bnet.compiler.context import Context
from bnet.compiler.scope import ModuleScope, Symbol
from bnet.compiler.walks import cyclic_components
from bnet.dsl import syntax as s
from bnet.dsl.parser import MAX_EXPRESSION_DEPTH

# The predicate used, and how many operators and calls of the using body enclose the use: the
# depth it adds to, counted as the parser counts E307's (dsl/parser.py).
Use = tuple[Symbol, int]


def check_predicate_nesting(ctx: Context) -> None:
    uses = {
        symbol: _uses(symbol)
        for scope in ctx.program.modules.values()
        for symbol in scope.declared.values()
        if symbol.kind == "predicate"
    }
    graph = {symbol: [used for used, _ in found] for symbol, found in uses.items()}
    cyclic = cyclic_components(graph)
    for symbol, component in cyclic.items():
        loop = _loop(symbol, graph, component)
        ctx.error(
            symbol.module,
            codes.TOO_DEEP,
            f"predicate '{symbol.name}' uses itself, so inlining it would never end",
            symbol.span,
            notes=[" uses ".join(member.name for member in loop)],
            hint="a predicate may use other predicates, but not through a loop back to itself",
        )
    depths = _inlined_depths(uses, set(cyclic))
    for symbol, depth in depths.items():
        within = all(depths.get(used, 0) <= MAX_EXPRESSION_DEPTH for used, _ in uses[symbol])
        if depth > MAX_EXPRESSION_DEPTH and within:  # the first of a chain too deep
            ctx.error(
                symbol.module,
                codes.TOO_DEEP,
                f"predicate '{symbol.name}' nests {depth} levels deep once the predicates it "
                f"uses are inlined; the most is {MAX_EXPRESSION_DEPTH}",
                symbol.span,
                hint="use fewer predicates inside one another",
            )


def _uses(symbol: Symbol) -> list[Use]:
    """The predicates a predicate's body uses, and the operators and calls around each."""
    decl: s.PredicateDecl = symbol.decl
    params = {param.name.text for param in decl.params}
    found: list[Use] = []
    pending: list[tuple[s.Value, int]] = [(decl.body, 0)]
    while pending:
        expr, around = pending.pop()
        if isinstance(expr, s.Ref | s.Call):
            ref = expr if isinstance(expr, s.Ref) else expr.callee
            used = _predicate_named(symbol.module, ref, params)
            if used is not None:
                found.append((used, around))  # the use's body replaces the call itself
        if isinstance(expr, s.Call):
            pending.extend((arg.value, around + 1) for arg in expr.args)
        elif isinstance(expr, s.Unary):
            pending.append((expr.operand, around + 1))
        elif isinstance(expr, s.Binary):
            pending.extend(((expr.left, around + 1), (expr.right, around + 1)))
    return found


def _predicate_named(scope: ModuleScope, ref: s.Ref, params: set[str]) -> Symbol | None:
    """The predicate `ref` names, looked up without marking anything used or reporting."""
    first = ref.parts[0].text
    if len(ref.parts) == 1:
        symbol = None if first in params else scope.lookup(first)
    elif len(ref.parts) == 2 and first in scope.aliases:
        symbol = scope.aliases[first][0].declared.get(ref.parts[1].text)
    else:
        symbol = None
    return symbol if symbol is not None and symbol.kind == "predicate" else None


def _loop(start: Symbol, graph: dict[Symbol, list[Symbol]], component: set[Symbol]) -> list[Symbol]:
    """A shortest way from `start` back to itself, within its component."""
    came_from: dict[Symbol, Symbol] = {}
    frontier = [start]
    while frontier:
        following: list[Symbol] = []
        for symbol in frontier:
            for used in graph[symbol]:
                if used is start:
                    path = [symbol]
                    while path[-1] is not start:
                        path.append(came_from[path[-1]])
                    return [*reversed(path), start]
                if used in component and used not in came_from:
                    came_from[used] = symbol
                    following.append(used)
        frontier = following
    raise AssertionError(f"{start.name} is on a cycle but no way leads back to it")


def _inlined_depths(uses: dict[Symbol, list[Use]], cyclic: set[Symbol]) -> dict[Symbol, int]:
    """How deep each predicate's body is once every predicate it uses is inlined, for the
    predicates on no cycle (children first, iteratively: a chain may be thousands long)."""
    depths: dict[Symbol, int] = {}
    for root in uses:
        if root in depths or root in cyclic:
            continue
        pending = [root]
        while pending:
            symbol = pending[-1]
            waiting = [
                used
                for used, _ in uses[symbol]
                if used not in depths and used not in cyclic and used in uses
            ]
            if waiting:
                pending.extend(waiting)
                continue
            pending.pop()
            if symbol in depths:
                continue
            body: s.PredicateDecl = symbol.decl
            own = getattr(body.body, "depth", 0)  # a name or literal alone is no level
            depths[symbol] = max(
                [own, *(around + depths.get(used, 0) for used, around in uses[symbol])]
            )
    return depths
