"""`bnet lint` checks without lowering: its diagnostics are exactly those of a compile, and
the process imports only what it needs (not pydantic, which only reading or writing an IR
file needs).
"""

from __future__ import annotations

import random
import re
import subprocess
import sys
from pathlib import Path

from bnet.compiler import compile_source
from bnet.compiler.render import render_json, render_text

REPO = Path(__file__).resolve().parents[2]
PROGRAMS = sorted(
    [*(REPO / "tasks").glob("*.bnet"), *(REPO / "tests" / "golden" / "valid").glob("*.bnet")]
)
WORD = re.compile(r"[A-Za-z_]\w*")
NUMBER = re.compile(r"(?<![\w.])\d+(?:\.\d+)?(?:[ \t]*(?:m/s|min|deg|rad|cm|mm|ms|m|s)\b)?")
NUMBERS = ["0", "1", "2.5", "-1", "300", "256", "1e400", "0 m", "-1 m", "1e400 m", "0.5 s",
           "90 deg", "2 m/s", "40 m", "0.01 m", "7"]  # fmt: skip


def _diagnostics(text: str, *, lower: bool) -> tuple[str, str]:
    result = compile_source(text, "office.bnet", lint=True, lower=lower)
    return render_text(result.diagnostics, result.source_of), render_json(result.diagnostics)


def _edited(text: str, rng: random.Random) -> str:
    """Names and numbers swapped for others: still parses, rarely still checks."""
    for _ in range(rng.randint(1, 3)):
        numbers = list(NUMBER.finditer(text))
        if numbers and rng.random() < 0.5:
            start, end = rng.choice(numbers).span()
            text = text[:start] + rng.choice(NUMBERS) + text[end:]
        else:
            words = list(WORD.finditer(text))
            start, end = rng.choice(words).span()
            text = text[:start] + rng.choice(words).group() + text[end:]
    return text


def test_lint_reports_what_a_compile_reports() -> None:
    rng = random.Random(5)
    sources = [path.read_text(encoding="utf-8") for path in PROGRAMS]
    texts = sources + [_edited(rng.choice(sources), rng) for _ in range(200)]
    checked = 0
    for text in texts:
        plain = _diagnostics(text, lower=False)
        assert plain == _diagnostics(text, lower=True), text
        checked += "error[E001]" not in plain[0]
    assert checked > 100  # most edits reach the checks, not only the parser


def test_lint_imports_neither_pydantic_nor_lark_nor_the_simulator() -> None:
    code = (
        "import sys\n"
        "from bnet.cli import main\n"
        f"assert main(['lint', {str(REPO / 'tasks' / 'office.bnet')!r}]) == 0\n"
        "print(' '.join(sorted({name.split('.')[0] for name in sys.modules})))\n"
    )
    loaded = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True
    ).stdout.split()
    for heavy in ("pydantic", "lark", "numpy", "cv2", "pybullet"):
        assert heavy not in loaded


def test_compile_imports_no_simulator_and_no_lark() -> None:
    code = (
        "import sys\n"
        "from bnet.cli import main\n"
        f"assert main(['compile', {str(REPO / 'tasks' / 'office.bnet')!r}]) == 0\n"
        "print(' '.join(sorted({name.split('.')[0] for name in sys.modules})), file=sys.stderr)\n"
    )
    loaded = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True
    ).stderr.split()
    for heavy in ("lark", "numpy", "cv2", "pybullet"):
        assert heavy not in loaded
