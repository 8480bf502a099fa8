"""Which class implements each schema name: std, then plugins from the `bnet.schemas`
entry-point group, then anything registered in-process (tests, embedding applications)."""

from __future__ import annotations

from importlib.metadata import entry_points

from .errors import ProgramError, UnknownSchemaError
from .schemas import STD_SCHEMAS, MotorSchema

ENTRY_POINT_GROUP = "bnet.schemas"


class SchemaRegistry:
    def __init__(self, *, load_plugins: bool = True) -> None:
        self._classes: dict[str, type[MotorSchema]] = {s.name: s for s in STD_SCHEMAS}
        self._origin: dict[str, str] = {s.name: "std" for s in STD_SCHEMAS}
        if load_plugins:
            self._load_entry_points()

    def _load_entry_points(self) -> None:
        for entry in sorted(entry_points(group=ENTRY_POINT_GROUP), key=lambda e: e.name):
            try:
                loaded = entry.load()
            except Exception as error:  # a broken plugin is the user's to fix, not a crash
                raise ProgramError(
                    f"schema plugin {entry.name!r} ({entry.value}) failed to load: {error}"
                ) from None
            self.register(loaded, name=entry.name, origin=f"entry point {entry.value}")

    def register(
        self, schema: type[MotorSchema], *, name: str | None = None, origin: str = "registered"
    ) -> None:
        if not (isinstance(schema, type) and issubclass(schema, MotorSchema)):
            raise ProgramError(
                f"schema plugin {name or schema!r} is not a bnet.runtime.MotorSchema subclass"
            )
        key = name or schema.name
        if key != schema.name:
            raise ProgramError(
                f"schema plugin registered as {key!r} but its class says name = {schema.name!r}"
            )
        if key in self._classes and self._classes[key] is not schema:
            raise ProgramError(
                f"schema {key!r} from {origin} clashes with the one from {self._origin[key]}"
            )
        self._classes[key] = schema
        self._origin[key] = origin

    def get(self, name: str) -> type[MotorSchema]:
        schema = self._classes.get(name)
        if schema is None:
            raise UnknownSchemaError(
                f"no motor schema named {name!r} is known to the runtime",
                hint=f"std provides {', '.join(sorted(self._classes))}; register your own "
                f"through the {ENTRY_POINT_GROUP!r} entry-point group (docs/runtime.md)",
            )
        return schema

    def names(self) -> list[str]:
        return sorted(self._classes)
