"""Completion: what may be written at the cursor, judged from the text before it.

After a number, its units; inside a call's parentheses, the callee's parameters; in
`from M import ...`, what M declares; after `module.`, that module's names; in a user's
block, posture names and, after an arrow, tasks; elsewhere every name the file sees, with
what each is."""

from __future__ import annotations

import re
from pathlib import Path

from lsprotocol import types as lsp

from bnet.compiler.scope import STD_MODULE, STD_PATH
from bnet.compiler.symbols import Declaration, SymbolIndex
from bnet.compiler.types import UNITS
from bnet.dsl import syntax as s
from bnet.lsp.hover import parameter_line, units_of

_AFTER_NUMBER = re.compile(r"(?<![\w.])\d+(?:\.\d*)?\s+[a-z/]*$")
_IN_CALL = re.compile(r"([A-Za-z_]\w*(?:\.[A-Za-z_]\w*)?)\(([^()]*)$")
_QUALIFIED = re.compile(r"([A-Za-z_]\w*)\.\w*$")
_AFTER_ARROW = re.compile(r"(->|=>|==>)\s*\w*$")
_LINE_START = re.compile(r"^\s*\w*$")
_IMPORT_LIST = re.compile(r'^from\s+(\w+|"[^"]*")\s+import\b')

KIND_OF_ITEM: dict[str, lsp.CompletionItemKind] = {
    "schema": lsp.CompletionItemKind.Function,
    "sensor": lsp.CompletionItemKind.Property,
    "predicate": lsp.CompletionItemKind.Function,
    "behavior": lsp.CompletionItemKind.Method,
    "fusion primitive": lsp.CompletionItemKind.Class,
    "network": lsp.CompletionItemKind.Module,
    "task": lsp.CompletionItemKind.Event,
    "user": lsp.CompletionItemKind.Struct,
    "posture": lsp.CompletionItemKind.EnumMember,
    "target": lsp.CompletionItemKind.Constant,
    "world": lsp.CompletionItemKind.Module,
    "scenario": lsp.CompletionItemKind.Event,
    "parameter": lsp.CompletionItemKind.Variable,
}


def complete(
    index: SymbolIndex | None, path: str, prefix: str, line: int
) -> list[lsp.CompletionItem]:
    """Items for a cursor on 1-based `line` with `prefix` the line's text before it."""
    if _AFTER_NUMBER.search(prefix):
        return _units()
    if index is None:
        return []
    call = _IN_CALL.search(prefix)
    if call and ":" not in call[2].rsplit(",", 1)[-1]:
        # An argument's name or, written positionally, its value: the parameters first.
        return _call_parameters(index, path, call[1], call[2]) + _names(
            _in_scope(index, path, line), sort_group="1"
        )
    imported = _import_source(index, path, prefix, line)
    if imported is not None:
        return _names(_declared_in(index, imported))
    qualified = _QUALIFIED.search(prefix)
    if qualified:
        module = index.aliases.get(path, {}).get(qualified[1])
        return _names(index.visible.get(module, {})) if module else []
    if isinstance(_item_at(index, path, line), s.UserDecl):
        wanted = "task" if _AFTER_ARROW.search(prefix) else "posture"
        if wanted == "task" or _LINE_START.search(prefix):
            return _names(index.visible.get(path, {}), kinds=(wanted,))
    return _names(_in_scope(index, path, line))


def _import_source(index: SymbolIndex, path: str, prefix: str, line: int) -> str | None:
    """The path of the module whose names a `from M import ...` at the cursor lists."""
    item = _item_at(index, path, line)
    written: str | None = None
    if isinstance(item, s.ImportNames):
        module = item.module
        written = module.text if isinstance(module, s.Name) else f'"{module.value}"'
    elif match := _IMPORT_LIST.match(prefix):
        written = match[1]
    if written is None:
        return None
    if written == STD_MODULE:
        return STD_PATH
    return str(Path(path).parent / written.strip('"'))


def _declared_in(index: SymbolIndex, module: str) -> dict[str, Declaration]:
    return {
        declaration.name: declaration
        for declaration in index.declarations_in(module)
        if declaration.container is None
    }


def _units() -> list[lsp.CompletionItem]:
    return [
        lsp.CompletionItem(label=unit, kind=lsp.CompletionItemKind.Unit, detail=kind)
        for unit, (kind, _) in UNITS.items()
    ]


def _names(
    names: dict[str, Declaration], kinds: tuple[str, ...] | None = None, sort_group: str = "0"
) -> list[lsp.CompletionItem]:
    items = []
    for name, declaration in sorted(names.items()):
        if kinds is not None and declaration.kind not in kinds:
            continue
        params = getattr(declaration.node, "params", ())
        signature = ", ".join(f"{p.name.text}: {p.type.text}" for p in params)
        detail = declaration.kind + (f" ({signature})" if params else "")
        if declaration.is_std:
            detail += " from std"
        items.append(
            lsp.CompletionItem(
                label=name,
                kind=KIND_OF_ITEM.get(declaration.kind),
                detail=detail,
                sort_text=f"{sort_group}{name}",
            )
        )
    return items


def _in_scope(index: SymbolIndex, path: str, line: int) -> dict[str, Declaration]:
    """The file's names and, inside a declaration, its parameters and step labels."""
    names = dict(index.visible.get(path, {}))
    item = _item_at(index, path, line)
    if item is not None:
        for declaration in index.declarations_in(path):
            if declaration.kind in ("parameter", "step") and _inside(declaration.span, item):
                names[declaration.name] = declaration
    return names


def _call_parameters(
    index: SymbolIndex, path: str, callee: str, written: str
) -> list[lsp.CompletionItem]:
    declaration = _lookup(index, path, callee)
    params = getattr(declaration.node, "params", ()) if declaration is not None else ()
    given = set(re.findall(r"(\w+)\s*:", written))
    return [
        lsp.CompletionItem(
            label=param.name.text,
            kind=lsp.CompletionItemKind.Field,
            detail=param.type.text
            + (f" in {units_of(param.type.text)}" if units_of(param.type.text) else ""),
            documentation=parameter_line(param),
            insert_text=f"{param.name.text}: ",
            sort_text=f"0{param.name.text}",
        )
        for param in params
        if param.name.text not in given
    ]


def _lookup(index: SymbolIndex, path: str, name: str) -> Declaration | None:
    if "." not in name:
        return index.visible.get(path, {}).get(name)
    alias, member = name.split(".", 1)
    module = index.aliases.get(path, {}).get(alias)
    return index.visible.get(module, {}).get(member) if module else None


def _item_at(index: SymbolIndex, path: str, line: int) -> object | None:
    module = index.modules.get(path)
    if module is None:
        return None
    for item in module.items:
        span = item.span
        if span.line <= line <= span.end_line:
            return item
    return None


def _inside(span: s.Span, item: object) -> bool:
    outer = getattr(item, "span", None)
    return outer is not None and outer.line <= span.line <= outer.end_line
