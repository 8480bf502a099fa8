"""`bnet run --format json` prints its diagnostics on standard output, although the command
keeps descriptor 1 silenced for pybullet while it works."""

from __future__ import annotations

import json
from pathlib import Path


def test_run_prints_json_diagnostics_to_stdout(run_bnet, tmp_path: Path) -> None:
    broken = tmp_path / "broken.bnet"
    broken.write_text("task T1 {\n")
    result = run_bnet("run", str(broken), "--format", "json")
    assert result.returncode == 1
    assert "Traceback" not in result.stderr
    (diagnostic,) = json.loads(result.stdout)
    assert (diagnostic["file"], diagnostic["line"], diagnostic["column"]) == (str(broken), 2, 1)
    assert diagnostic["code"] == "E001"
