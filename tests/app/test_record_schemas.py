"""The channels' JSON Schemas are ones Foxglove and Lichtblick can read: they turn a JSON
Schema into message definitions field by field, and accept per field one type among
boolean, string (plain or base64), number, integer, object (with properties) and array
(of those), or a oneOf of numeric constants; anything else makes the channel unreadable."""

from __future__ import annotations

from typing import Any

import pytest

from bnet.app.record.channels import CHANNELS
from bnet.app.record.schemas import SCHEMAS, schema_bytes

SCALARS = {"boolean", "number", "integer", "string"}


def _scalar(kind: object) -> bool:
    return isinstance(kind, str) and kind in SCALARS


def _problems(schema: dict[str, Any], where: str) -> list[str]:
    if schema.get("type") != "object" or not isinstance(schema.get("properties"), dict):
        return [f"{where}: not an object with properties"]
    problems = []
    for name, field in schema["properties"].items():
        path = f"{where}.{name}"
        if "oneOf" in field:
            if not all(isinstance(option.get("const"), int) for option in field["oneOf"]):
                problems.append(f"{path}: oneOf without numeric constants")
            continue
        kind = field.get("type")
        if kind == "object":
            problems += _problems(field, path)
        elif kind == "array":
            items = field.get("items", {})
            if items.get("type") == "object":
                problems += _problems(items, path)
            elif not _scalar(items.get("type")) or "contentEncoding" in items:
                problems.append(f"{path}: array of {items.get('type')!r}")
        elif not _scalar(kind):
            problems.append(f"{path}: type {kind!r}")
        elif field.get("contentEncoding", "base64") != "base64":
            problems.append(f"{path}: contentEncoding {field['contentEncoding']!r}")
    return problems


@pytest.mark.parametrize("name", sorted(SCHEMAS))
def test_foxglove_can_read_the_schema(name: str) -> None:
    assert _problems(SCHEMAS[name], name) == []
    assert schema_bytes(name) == schema_bytes(name)  # the same bytes every time


def test_the_check_finds_what_foxglove_refuses() -> None:
    nullable = {"type": "object", "properties": {"a": {"type": ["string", "null"]}}}
    assert _problems(nullable, "x") == ["x.a: type ['string', 'null']"]


def test_every_channel_has_its_schema() -> None:
    assert {channel.schema for channel in CHANNELS} <= set(SCHEMAS)
    foxglove = {c.schema for c in CHANNELS if c.schema.startswith("foxglove.")}
    assert foxglove == {
        "foxglove.SceneUpdate", "foxglove.CompressedImage", "foxglove.ImageAnnotations",
        "foxglove.LaserScan", "foxglove.PoseInFrame", "foxglove.FrameTransforms", "foxglove.Log",
    }  # fmt: skip
