"""A server's life beyond one clean file: broken and half-typed text, imports that change,
non-ASCII text, what it imports, and its command line."""

from __future__ import annotations

import random
import subprocess
import sys
from pathlib import Path

from conftest import OFFICE, Editor, apply_edits, position_of, start_editor

URI = OFFICE.as_uri()
QUESTIONS = (
    "textDocument/hover",
    "textDocument/definition",
    "textDocument/completion",
    "textDocument/documentSymbol",
    "textDocument/codeAction",
)


def ask_everything(editor: Editor, uri: str, position: dict[str, int]) -> None:
    """Every kind of question at one position: each gets an answer, none an error."""
    where = {"textDocument": {"uri": uri}, "position": position}
    span = {"start": position, "end": position}
    params = {
        "textDocument/documentSymbol": {"textDocument": {"uri": uri}},
        "textDocument/codeAction": {
            "textDocument": {"uri": uri},
            "range": span,
            "context": {"diagnostics": []},
        },
    }
    for method in QUESTIONS:
        response = editor.client.request(method, params.get(method, where))
        assert "error" not in response, (method, position, response)
    response = editor.client.request(
        "textDocument/references", {**where, "context": {"includeDeclaration": True}}
    )
    assert "error" not in response


def test_truncated_and_junk_text_never_stops_the_server(editor: Editor) -> None:
    text = OFFICE.read_text(encoding="utf-8")
    editor.open(OFFICE)
    chooser = random.Random(19)
    cuts = sorted(chooser.sample(range(1, len(text)), 12))
    junk = bytes(chooser.randrange(256) for _ in range(600)).decode("latin-1")
    broken = [text[:cut] for cut in cuts]
    broken += [junk, "\x00" * 40 + text[:200], text[:900] + junk + text[900:], "(" * 5000]
    for version in broken:
        published = editor.replace(URI, version)
        assert isinstance(published["diagnostics"], list)
        lines = version.split("\n")
        line = chooser.randrange(len(lines))
        character = chooser.randrange(len(lines[line]) + 1)
        ask_everything(editor, URI, {"line": line, "character": character})
    # Whole again: no diagnostics, and answers about the real text.
    assert editor.replace(URI, text)["diagnostics"] == []
    hover = editor.client.call("textDocument/hover", editor.at(URI, "visit(target1)"))
    assert "fusion primitive" in hover["contents"]["value"]


def test_incremental_changes_are_applied_in_order(editor: Editor) -> None:
    editor.open(OFFICE)
    text = editor.texts[URI]
    start = position_of(text, "0.9 m")
    end = position_of(text, "0.9 m", offset=len("0.9 m"))
    # Two edits in one message, then a third: the server must apply them in turn.
    changes = [
        {"range": {"start": start, "end": end}, "text": "0.9"},
        {"range": {"start": start, "end": start}, "text": "1"},
    ]
    editor.versions[URI] += 1
    editor.client.notify(
        "textDocument/didChange",
        {"textDocument": {"uri": URI, "version": editor.versions[URI]}, "contentChanges": changes},
    )
    published = editor.diagnostics(URI)
    assert [item["code"] for item in published["diagnostics"]] == ["E302"]
    found = published["diagnostics"][0]
    assert found["range"]["start"] == start
    assert found["range"]["end"] == {**start, "character": start["character"] + len("10.9")}
    assert "help: write 10.9 m" in found["message"]


def test_a_changed_import_rechecks_its_importers_and_renames_reach_it(
    editor: Editor, tmp_path: Path
) -> None:
    library = tmp_path / "lib.bnet"
    library.write_text(
        "from std import laser_avoid, nearest_obstacle\n"
        "behavior careful = laser_avoid(safe_distance: 0.5 m)  when nearest_obstacle < 1 m\n",
        encoding="utf-8",
    )
    main = tmp_path / "main.bnet"
    main.write_text(
        'from "lib.bnet" import careful\n'
        "fusion roam {\n"
        "    uses careful\n"
        "    weights {\n"
        "        default: 1.00\n"
        "    }\n"
        "    goal false\n"
        "}\n"
        'task T0 "Roam" {\n'
        "    priority low\n"
        "    idle\n"
        "    roam\n"
        "}\n",
        encoding="utf-8",
    )
    assert editor.open(main)["diagnostics"] == []
    # Linted alone, a library's declarations are unused.
    assert [item["code"] for item in editor.open(library)["diagnostics"]] == ["W101"]
    # Opening the library re-checks its importer, from the buffer now: still clean.
    rechecked = editor.client.wait_notification(
        "textDocument/publishDiagnostics", lambda params: params["uri"] == main.as_uri()
    )
    assert rechecked["diagnostics"] == []
    # Renamed in the library's buffer, unsaved: the importer hears of it.
    changed = library.read_text(encoding="utf-8").replace("careful", "cautious")
    editor.replace(library.as_uri(), changed)
    published = editor.client.wait_notification(
        "textDocument/publishDiagnostics", lambda params: params["uri"] == main.as_uri()
    )
    # The import names nothing now, and so does the use.
    assert [item["code"] for item in published["diagnostics"]] == ["E103", "E201"]
    assert "declares no 'careful'" in published["diagnostics"][0]["message"]
    editor.replace(library.as_uri(), library.read_text(encoding="utf-8"))
    published = editor.client.wait_notification(
        "textDocument/publishDiagnostics", lambda params: params["uri"] == main.as_uri()
    )
    assert published["diagnostics"] == []
    # A rename in the importer reaches the declaration in the imported file.
    edit = editor.client.call(
        "textDocument/rename",
        {**editor.at(main.as_uri(), "careful", 1), "newName": "gentle"},
    )
    changes = edit["changes"]
    assert set(changes) == {main.as_uri(), library.as_uri()}
    assert apply_edits(editor.texts[main.as_uri()], changes[main.as_uri()]).count("gentle") == 2
    renamed_library = apply_edits(editor.texts[library.as_uri()], changes[library.as_uri()])
    assert "behavior gentle = laser_avoid" in renamed_library


