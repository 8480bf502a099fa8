"""The README's promises: its example program compiles, its commands exist."""

from __future__ import annotations

import re
from pathlib import Path

from bnet.compiler import compile_source

README = Path(__file__).resolve().parent.parent / "README.md"


def test_readme_example_program_lints_clean_but_for_unused_names():
    blocks = re.findall(r"```bnet\n(.*?)```", README.read_text(encoding="utf-8"), re.S)
    assert blocks, "the README shows no .bnet program"
    result = compile_source(blocks[0], "README.md", lint=True)
    errors = [d for d in result.diagnostics if d.severity.value == "error"]
    assert errors == []
    assert result.program is not None
    assert [f.id for f in result.program.fusions] == []  # nothing uses visit yet: not lowered
    assert {d.code.code for d in result.diagnostics} <= {"W101"}


def test_readme_first_lines_are_the_two_commands():
    lines = README.read_text(encoding="utf-8").splitlines()
    commands = lines[lines.index("```sh") + 1 : lines.index("```sh") + 3]
    assert "pip install -e ." in commands[0] and "bnet " in commands[0]
    assert "pip install -e '.[test]'" in commands[1] and commands[1].endswith("pytest")
