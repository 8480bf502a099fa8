"""The language server: pygls's protocol machinery, bnet's compiler behind it.

Each open document is compiled on open and, after a change, once the edits have paused
for `debounce` seconds, reparsing only the declarations the edits touched (reparse.py).
A request about a document whose change is waiting compiles it first, so that answers
always match the text.  A compile reads imported modules from the editor's buffers where
they are open, and a change to one file re-checks every open document that imports it.
"""

from __future__ import annotations

import asyncio
import logging
import os
from pathlib import Path

from lsprotocol import types as lsp
from pygls.exceptions import JsonRpcInvalidRequest
from pygls.lsp.server import LanguageServer
from pygls.uris import from_fs_path, to_fs_path

from bnet.compiler.symbols import Declaration
from bnet.dsl import syntax as s
from bnet.lsp.analysis import Analysis, analyse, path_of
from bnet.lsp.completion import complete
from bnet.lsp.diagnostics import (
    SOURCE,
    fix_action,
    import_summaries,
    overlaps,
    to_protocol,
)
from bnet.lsp.hover import describe_declaration, describe_diagnostic
from bnet.lsp.navigation import Navigator, RenameRefused
from bnet.lsp.outline import outline
from bnet.lsp.positions import Lines
from bnet.lsp.reparse import IncrementalParser

logger = logging.getLogger(__name__)

# Long enough to take a burst of changes sent together (a paste, several cursors, an
# editor that sends each keystroke of fast typing) in one check, short enough that the
# diagnostics of an edit arrive well within 50 ms.
DEFAULT_DEBOUNCE_S = 0.01


def _version() -> str:
    """bnet's installed version (from the package metadata: `bnet/__init__` is the CLI's)."""
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("bnet")
    except PackageNotFoundError:
        return "unknown"


class BnetLanguageServer(LanguageServer):
    def __init__(self, debounce: float = DEFAULT_DEBOUNCE_S) -> None:
        super().__init__("bnet", _version())
        self.debounce = debounce
        self.analyses: dict[str, Analysis] = {}  # uri -> its latest compile
        self.parsed: dict[str, Analysis] = {}  # uri -> its latest compile that parsed
        self.pending: set[str] = set()
        self.parser = IncrementalParser()
        self._timer: asyncio.TimerHandle | None = None

    # ------------------------------------------------------------------ documents

    def path_of(self, uri: str) -> str:
        return path_of(uri, to_fs_path(uri))

    def uri_of(self, path: str) -> str:
        for uri in self.workspace.text_documents:
            if self.path_of(uri) == os.path.normpath(path):
                return uri
        return from_fs_path(str(Path(path).absolute())) or path

    def read(self, path: str) -> str:
        """An imported module's text: the editor's buffer if it is open, else the file."""
        for uri, document in self.workspace.text_documents.items():
            if self.path_of(uri) == os.path.normpath(path):
                return document.source
        return Path(path).read_text(encoding="utf-8")

    def schedule(self, uri: str) -> None:
        self.pending.add(uri)
        if self._timer is not None:
            self._timer.cancel()
        self._timer = asyncio.get_running_loop().call_later(self.debounce, self.flush)

    def flush(self) -> None:
        if self._timer is not None:
            self._timer.cancel()
            self._timer = None
        changed, self.pending = self.pending, set()
        for uri in sorted(changed):
            self.check(uri)
        paths = {self.path_of(uri) for uri in changed}
        for uri, analysis in list(self.analyses.items()):
            if uri not in changed and paths & _normalised(analysis.sources):
                self.check(uri)

    def current(self, uri: str) -> Analysis | None:
        """The document's analysis, compiled first if a change is waiting."""
        if uri in self.pending:
            self.flush()
        return self.analyses.get(uri)

    def check(self, uri: str) -> None:
        document = self.workspace.text_documents.get(uri)
        if document is None:
            return
        path = self.path_of(uri)
        analysis = analyse(uri, path, document.source, document.version, self.read, self.parser)
        self.analyses[uri] = analysis
        if analysis.parsed:
            self.parsed[uri] = analysis
        self.publish(analysis)

    def publish(self, analysis: Analysis) -> None:
        lines = Lines(analysis.text)
        published = [
            to_protocol(item, lines, self.related_lines)
            for item in analysis.diagnostics
            if item.location.path == analysis.path
        ]
        if analysis.failure is not None:
            start = lsp.Position(line=0, character=0)
            published.append(
                lsp.Diagnostic(
                    range=lsp.Range(start=start, end=start),
                    message=analysis.failure,
                    severity=lsp.DiagnosticSeverity.Error,
                    source=SOURCE,
                )
            )
        if analysis.parsed:
            assert analysis.index is not None
            module = analysis.index.modules[analysis.path]
            published += import_summaries(module, analysis.diagnostics, lines)
        self.text_document_publish_diagnostics(
            lsp.PublishDiagnosticsParams(
                uri=analysis.uri, diagnostics=published, version=analysis.version
            )
        )

    def related_lines(self, path: str) -> tuple[str, Lines] | None:
        if path.startswith("<"):
            return None
        for analysis in self.analyses.values():
            if analysis.index is not None and path in analysis.index.modules:
                return self.uri_of(path), Lines(analysis.index.modules[path].source)
        return None

    def forget(self, uri: str) -> None:
        self.parser.forget(self.path_of(uri))
        self.pending.discard(uri)
        self.analyses.pop(uri, None)
        self.parsed.pop(uri, None)
        self.text_document_publish_diagnostics(
            lsp.PublishDiagnosticsParams(uri=uri, diagnostics=[])
        )

    # ------------------------------------------------------------------ lookups

    def declaration_at(
        self, uri: str, position: lsp.Position
    ) -> tuple[Analysis, Declaration, s.Span] | None:
        """The declaration named at the cursor, and the span of the name there."""
        self.current(uri)
        analysis = self.parsed.get(uri)
        if analysis is None or analysis.index is None:
            return None
        line, column = Lines(analysis.text).from_position(position)
        found = analysis.index.at(analysis.path, line, column)
        return None if found is None else (analysis, *found)

    def navigator(self, analysis: Analysis) -> Navigator:
        assert analysis.index is not None
        return Navigator(analysis.index, self.uri_of)


