"""Checking one document in-process: completion in import lists, and a compiler bug that
must not take the server down."""

from __future__ import annotations

from pathlib import Path

from bnet.dsl import syntax as s
from bnet.lsp.analysis import analyse
from bnet.lsp.completion import complete

OFFICE = Path(__file__).resolve().parents[2] / "tasks" / "office.bnet"


def read_nothing(path: str) -> str:
    raise OSError(2, "No such file or directory")


def test_an_import_list_completes_with_what_the_module_declares() -> None:
    text = OFFICE.read_text(encoding="utf-8")
    analysis = analyse("file:///office.bnet", str(OFFICE), text, 1, read_nothing)
    line = (
        text.split("\n").index(
            "                holding, object_in_reach, visible, near, requester,"
        )
        + 1
    )
    labels = {
        item.label for item in complete(analysis.index, str(OFFICE), "                ", line)
    }
    assert {"laser_avoid", "open_space", "bearing_to", "standing", "requester"} <= labels
    assert "visit" not in labels and "t" not in labels  # not std's, nor a parameter


def test_a_compiler_bug_is_reported_not_raised() -> None:
    def broken_parse(text: str, path: str) -> s.Module:
        raise RuntimeError("the parser fell over")

    analysis = analyse("file:///x.bnet", "x.bnet", "task T0 {}", 3, read_nothing, broken_parse)
    assert analysis.failure is not None
    assert "RuntimeError: the parser fell over" in analysis.failure
    assert "bug in bnet" in analysis.failure
    assert analysis.index is None and analysis.diagnostics == []
