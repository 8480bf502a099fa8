"""A real `bnet lsp` subprocess driven over its pipes, and helpers to point into texts."""

from __future__ import annotations

import sys
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest

from bnet.lsp.pipe import PipeClient

REPO = Path(__file__).resolve().parents[2]
OFFICE = REPO / "tasks" / "office.bnet"


class Editor:
    """An editor's side of a session: open documents, edit them, ask about positions."""

    def __init__(self, client: PipeClient) -> None:
        self.client = client
        self.versions: dict[str, int] = {}
        self.texts: dict[str, str] = {}

    def open(self, path: Path, text: str | None = None) -> dict[str, Any]:
        uri = path.as_uri()
        self.texts[uri] = path.read_text(encoding="utf-8") if text is None else text
        self.versions[uri] = 1
        self.client.notify(
            "textDocument/didOpen",
            {
                "textDocument": {
                    "uri": uri,
                    "languageId": "bnet",
                    "version": 1,
                    "text": self.texts[uri],
                }
            },
        )
        return self.diagnostics(uri)

    def replace(self, uri: str, text: str) -> dict[str, Any]:
        """Send the whole new text as one change; the diagnostics that answer it."""
        self.versions[uri] += 1
        self.texts[uri] = text
        self.client.notify(
            "textDocument/didChange",
            {
                "textDocument": {"uri": uri, "version": self.versions[uri]},
                "contentChanges": [{"text": text}],
            },
        )
        return self.diagnostics(uri)

    def diagnostics(self, uri: str) -> dict[str, Any]:
        version = self.versions[uri]
        return self.client.wait_notification(
            "textDocument/publishDiagnostics",
            lambda params: params["uri"] == uri and params.get("version") == version,
        )

    def at(self, uri: str, needle: str, occurrence: int = 0, offset: int = 0) -> dict[str, Any]:
        """Request params for the position `offset` characters into the `occurrence`-th
        `needle` of the document."""
        return {
            "textDocument": {"uri": uri},
            "position": position_of(self.texts[uri], needle, occurrence, offset),
        }


def position_of(text: str, needle: str, occurrence: int = 0, offset: int = 0) -> dict[str, int]:
    """An LSP position (0-based line, UTF-16 column) of a place in `text`."""
    start = -1
    for _ in range(occurrence + 1):
        start = text.index(needle, start + 1)
    start += offset
    line = text.count("\n", 0, start)
    column_text = text[text.rfind("\n", 0, start) + 1 : start]
    return {"line": line, "character": len(column_text.encode("utf-16-le")) // 2}


def apply_edits(text: str, edits: list[dict[str, Any]]) -> str:
    """Apply LSP TextEdits to `text`, last first so that earlier ranges stay right."""
    lines = text.split("\n")

    def offset(position: dict[str, int]) -> int:
        before = sum(len(line) + 1 for line in lines[: position["line"]])
        line = lines[position["line"]]
        units, index = 0, 0
        while units < position["character"] and index < len(line):
            units += 2 if ord(line[index]) > 0xFFFF else 1
            index += 1
        return before + index

    spans = sorted(
        (
            (offset(edit["range"]["start"]), offset(edit["range"]["end"]), edit["newText"])
            for edit in edits
        ),
        reverse=True,
    )
    for start, end, new_text in spans:
        text = text[:start] + new_text + text[end:]
    return text


def start_editor(*extra: str, stderr: Any = None) -> tuple[PipeClient, Editor]:
    client = PipeClient([sys.executable, *extra, "-m", "bnet", "lsp"], stderr=stderr)
    result = client.call("initialize", {"processId": None, "rootUri": None, "capabilities": {}})
    assert result["capabilities"]["hoverProvider"]
    client.notify("initialized", {})
    return client, Editor(client)


@pytest.fixture(scope="session")
def server() -> Iterator[PipeClient]:
    """One server for the whole session, as an editor keeps one: each test's documents are
    closed after it, so that none sees another's."""
    client, _ = start_editor()
    try:
        yield client
    finally:
        assert client.close() == 0


@pytest.fixture
def editor(server: PipeClient) -> Iterator[Editor]:
    session = Editor(server)
    yield session
    for uri in session.texts:
        server.notify("textDocument/didClose", {"textDocument": {"uri": uri}})
    # Whatever the test did, the server still answers; the answer comes after every
    # notification the closes caused, which are then dropped.
    assert (
        server.call("textDocument/documentSymbol", {"textDocument": {"uri": OFFICE.as_uri()}}) == []
    )
    server.notifications.clear()