def _normalised(paths: frozenset[str]) -> set[str]:
    """Paths as an open document's, for comparing: an import of "../lib.bnet" names the
    file a document opened as lib.bnet beside its parent folder is."""
    return {os.path.normpath(path) for path in paths}


# ---------------------------------------------------------------------------- handlers
# Module-level functions whose first parameter is named `ls`: pygls passes the server.


def did_open(ls: BnetLanguageServer, params: lsp.DidOpenTextDocumentParams) -> None:
    ls.pending.add(params.text_document.uri)
    ls.flush()


def did_change(ls: BnetLanguageServer, params: lsp.DidChangeTextDocumentParams) -> None:
    ls.schedule(params.text_document.uri)


def did_save(ls: BnetLanguageServer, params: lsp.DidSaveTextDocumentParams) -> None:
    ls.schedule(params.text_document.uri)


def did_close(ls: BnetLanguageServer, params: lsp.DidCloseTextDocumentParams) -> None:
    ls.forget(params.text_document.uri)


def did_change_watched_files(
    ls: BnetLanguageServer, params: lsp.DidChangeWatchedFilesParams
) -> None:
    """A module changed on disk (a save elsewhere, a checkout): its open importers are
    checked again."""
    paths = {ls.path_of(change.uri) for change in params.changes}
    for uri, analysis in list(ls.analyses.items()):
        if paths & _normalised(analysis.sources):
            ls.schedule(uri)


def hover(ls: BnetLanguageServer, params: lsp.HoverParams) -> lsp.Hover | None:
    uri = params.text_document.uri
    parts: list[str] = []
    found = ls.declaration_at(uri, params.position)
    shown: lsp.Range | None = None
    if found is not None:
        named, declaration, span = found
        assert named.index is not None
        parts.append(describe_declaration(named.index, declaration))
        shown = Lines(named.text).to_range(span)
    latest = ls.analyses.get(uri)
    if latest is not None:
        lines = Lines(latest.text)
        here = lsp.Range(start=params.position, end=params.position)
        for item in latest.diagnostics:
            if item.location.path == latest.path and overlaps(
                lines.to_range(item.location.span), here
            ):
                parts.append(describe_diagnostic(item))
    if not parts:
        return None
    content = lsp.MarkupContent(kind=lsp.MarkupKind.Markdown, value="\n\n---\n\n".join(parts))
    return lsp.Hover(contents=content, range=shown)


def definition(ls: BnetLanguageServer, params: lsp.DefinitionParams) -> list[lsp.Location]:
    found = ls.declaration_at(params.text_document.uri, params.position)
    if found is None:
        return []
    analysis, declaration, _ = found
    return ls.navigator(analysis).definition(declaration)


