"""Diagnostic records and the one collector every pass reports into."""

from __future__ import annotations

import re
from collections.abc import Iterable
from dataclasses import dataclass, field

from bnet.compiler.codes import Code, Severity
from bnet.dsl.lines import split_lines
from bnet.dsl.syntax import Span


@dataclass(frozen=True)
class Location:
    path: str
    span: Span


@dataclass(frozen=True)
class Related:
    """A second place that explains the first, e.g. where a name was declared before."""

    location: Location
    label: str


@dataclass(frozen=True)
class Fix:
    """An edit that does what the hint says: `replacement` written over `span` (an empty
    span inserts), for an editor's quick fix.  `replaces` is the text the span is expected
    to hold, where it is known: an editor offers the fix only if it does."""

    span: Span
    replacement: str
    title: str
    replaces: str | None = None


class Suggestion(str):
    """A "did you mean" hint that remembers the word it would replace and with what, so that
    the diagnostic can carry the fix without every caller building one."""

    word: str
    replacement: str

    def __new__(cls, text: str, word: str, replacement: str) -> Suggestion:
        hint = super().__new__(cls, text)
        hint.word = word
        hint.replacement = replacement
        return hint


@dataclass(frozen=True)
class Diagnostic:
    code: Code
    message: str
    location: Location
    related: tuple[Related, ...] = ()
    notes: tuple[str, ...] = ()
    hint: str | None = None
    fix: Fix | None = None

    @property
    def severity(self) -> Severity:
        return self.code.severity

    def sort_key(self) -> tuple:
        span = self.location.span
        return (self.location.path, span.line, span.column, self.code.code, self.message)


_ALLOW = re.compile(r"#\s*bnet:\s*allow(-file)?\s+([A-Z]\d{3}(?:\s*,\s*[A-Z]\d{3})*)")


@dataclass
class Suppressions:
    """The `# bnet: allow CODE` comments of one file."""

    by_line: dict[int, set[str]] = field(default_factory=dict)
    whole_file: set[str] = field(default_factory=set)

    @classmethod
    def scan(cls, source: str) -> Suppressions:
        found = cls()
        for number, line in enumerate(split_lines(source), start=1):
            for match in _ALLOW.finditer(line):
                codes = {code.strip() for code in match[2].split(",")}
                if match[1]:
                    found.whole_file |= codes
                else:
                    found.by_line.setdefault(number, set()).update(codes)
        return found

    def allows(self, code: str, line: int) -> bool:
        return (
            code in self.whole_file
            or code in self.by_line.get(line, ())
            or code in self.by_line.get(line - 1, ())
        )


class Diagnostics:
    """Collects diagnostics from every pass; reports them sorted by position."""

    def __init__(self) -> None:
        self._items: list[Diagnostic] = []
        self._suppressions: dict[str, Suppressions] = {}

    def register_source(self, path: str, source: str) -> None:
        self._suppressions[path] = Suppressions.scan(source)

    def report(
        self,
        code: Code,
        message: str,
        path: str,
        span: Span,
        *,
        related: Iterable[Related] = (),
        notes: Iterable[str] = (),
        hint: str | None = None,
        fix: Fix | None = None,
    ) -> None:
        if fix is None and isinstance(hint, Suggestion):
            # The suggestion replaces the word the diagnostic points at, and only that.
            title = f"replace '{hint.word}' with '{hint.replacement}'"
            fix = Fix(span, hint.replacement, title, replaces=hint.word)
        if code.severity is Severity.WARNING:
            suppressions = self._suppressions.get(path)
            if suppressions is not None and suppressions.allows(code.code, span.line):
                return
        self._items.append(
            Diagnostic(code, message, Location(path, span), tuple(related), tuple(notes), hint, fix)
        )

    @property
    def has_errors(self) -> bool:
        return any(item.severity is Severity.ERROR for item in self._items)

    def sorted(self, *, include_warnings: bool = True) -> list[Diagnostic]:
        unique = {
            (item.sort_key(), item.hint, item.notes): item
            for item in self._items
            if include_warnings or item.severity is Severity.ERROR
        }
        return [unique[key] for key in sorted(unique, key=lambda key: key[0])]


def did_you_mean(word: str, candidates: Iterable[str]) -> str | None:
    """A hint naming the closest candidate, if one is close enough to be a typo."""
    import difflib  # only a file with a mistake needs it: a clean lint spares the import

    matches = difflib.get_close_matches(word, sorted(set(candidates)), n=1, cutoff=0.7)
    return Suggestion(f"did you mean '{matches[0]}'?", word, matches[0]) if matches else None
