"""The IR as JSON: reading a file (version, then shape, then the compiler's value rules) and
writing one (same program, same bytes).

pydantic validates and serialises the IR's dataclasses.  It is imported, and its validator
built, on the first read or write only: a process that builds IR values without a file
(`bnet lint`) or merely imports the runtime pays for neither.
"""

from __future__ import annotations

import functools
import json
from pathlib import Path
from typing import TYPE_CHECKING, Any

from bnet.ir.model import SCHEMA_VERSION, Program

if TYPE_CHECKING:
    from pydantic import TypeAdapter

# How many broken rules one message lists before it says how many more there are, and how
# many steps of a JSON path it shows (a deeply nested expression's path is elided between).
SHOWN_PROBLEMS = 5
MAX_PATH_PARTS = 16


class IRError(ValueError):
    """The file is not a valid IR: unreadable as text, not JSON, malformed, or breaking one
    of the compiler's rules.  The message names the file and the JSON path of the value."""


class IRVersionError(IRError):
    """The file is an IR of another schema version, or not an IR at all."""


@functools.cache
def _adapter() -> TypeAdapter[Program]:
    from pydantic import TypeAdapter

    return TypeAdapter(Program)


def dump_json(program: Program) -> str:
    """The IR as JSON text: same program, same bytes (key order is the classes' field order)."""
    return _adapter().dump_json(program, indent=2, by_alias=True).decode("utf-8") + "\n"


def json_schema() -> str:
    return json.dumps(_adapter().json_schema(by_alias=True), indent=2) + "\n"


def load(path: str | Path) -> Program:
    """Read an IR file.  Raises OSError if it cannot be read and IRError if it is not an IR
    this bnet can run."""
    path = Path(path)
    data = path.read_bytes()
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as error:
        raise IRError(
            f"{path}: not a bnet IR file (not UTF-8 text: byte 0x{data[error.start]:02x} "
            f"at offset {error.start})"
        ) from None
    return parse_json(text, source=str(path))


def parse_json(text: str, *, source: str = "<ir>") -> Program:
    """Read an IR document, checking its schema version before its shape and its shape before
    the compiler's value rules.  Raises IRVersionError for a foreign version or a document that
    is not an IR, IRError for a malformed one or one that breaks a rule."""
    try:
        document = json.loads(text)
    except json.JSONDecodeError as error:
        raise IRVersionError(
            f"{source}: not a bnet IR file (invalid JSON at line {error.lineno}, "
            f"column {error.colno}: {error.msg})"
        ) from None
    except RecursionError:
        raise IRVersionError(
            f"{source}: not a bnet IR file (its JSON is nested too deeply to read)"
        ) from None
    _check_version(document, source)
    return _checked(_validated(document, source), source)


def _check_version(document: object, source: str) -> None:
    if not isinstance(document, dict) or "schema_version" not in document:
        raise IRVersionError(f"{source}: not a bnet IR file (no schema_version field)")
    version = document["schema_version"]
    if type(version) is not int:
        raise IRVersionError(
            f"{source}: schema_version must be a whole number, like {SCHEMA_VERSION}, "
            f"not the {_json_kind(version)} {json.dumps(version)}"
        )
    if version != SCHEMA_VERSION:
        raise IRVersionError(
            f"{source}: IR schema version {version}, but this bnet reads version "
            f"{SCHEMA_VERSION}; recompile the .bnet file with this bnet"
        )


def _json_kind(value: object) -> str:
    kinds = {str: "string", bool: "boolean", float: "number", list: "array", dict: "object"}
    return kinds.get(type(value), "value")


def _validated(document: Any, source: str) -> Program:
    from pydantic import ValidationError

    try:
        return _adapter().validate_python(document)
    except ValidationError as error:
        first = error.errors()[0]
        raise IRError(
            f"{source}: malformed IR ({error.error_count()} problem(s); first at "
            f"{json_path(first['loc'], document)}: {first['msg']})"
        ) from None


def _checked(program: Program, source: str) -> Program:
    from bnet.ir import rules  # only a file read needs the rules

    found = rules.problems(program)
    if found:
        path, message = found[0]
        lines = [f"{source}: invalid IR at {path}: {message}"]
        lines += [f"  also at {path}: {message}" for path, message in found[1:SHOWN_PROBLEMS]]
        if len(found) > SHOWN_PROBLEMS:
            lines.append(f"  and {len(found) - SHOWN_PROBLEMS} more")
        lines.append("  recompile the .bnet file instead of editing its IR")
        raise IRError("\n".join(lines))
    return program


def json_path(location: tuple[int | str, ...], document: object) -> str:
    """pydantic's error location as a JSON path: ("fusions", 0, "weights") -> fusions[0].weights.

    pydantic puts the member of a union it tried into the location: a tag ("goal", "not",
    "operand") or a type ("value", "float").  Those are left out: a name is kept only where the
    document has an object that has, or lacks, that key."""
    parts: list[int | str] = []
    node = document
    for part in location:
        if isinstance(part, str) and not _is_key(node, part):
            continue
        parts.append(part)
        node = _child(node, part)
    if len(parts) > MAX_PATH_PARTS:
        parts = [*parts[: MAX_PATH_PARTS // 2], "…", *parts[-MAX_PATH_PARTS // 2 :]]
    path = ""
    for part in parts:
        path += f"[{part}]" if isinstance(part, int) else (f".{part}" if path else part)
    return path or "the top level"


def _is_key(node: object, part: str) -> bool:
    """Whether `part` is a key of the object `node`, or a missing one (not its `kind` tag)."""
    return isinstance(node, dict) and (part in node or node.get("kind") != part)


def _child(node: object, part: int | str) -> object:
    if isinstance(node, dict) and part in node:
        return node[part]
    if isinstance(node, list) and isinstance(part, int) and 0 <= part < len(node):
        return node[part]
    return None


def validated(program: Program) -> Program:
    """`program` as a file would give it back: every value converted to its field's type (an
    int in a float field becomes a float, a list a tuple).  The compiler returns its programs
    through this, so that a program run straight from source and one read from its IR file
    are the same values."""
    adapter = _adapter()
    # No warnings: loose values (a list for a tuple) are what this is here to convert.
    return adapter.validate_python(adapter.dump_python(program, by_alias=True, warnings=False))