def references(ls: BnetLanguageServer, params: lsp.ReferenceParams) -> list[lsp.Location]:
    found = ls.declaration_at(params.text_document.uri, params.position)
    if found is None:
        return []
    analysis, declaration, _ = found
    return ls.navigator(analysis).references(
        declaration, include_declaration=params.context.include_declaration
    )


def prepare_rename(ls: BnetLanguageServer, params: lsp.PrepareRenameParams) -> lsp.Range | None:
    found = ls.declaration_at(params.text_document.uri, params.position)
    if found is None:
        return None
    analysis, declaration, span = found
    try:
        ls.navigator(analysis).check_rename(declaration)
    except RenameRefused as refused:
        raise JsonRpcInvalidRequest(str(refused)) from None
    return Lines(analysis.text).to_range(span)


def rename(ls: BnetLanguageServer, params: lsp.RenameParams) -> lsp.WorkspaceEdit | None:
    uri = params.text_document.uri
    found = ls.declaration_at(uri, params.position)
    if found is None:
        return None
    analysis, declaration, _ = found
    if analysis is not ls.analyses.get(uri):
        raise JsonRpcInvalidRequest("the file has errors that stop bnet reading it: fix them first")
    try:
        return ls.navigator(analysis).rename(declaration, params.new_name)
    except RenameRefused as refused:
        raise JsonRpcInvalidRequest(str(refused)) from None


def completion(ls: BnetLanguageServer, params: lsp.CompletionParams) -> lsp.CompletionList:
    uri = params.text_document.uri
    ls.current(uri)
    document = ls.workspace.get_text_document(uri)
    lines = Lines(document.source)
    line, column = lines.from_position(params.position)
    prefix = lines.line(line)[: column - 1]
    analysis = ls.parsed.get(uri)
    index = analysis.index if analysis is not None else None
    items = complete(index, ls.path_of(uri), prefix, line)
    return lsp.CompletionList(is_incomplete=False, items=items)


def document_symbol(
    ls: BnetLanguageServer, params: lsp.DocumentSymbolParams
) -> list[lsp.DocumentSymbol]:
    ls.current(params.text_document.uri)
    analysis = ls.parsed.get(params.text_document.uri)
    if analysis is None or analysis.index is None:
        return []
    return outline(analysis.index.modules[analysis.path])


def code_action(ls: BnetLanguageServer, params: lsp.CodeActionParams) -> list[lsp.CodeAction]:
    uri = params.text_document.uri
    analysis = ls.current(uri)
    if analysis is None:
        return []
    lines = Lines(analysis.text)
    actions = []
    for item in analysis.diagnostics:
        if item.location.path != analysis.path:
            continue
        published = to_protocol(item, lines, ls.related_lines)
        if not overlaps(published.range, params.range):
            continue
        action = fix_action(item, lines, uri, published)
        if action is not None:
            actions.append(action)
    return actions


def create_server(debounce: float = DEFAULT_DEBOUNCE_S) -> BnetLanguageServer:
    server = BnetLanguageServer(debounce)
    server.feature(lsp.TEXT_DOCUMENT_DID_OPEN)(did_open)
    server.feature(lsp.TEXT_DOCUMENT_DID_CHANGE)(did_change)
    server.feature(lsp.TEXT_DOCUMENT_DID_SAVE)(did_save)
    server.feature(lsp.TEXT_DOCUMENT_DID_CLOSE)(did_close)
    server.feature(lsp.WORKSPACE_DID_CHANGE_WATCHED_FILES)(did_change_watched_files)
    server.feature(lsp.TEXT_DOCUMENT_HOVER)(hover)
    server.feature(lsp.TEXT_DOCUMENT_DEFINITION)(definition)
    server.feature(lsp.TEXT_DOCUMENT_REFERENCES)(references)
    server.feature(lsp.TEXT_DOCUMENT_PREPARE_RENAME)(prepare_rename)
    server.feature(lsp.TEXT_DOCUMENT_RENAME, lsp.RenameOptions(prepare_provider=True))(rename)
    server.feature(
        lsp.TEXT_DOCUMENT_COMPLETION, lsp.CompletionOptions(trigger_characters=[".", "("])
    )(completion)
    server.feature(lsp.TEXT_DOCUMENT_DOCUMENT_SYMBOL)(document_symbol)
    server.feature(
        lsp.TEXT_DOCUMENT_CODE_ACTION,
        lsp.CodeActionOptions(code_action_kinds=[lsp.CodeActionKind.QuickFix]),
    )(code_action)
    return server


def serve(debounce: float = DEFAULT_DEBOUNCE_S) -> None:
    """Serve one editor over standard input and output until it says exit."""
    create_server(debounce).start_io()
