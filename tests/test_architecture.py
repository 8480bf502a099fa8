"""The import graph, read from the modules' own imports: no cycles, and one direction.

    ir  <-  dsl, compiler        the language produces the IR
    ir  <-  runtime              the runtime consumes it
    robots, perception           know nothing of the language (common only)
    app                          wires them all together
    cli (bnet.cli, bnet.commands) sits on top; nothing imports it

Every import counts: at the top, inside functions, and under `if TYPE_CHECKING:` (a type-only
cycle is still a cycle for a reader and for mypy).  The modules are found through pyproject's
package-dir, so a new top-level folder is checked as soon as it is mapped.
"""

from __future__ import annotations

import ast
import graphlib
import itertools
import tomllib
from collections.abc import Iterable, Mapping
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]

Graph = Mapping[str, set[str]]

# Which layers each layer may import (itself always).  `None`: any layer but the CLI.
ALLOWED: dict[str, set[str] | None] = {
    "common": set(),
    "ir": set(),
    "dsl": {"ir", "common", "compiler"},
    "compiler": {"ir", "common", "dsl"},
    "runtime": {"ir", "common"},
    "robots": {"common"},
    "perception": {"common"},
    # The language server is an editor's view of the language: never the runtime or the robot.
    "lsp": {"ir", "common", "dsl", "compiler"},
    "app": None,
    "cli": None,
}


def package_folders(repo: Path) -> dict[str, Path]:
    pyproject = tomllib.loads((repo / "pyproject.toml").read_text(encoding="utf-8"))
    mapping = pyproject["tool"]["setuptools"]["package-dir"]
    return {package: repo / folder for package, folder in mapping.items()}


def module_files(folders: Mapping[str, Path]) -> dict[str, Path]:
    """Every module of every mapped folder, by its dotted name."""
    modules: dict[str, Path] = {}
    for package, folder in folders.items():
        for path in sorted(folder.rglob("*.py")):
            parts = path.relative_to(folder).with_suffix("").parts
            if any(part.startswith(".") or part == "__pycache__" for part in parts):
                continue
            if parts[-1] == "__init__":
                parts = parts[:-1]
            modules[".".join((package, *parts))] = path
    return modules


def imports_of(name: str, path: Path, known: Iterable[str]) -> set[str]:
    """The bnet modules `name` imports anywhere in its file, relative imports resolved."""
    known = set(known)
    tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
    is_package = path.name == "__init__.py"
    found: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            found.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = _resolve(name, is_package, node.module, node.level)
            # `from bnet import ir` imports the module bnet.ir; `from bnet.ir import Point`
            # imports bnet.ir.
            submodules = {f"{base}.{alias.name}" for alias in node.names} & known
            found.update(submodules or {base})
    return {_owner(target, known) for target in found if target.split(".")[0] == "bnet"}


def _resolve(name: str, is_package: bool, module: str | None, level: int) -> str:
    if level == 0:
        return module or ""
    parts = name.split(".")
    base = parts if is_package else parts[:-1]
    base = base[: len(base) - (level - 1)]
    return ".".join([*base, *([module] if module else [])])


def _owner(target: str, known: set[str]) -> str:
    """The longest known module that `target` names or lies in (a name imported from it)."""
    parts = target.split(".")
    while parts and ".".join(parts) not in known:
        parts.pop()
    return ".".join(parts) or target


def import_graph(repo: Path = REPO) -> dict[str, set[str]]:
    modules = module_files(package_folders(repo))
    return {
        name: imports_of(name, path, modules) - {name} for name, path in sorted(modules.items())
    }


def layer(module: str) -> str:
    parts = module.split(".")
    if len(parts) == 1 or parts[1] in ("cli", "commands", "__main__"):
        return "cli"
    return parts[1]


def find_cycle(graph: Graph) -> list[str] | None:
    """One import cycle, as the modules in order with the first repeated at the end."""
    try:
        graphlib.TopologicalSorter(graph).prepare()
    except graphlib.CycleError as error:
        cycle: list[str] = list(reversed(error.args[1]))
        return cycle
    return None


def cycles(graph: Graph) -> list[list[str]]:
    """One cycle through each group of modules that import each other (a strongly
    connected component), so that every tangle is reported, not only the first."""
    found = []
    for component in _components(graph):
        inside = {module: graph[module] & component for module in component}
        cycle = find_cycle(inside)
        assert cycle is not None
        found.append(cycle)
    return sorted(found)


