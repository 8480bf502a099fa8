"""An import is found beside the importing file, whether that file was named by a relative
or an absolute path and whatever the working directory."""

from __future__ import annotations

from pathlib import Path

import pytest

from bnet.cli import main

LIBRARY = (
    "from std import laser_avoid, nearest_obstacle\n"
    "behavior careful = laser_avoid(safe_distance: 0.5 m)  when nearest_obstacle < 1 m\n"
)
MAIN = 'from "lib.bnet" import careful  # bnet: allow W101\n'


@pytest.mark.parametrize("absolute", [True, False])
def test_an_import_is_read_beside_its_importer(
    tmp_path: Path,
    monkeypatch: pytest.MonkeyPatch,
    capsys: pytest.CaptureFixture[str],
    absolute: bool,
) -> None:
    folder = tmp_path / "project"
    folder.mkdir()
    (folder / "lib.bnet").write_text(LIBRARY, encoding="utf-8")
    (folder / "main.bnet").write_text(MAIN, encoding="utf-8")
    monkeypatch.chdir(tmp_path)
    target = folder / "main.bnet" if absolute else Path("project") / "main.bnet"
    assert main(["lint", str(target)]) == 0, capsys.readouterr().err
