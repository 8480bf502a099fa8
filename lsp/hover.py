"""What hovering over a name shows: its declaration as written, its parameters with units,
what it means (the comments written beside it), and for tasks and postures what the
program does with them; over a diagnostic, its code explained."""

from __future__ import annotations

import re
from collections.abc import Callable

from bnet.compiler.diagnostics import Diagnostic
from bnet.compiler.explanations import explanation
from bnet.compiler.symbols import Declaration, SymbolIndex
from bnet.compiler.types import UNITS
from bnet.dsl import syntax as s
from bnet.lsp.positions import Lines

_TRAILING_COMMENT = re.compile(r"\s#\s?(.*)$")
_MAX_SHOWN_LINES = 8


def describe_declaration(index: SymbolIndex, declaration: Declaration) -> str:
    """Markdown for one declaration."""
    describe = _BY_KIND.get(declaration.kind, _plain)
    parts = [describe(index, declaration)]
    meaning = _comments(index, declaration)
    if meaning:
        parts.append(meaning)
    return "\n\n".join(part for part in parts if part)


def describe_diagnostic(diagnostic: Diagnostic) -> str:
    code = diagnostic.code
    lines = [f"**{diagnostic.severity.value}[{code.code}]**: {code.title}", diagnostic.message]
    lines.extend(f"note: {note}" for note in diagnostic.notes)
    if diagnostic.hint:
        lines.append(f"help: {diagnostic.hint}")
    if code.code.startswith("W"):
        lines.append(f"silence it with `# bnet: allow {code.code}` on this line or the one above")
    explained = explanation(code.code)
    if explained is not None:
        lines.append(f"{explained.summary} (`bnet explain {code.code}` shows more)")
    return "\n\n".join(lines)


# ---------------------------------------------------------------------------- by kind


def _source(index: SymbolIndex, declaration: Declaration) -> str:
    """The declaration's lines as written, without comments, shortened if long."""
    module = index.modules.get(declaration.path)
    span = getattr(declaration.node, "span", None)
    if module is None or span is None:
        return declaration.name
    written = Lines(module.source).lines[span.line - 1 : span.end_line]
    lines = [_without_comment(line) for line in written if not line.lstrip().startswith("#")]
    if len(lines) > _MAX_SHOWN_LINES:
        lines = [*lines[: _MAX_SHOWN_LINES - 1], "    ..."]
    return "\n".join(line for line in lines if line.strip()).strip()


def _without_comment(line: str) -> str:
    return _TRAILING_COMMENT.sub("", line).rstrip()


def _code(text: str) -> str:
    return f"```bnet\n{text}\n```"


def _header(declaration: Declaration) -> str:
    where = f" of {declaration.container}" if declaration.container else ""
    origin = " (std)" if declaration.is_std else ""
    return f"*{declaration.kind}{where}*{origin}"


def _plain(index: SymbolIndex, declaration: Declaration) -> str:
    return f"{_header(declaration)} **{declaration.name}**"


def _with_source(index: SymbolIndex, declaration: Declaration) -> str:
    text = _header(declaration) + "\n\n" + _code(_source(index, declaration))
    params = getattr(declaration.node, "params", ())
    if params:
        text += "\n\n" + parameters(params)
    return text


def parameters(params: tuple[s.Param, ...]) -> str:
    """One line per parameter: its name, type with the units it is written in, default."""
    return "\n".join(f"- {parameter_line(param)}" for param in params)


def parameter_line(param: s.Param) -> str:
    units = units_of(param.type.text)
    written = f" (in {units})" if units else ""
    default = ""
    if param.default is not None:
        default = f", default `{_expression(param.default)}`"
    return f"`{param.name.text}`: {param.type.text}{written}{default}"


def units_of(type_name: str) -> str:
    return ", ".join(unit for unit, (kind, _) in UNITS.items() if kind == type_name)


def _expression(expr: s.Expr) -> str:
    if isinstance(expr, s.Quantity):
        return f"{expr.value:g} {expr.unit}"
    if isinstance(expr, s.Number):
        return f"{expr.value:g}"
    if isinstance(expr, s.Bool):
        return "true" if expr.value else "false"
    if isinstance(expr, s.Ref):
        return expr.text
    return "..."


def _behavior(index: SymbolIndex, declaration: Declaration) -> str:
    text = _with_source(index, declaration)
    node = declaration.node
    if not isinstance(node, s.BehaviorDecl):
        return text
    callee = node.call.callee.parts[-1].span
    found = index.at(declaration.path, callee.line, callee.column)
    schema = found[0].node if found is not None else None
    if isinstance(schema, s.SchemaDecl):
        text += f"\n\nruns schema **{schema.name.text}**:\n" + parameters(schema.params)
    return text