def _components(graph: Graph) -> list[set[str]]:
    """The strongly connected components of more than one module (Tarjan's algorithm,
    iterative, so that a deep graph cannot exhaust the stack)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    components = []
    for root in sorted(graph):
        if root in index:
            continue
        work = [(root, iter(sorted(graph.get(root, ()))))]
        index[root] = low[root] = len(index)
        stack.append(root)
        on_stack.add(root)
        while work:
            module, targets = work[-1]
            target = next(targets, None)
            if target is not None:
                if target not in index:
                    index[target] = low[target] = len(index)
                    stack.append(target)
                    on_stack.add(target)
                    work.append((target, iter(sorted(graph.get(target, ())))))
                elif target in on_stack:
                    low[module] = min(low[module], index[target])
                continue
            work.pop()
            if work:
                low[work[-1][0]] = min(low[work[-1][0]], low[module])
            if low[module] == index[module]:
                component = set()
                while True:
                    member = stack.pop()
                    on_stack.discard(member)
                    component.add(member)
                    if member == module:
                        break
                if len(component) > 1:
                    components.append(component)
    return components


def wrong_direction(graph: Graph) -> list[str]:
    """Every import that crosses layers against the allowed direction."""
    found = []
    for module, targets in sorted(graph.items()):
        allowed = ALLOWED.get(layer(module), set())
        for target in sorted(targets):
            source_layer, target_layer = layer(module), layer(target)
            if target_layer == source_layer:
                continue
            if target_layer == "cli" or (allowed is not None and target_layer not in allowed):
                found.append(f"{module} imports {target} ({source_layer} -> {target_layer})")
    return found


# Cycles known and owned elsewhere, each with why it is still here.  The test fails when one
# of these is gone too, so that the list only shrinks.
KNOWN_CYCLES: dict[frozenset[str], str] = {
    frozenset({"bnet.dsl.parser", "bnet.dsl.lark_frontend"}): (
        "parser.parse falls back to lark_frontend (a function-local import), which builds its "
        "tree with parser's callbacks and errors; the dsl hardening work is reshaping both"
    ),
}


# ---------------------------------------------------------------------------- the checker


def test_the_checker_reports_a_cycle_with_its_modules() -> None:
    graph = {
        "bnet.app.a": {"bnet.app.b"},
        "bnet.app.b": {"bnet.app.c"},
        "bnet.app.c": {"bnet.app.a"},
        "bnet.ir": set(),
    }
    cycle = find_cycle(graph)
    assert cycle is not None
    assert cycle[0] == cycle[-1] and set(cycle) == {"bnet.app.a", "bnet.app.b", "bnet.app.c"}
    for source, target in itertools.pairwise(cycle):
        assert target in graph[source], cycle
    assert find_cycle({"bnet.app.a": {"bnet.app.b"}, "bnet.app.b": set()}) is None


def test_the_checker_reports_every_tangle() -> None:
    graph = {
        "bnet.app.a": {"bnet.app.b"},
        "bnet.app.b": {"bnet.app.a", "bnet.ir"},
        "bnet.ir": {"bnet.ir.model"},
        "bnet.ir.model": {"bnet.ir"},
        "bnet.common": set(),
    }
    found = cycles(graph)
    assert [set(cycle) for cycle in found] == [
        {"bnet.app.a", "bnet.app.b"},
        {"bnet.ir", "bnet.ir.model"},
    ]
    assert cycles({"bnet.app.a": {"bnet.app.b"}, "bnet.app.b": set()}) == []


def test_the_checker_reports_imports_against_the_direction() -> None:
    graph = {
        "bnet.ir.model": {"bnet.common.errors"},
        "bnet.runtime.fusion": {"bnet.ir", "bnet.compiler.pipeline"},
        "bnet.robots.world": {"bnet.common.angles", "bnet.ir"},
        "bnet.app.program": {"bnet.compiler", "bnet.cli"},
        "bnet.commands.run": {"bnet.app.program", "bnet.cli"},
    }
    assert wrong_direction(graph) == [
        "bnet.app.program imports bnet.cli (app -> cli)",
        "bnet.ir.model imports bnet.common.errors (ir -> common)",
        "bnet.robots.world imports bnet.ir (robots -> ir)",
        "bnet.runtime.fusion imports bnet.compiler.pipeline (runtime -> compiler)",
    ]


def test_imports_are_read_everywhere_in_a_file(tmp_path: Path) -> None:
    (tmp_path / "pkg").mkdir()
    (tmp_path / "pkg" / "__init__.py").write_text("")
    (tmp_path / "pkg" / "b.py").write_text("")
    (tmp_path / "pkg" / "c.py").write_text("")
    (tmp_path / "pkg" / "a.py").write_text(
        "from typing import TYPE_CHECKING\n"
        "if TYPE_CHECKING:\n    from bnet.x.b import Thing\n"
        "def later():\n    from . import c\n"
        "import bnet.common.errors\n"
    )
    known = {"bnet.x", "bnet.x.a", "bnet.x.b", "bnet.x.c", "bnet.common.errors"}
    found = imports_of("bnet.x.a", tmp_path / "pkg" / "a.py", known)
    assert found == {"bnet.x.b", "bnet.x.c", "bnet.common.errors"}


# ---------------------------------------------------------------------------- the tree


def test_the_graph_covers_every_package() -> None:
    layers = {layer(module) for module in import_graph()}
    assert layers == set(ALLOWED)


def test_there_are_no_import_cycles() -> None:
    found = cycles(import_graph())
    unknown = [cycle for cycle in found if frozenset(cycle) not in KNOWN_CYCLES]
    assert not unknown, "import cycles:\n" + "\n".join(" -> ".join(c) for c in unknown)
    gone = set(KNOWN_CYCLES) - {frozenset(cycle) for cycle in found}
    assert not gone, f"no longer a cycle, remove it from KNOWN_CYCLES: {sorted(map(sorted, gone))}"


def test_imports_point_one_way() -> None:
    assert wrong_direction(import_graph()) == []
