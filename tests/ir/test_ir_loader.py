"""Reading an IR file: a hand-edited IR cannot do what no source can.

Each case edits the office program's golden IR the way a user with a text editor might, and
checks that `ir.load` refuses it with a message naming the file and the JSON path of the bad
value, and that `bnet run` turns that into exit 1 without a traceback.
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest

from bnet import ir
from bnet.cli import main

REPO = Path(__file__).resolve().parents[2]
GOLDEN_IR = REPO / "tests" / "golden" / "office.ir.json"

Document = dict[str, Any]


def _office() -> Document:
    document: Document = json.loads(GOLDEN_IR.read_text(encoding="utf-8"))
    return document


def _write(tmp_path: Path, document: Document) -> Path:
    path = tmp_path / "edited.ir.json"
    # allow_nan: json writes NaN and Infinity, which json.loads (and so the loader) accepts.
    path.write_text(json.dumps(document, indent=2, allow_nan=True), encoding="utf-8")
    return path


def _refused(path: Path) -> str:
    with pytest.raises(ir.IRError) as error:
        ir.load(path)
    message = str(error.value)
    assert message.startswith(f"{path}: "), message
    return message


def _set_weight(value: float) -> Callable[[Document], str]:
    def edit(document: Document) -> str:
        index = 0  # every fusion of the office program uses four behaviors
        document["fusions"][index]["weights"][1][0] = value
        return f"fusions[{index}].weights[1][0]"

    return edit


def _drop_row(document: Document) -> str:
    index = 0
    document["fusions"][index]["weights"].pop()
    return f"fusions[{index}].weights"


def _short_row(document: Document) -> str:
    index = 0
    document["fusions"][index]["weights"][2] = [0.5]
    return f"fusions[{index}].weights[2]"


def _unknown_behavior(document: Document) -> str:
    document["fusions"][0]["behaviors"][0] = "no_such_behavior"
    return "fusions[0].behaviors[0]"


def _unknown_network(document: Document) -> str:
    document["tasks"][1]["network"] = "nowhere"
    return "tasks[1].network"


def _link_to_a_missing_step(document: Document) -> str:
    network = next(i for i, n in enumerate(document["networks"]) if n["links"])
    document["networks"][network]["links"][0]["target"] = 99
    return f"networks[{network}].links[0].target"


def _cycle(document: Document) -> str:
    network = next(i for i, n in enumerate(document["networks"]) if n["links"])
    link = document["networks"][network]["links"][0]
    document["networks"][network]["links"].append(
        {"source": link["target"], "target": link["source"], "kind": "ordering"}
    )
    return f"networks[{network}].links"


def _two_idle_tasks(document: Document) -> str:
    for task in document["tasks"]:
        task["idle"] = True
    return "tasks"


def _negative_timing(document: Document) -> str:
    document["interaction"]["ignore_requester"] = -1.0
    return "interaction.ignore_requester"


def _infinite_coordinate(document: Document) -> str:
    document["worlds"][0]["robot"]["position"]["x"] = math.inf
    return "worlds[0].robot.position.x"


def _outside_bounds(document: Document) -> str:
    document["worlds"][0]["targets"][0]["position"]["x"] = 1e6
    return "worlds[0].targets[0].position"


def _color_out_of_range(document: Document) -> str:
    document["users"][0]["clothing"]["shirt"]["r"] = 300
    return "users[0].clothing.shirt.r"


EDITS: dict[str, tuple[Callable[[Document], str], str]] = {
    "nan-weight": (_set_weight(math.nan), "not a finite number"),
    "infinite-weight": (_set_weight(math.inf), "not a finite number"),
    "negative-weight": (_set_weight(-0.5), "weight -0.5 is not a finite, non-negative number"),
    "missing-row": (_drop_row, "15 rows, but 4 behavior(s) need 2**4 = 16"),
    "short-row": (_short_row, "1 weight(s), but the fusion primitive uses 4 behavior(s)"),
    "unknown-behavior": (_unknown_behavior, "no behavior has the id 'no_such_behavior'"),
    "unknown-network": (_unknown_network, "no network 'nowhere'"),
    "missing-step": (_link_to_a_missing_step, "step 99 of"),
    "cycle": (_cycle, "depend on each other in a cycle"),
    "two-idle-tasks": (_two_idle_tasks, "tasks are marked idle; exactly one must be"),
    "negative-timing": (_negative_timing, "-1 cannot be negative"),
    "infinite-coordinate": (_infinite_coordinate, "inf is not a finite number"),
    "outside-bounds": (_outside_bounds, "lies outside the world's bounds"),
    "color-out-of-range": (_color_out_of_range, "less than or equal to 255"),
}


@pytest.mark.parametrize("case", EDITS)
def test_an_edit_no_source_could_make_is_refused_by_path(case: str, tmp_path: Path) -> None:
    edit, expected = EDITS[case]
    document = _office()
    where = edit(document)
    message = _refused(_write(tmp_path, document))
    assert f" at {where}: " in message or f" at {where} " in message, message
    assert expected in message


def test_the_golden_ir_itself_is_accepted() -> None:
    program = ir.load(GOLDEN_IR)
    assert ir.dump_json(program) == GOLDEN_IR.read_text(encoding="utf-8")


def test_many_problems_are_listed_then_counted(tmp_path: Path) -> None:
    document = _office()
    for fusion in document["fusions"]:
        fusion["weights"] = [[-1.0] * len(fusion["behaviors"])] * len(fusion["weights"])
    lines = _refused(_write(tmp_path, document)).splitlines()
    assert lines[0].startswith(f"{tmp_path / 'edited.ir.json'}: invalid IR at fusions[0]")
    assert len([line for line in lines if line.startswith("  also at ")]) == 4
    assert any(line.startswith("  and ") and line.endswith(" more") for line in lines)
    assert "recompile" in lines[-1]


@pytest.mark.parametrize(
    ("version", "expected"),
    [
        ('"4"', 'schema_version must be a whole number, like 4, not the string "4"'),
        ("4.0", "schema_version must be a whole number, like 4, not the number 4.0"),
        ("true", "schema_version must be a whole number, like 4, not the boolean true"),
        ("null", "schema_version must be a whole number, like 4, not the value null"),
        ("3", "IR schema version 3, but this bnet reads version 4; recompile"),
    ],
)
def test_a_schema_version_that_is_not_this_one_says_what_it_is(
    version: str, expected: str, tmp_path: Path
) -> None:
    text = GOLDEN_IR.read_text(encoding="utf-8")
    path = tmp_path / "versioned.ir.json"
    path.write_text(text.replace('"schema_version": 4', f'"schema_version": {version}', 1))
    with pytest.raises(ir.IRVersionError) as error:
        ir.load(path)
    assert str(error.value).startswith(f"{path}: {expected}")


def test_a_file_that_is_not_utf8_is_refused_by_name(tmp_path: Path) -> None:
    path = tmp_path / "binary.ir.json"
    path.write_bytes(b"\xff")
    message = _refused(path)
    assert "not UTF-8" in message and "0xff" in message


def test_a_malformed_value_names_its_json_path(tmp_path: Path) -> None:
    document = _office()
    document["fusions"][0]["weights"][0][0] = "heavy"
    message = _refused(_write(tmp_path, document))
    assert "malformed IR" in message and "fusions[0].weights[0][0]" in message


@pytest.mark.parametrize("case", ["negative-weight", "missing-row"])
def test_bnet_run_refuses_a_broken_ir_with_exit_1(
    case: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    edit, expected = EDITS[case]
    document = _office()
    where = edit(document)
    path = _write(tmp_path, document)
    out = tmp_path / "out"
    code = main(["run", str(path), "--out", str(out), "--quiet", "--until", "1s"])
    captured = capsys.readouterr()
    assert code == 1
    assert "Traceback" not in captured.out + captured.err
    assert f"{path}: invalid IR at {where}: {expected}" in captured.err
    assert not out.exists()  # refused before any result folder is made


def test_bnet_run_refuses_a_non_utf8_ir_with_exit_1(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    path = tmp_path / "binary.ir.json"
    path.write_bytes(b"\xff")
    code = main(["run", str(path), "--quiet"])
    captured = capsys.readouterr()
    assert code == 1
    assert "Traceback" not in captured.out + captured.err
    assert f"{path}: not a bnet IR file (not UTF-8 text" in captured.err


def test_a_malformed_value_inside_an_expression_has_the_files_path(tmp_path: Path) -> None:
    """pydantic names a union member's tag in its location; the path is the file's own."""
    document = _office()
    document["fusions"][0]["goal"] = {
        "kind": "not",
        "operand": {"kind": "const", "type": "bool", "value": [1]},
    }
    message = _refused(_write(tmp_path, document))
    assert "first at fusions[0].goal.operand.value: " in message, message


def test_json_nested_too_deeply_is_refused_by_name(tmp_path: Path) -> None:
    path = tmp_path / "deep.ir.json"
    path.write_text('{"schema_version": 4, "x": ' + "[" * 100_000 + "]" * 100_000 + "}")
    message = _refused(path)
    assert "nested too deeply" in message


def test_an_expression_nested_past_validation_depth_is_refused_with_a_short_path(
    tmp_path: Path,
) -> None:
    text = json.dumps(_office() | {"fusions": "FUSIONS"})
    goal = '{"kind": "not", "operand": ' * 400 + '{"kind": "const", "type": "bool", "value": true}'
    fusion = json.loads(GOLDEN_IR.read_text(encoding="utf-8"))["fusions"][0]
    fusion_text = json.dumps(fusion | {"goal": "GOAL"}).replace('"GOAL"', goal + "}" * 400)
    path = tmp_path / "deep-goal.ir.json"
    path.write_text(text.replace('"FUSIONS"', f"[{fusion_text}]"))
    message = _refused(path)
    assert "malformed IR" in message and "…" in message
    assert len(message.splitlines()[0]) < 400
