"""Every feature of `bnet lsp`, asked over a real pipe about tasks/office.bnet."""

from __future__ import annotations

import re

import pytest
from conftest import OFFICE, Editor, apply_edits, position_of

from bnet.compiler.pipeline import compile_source

URI = OFFICE.as_uri()


def hover_text(editor: Editor, needle: str, occurrence: int = 0) -> str:
    result = editor.client.call("textDocument/hover", editor.at(URI, needle, occurrence))
    assert result is not None, f"no hover over {needle!r}"
    return result["contents"]["value"]


def test_office_opens_without_diagnostics(editor: Editor) -> None:
    assert editor.open(OFFICE)["diagnostics"] == []


def test_hover_explains_each_kind_of_name(editor: Editor) -> None:
    editor.open(OFFICE)
    behavior = hover_text(editor, "avoid ")
    assert "runs schema **laser_avoid**" in behavior
    assert "`safe_distance`: length (in m, cm, mm), default `0.8 m`" in behavior
    schema = hover_text(editor, "wall_follow(")
    assert "schema wall_follow(distance: length = 0.7 m, gain: number = 1.0)" in schema
    predicate = hover_text(editor, "near(requester")
    assert "distance_to(t) <= within" in predicate
    task = hover_text(editor, "T3 ")
    assert "priority **medium**" in task
    assert "take_object ==> visit(target3)" in task
    assert "user1: kneeling_with_object -> T3" in task
    posture = hover_text(editor, "kneeling ->")
    assert "`user1: kneeling -> T1`" in posture and "`user2: kneeling -> T4`" in posture
    sensor = hover_text(editor, "holding", 1)
    assert "the gripper holds an object" in sensor
    place = hover_text(editor, "corridor_west", 1)
    assert "place of office" in place


def test_hover_over_a_diagnostic_explains_it(editor: Editor) -> None:
    editor.open(OFFICE)
    text = editor.texts[URI].replace("    wander\n}", "    wandr\n}")
    published = editor.replace(URI, text)
    codes = [item["code"] for item in published["diagnostics"]]
    assert "E201" in codes
    value = editor.client.call("textDocument/hover", editor.at(URI, "wandr"))["contents"]["value"]
    assert "E201" in value and "undefined name" in value and "did you mean 'wander'?" in value
    # The code's long explanation, as `bnet explain E201` gives it, in brief.
    assert "neither declared in the file nor imported into it" in value
    assert "`bnet explain E201`" in value


def test_definition_of_a_use_is_its_declaration(editor: Editor) -> None:
    editor.open(OFFICE)
    text = editor.texts[URI]
    found = editor.client.call("textDocument/definition", editor.at(URI, "take_object ==>"))
    assert found == [
        {
            "uri": URI,
            "range": {
                "start": position_of(text, "take_object {"),
                "end": position_of(text, "take_object {", offset=len("take_object")),
            },
        }
    ]
    # A name std declares has no file to go to; a scenario's place is in its world.
    assert editor.client.call("textDocument/definition", editor.at(URI, "laser_avoid(")) == []
    place = editor.client.call("textDocument/definition", editor.at(URI, "corridor_west,"))
    assert place[0]["range"]["start"] == position_of(text, "corridor_west (")


def test_references_find_every_use_of_a_task(editor: Editor) -> None:
    editor.open(OFFICE)
    text = editor.texts[URI]
    params = {**editor.at(URI, "T5 "), "context": {"includeDeclaration": True}}
    found = editor.client.call("textDocument/references", params)
    lines = sorted(item["range"]["start"]["line"] for item in found)
    expected = sorted(
        number
        for number, line in enumerate(text.split("\n"))
        for _ in range(line.count("T5"))
        if not line.lstrip().startswith("#")
    )
    assert lines == expected
    without = editor.client.call(
        "textDocument/references", {**params, "context": {"includeDeclaration": False}}
    )
    assert len(without) == len(found) - 1


def test_completion_offers_what_fits_the_place(editor: Editor) -> None:
    editor.open(OFFICE)
    text = editor.texts[URI]

    def items(needle: str, offset: int, occurrence: int = 0) -> list[dict]:
        where = position_of(text, needle, occurrence, offset)
        params = {"textDocument": {"uri": URI}, "position": where}
        return editor.client.call("textDocument/completion", params)["items"]

    def labels(needle: str, offset: int, occurrence: int = 0) -> set[str]:
        return {item["label"] for item in items(needle, offset, occurrence)}

    assert {"m", "cm", "s", "deg"} <= labels("0.45 m", len("0.45 "))
    in_call = items("laser_avoid(safe", len("laser_avoid("))
    first = sorted(in_call, key=lambda item: item["sortText"])[:2]
    assert {item["label"] for item in first} == {"safe_distance", "gain"}
    safe_distance = next(item for item in first if item["label"] == "safe_distance")
    assert safe_distance["insertText"] == "safe_distance: "
    assert safe_distance["detail"] == "length in m, cm, mm"
    assert "target1" in {item["label"] for item in in_call}  # a value written positionally
    in_value = labels("laser_avoid(safe_distance: 0.45", len("laser_avoid(safe_distance: "))
    assert "safe_distance" not in in_value and "target1" in in_value
    in_user = labels("    arms_up -> T2", 4)
    assert {"kneeling", "arms_up", "standing"} <= in_user and "T1" not in in_user
    after_arrow = labels("    arms_up -> T2", len("    arms_up -> "))
    assert {"T0", "T1", "T6"} <= after_arrow and "kneeling" not in after_arrow
    anywhere = labels("    visit(target3) -> visit(target1) -> visit(target3)", 4)
    assert {"visit", "take_object", "target1", "avoid"} <= anywhere


