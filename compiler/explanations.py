"""The long explanation of every diagnostic code, kept in explanations.md beside codes.py.

    explanation("E201") -> Explanation(code, title, text, wrong, right)

The file is read only when an explanation is asked for (`bnet explain`, SARIF output).
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from functools import cache
from importlib.resources import files

_SECTION = re.compile(r"^## ([EW]\d{3}): (.+)$", re.M)
_EXAMPLE = re.compile(r"^### (Wrong|Right)\n\n```bnet\n(.*?)```", re.M | re.S)


@dataclass(frozen=True)
class Explanation:
    code: str
    title: str
    text: str  # the prose, paragraphs separated by blank lines
    wrong: str | None  # a program that reports the code (None where no source can show it)
    right: str | None  # the same program fixed: no error, and not this code

    @property
    def summary(self) -> str:
        """The first paragraph, on one line."""
        return " ".join(self.text.split("\n\n")[0].split())


def source_text() -> str:
    return (files("bnet.compiler") / "explanations.md").read_text(encoding="utf-8")


@cache
def all_explanations() -> dict[str, Explanation]:
    text = source_text()
    heads = list(_SECTION.finditer(text))
    result: dict[str, Explanation] = {}
    for index, head in enumerate(heads):
        end = heads[index + 1].start() if index + 1 < len(heads) else len(text)
        body = text[head.end() : end].strip("\n")
        examples = {match[1]: match[2] for match in _EXAMPLE.finditer(body)}
        prose = body.split("\n### ", 1)[0].strip()
        result[head[1]] = Explanation(
            head[1], head[2], prose, examples.get("Wrong"), examples.get("Right")
        )
    return result


def explanation(code: str) -> Explanation | None:
    return all_explanations().get(code.upper())
