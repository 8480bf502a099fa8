"""Go to definition, find references and rename, all from the symbol index.

Positions in the index are bnet's; each file's own text converts them, so that a location
in an imported module is right in that module's lines."""

from __future__ import annotations

import re
from collections.abc import Callable
from functools import cache
from importlib import resources

from lsprotocol import types as lsp

from bnet.compiler.symbols import Declaration, SymbolIndex
from bnet.dsl import syntax as s
from bnet.lsp.positions import Lines

_IDENTIFIER = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")
_KEYWORD = re.compile(r'"([a-z_]+)"')

UriOf = Callable[[str], str]  # a module's path -> its document's URI


class RenameRefused(Exception):
    """A rename that cannot be done, with the reason to show the user."""


class Navigator:
    def __init__(self, index: SymbolIndex, uri_of: UriOf) -> None:
        self.index = index
        self.uri_of = uri_of
        self._lines: dict[str, Lines] = {}

    def lines(self, path: str) -> Lines:
        if path not in self._lines:
            module = self.index.modules.get(path)
            self._lines[path] = Lines(module.source if module else "")
        return self._lines[path]

    def location(self, path: str, span: s.Span) -> lsp.Location:
        return lsp.Location(uri=self.uri_of(path), range=self.lines(path).to_range(span))

    def definition(self, declaration: Declaration) -> list[lsp.Location]:
        if declaration.is_std:
            return []  # std lives inside bnet, not in a file the editor can open
        return [self.location(declaration.path, declaration.span)]

    def references(
        self, declaration: Declaration, *, include_declaration: bool
    ) -> list[lsp.Location]:
        found = [self.location(ref.path, ref.span) for ref in self.index.uses_of(declaration)]
        if include_declaration and not declaration.is_std:
            found.insert(0, self.location(declaration.path, declaration.span))
        return found

    def rename(self, declaration: Declaration, new_name: str) -> lsp.WorkspaceEdit:
        self.check_rename(declaration, new_name)
        spans = [(declaration.path, declaration.span)]
        spans += [(ref.path, ref.span) for ref in self.index.uses_of(declaration)]
        changes: dict[str, list[lsp.TextEdit]] = {}
        for path, span in sorted(set(spans)):
            edit = lsp.TextEdit(range=self.lines(path).to_range(span), new_text=new_name)
            changes.setdefault(self.uri_of(path), []).append(edit)
        return lsp.WorkspaceEdit(changes=changes)

    def check_rename(self, declaration: Declaration, new_name: str | None = None) -> None:
        if declaration.is_std:
            raise RenameRefused(f"'{declaration.name}' is declared in std, which is bnet's own")
        if new_name is None:
            return
        if not _IDENTIFIER.fullmatch(new_name) or new_name in keywords():
            raise RenameRefused(f"'{new_name}' is not a name: write letters, digits and _")
        clash = self._clash(declaration, new_name)
        if clash is not None:
            raise RenameRefused(f"'{new_name}' is already the name of a {clash.kind} here")

    def _clash(self, declaration: Declaration, new_name: str) -> Declaration | None:
        """A name the renamed one would collide with where it is declared or used."""
        paths = {declaration.path} | {ref.path for ref in self.index.uses_of(declaration)}
        for path in paths:
            other = self.index.visible.get(path, {}).get(new_name)
            if other is not None and other is not declaration:
                return other
        if declaration.container is not None:
            for other in self.index.declarations_in(declaration.path):
                if other.container == declaration.container and other.name == new_name:
                    return other
        return None


@cache
def keywords() -> frozenset[str]:
    """The grammar's words, which no declared name may be: read from the grammar itself."""
    grammar = resources.files("bnet.dsl").joinpath("bnet.lark").read_text("utf-8")
    return frozenset(_KEYWORD.findall(grammar))