def _parameter(index: SymbolIndex, declaration: Declaration) -> str:
    node = declaration.node
    line = parameter_line(node) if isinstance(node, s.Param) else declaration.name
    return f"{_header(declaration)}\n\n{line}"


def _task(index: SymbolIndex, declaration: Declaration) -> str:
    node = declaration.node
    if not isinstance(node, s.TaskDecl):
        return _plain(index, declaration)
    lines = [f"{_header(declaration)} **{node.name.text}**"]
    if node.title is not None:
        lines[0] += f" — {node.title.value}"
    module = index.modules[declaration.path]
    source = Lines(module.source)
    facts = []
    for item in node.items:
        if isinstance(item, s.PriorityItem):
            facts.append(f"priority **{item.level.text}**")
        elif isinstance(item, s.IdleItem):
            facts.append("the **idle** task: it runs when nothing is requested")
    lines.extend(facts)
    steps = [
        _without_comment(source.line(item.span.line)).strip()
        for item in node.items
        if isinstance(item, (s.Chain, s.NodeDecl))
    ]
    if steps:
        lines.append("steps:\n" + _code("\n".join(steps)))
    requested = [
        f"{user}: {posture} -> {node.name.text}"
        for user, posture in _bindings_of(
            index, lambda binding: binding.task.text == node.name.text
        )
    ]
    if requested:
        lines.append("requested by " + ", ".join(f"`{item}`" for item in requested))
    return "\n\n".join(lines)


def _posture(index: SymbolIndex, declaration: Declaration) -> str:
    lines = [_plain(index, declaration)]
    bound = [
        f"`{user}: {declaration.name} -> {task}`"
        for user, task in _bindings_of(
            index, lambda binding: binding.posture.text == declaration.name, task=True
        )
    ]
    lines.append("bound to " + ", ".join(bound) if bound else "bound to no task in this program")
    if _is_attention_posture(index, declaration.name):
        lines.append(
            "the **attention posture**: a user showing it is attended to, and asks nothing"
        )
    return "\n\n".join(lines)


def _is_attention_posture(index: SymbolIndex, name: str) -> bool:
    for module in index.modules.values():
        for item in module.items:
            if isinstance(item, s.InteractionDecl):
                for prop in item.props.items:
                    if prop.name.text == "attention_posture" and isinstance(prop.value, s.Ref):
                        return prop.value.text == name
    return False


def _user(index: SymbolIndex, declaration: Declaration) -> str:
    node = declaration.node
    lines = [_plain(index, declaration)]
    if isinstance(node, s.UserDecl):
        if node.title is not None:
            lines[0] += f" — {node.title.value}"
        lines.extend(
            f"- `{item.posture.text} -> {item.task.text}`"
            for item in node.items
            if isinstance(item, s.Binding)
        )
    return "\n".join(lines)


def _bindings_of(
    index: SymbolIndex, wanted: Callable[[s.Binding], bool], *, task: bool = False
) -> list[tuple[str, str]]:
    """(user, posture) of the bindings `wanted` accepts, or (user, task) with `task`."""
    found = []
    for module in index.modules.values():
        for item in module.items:
            if not isinstance(item, s.UserDecl):
                continue
            for binding in item.items:
                if isinstance(binding, s.Binding) and wanted(binding):
                    other = binding.task.text if task else binding.posture.text
                    found.append((item.name.text, other))
    return found


_BY_KIND: dict[str, Callable[[SymbolIndex, Declaration], str]] = {
    "schema": _with_source,
    "sensor": _with_source,
    "predicate": _with_source,
    "behavior": _behavior,
    "fusion primitive": _with_source,
    "network": _with_source,
    "parameter": _parameter,
    "task": _task,
    "posture": _posture,
    "user": _user,
}


# ---------------------------------------------------------------------------- comments


def _comments(index: SymbolIndex, declaration: Declaration) -> str:
    """The comment lines just above the declaration and the one at the end of its line:
    how std and programs say what a name means."""
    module = index.modules.get(declaration.path)
    if module is None:
        return ""
    lines = Lines(module.source)
    start = getattr(declaration.node, "span", declaration.span).line
    above: list[str] = []
    number = start - 1
    while number >= 1 and lines.line(number).lstrip().startswith("#"):
        text = lines.line(number).lstrip()[1:].strip()
        if text.startswith("--"):  # a section heading speaks of all that follows it
            break
        above.insert(0, text)
        number -= 1
    trailing = _TRAILING_COMMENT.search(lines.line(declaration.span.line))
    if trailing and not lines.line(declaration.span.line).lstrip().startswith("#"):
        above.append(trailing[1].strip())
    return " ".join(above)
