"""What every checking pass shares: the loaded program, the collector, the expression checker."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from bnet import ir as ir_module
from bnet.compiler import codes
from bnet.compiler.diagnostics import Diagnostics, Related, did_you_mean
from bnet.compiler.expressions import Env, Expressions
from bnet.compiler.scope import ModuleScope, Program, Symbol
from bnet.dsl import syntax as s


@dataclass
class Context:
    program: Program
    expressions: Expressions
    # The checks build their IR values as `ctx.ir.Point(...)`: bnet.ir itself, under the name
    # they use (a class attribute, not a field).
    ir = ir_module

    @property
    def diagnostics(self) -> Diagnostics:
        return self.program.diagnostics

    def error(
        self, scope: ModuleScope, code: codes.Code, message: str, span: s.Span, **extra: Any
    ) -> None:
        self.diagnostics.report(code, message, scope.path, span, **extra)

    def lookup(
        self, scope: ModuleScope, ref: s.Ref, kinds: tuple[str, ...], wanted: str
    ) -> Symbol | None:
        """Resolve `ref` and insist it names one of `kinds`; report otherwise."""
        symbol = self.program.resolve(scope, ref)
        if symbol is None:
            return None
        if symbol.kind not in kinds:
            self.error(
                scope,
                codes.WRONG_KIND,
                f"'{ref.text}' is a {symbol.kind}, but {wanted} is needed here",
                ref.span,
                related=[Related(symbol.location, f"the {symbol.kind} is declared here")],
            )
            return None
        return symbol

    def lookup_name(
        self, scope: ModuleScope, name: s.Name, kinds: tuple[str, ...], wanted: str
    ) -> Symbol | None:
        return self.lookup(scope, s.Ref((name,), name.span), kinds, wanted)

    def env(self, scope: ModuleScope, params: dict[str, str | None] | None = None) -> Env:
        return Env(scope, params or {})

    def unknown_word(
        self,
        scope: ModuleScope,
        code: codes.Code,
        what: str,
        word: s.Name,
        choices: tuple[str, ...] | list[str],
    ) -> None:
        self.error(
            scope,
            code,
            f"'{word.text}' is not a known {what}",
            word.span,
            hint=did_you_mean(word.text, choices) or f"use one of: {', '.join(choices)}",
        )
