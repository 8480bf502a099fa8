"""`--emit dot` and `bnet graph`: tasks in order, users and their postures, fusion tables."""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
import xml.etree.ElementTree as ElementTree
from pathlib import Path

import pytest

from bnet import ir
from bnet.compiler import compile_file
from bnet.compiler.emit_dot import FONT, emit_dot

OFFICE = Path(__file__).parents[2] / "tasks" / "office.bnet"


@pytest.fixture(scope="module")
def program() -> ir.Program:
    result = compile_file(str(OFFICE))
    assert result.ok and result.program is not None
    return result.program


def test_tasks_come_in_order_stacked_from_the_top(program: ir.Program) -> None:
    dot = emit_dot(program)
    labels = re.findall(r'label="(T\d) \((low|medium|high)\): ', dot)
    assert [task for task, _ in labels] == [f"T{n}" for n in range(7)]
    # Each task's first step is one rank below the one before: an invisible chain from the
    # users down through T0 ... T6.
    chain = re.findall(r"  (\S+) -> (\S+) \[style=invis, weight=10\];", dot)
    firsts = []
    for index in range(7):
        found = re.search(rf"subgraph cluster_{index} {{\n.*?\n    (n{index}_\d+) ", dot, re.S)
        assert found is not None
        firsts.append(found.group(1))
    assert [a for a, _ in chain[:7]] == ["user_0", *firsts[:6]]
    assert [b for _, b in chain[:7]] == firsts


def test_a_fusion_primitive_is_a_bac_table(program: ir.Program) -> None:
    dot = emit_dot(program)
    wander = next(line for line in dot.splitlines() if "fusion wander</b>" in line)
    assert "shape=plain" in wander and "label=<<table" in wander
    # One header per behavior with its precondition, one row per BAC index, and the goal.
    for behavior in ("avoid", "avoid_rear", "explore", "hug_wall"):
        assert f"<b>{behavior}</b>" in wander
    assert "when nearest_obstacle &lt; 0.9 m" in wander
    assert wander.count('<tr><td align="left">') == 16
    assert '<td align="left">8 (1000)</td><td>0.6</td><td>0.1</td><td>0.3</td><td>0</td>' in wander
    assert "goal: false" in wander


def test_users_show_their_posture_bindings(program: ir.Program) -> None:
    dot = emit_dot(program)
    user = next(line for line in dot.splitlines() if line.startswith("  user_0 ["))
    for posture, task in (("kneeling", "T1"), ("arms_up", "T2"), ("kneeling_with_object", "T3")):
        assert f'<td align="left">{posture}</td><td>{task}</td>' in user


def test_one_font(program: ir.Program) -> None:
    dot = emit_dot(program)
    assert set(re.findall(r'fontname="([^"]+)"', dot)) == {FONT}
    assert "face=" not in dot


def _bnet(*args: str, env: dict[str, str] | None = None) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "bnet", *args], capture_output=True, text=True,
                          timeout=120, env=env)  # fmt: skip


@pytest.mark.skipif(shutil.which("dot") is None, reason="Graphviz's dot is not installed")
def test_graph_draws_an_svg_that_parses(tmp_path: Path) -> None:
    out = tmp_path / "graph.svg"
    result = _bnet("graph", str(OFFICE), "-o", str(out))
    assert result.returncode == 0, result.stderr
    root = ElementTree.parse(out).getroot()
    assert root.tag.endswith("svg")
    texts = [element.text or "" for element in root.iter() if element.tag.endswith("text")]
    assert any(text.startswith("T6 (high)") for text in texts)
    assert "fusion wander" in texts
    again = _bnet("graph", str(OFFICE), "-o", str(out))
    assert again.returncode == 1 and "does not overwrite" in again.stderr


def test_graph_without_graphviz_says_how_to_install_it(tmp_path: Path) -> None:
    bare = tmp_path / "bin"
    bare.mkdir()
    (bare / "python").symlink_to(sys.executable)
    result = _bnet("graph", str(OFFICE), "-o", str(tmp_path / "g.svg"),
                   env={**os.environ, "PATH": str(bare)})  # fmt: skip
    assert result.returncode == 1
    assert "apt-get install graphviz" in result.stderr and "Traceback" not in result.stderr
    assert not (tmp_path / "g.svg").exists()


def test_graph_reports_errors_in_the_program_with_their_position(tmp_path: Path) -> None:
    broken = tmp_path / "broken.bnet"
    broken.write_text("task T1 {\n")
    result = _bnet("graph", str(broken), "-o", str(tmp_path / "g.svg"))
    assert result.returncode == 1
    assert f"{broken}:2:1: error[E001]" in result.stderr and "Traceback" not in result.stderr
