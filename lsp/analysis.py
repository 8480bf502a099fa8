"""Compiling the editor's documents: each open file with its imports read from the
editor's buffers, its diagnostics and its symbol index, and which documents a change to a
file concerns."""

from __future__ import annotations

import logging
import os
from collections.abc import Callable
from dataclasses import dataclass, field

from bnet.compiler.diagnostics import Diagnostic
from bnet.compiler.pipeline import compile_source
from bnet.compiler.symbols import SymbolIndex
from bnet.dsl import syntax as s

logger = logging.getLogger(__name__)


@dataclass
class Analysis:
    """What one compile of an open document found."""

    uri: str
    path: str
    version: int | None
    text: str
    diagnostics: list[Diagnostic]
    index: SymbolIndex | None  # None when the text did not parse
    sources: frozenset[str] = field(default_factory=frozenset)  # every module it loaded
    failure: str | None = None  # why the compiler could not check it (a bug in bnet)

    @property
    def parsed(self) -> bool:
        return self.index is not None and self.path in self.index.modules


def analyse(
    uri: str,
    path: str,
    text: str,
    version: int | None,
    read: Callable[[str], str],
    parse: Callable[[str, str], s.Module] | None = None,
) -> Analysis:
    """Compile `text` as the file at `path`, with imports read by `read` and every module
    parsed by `parse`.  A bug in the compiler is reported as such (`failure`), never a
    crash of the server."""
    try:
        result = compile_source(
            text, path, lint=True, lower=False, read=read, parse=parse, symbols=True
        )
    except Exception as bug:  # an editor keeps its server whatever a half-typed file does
        logger.exception("checking %s failed", path)
        failure = (
            f"bnet could not check this file: {type(bug).__name__}: {bug}. This is a bug in bnet."
        )
        return Analysis(uri, path, version, text, [], None, failure=failure)
    index = result.symbols if result.symbols is not None and result.symbols.modules else None
    return Analysis(uri, path, version, text, result.diagnostics, index, frozenset(result.sources))


def path_of(uri: str, fs_path: str | None) -> str:
    """The path a document is compiled as: its file's, or its URI for an unsaved one (whose
    relative imports then resolve from the working directory)."""
    return os.path.normpath(fs_path) if fs_path else uri
