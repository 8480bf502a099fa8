"""The symbol index: every declared name of a resolved program, where it is declared and
where it is used, for an editor's hover, go to definition, references and rename.

    index_program(program) -> SymbolIndex

Built from the resolve pass's scopes (the declarations and imports of every loaded module)
and one walk over each syntax tree that looks up each name the way the checks do.  Beside
the program's symbols it indexes the names that live inside one declaration: parameters,
the labelled steps of a network, and a world's named elements (rooms, places, objects,
visitors), which a scenario in that world refers to.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from dataclasses import dataclass, field

from bnet.compiler.scope import ModuleScope, Program, Symbol
from bnet.dsl import syntax as s

# A world element's kind whose name is a program symbol placed there, not a new name.
_PLACED_SYMBOL = {"target": "target", "person": "user"}


@dataclass(eq=False)
class Declaration:
    """One declared name.  `node` is the declaring syntax node (for postures and targets
    the declaring list); `container` names the declaration a local name belongs to."""

    name: str
    kind: str
    path: str
    span: s.Span
    node: object
    container: str | None = None

    @property
    def is_std(self) -> bool:
        return self.path.startswith("<")


@dataclass(frozen=True)
class Reference:
    path: str
    span: s.Span
    declaration: Declaration


@dataclass
class SymbolIndex:
    declarations: list[Declaration] = field(default_factory=list)
    references: list[Reference] = field(default_factory=list)
    modules: dict[str, s.Module] = field(default_factory=dict)
    # Per module: the names it sees unqualified, and its module aliases.
    visible: dict[str, dict[str, Declaration]] = field(default_factory=dict)
    aliases: dict[str, dict[str, str]] = field(default_factory=dict)

    def at(self, path: str, line: int, column: int) -> tuple[Declaration, s.Span] | None:
        """The declaration named at a 1-based position, by its declaration or a use, and
        the span of the name there."""
        for declaration in self.declarations:
            if declaration.path == path and _contains(declaration.span, line, column):
                return declaration, declaration.span
        for reference in self.references:
            if reference.path == path and _contains(reference.span, line, column):
                return reference.declaration, reference.span
        return None

    def uses_of(self, declaration: Declaration) -> list[Reference]:
        return [ref for ref in self.references if ref.declaration is declaration]

    def declarations_in(self, path: str) -> list[Declaration]:
        return [item for item in self.declarations if item.path == path]


def _contains(span: s.Span, line: int, column: int) -> bool:
    """A cursor just after a name is still on it, as editors place it after typing."""
    return span.line == line == span.end_line and span.column <= column <= span.end_column


def index_program(program: Program) -> SymbolIndex:
    index = SymbolIndex()
    by_symbol: dict[int, Declaration] = {}
    for scope in program.modules.values():
        index.modules[scope.path] = scope.module
        for symbol in scope.declared.values():
            declaration = _declaration_of(symbol)
            by_symbol[id(symbol)] = declaration
            index.declarations.append(declaration)
    for scope in program.modules.values():
        visible = {name: by_symbol[id(symbol)] for name, symbol in scope.declared.items()}
        for name, (symbol, _) in scope.imported.items():
            if id(symbol) in by_symbol:
                visible[name] = by_symbol[id(symbol)]
        index.visible[scope.path] = visible
        index.aliases[scope.path] = {
            alias: target.path for alias, (target, _) in scope.aliases.items()
        }
    # Every module's local names first: a call's argument names refer to the parameters of
    # a declaration that may live in a module walked later.
    params: dict[int, Declaration] = {}
    walkers = [_Walker(index, scope, by_symbol, params) for scope in program.modules.values()]
    for walker in walkers:
        walker.declare_all()
    for walker in walkers:
        walker.walk_module()
    return index


def _declaration_of(symbol: Symbol) -> Declaration:
    return Declaration(symbol.name, symbol.kind, symbol.module.path, symbol.span, symbol.decl)


class _Walker:
    """Looks up every name of one module's tree; one handler per node type that names
    something, a generic descent through every other."""

    def __init__(
        self,
        index: SymbolIndex,
        scope: ModuleScope,
        by_symbol: dict[int, Declaration],
        params: dict[int, Declaration],
    ) -> None:
        self.index = index
        self.scope = scope
        self.path = scope.path
        self.by_symbol = by_symbol
        self.params = params  # id of a Param node -> its declaration, of every module
        self.locals_of: dict[int, dict[str, Declaration]] = {}  # by id of the item
        self.locals: dict[str, Declaration] = {}  # parameters and step labels in scope
        self.world: dict[str, Declaration] = {}  # named elements of the world in scope
        self.worlds: dict[str, dict[str, Declaration]] = {}
        self.handlers: dict[type, Callable] = {
            s.ImportNames: self.import_names,
            s.ImportModule: _ignore,
            s.Ref: self.ref,
            s.Call: self.call,
            s.Param: self.param,
            s.Binding: self.binding,
            s.CueEvent: self.cue_event,
            s.ExpectRow: self.expect_row,
            s.ScenarioWorld: self.scenario_world,
            s.Cue: self.cue,
            s.Population: self.population,
            s.Habit: self.habit,
            s.Prop: self.prop,
            s.Action: self.action,
            s.ActionArg: self.action_arg,
            s.WorldDecl: self.world_decl,
            s.ScenarioDecl: self.scenario_decl,
        }

    # ------------------------------------------------------------------ walking

    def declare_all(self) -> None:
        for item in self.scope.module.items:
            self.locals_of[id(item)] = self.declare_locals(item)
            # Worlds first: a scenario may come before the world it plays in.
            if isinstance(item, s.WorldDecl):
                self.worlds[item.name.text] = self.declare_elements(item)

    def walk_module(self) -> None:
        for item in self.scope.module.items:
            self.locals = self.locals_of[id(item)]
            self.visit(item)
        self.locals = {}

    def visit(self, node: object) -> None:
        handler = self.handlers.get(type(node))
        if handler is not None:
            handler(node)
            return
        for child in _children(node):
            self.visit(child)

    def declare_locals(self, item: object) -> dict[str, Declaration]:
        owner = getattr(item, "name", None)
        container = owner.text if isinstance(owner, s.Name) else None
        found: dict[str, Declaration] = {}
        for param in getattr(item, "params", ()):
            declaration = self.declare(param.name, "parameter", param, container)
            found[param.name.text] = self.params[id(param)] = declaration
        for step in getattr(item, "items", ()):
            if isinstance(step, s.NodeDecl):
                found[step.label.text] = self.declare(step.label, "step", step, container)
        return found

    def declare_elements(self, world: s.WorldDecl) -> dict[str, Declaration]:
        found: dict[str, Declaration] = {}
        for element in world.elements:
            if element.name is None:
                continue
            placed = self.lookup(element.name.text)
            if placed is not None and placed.kind == _PLACED_SYMBOL.get(element.kind.text):
                self.use(element.name.span, placed)
                found[element.name.text] = placed
            elif element.name.text not in found:
                found[element.name.text] = self.declare(
                    element.name, element.kind.text, element, world.name.text
                )
        return found

    def declare(self, name: s.Name, kind: str, node: object, container: str | None) -> Declaration:
        declaration = Declaration(name.text, kind, self.path, name.span, node, container)
        self.index.declarations.append(declaration)
        return declaration

    def use(self, span: s.Span, declaration: Declaration | None) -> None:
        if declaration is not None:
            self.index.references.append(Reference(self.path, span, declaration))

    def lookup(self, name: str) -> Declaration | None:
        found = self.locals.get(name) or self.index.visible[self.path].get(name)
        return found or self.world.get(name)

    def use_name(self, name: s.Name | None) -> None:
        if name is not None:
            self.use(name.span, self.lookup(name.text))

    # ------------------------------------------------------------------ handlers

    def import_names(self, node: s.ImportNames) -> None:
        for name in node.names:
            entry = self.scope.imported.get(name.text)
            if entry is not None and entry[1] is name:
                self.use(name.span, self.by_symbol.get(id(entry[0])))

    def ref(self, node: s.Ref) -> None:
        self.use(node.parts[-1].span, self.resolve(node))

    def resolve(self, node: s.Ref) -> Declaration | None:
        if len(node.parts) == 1:
            return self.lookup(node.parts[0].text)
        target = self.scope.aliases.get(node.parts[0].text)
        if target is None or len(node.parts) != 2:
            return None
        symbol = target[0].declared.get(node.parts[1].text)
        return self.by_symbol.get(id(symbol)) if symbol is not None else None

    def call(self, node: s.Call) -> None:
        self.ref(node.callee)
        callee = self.resolve(node.callee)
        params = getattr(callee.node, "params", ()) if callee is not None else ()
        by_name = {param.name.text: param for param in params}
        for arg in node.args:
            if arg.name is not None and arg.name.text in by_name:
                self.use(arg.name.span, self.params.get(id(by_name[arg.name.text])))
            self.visit(arg.value)

    def param(self, node: s.Param) -> None:
        if node.default is not None:
            self.visit(node.default)

    def binding(self, node: s.Binding) -> None:
        self.use_name(node.posture)
        self.use_name(node.task)

    def cue_event(self, node: s.CueEvent) -> None:
        self.use_name(node.subject)
        if node.object is not None:
            self.use_name(node.object)

    def expect_row(self, node: s.ExpectRow) -> None:
        for name in (*node.words, node.request, node.current, *node.queue):
            self.use_name(name)

    def scenario_world(self, node: s.ScenarioWorld) -> None:
        self.use_name(node.world)

    def cue(self, node: s.Cue) -> None:
        self.visit(node.trigger)
        self.use_name(node.person)
        for action in node.actions:
            self.visit(action)

    def population(self, node: s.Population) -> None:
        for habit in node.habits:
            self.visit(habit)

    def habit(self, node: s.Habit) -> None:
        self.use_name(node.person)
        self.visit(node.every)
        for arg in node.args:
            self.visit(arg)

    def prop(self, node: s.Prop) -> None:
        self.visit(node.value)

    def action(self, node: s.Action) -> None:
        if node.object is not None:
            self.visit(node.object)
        for arg in node.args:
            self.visit(arg)

    def action_arg(self, node: s.ActionArg) -> None:
        self.visit(node.value)

    def world_decl(self, node: s.WorldDecl) -> None:
        self.world = self.worlds.get(node.name.text, {})
        for element in node.elements:
            for child in (element.at, element.to, element.props):
                if child is not None:
                    self.visit(child)
        self.world = {}

    def scenario_decl(self, node: s.ScenarioDecl) -> None:
        worlds = [item.world.text for item in node.items if isinstance(item, s.ScenarioWorld)]
        self.world = self.worlds.get(worlds[0], {}) if worlds else {}
        for item in node.items:
            self.visit(item)
        self.world = {}


def _ignore(node: object) -> None:
    """Module paths and aliases name files, not declarations."""


def _children(node: object) -> Iterator[object]:
    """A node's sub-nodes, skipping names: a name that refers to something is handled by
    its parent's handler, every other one declares or merely labels."""
    if not isinstance(node, tuple) or isinstance(node, (s.Name, s.Span)):
        return
    for child in node:
        if isinstance(child, tuple) and not isinstance(child, (s.Name, s.Span)):
            yield child
