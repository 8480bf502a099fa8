"""bnet's diagnostics as the protocol's, and the quick fixes they carry as code actions."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

from lsprotocol import types as lsp

from bnet.compiler.codes import Severity
from bnet.compiler.diagnostics import Diagnostic
from bnet.dsl import syntax as s
from bnet.lsp.positions import Lines

SOURCE = "bnet"

_SEVERITY = {
    Severity.ERROR: lsp.DiagnosticSeverity.Error,
    Severity.WARNING: lsp.DiagnosticSeverity.Warning,
}


def to_protocol(
    diagnostic: Diagnostic, lines: Lines, related: Callable[[str], tuple[str, Lines] | None]
) -> lsp.Diagnostic:
    """`related(path)` gives a related location's document URI and lines, or None where
    there is no file to point at (std)."""
    message = diagnostic.message
    if diagnostic.hint:
        message += f"\nhelp: {diagnostic.hint}"
    information = []
    for item in diagnostic.related:
        found = related(item.location.path)
        if found is not None:
            uri, other = found
            location = lsp.Location(uri=uri, range=other.to_range(item.location.span))
            information.append(lsp.DiagnosticRelatedInformation(location, item.label))
    return lsp.Diagnostic(
        range=lines.to_range(diagnostic.location.span),
        message=message,
        severity=_SEVERITY[diagnostic.severity],
        code=diagnostic.code.code,
        source=SOURCE,
        related_information=information or None,
        tags=[lsp.DiagnosticTag.Unnecessary] if diagnostic.code.code == "W101" else None,
    )


def fix_action(
    diagnostic: Diagnostic, lines: Lines, uri: str, published: lsp.Diagnostic
) -> lsp.CodeAction | None:
    """The quick fix a diagnostic suggests, if the text still reads as it did."""
    fix = diagnostic.fix
    if fix is None or (fix.replaces is not None and lines.text_of(fix.span) != fix.replaces):
        return None
    edit = lsp.TextEdit(range=lines.to_range(fix.span), new_text=fix.replacement)
    return lsp.CodeAction(
        title=fix.title,
        kind=lsp.CodeActionKind.QuickFix,
        diagnostics=[published],
        is_preferred=True,
        edit=lsp.WorkspaceEdit(changes={uri: [edit]}),
    )


def overlaps(a: lsp.Range, b: lsp.Range) -> bool:
    def key(position: lsp.Position) -> tuple[int, int]:
        return (position.line, position.character)

    return key(a.start) <= key(b.end) and key(b.start) <= key(a.end)


def import_summaries(
    module: s.Module, diagnostics: list[Diagnostic], lines: Lines
) -> list[lsp.Diagnostic]:
    """One error on each import of a module that has errors of its own: an editor shows a
    file's diagnostics only in that file, and the imported one may not be open."""
    errors: dict[str, list[Diagnostic]] = {}
    for diagnostic in diagnostics:
        if diagnostic.location.path != module.path and diagnostic.severity is Severity.ERROR:
            errors.setdefault(diagnostic.location.path, []).append(diagnostic)
    found: list[lsp.Diagnostic] = []
    directory = Path(module.path).parent
    for item in module.items:
        if not isinstance(item, (s.ImportModule, s.ImportNames)):
            continue
        if not isinstance(item.module, s.String):
            continue
        theirs = errors.get(str(directory / item.module.value), [])
        if theirs:
            first = theirs[0]
            where = f"{first.location.span.line}:{first.location.span.column}"
            found.append(
                lsp.Diagnostic(
                    range=lines.to_range(item.module.span),
                    message=f"'{item.module.value}' has {len(theirs)} error(s); the first, "
                    f"at {where}: {first.message}",
                    severity=lsp.DiagnosticSeverity.Error,
                    code=first.code.code,
                    source=SOURCE,
                )
            )
    return found
