"""The IR's classes: immutable values built by keyword, and a package that loads fast.

They are plain dataclasses whose methods come from one shared base (bnet/ir/record.py);
these tests hold them to what a frozen dataclass would do.
"""

from __future__ import annotations

import dataclasses
import subprocess
import sys
from pathlib import Path

import pytest

from bnet import ir

GOLDEN_IR = Path(__file__).resolve().parents[2] / "tests" / "golden" / "office.ir.json"


def test_records_compare_and_hash_by_value() -> None:
    point = ir.Point(x=1.0, y=2.0)
    assert point == ir.Point(x=1.0, y=2.0)
    assert point != ir.Point(x=1.0, y=3.0)
    assert hash(point) == hash(ir.Point(x=1.0, y=2.0))
    assert len({point, ir.Point(x=1.0, y=2.0), ir.Point(x=2.0, y=1.0)}) == 2
    # Same values, different classes: not equal (a Place is not its Point).
    assert ir.RobotAt(target="T1") != ir.Place(name="T1", position=ir.Point(x=1.0, y=2.0))


def test_records_are_frozen() -> None:
    point = ir.Point(x=1.0, y=2.0)
    with pytest.raises(dataclasses.FrozenInstanceError):
        point.x = 5.0  # type: ignore[misc]
    with pytest.raises(dataclasses.FrozenInstanceError):
        del point.y  # type: ignore[misc]
    assert point == ir.Point(x=1.0, y=2.0)


def test_records_take_keywords_defaults_and_nothing_else() -> None:
    assert ir.Const(type="bool", value=True).kind == "const"
    assert ir.QueuePolicy().keys == ("priority", "fifo")
    with pytest.raises(TypeError, match=r"Point\(\) needs 'y'"):
        ir.Point(x=1.0)  # type: ignore[call-arg]
    with pytest.raises(TypeError, match=r"Point\(\) has no field 'z'"):
        ir.Point(x=1.0, y=2.0, z=3.0)  # type: ignore[call-arg]


def test_records_work_with_the_dataclasses_functions() -> None:
    rect = ir.Rect(min=ir.Point(x=0.0, y=0.0), max=ir.Point(x=4.0, y=3.0))
    assert dataclasses.is_dataclass(rect)
    assert [field.name for field in dataclasses.fields(rect)] == ["min", "max"]
    assert dataclasses.asdict(rect) == {"min": {"x": 0.0, "y": 0.0}, "max": {"x": 4.0, "y": 3.0}}
    moved = dataclasses.replace(rect, max=ir.Point(x=5.0, y=3.0))
    assert moved.max.x == 5.0 and rect.max.x == 4.0
    assert repr(rect.min) == "Point(x=0.0, y=0.0)"


def test_validation_converts_values_to_their_field_types() -> None:
    """What the compiler returns goes through `ir.validated`: an int in a float field comes
    back a float and a list a tuple, as if the program had been read from its file."""
    program = ir.load(GOLDEN_IR)
    loose = dataclasses.replace(
        program.fusions[0], weights=[[1] * len(program.fusions[0].behaviors)] * 16
    )
    checked = ir.validated(dataclasses.replace(program, fusions=[loose, *program.fusions[1:]]))
    weights = checked.fusions[0].weights
    assert isinstance(weights, tuple) and isinstance(weights[0], tuple)
    assert all(type(weight) is float for row in weights for weight in row)
    assert isinstance(checked.fusions, tuple)


def _modules_after(statement: str) -> set[str]:
    code = f"import sys\n{statement}\nprint(' '.join(sorted(sys.modules)))"
    result = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True
    )
    return set(result.stdout.split())


def test_importing_the_ir_or_the_runtime_costs_no_pydantic_and_no_language() -> None:
    for statement in ("import bnet.ir", "import bnet.runtime"):
        loaded = _modules_after(statement)
        roots = {name.split(".")[0] for name in loaded}
        assert not roots & {"pydantic", "pydantic_core", "lark"}, statement
        assert not {name for name in loaded if name.startswith(("bnet.dsl", "bnet.compiler"))}


def test_reading_a_file_brings_pydantic_in() -> None:
    loaded = _modules_after(
        f"from pathlib import Path\nfrom bnet import ir\nir.load(Path({str(GOLDEN_IR)!r}))"
    )
    assert "pydantic" in loaded
