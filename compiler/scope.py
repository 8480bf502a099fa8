"""Resolve: load a file and its imports, and build each module's table of names.

A module sees its own declarations, the names it imports with `from M import a, b`, and the
modules it imports whole (`import std`), whose declarations it reaches as `std.name`.  Two
different things under one unqualified name are a clash, never a silent shadowing.
"""

from __future__ import annotations

from collections.abc import Callable, Generator
from dataclasses import dataclass, field
from functools import cache
from importlib import resources
from pathlib import Path
from typing import Any

from bnet.compiler import codes
from bnet.compiler.diagnostics import Diagnostics, Location, Related, did_you_mean
from bnet.compiler.walks import Frame, run_frames
from bnet.dsl import syntax as s
from bnet.dsl.parser import NestingTooDeep, ParseError, parse

_parse = parse  # Program's default parse, by a name its parameter does not hide

STD_MODULE = "std"
STD_PATH = "<std>/std.bnet"

# Declarations that declare one name.
NamedDecl = (
    s.SchemaDecl, s.SensorDecl, s.PredicateDecl, s.BehaviorDecl, s.FusionDecl, s.NetworkDecl,
    s.TaskDecl, s.UserDecl, s.WorldDecl, s.ScenarioDecl,
)  # fmt: skip
# Declaration class -> the kind of name it declares, as users call it in messages.
KIND_OF: dict[type, str] = {
    s.SchemaDecl: "schema",
    s.SensorDecl: "sensor",
    s.PredicateDecl: "predicate",
    s.BehaviorDecl: "behavior",
    s.FusionDecl: "fusion primitive",
    s.NetworkDecl: "network",
    s.TaskDecl: "task",
    s.UserDecl: "user",
    s.WorldDecl: "world",
    s.ScenarioDecl: "scenario",
}


@dataclass(eq=False)
class Symbol:
    """A declared name: what it is, where, and which declaration node it came from."""

    name: str
    kind: str
    module: ModuleScope
    span: Span
    # The syntax node (for postures and targets the declaring list): its class follows from
    # `kind`, which every use checks first, so it is not narrowed here.
    decl: Any
    used: bool = False

    @property
    def location(self) -> Location:
        return Location(self.module.path, self.span)

    @property
    def is_std(self) -> bool:
        return self.module.path == STD_PATH


Span = s.Span


@dataclass(eq=False)
class ModuleScope:
    path: str
    module: s.Module
    declared: dict[str, Symbol] = field(default_factory=dict)
    imported: dict[str, tuple[Symbol, s.Name]] = field(default_factory=dict)
    aliases: dict[str, tuple[ModuleScope, s.Name]] = field(default_factory=dict)
    used_names: set[str] = field(default_factory=set)  # imported names and aliases in use

    def lookup(self, name: str) -> Symbol | None:
        symbol = self.declared.get(name)
        if symbol is None and name in self.imported:
            symbol = self.imported[name][0]
        return symbol

    def visible_names(self) -> list[str]:
        return [*self.declared, *self.imported, *self.aliases]


