"""Parsing an edited file again without parsing all of it: incremental within a file.

A .bnet file is a sequence of declarations, each starting at the beginning of a line with
its keyword.  The text is cut there into parts; a part whose text and first line are what
they were at the last parse keeps its trees (whose spans are still right), and only the
others are parsed, each as if it stood at its line in the file.  An edit within a line, as
when typing, reparses one declaration.  A part that does not parse on its own means the
file has a syntax error: the whole text is then parsed, so that the error reported is the
one a full parse finds.
"""

from __future__ import annotations

import re

from bnet.dsl import syntax as s
from bnet.dsl.parser import ParseError, parse

# The words a top-level item starts with (dsl/bnet.lark's `_item` rules).
_ITEM_START = re.compile(
    r"^(?:import|from|schema|sensor|predicate|posture|target|behavior|fusion|network|task|"
    r"user|interaction|queue|world|scenario)\b",
    re.MULTILINE,
)

Part = tuple[int, str]  # first line (1-based), text


class IncrementalParser:
    """`parse(text, path)` that remembers, per path, the trees of the last text's parts."""

    def __init__(self) -> None:
        self._trees: dict[str, dict[Part, tuple[s.Item, ...]]] = {}
        self.parsed_parts = 0  # parts parsed since created, for tests and benchmarks

    def __call__(self, text: str, path: str) -> s.Module:
        known = self._trees.get(path, {})
        kept: dict[Part, tuple[s.Item, ...]] = {}
        items: list[s.Item] = []
        for part in split(text):
            trees = known.get(part)
            if trees is None:
                self.parsed_parts += 1
                try:
                    trees = _parse_part(part, path)
                except ParseError:
                    return parse(text, path)  # the error as the whole text has it
            kept[part] = trees
            items.extend(trees)
        # Only the last text's parts are kept: an editor's next text is mostly this one.
        self._trees[path] = kept
        return s.Module(path=path, source=text, items=tuple(items))

    def forget(self, path: str) -> None:
        self._trees.pop(path, None)


def split(text: str) -> list[Part]:
    """The text cut before each line that starts a top-level item; what comes before the
    first such line (comments, blank lines) belongs to the first part."""
    starts = [match.start() for match in _ITEM_START.finditer(text)]
    if not starts or starts[0] != 0:
        starts.insert(0, 0)
    parts = []
    line = 1
    for index, start in enumerate(starts):
        end = starts[index + 1] if index + 1 < len(starts) else len(text)
        chunk = text[start:end]
        parts.append((line, chunk))
        line += chunk.count("\n")
    return parts


def _parse_part(part: Part, path: str) -> tuple[s.Item, ...]:
    first_line, chunk = part
    # Blank lines before it put its spans at its lines in the file; columns are right
    # already, since every part starts at the beginning of a line.
    return parse("\n" * (first_line - 1) + chunk, path).items