def test_positions_count_utf16_units_after_non_ascii_text(editor: Editor, tmp_path: Path) -> None:
    path = tmp_path / "emoji.bnet"
    # "😀" is two UTF-16 units, "é" one: the error after them must be placed by units.
    text = 'scenario s "é😀" { world nowhere }\n'
    published = editor.open(path, text)
    undefined = [item for item in published["diagnostics"] if item["code"] == "E201"]
    assert len(undefined) == 1, published
    start = len('scenario s "é😀" { world ') + 1
    assert undefined[0]["range"] == {
        "start": {"line": 0, "character": start},
        "end": {"line": 0, "character": start + len("nowhere")},
    }
    assert undefined[0]["range"]["start"] == position_of(text, "nowhere")


def test_the_server_never_imports_the_simulator_or_vision(tmp_path: Path) -> None:
    log = tmp_path / "imports.txt"
    with log.open("wb") as stderr:
        client, editor = start_editor("-X", "importtime", stderr=stderr)
        editor.open(OFFICE)
        ask_everything(editor, URI, position_of(OFFICE.read_text(encoding="utf-8"), "visit("))
        assert client.close() == 0
    imported = {
        line.split("|")[-1].strip().split(".")[0]
        for line in log.read_text(encoding="utf-8").splitlines()
        if line.startswith("import time:")
    }
    assert "lsprotocol" in imported  # the log is the server's
    assert imported.isdisjoint({"numpy", "cv2", "pybullet", "matplotlib", "pydantic"})


def test_bad_command_line_is_a_usage_error() -> None:
    result = subprocess.run(
        [sys.executable, "-m", "bnet", "lsp", "--debounce", "-1"],
        capture_output=True,
        text=True,
        stdin=subprocess.DEVNULL,
        timeout=60,
    )
    assert result.returncode == 2
    assert "--debounce" in result.stderr and "Traceback" not in result.stderr


def test_errors_in_an_unopened_import_show_on_the_import(editor: Editor, tmp_path: Path) -> None:
    library = tmp_path / "lib.bnet"
    library.write_text(
        "from std import laser_avoid\nbehavior careful = laser_avoid(safe_distance: 0.5)\n",
        encoding="utf-8",
    )
    main = tmp_path / "main.bnet"
    text = 'from "lib.bnet" import careful  # bnet: allow W101\n'
    published = editor.open(main, text)
    assert [item["code"] for item in published["diagnostics"]] == ["E302"]
    found = published["diagnostics"][0]
    assert found["range"]["start"] == position_of(text, '"lib.bnet"')
    column = len("behavior careful = laser_avoid(safe_distance: ") + 1
    assert f"'lib.bnet' has 1 error(s); the first, at 2:{column}: " in found["message"]


def test_a_module_changed_on_disk_rechecks_its_open_importers(
    editor: Editor, tmp_path: Path
) -> None:
    library = tmp_path / "lib.bnet"
    library.write_text(
        "from std import laser_avoid\nbehavior careful = laser_avoid(safe_distance: 0.5 m)\n",
        encoding="utf-8",
    )
    main = tmp_path / "main.bnet"
    assert editor.open(main, 'from "lib.bnet" import careful  # bnet: allow W101\n') == {
        "uri": main.as_uri(),
        "version": 1,
        "diagnostics": [],
    }
    library.write_text("from std import laser_avoid\n", encoding="utf-8")
    editor.client.notify(
        "workspace/didChangeWatchedFiles",
        {"changes": [{"uri": library.as_uri(), "type": 2}]},
    )
    published = editor.diagnostics(main.as_uri())
    assert [item["code"] for item in published["diagnostics"]] == ["E103"]


def test_an_import_through_a_parent_folder_reads_the_open_buffer(
    editor: Editor, tmp_path: Path
) -> None:
    library = tmp_path / "lib.bnet"
    library.write_text(
        "from std import laser_avoid\nbehavior careful = laser_avoid(safe_distance: 0.5 m)\n",
        encoding="utf-8",
    )
    (tmp_path / "tasks").mkdir()
    main = tmp_path / "tasks" / "main.bnet"
    text = 'from "../lib.bnet" import careful  # bnet: allow W101\n'
    assert editor.open(main, text)["diagnostics"] == []
    editor.open(library)
    editor.client.wait_notification(
        "textDocument/publishDiagnostics", lambda params: params["uri"] == main.as_uri()
    )
    editor.replace(library.as_uri(), "from std import laser_avoid\n")
    published = editor.client.wait_notification(
        "textDocument/publishDiagnostics", lambda params: params["uri"] == main.as_uri()
    )
    assert [item["code"] for item in published["diagnostics"]] == ["E103"]