def test_document_symbols_are_the_outline(editor: Editor) -> None:
    editor.open(OFFICE)
    symbols = editor.client.call("textDocument/documentSymbol", {"textDocument": {"uri": URI}})
    names = [item["name"] for item in symbols]
    assert names[:3] == ["target1", "target2", "target3"]
    assert [name for name in names if name.startswith("T")] == [f"T{n}" for n in range(7)]
    office = next(item for item in symbols if item["name"] == "office")
    assert {"office_a", "corridor_west", "visitor"} <= {
        child["name"] for child in office["children"]
    }


def test_rename_changes_every_use_and_nothing_else(editor: Editor) -> None:
    editor.open(OFFICE)
    text = editor.texts[URI]
    prepared = editor.client.call("textDocument/prepareRename", editor.at(URI, "visit(target1)"))
    assert prepared["start"] == position_of(text, "visit(target1)")
    edit = editor.client.call(
        "textDocument/rename", {**editor.at(URI, "visit(t"), "newName": "go_to"}
    )
    renamed = apply_edits(text, edit["changes"][URI])
    # Every use is a call, `visit(...)`, and so is the declaration; titles and comments say
    # "visit targets" and stay.
    assert "visit(" not in renamed
    assert renamed.count("go_to(") == text.count("visit(")
    assert renamed.count("visit") == text.count("visit") - text.count("visit(")
    result = compile_source(renamed, str(OFFICE), lint=True, lower=False)
    assert result.diagnostics == []


def test_rename_of_a_parameter_stays_inside_its_declaration(editor: Editor) -> None:
    editor.open(OFFICE)
    text = editor.texts[URI]
    edit = editor.client.call(
        "textDocument/rename", {**editor.at(URI, "t: target) {"), "newName": "spot"}
    )
    renamed = apply_edits(text, edit["changes"][URI])
    fusion = renamed[renamed.index("fusion visit") : renamed.index("fusion take_object")]
    assert "fusion visit(spot: target)" in fusion
    assert "seek(spot)" in fusion and "near(spot, 1.0 m)" in fusion
    # seek's own parameter is another `t`, and stays.
    assert "behavior seek(t: target) = goal_attraction(goal: t) when visible(t)" in renamed
    assert compile_source(renamed, str(OFFICE), lint=True, lower=False).diagnostics == []


def test_rename_refuses_std_names_keywords_and_clashes(editor: Editor) -> None:
    editor.open(OFFICE)
    refusals = [
        ("laser_avoid(", "my_avoid", "std"),
        ("T1 ", "task", "not a name"),
        ("T1 ", "T2", "already the name of a task"),
    ]
    for needle, new_name, reason in refusals:
        response = editor.client.request(
            "textDocument/rename", {**editor.at(URI, needle), "newName": new_name}
        )
        assert reason in response["error"]["message"]


def test_code_actions_apply_the_suggested_fixes(editor: Editor) -> None:
    editor.open(OFFICE)
    original = editor.texts[URI]
    broken = original.replace(
        "when nearest_obstacle < 0.9 m", "when nearest_obstacle < 0.9"
    ).replace("    wander\n}", "    wandr\n}")
    published = editor.replace(URI, broken)
    by_code = {item["code"]: item for item in published["diagnostics"]}
    assert {"E302", "E201"} <= set(by_code)
    edits = []
    for code in ("E302", "E201"):
        params = {
            "textDocument": {"uri": URI},
            "range": by_code[code]["range"],
            "context": {"diagnostics": [by_code[code]]},
        }
        actions = editor.client.call("textDocument/codeAction", params)
        assert len(actions) == 1 and actions[0]["kind"] == "quickfix"
        edits += actions[0]["edit"]["changes"][URI]
    assert apply_edits(broken, edits) == original
    assert editor.replace(URI, original)["diagnostics"] == []


def code_words(text: str, name: str) -> int:
    """How often `name` appears as a word outside comments and strings."""
    code = re.sub(r'"[^"\n]*"', '""', re.sub(r"#[^\n]*", "", text))
    return len(re.findall(rf"\b{re.escape(name)}\b", code))


@pytest.mark.parametrize(
    ("needle", "name", "new_name"),
    [
        ("target1, target2", "target1", "post_one"),  # also placed in both worlds
        ('user1 "User 1"', "user1", "alice"),  # persons, held_by, cues, expected rows
        ('T3 "Take', "T3", "Fetch"),  # bindings, scenario events, expected rows
        ("corridor_west (", "corridor_west", "hallway"),  # a place, from the scenarios
        ("standing", "standing", "upright"),  # std's: refused
    ],
)
def test_rename_reaches_every_kind_of_use(
    editor: Editor, needle: str, name: str, new_name: str
) -> None:
    editor.open(OFFICE)
    text = editor.texts[URI]
    response = editor.client.request(
        "textDocument/rename", {**editor.at(URI, needle), "newName": new_name}
    )
    if name == "standing":
        assert "std" in response["error"]["message"]
        return
    renamed = apply_edits(text, response["result"]["changes"][URI])
    assert code_words(renamed, name) == 0
    assert code_words(renamed, new_name) == code_words(text, name)
    assert compile_source(renamed, str(OFFICE), lint=True, lower=False).diagnostics == []