class Program:
    """All loaded modules, the main one first."""

    def __init__(
        self,
        diagnostics: Diagnostics,
        read: Callable[[str], str] | None = None,
        parse: Callable[[str, str], s.Module] | None = None,
    ) -> None:
        """`read` gives an imported module's text by path (an editor's unsaved buffers),
        by default the file's; `parse` turns a text and its path into a tree (an editor's
        reuses the trees of the parts it has parsed before), by default dsl's parse."""
        self.diagnostics = diagnostics
        self._read = read or _read_file
        self._parse = parse or _parse
        self.modules: dict[str, ModuleScope] = {}
        self.sources: dict[str, str] = {}
        self._loading: list[str] = []

    @property
    def main(self) -> ModuleScope:
        return next(iter(self.modules.values()))

    def source_of(self, path: str) -> str | None:
        return self.sources.get(path)

    def release(self) -> None:
        """Empty the scopes once the compile is done with them.  Symbols and their scopes
        refer to each other, so without this every syntax tree they hold waits for the
        cycle collector, whose one pass over a large program costs a tenth of its compile;
        emptied, it is freed as soon as the compile returns."""
        for scope in self.modules.values():
            scope.declared.clear()
            scope.imported.clear()
            scope.aliases.clear()

    # ------------------------------------------------------------------ loading

    def load_main(self, text: str, path: str) -> ModuleScope | None:
        return self._load(text, path, directory=Path(path).parent)

    def _load(self, text: str, path: str, directory: Path | None) -> ModuleScope | None:
        return run_frames(self._load_frame(text, path, directory))

    def _load_frame(
        self, text: str, path: str, directory: Path | None
    ) -> Generator[Frame, ModuleScope | None, ModuleScope | None]:
        """Parse a module, declare its names and load what it imports, imports first."""
        self.sources[path] = text
        self.diagnostics.register_source(path, text)
        try:
            module = self._parse(text, path)
        except ParseError as failure:
            # Every syntax error of the file, and only those: past one, the tree lacks what
            # the error swallowed, and later passes would report that as mistakes of their
            # own.  Too deep a nesting is refused like a syntax error: every later pass
            # recurses through expressions.
            for error in failure.all_errors:
                code = codes.TOO_DEEP if isinstance(error, NestingTooDeep) else codes.SYNTAX
                self.diagnostics.report(code, error.message, path, error.span, hint=error.hint)
            return None
        scope = ModuleScope(path, module)
        self.modules[path] = scope
        self._loading.append(path)
        self._declare(scope)
        yield from self._import(scope, directory)
        self._loading.pop()
        return scope

    def _load_std(self) -> ModuleScope | Frame:
        if STD_PATH in self.modules:
            return self.modules[STD_PATH]
        return self._load_frame(std_source(), STD_PATH, directory=None)

    def _resolve_module(
        self, importer: ModuleScope, module: s.String | s.Name, directory: Path | None
    ) -> ModuleScope | Frame | None:
        """The module an import names if it is loaded, the frame that loads it if not, or
        None (reported)."""
        if isinstance(module, s.Name):
            if module.text == STD_MODULE:
                return self._load_std()
            self.diagnostics.report(
                codes.MODULE_NOT_FOUND,
                f"there is no built-in module named '{module.text}'",
                importer.path,
                module.span,
                hint=did_you_mean(module.text, [STD_MODULE])
                or 'import a file by its path in quotes: import "lib/robot.bnet" as robot',
            )
            return None
        base = directory if directory is not None else Path.cwd()
        # An absolute module path replaces `base`; a relative one is read beside the importer
        # wherever the importer was named from (a relative or an absolute path).
        path = str(base / module.value)
        if path in self._loading:
            cycle = " -> ".join([*self._loading[self._loading.index(path) :], path])
            self.diagnostics.report(
                codes.IMPORT_CYCLE,
                f"'{module.value}' is already being imported: modules import each other",
                importer.path,
                module.span,
                notes=[f"import chain: {cycle}"],
            )
            return None
        if path in self.modules:
            return self.modules[path]
        try:
            text = self._read(path)
        except (OSError, UnicodeDecodeError, ValueError) as error:
            reason = (
                error.strerror
                if isinstance(error, OSError)
                else "not UTF-8 text"
                if isinstance(error, UnicodeDecodeError)
                else "no file can have that name"  # ValueError: a NUL in the path
            )
            self.diagnostics.report(
                codes.MODULE_NOT_FOUND,
                f"cannot read module '{module.value}': {reason}",
                importer.path,
                module.span,
                notes=[f"looked for {path}"],
            )
            return None
        return self._load_frame(text, path, directory=Path(path).parent)

    # ------------------------------------------------------------------ names

    def _declare(self, scope: ModuleScope) -> None:
        for item in scope.module.items:
            if isinstance(item, (s.PostureDecl, s.TargetDecl)):
                kind = "posture" if isinstance(item, s.PostureDecl) else "target"
                for name in item.names:
                    self._add(scope, name, kind, item)
            elif isinstance(item, NamedDecl):
                self._add(scope, item.name, KIND_OF[type(item)], item)

    def _add(self, scope: ModuleScope, name: s.Name, kind: str, decl: object) -> None:
        previous = scope.declared.get(name.text)
        if previous is not None:
            self.diagnostics.report(
                codes.DUPLICATE_NAME,
                f"'{name.text}' is declared twice",
                scope.path,
                name.span,
                related=[Related(previous.location, f"first declared here as a {previous.kind}")],
                hint="give one of them another name",
            )
            return
        scope.declared[name.text] = Symbol(name.text, kind, scope, name.span, decl)

    def _import(
        self, scope: ModuleScope, directory: Path | None
    ) -> Generator[Frame, ModuleScope | None, None]:
        for item in scope.module.items:
            if isinstance(item, (s.ImportModule, s.ImportNames)):
                found = self._resolve_module(scope, item.module, directory)
                target = (yield found) if isinstance(found, Generator) else found
                if target is None:
                    continue
                if isinstance(item, s.ImportModule):
                    self._bind_alias(scope, item.alias or _default_alias(item.module), target)
                else:
                    for name in item.names:
                        self._bind_imported(scope, name, target)

    def _bind_alias(self, scope: ModuleScope, alias: s.Name, target: ModuleScope) -> None:
        clash = scope.declared.get(alias.text)
        if clash is not None or alias.text in scope.aliases:
            where = (
                clash.location if clash else Location(scope.path, scope.aliases[alias.text][1].span)
            )
            self.diagnostics.report(
                codes.NAME_CLASH,
                f"the module name '{alias.text}' is already used in this file",
                scope.path,
                alias.span,
                related=[Related(where, "used here")],
                hint=f"import it under another name: import ... as {alias.text}_module",
            )
            return
        scope.aliases[alias.text] = (target, alias)

    def _bind_imported(self, scope: ModuleScope, name: s.Name, target: ModuleScope) -> None:
        symbol = target.declared.get(name.text)
        if symbol is None:
            self.diagnostics.report(
                codes.NOT_EXPORTED,
                f"module '{_module_label(target)}' declares no '{name.text}'",
                scope.path,
                name.span,
                hint=did_you_mean(name.text, target.declared),
            )
            return
        local = scope.declared.get(name.text)
        if local is not None:
            self.diagnostics.report(
                codes.NAME_CLASH,
                f"'{name.text}' is both imported from '{_module_label(target)}' and declared here",
                scope.path,
                local.span,
                related=[Related(Location(scope.path, name.span), "imported here")],
                hint=f"rename the declaration, or drop the import and write "
                f"{_module_label(target)}.{name.text}",
            )
            return
        already = scope.imported.get(name.text)
        if already is not None and already[0] is not symbol:
            self.diagnostics.report(
                codes.NAME_CLASH,
                f"'{name.text}' is imported from two modules",
                scope.path,
                name.span,
                related=[Related(Location(scope.path, already[1].span), "first imported here")],
                hint="import the modules whole and qualify the names: module.name",
            )
            return
        scope.imported[name.text] = (symbol, name)

    # ------------------------------------------------------------------ lookup

    def resolve(self, scope: ModuleScope, ref: s.Ref, *, report: bool = True) -> Symbol | None:
        """The symbol a (possibly qualified) reference names, or None (reported)."""
        first = ref.parts[0]
        if len(ref.parts) == 1:
            symbol = scope.lookup(first.text)
            if symbol is None and report:
                self.report_undefined(scope, first)
            if symbol is not None:
                symbol.used = True
                scope.used_names.add(first.text)
            return symbol
        if first.text not in scope.aliases:
            if report:
                self.diagnostics.report(
                    codes.UNDEFINED_NAME,
                    f"no module named '{first.text}' is imported here",
                    scope.path,
                    first.span,
                    hint=did_you_mean(first.text, scope.aliases)
                    or f"add `import {first.text}` at the top of the file",
                )
            return None
        target, _ = scope.aliases[first.text]
        scope.used_names.add(first.text)
        if len(ref.parts) > 2:
            if report:
                self.diagnostics.report(
                    codes.UNDEFINED_NAME,
                    f"'{ref.text}' has too many parts: write module.name",
                    scope.path,
                    ref.span,
                )
            return None
        member = ref.parts[1]
        symbol = target.declared.get(member.text)
        if symbol is None and report:
            self.diagnostics.report(
                codes.UNDEFINED_NAME,
                f"module '{first.text}' declares no '{member.text}'",
                scope.path,
                member.span,
                hint=did_you_mean(member.text, target.declared),
            )
        if symbol is not None:
            symbol.used = True
        return symbol

    def report_undefined(
        self, scope: ModuleScope, name: s.Name, extra: tuple[str, ...] = ()
    ) -> None:
        hint = did_you_mean(name.text, [*scope.visible_names(), *extra])
        if hint is None and name.text in std_names():
            hint = f"it is in std: add it to `from std import ...` or write std.{name.text}"
        self.diagnostics.report(
            codes.UNDEFINED_NAME, f"'{name.text}' is not declared", scope.path, name.span, hint=hint
        )

    def all_symbols(self) -> list[Symbol]:
        return [symbol for scope in self.modules.values() for symbol in scope.declared.values()]


@cache
def std_source() -> str:
    return resources.files("bnet.dsl").joinpath("stdlib/std.bnet").read_text("utf-8")


@cache
def std_names() -> frozenset[str]:
    """What std declares, for hints in files that do not import it."""
    names: set[str] = set()
    for item in parse(std_source(), STD_PATH).items:
        if isinstance(item, (s.PostureDecl, s.TargetDecl)):
            names.update(name.text for name in item.names)
        elif isinstance(item, NamedDecl):
            names.add(item.name.text)
    return frozenset(names)


def _read_file(path: str) -> str:
    return Path(path).read_text(encoding="utf-8")


def _default_alias(module: s.String | s.Name) -> s.Name:
    if isinstance(module, s.Name):
        return module
    return s.Name(Path(module.value).stem, module.span)


def _module_label(scope: ModuleScope) -> str:
    return STD_MODULE if scope.path == STD_PATH else Path(scope.path).stem
