"""Document symbols: the outline of one file, its declarations in order, a world's named
elements under it."""

from __future__ import annotations

from lsprotocol import types as lsp

from bnet.compiler.scope import KIND_OF
from bnet.dsl import syntax as s
from bnet.lsp.positions import Lines

_SYMBOL_KIND: dict[str, lsp.SymbolKind] = {
    "schema": lsp.SymbolKind.Function,
    "sensor": lsp.SymbolKind.Property,
    "predicate": lsp.SymbolKind.Function,
    "behavior": lsp.SymbolKind.Method,
    "fusion primitive": lsp.SymbolKind.Class,
    "network": lsp.SymbolKind.Module,
    "task": lsp.SymbolKind.Event,
    "user": lsp.SymbolKind.Struct,
    "world": lsp.SymbolKind.Namespace,
    "scenario": lsp.SymbolKind.Event,
    "posture": lsp.SymbolKind.EnumMember,
    "target": lsp.SymbolKind.Constant,
}


def outline(module: s.Module) -> list[lsp.DocumentSymbol]:
    lines = Lines(module.source)
    symbols: list[lsp.DocumentSymbol] = []
    for item in module.items:
        if isinstance(item, (s.PostureDecl, s.TargetDecl)):
            kind = "posture" if isinstance(item, s.PostureDecl) else "target"
            symbols.extend(_symbol(lines, name, kind, item.span) for name in item.names)
        elif isinstance(name := getattr(item, "name", None), s.Name) and type(item) in KIND_OF:
            symbol = _symbol(lines, name, KIND_OF[type(item)], item.span)
            if isinstance(item, s.WorldDecl):
                symbol.children = [
                    _symbol(lines, element.name, element.kind.text, element.span)
                    for element in item.elements
                    if element.name is not None
                ]
            symbols.append(symbol)
    return symbols


def _symbol(lines: Lines, name: s.Name, kind: str, span: s.Span) -> lsp.DocumentSymbol:
    return lsp.DocumentSymbol(
        name=name.text,
        detail=kind,
        kind=_SYMBOL_KIND.get(kind, lsp.SymbolKind.Object),
        range=lines.to_range(span),
        selection_range=lines.to_range(name.span),
    )
