"""How the IR's classes are declared: stdlib dataclasses, plus two annotations that only
pydantic reads, when `bnet.ir.codec` builds its validator.

The classes are plain dataclasses so that building IR values (every check of `bnet lint`
does) costs no pydantic import and no model building; pydantic validates and serialises the
same classes, lazily, only when a file is read or written.  Nothing here imports pydantic:
the hooks below import it when pydantic itself calls them.
"""

from __future__ import annotations

from dataclasses import MISSING, Field, FrozenInstanceError, dataclass
from typing import TYPE_CHECKING, Any, ClassVar, dataclass_transform

if TYPE_CHECKING:
    from pydantic import GetCoreSchemaHandler
    from pydantic_core import CoreSchema


@dataclass_transform(frozen_default=True, kw_only_default=True)
class Record:
    """An IR class: immutable, fields by keyword, compared and hashed by value.

    Each subclass becomes a dataclass when it is defined, so that pydantic and the dataclasses
    functions (`fields`, `replace`, `asdict`) know its fields.  But dataclasses compile every
    method they generate from source, and for the IR's forty-odd classes that was a tenth of a
    whole `bnet lint`; so they generate none, and these shared methods do what a frozen
    dataclass's would.
    """

    # An unknown field in a file is an error, not silently dropped (pydantic reads this
    # attribute from stdlib dataclasses).
    __pydantic_config__: ClassVar[dict[str, Any]] = {"extra": "forbid"}
    __dataclass_fields__: ClassVar[dict[str, Field[Any]]]

    # The defaults of the fields that have one, and every field's name.
    _defaults: ClassVar[dict[str, Any]]
    _names: ClassVar[frozenset[str]]

    def __init_subclass__(cls) -> None:
        super().__init_subclass__()
        dataclass(init=False, repr=False, eq=False, kw_only=True)(cls)
        fields = cls.__dataclass_fields__
        cls._defaults = {n: f.default for n, f in fields.items() if f.default is not MISSING}
        cls._names = frozenset(fields)

    def __init__(self, **values: Any) -> None:
        fields = {**self._defaults, **values}
        if len(fields) != len(self._names) or not values.keys() <= self._names:
            unknown = sorted(values.keys() - self._names)
            missing = sorted(self._names - fields.keys())
            problem = f"has no field {unknown[0]!r}" if unknown else f"needs {missing[0]!r}"
            raise TypeError(f"{type(self).__name__}() {problem}")
        object.__setattr__(self, "__dict__", fields)  # one write, past the frozen __setattr__

    def _values(self) -> tuple[object, ...]:
        return tuple(getattr(self, name) for name in self.__dataclass_fields__)

    def __eq__(self, other: object) -> bool:
        if type(other) is not type(self):
            return NotImplemented
        return self._values() == other._values()

    def __hash__(self) -> int:
        return hash(self._values())

    def __repr__(self) -> str:
        fields = ", ".join(f"{name}={getattr(self, name)!r}" for name in self.__dataclass_fields__)
        return f"{type(self).__name__}({fields})"

    def __setattr__(self, name: str, value: object) -> None:
        raise FrozenInstanceError(f"cannot assign to field {name!r}")

    def __delattr__(self, name: str) -> None:
        raise FrozenInstanceError(f"cannot delete field {name!r}")


class _Discriminated:
    """Marks a union whose members are told apart by their `kind` field, so that pydantic
    picks the member by its tag and reports errors against that member alone."""

    def __get_pydantic_core_schema__(
        self, source: type[Any], handler: GetCoreSchemaHandler
    ) -> CoreSchema:
        from pydantic import Discriminator

        return Discriminator("kind").__get_pydantic_core_schema__(source, handler)


BY_KIND = _Discriminated()


class Bounds:
    """Constraints pydantic checks on a field (`ge`/`le` for numbers, `min_length` for
    tuples) and writes into the JSON Schema."""

    def __init__(self, **constraints: int) -> None:
        self.constraints = constraints

    def __get_pydantic_core_schema__(
        self, source: type[Any], handler: GetCoreSchemaHandler
    ) -> CoreSchema:
        schema = dict(handler(source))
        schema.update(self.constraints)
        return schema
