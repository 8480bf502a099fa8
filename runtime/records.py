"""Dataclass records to JSON values and back, driven by their fields' type hints.

`encode` turns a record (and whatever its fields hold: numbers, strings, enums, tuples,
lists, dicts with string keys, other records, numpy scalars) into plain JSON values;
`decode(kind, data)` checks `data` against the type `kind` and rebuilds the value.  JSON has
no infinity: a non-finite float is written as the string "inf", "-inf" or "nan".  Dict keys
are written sorted, so that the same record gives the same bytes whatever order it was
filled in.  A value that does not fit its type raises ValueError naming where it sits.
"""

from __future__ import annotations

import dataclasses
import enum
import functools
import math
import types
import typing
from typing import Any

import numpy as np

Json = None | bool | int | float | str | list["Json"] | dict[str, "Json"]

_NON_FINITE = {"inf": math.inf, "-inf": -math.inf, "nan": math.nan}


def encode(value: object) -> Json:
    """`value` as plain JSON values (see the module docstring)."""
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return {f.name: encode(getattr(value, f.name)) for f in dataclasses.fields(value)}
    if isinstance(value, enum.Enum):
        return encode(value.value)
    if isinstance(value, np.generic):
        return encode(value.item())
    if isinstance(value, float) and not math.isfinite(value):
        return "nan" if math.isnan(value) else ("inf" if value > 0 else "-inf")
    if value is None or isinstance(value, (bool, int, float, str)):
        return value
    if isinstance(value, (tuple, list)):
        return [encode(item) for item in value]
    if isinstance(value, dict):
        return {str(key): encode(value[key]) for key in sorted(value)}
    raise TypeError(f"cannot save a {type(value).__name__} in a state record")


def decode(kind: Any, data: object, where: str = "state") -> Any:
    """The value of type `kind` that `encode` wrote as `data`; ValueError if it does not fit."""
    origin = typing.get_origin(kind)
    if origin in (typing.Union, types.UnionType):
        return _decode_union(typing.get_args(kind), data, where)
    if origin is tuple:
        return _decode_tuple(typing.get_args(kind), data, where)
    if origin is list:
        (item,) = typing.get_args(kind)
        return [decode(item, v, f"{where}[{i}]") for i, v in enumerate(_list(data, where))]
    if origin is dict:
        _, item = typing.get_args(kind)
        return {str(k): decode(item, v, f"{where}.{k}") for k, v in _dict(data, where).items()}
    if isinstance(kind, type) and dataclasses.is_dataclass(kind):
        return _decode_record(kind, data, where)
    if isinstance(kind, type) and issubclass(kind, enum.Enum):
        try:
            return kind(data)
        except ValueError:
            raise ValueError(f"{where}: {data!r} is not a {kind.__name__}") from None
    return _decode_scalar(kind, data, where)


def _decode_union(options: tuple[Any, ...], data: object, where: str) -> Any:
    if data is None and type(None) in options:
        return None
    rest = [option for option in options if option is not type(None)]
    if len(rest) != 1:
        raise TypeError(f"{where}: only `X | None` unions can be restored")
    return decode(rest[0], data, where)


def _decode_tuple(items: tuple[Any, ...], data: object, where: str) -> tuple[Any, ...]:
    values = _list(data, where)
    if len(items) == 2 and items[1] is Ellipsis:
        return tuple(decode(items[0], v, f"{where}[{i}]") for i, v in enumerate(values))
    if len(values) != len(items):
        raise ValueError(f"{where}: expected {len(items)} values, got {len(values)}")
    pairs = enumerate(zip(items, values, strict=True))
    return tuple(decode(t, v, f"{where}[{i}]") for i, (t, v) in pairs)


def _decode_record(kind: type, data: object, where: str) -> Any:
    document = _dict(data, where)
    hints = _hints(kind)
    names = [f.name for f in dataclasses.fields(kind)]
    if set(document) != set(names):
        missing, extra = sorted(set(names) - set(document)), sorted(set(document) - set(names))
        raise ValueError(f"{where}: fields differ (missing {missing}, unknown {extra})")
    return kind(**{n: decode(hints[n], document[n], f"{where}.{n}") for n in names})


@functools.cache
def _hints(kind: type) -> dict[str, Any]:
    return typing.get_type_hints(kind)


def _decode_scalar(kind: Any, data: object, where: str) -> Any:
    if kind is type(None) or kind is None:
        if data is not None:
            raise ValueError(f"{where}: expected null, got {data!r}")
        return None
    if kind is bool:
        if not isinstance(data, bool):
            raise ValueError(f"{where}: expected true or false, got {data!r}")
        return data
    if kind is int:
        if not isinstance(data, int) or isinstance(data, bool):
            raise ValueError(f"{where}: expected a whole number, got {data!r}")
        return data
    if kind is float:
        if isinstance(data, str) and data in _NON_FINITE:
            return _NON_FINITE[data]
        if not isinstance(data, (int, float)) or isinstance(data, bool):
            raise ValueError(f"{where}: expected a number, got {data!r}")
        return float(data)
    if kind is str:
        if not isinstance(data, str):
            raise ValueError(f"{where}: expected a string, got {data!r}")
        return data
    raise TypeError(f"{where}: a {kind!r} cannot be restored")


def _list(data: object, where: str) -> list[Any]:
    if not isinstance(data, list):
        raise ValueError(f"{where}: expected a list, got {type(data).__name__}")
    return data


def _dict(data: object, where: str) -> dict[str, Any]:
    if not isinstance(data, dict):
        raise ValueError(f"{where}: expected an object, got {type(data).__name__}")
    return data


def assign(record: object, source: object) -> None:
    """Copy every field of `source` into `record`, a record of the same class, in place (so
    that whoever holds `record` sees the restored values)."""
    if type(record) is not type(source) or not dataclasses.is_dataclass(record):
        raise TypeError(f"cannot restore a {type(record).__name__} from {type(source).__name__}")
    for f in dataclasses.fields(record):
        setattr(record, f.name, getattr(source, f.name))
