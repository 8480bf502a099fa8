"""Users and their posture bindings, the interaction rules, the queue policy, and colors."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

from bnet.compiler import codes
from bnet.compiler.context import Context
from bnet.compiler.diagnostics import Location, Related, did_you_mean
from bnet.compiler.expressions import Bindings
from bnet.compiler.scope import ModuleScope, Symbol
from bnet.compiler.types import COLORS, describe
from bnet.dsl import syntax as s

if TYPE_CHECKING:  # built from ctx.ir: the pydantic models, or their plain twins for lint
    from bnet import ir

CLOTHING_PARTS = ("hair", "skin", "shirt", "trousers", "shoes")

# setting -> (type, IR field)
INTERACTION_SETTINGS = {
    "attention_posture": "posture",
    "request_after": "time",
    "ignore_requester": "time",
    "ignore_passerby": "time",
    "attention_timeout": "time",
    "approach_distance": "length",
}
QUEUE_KEYS = ("priority", "fifo", "lifo")


@dataclass(frozen=True)
class UserShape:
    clothing: ir.Clothing
    bindings: tuple[tuple[Symbol, Symbol], ...]  # (posture, task)


# ---------------------------------------------------------------------------- colors


def color_of(ctx: Context, scope: ModuleScope, value: s.Value) -> ir.Color | None:
    """A named color or rgb(r, g, b) with components 0..255; reports anything else."""
    if isinstance(value, s.Ref) and len(value.parts) == 1:
        rgb = COLORS.get(value.text)
        if rgb is not None:
            return ctx.ir.Color(r=rgb[0], g=rgb[1], b=rgb[2])
        ctx.error(
            scope,
            codes.BAD_COLOR,
            f"'{value.text}' is not a color bnet knows",
            value.span,
            hint=did_you_mean(value.text, COLORS) or "write rgb(red, green, blue) with 0..255",
        )
        return None
    if isinstance(value, s.Call) and value.callee.text == "rgb":
        components = [arg.value for arg in value.args]
        levels = [
            int(part.value)
            for part in components
            if isinstance(part, s.Number) and part.value.is_integer() and 0 <= part.value <= 255
        ]
        if len(components) == 3 and len(levels) == 3:
            return ctx.ir.Color(r=levels[0], g=levels[1], b=levels[2])
        ctx.error(
            scope,
            codes.BAD_COLOR,
            "rgb() takes three whole numbers from 0 to 255",
            value.span,
            hint="for example rgb(224, 172, 125)",
        )
        return None
    ctx.error(
        scope,
        codes.BAD_COLOR,
        "a color is a name like red or navy, or rgb(r, g, b)",
        value.span,
    )
    return None


def props_by_name(
    ctx: Context, scope: ModuleScope, props: s.Props, allowed: tuple[str, ...] | dict, what: str
) -> dict[str, s.Prop]:
    """Index properties by name, reporting unknown and repeated ones."""
    found: dict[str, s.Prop] = {}
    code = codes.BAD_CLOTHING if what == "clothing" else codes.UNKNOWN_SETTING
    word = "part" if what == "clothing" else "setting"
    for prop in props.items:
        name = prop.name.text
        if name not in allowed:
            ctx.error(
                scope,
                code,
                f"'{name}' is not {'an' if what[0] in 'aeiou' else 'a'} {what} {word}",
                prop.name.span,
                hint=did_you_mean(name, allowed) or f"the {word}s are: {', '.join(allowed)}",
            )
            continue
        if name in found:
            ctx.error(
                scope,
                code,
                f"'{name}' is set twice",
                prop.name.span,
                related=[Related(Location(scope.path, found[name].span), "first set here")],
            )
            continue
        found[name] = prop
    return found


def clothing_of(
    ctx: Context, scope: ModuleScope, props: s.Props, owner: s.Name
) -> ir.Clothing | None:
    found = props_by_name(ctx, scope, props, CLOTHING_PARTS, "clothing")
    missing = [part for part in CLOTHING_PARTS if part not in found]
    if missing:
        ctx.error(
            scope,
            codes.BAD_CLOTHING,
            f"the clothing of '{owner.text}' does not say the color of: {', '.join(missing)}",
            props.span,
            notes=["the posture detector models hair, skin, shirt, trousers and shoes"],
        )
    colors = {part: color_of(ctx, scope, prop.value) for part, prop in found.items()}
    if missing or any(color is None for color in colors.values()):
        return None
    return ctx.ir.Clothing(**colors)


# ---------------------------------------------------------------------------- users


def check_user(
    ctx: Context, scope: ModuleScope, decl: s.UserDecl, attention_posture: str
) -> UserShape | None:
    clothing_items = [item for item in decl.items if isinstance(item, s.ClothingItem)]
    clothing = None
    if not clothing_items:
        ctx.error(
            scope,
            codes.BAD_CLOTHING,
            f"user '{decl.name.text}' has no clothing",
            decl.name.span,
            hint="the detector knows users by their colors: "
            "clothing { hair: black, skin: tan, shirt: red, trousers: navy, shoes: black }",
        )
    else:
        clothing = clothing_of(ctx, scope, clothing_items[0].props, decl.name)
        for extra in clothing_items[1:]:
            ctx.error(scope, codes.BAD_CLOTHING, "clothing is given twice", extra.span)
    bindings: list[tuple[Symbol, Symbol]] = []
    seen: dict[str, s.Binding] = {}
    ok = True
    for item in decl.items:
        if not isinstance(item, s.Binding):
            continue
        if item.arrow.arrow != "->":
            ctx.error(
                scope,
                codes.BAD_ARROW,
                f"a posture is bound to its task with ->, not {item.arrow.arrow}",
                item.arrow.span,
            )
            ok = False
        posture = ctx.lookup_name(scope, item.posture, ("posture",), "a posture")
        task = ctx.lookup_name(scope, item.task, ("task",), "a task")
        if posture is None or task is None:
            ok = False
            continue
        if posture.name in seen:
            ctx.error(
                scope,
                codes.POSTURE_BOUND_TWICE,
                f"{decl.name.text}'s posture '{posture.name}' is bound to two tasks",
                item.posture.span,
                related=[
                    Related(Location(scope.path, seen[posture.name].span), "first bound here")
                ],
                hint="one posture can request only one task; train another posture",
            )
            ok = False
            continue
        if posture.name == attention_posture:
            ctx.error(
                scope,
                codes.ATTENTION_BOUND,
                f"'{posture.name}' is the attention posture and cannot request a task",
                item.posture.span,
                notes=["standing only makes the robot pay attention (section VI.B)"],
            )
            ok = False
            continue
        seen[posture.name] = item
        bindings.append((posture, task))
    if clothing is None or not ok:
        return None
    return UserShape(clothing, tuple(bindings))


# ---------------------------------------------------------------------------- rules


def check_interaction(
    ctx: Context, scope: ModuleScope, decl: s.InteractionDecl
) -> ir.Interaction | None:
    found = props_by_name(ctx, scope, decl.props, INTERACTION_SETTINGS, "interaction")
    values: dict[str, float | str] = {}
    ok = True
    for name, prop in found.items():
        expected = INTERACTION_SETTINGS[name]
        if expected == "posture":
            if not isinstance(prop.value, s.Ref):
                ctx.error(
                    scope,
                    codes.TYPE_MISMATCH,
                    "the attention posture must be a posture name",
                    prop.value.span,
                )
                ok = False
                continue
            symbol = ctx.lookup(scope, prop.value, ("posture",), "a posture")
            ok &= symbol is not None
            if symbol is not None:
                values[name] = symbol.name
            continue
        if isinstance(prop.value, (s.Point, s.Props, s.ListValue)):
            ctx.error(
                scope,
                codes.TYPE_MISMATCH,
                f"'{name}' must be {describe(expected)}",
                prop.value.span,
            )
            ok = False
            continue
        env = ctx.env(scope)
        if not (
            ctx.expressions.expect(prop.value, env, expected, f"'{name}'")
            and ctx.expressions.require_constant(prop.value, env, f"'{name}'")
        ):
            ok = False
            continue
        value = ctx.expressions.constant(prop.value, Bindings(scope))
        if not isinstance(value, str) and value < 0:
            ctx.error(scope, codes.TYPE_MISMATCH, f"'{name}' cannot be negative", prop.value.span)
            ok = False
            continue
        values[name] = value
    return ctx.ir.Interaction(**values) if ok else None


def check_queue(
    ctx: Context, scope: ModuleScope, keys: tuple[s.Name, ...]
) -> ir.QueuePolicy | None:
    ok = True
    for key in keys:
        if key.text not in QUEUE_KEYS:
            ctx.unknown_word(scope, codes.BAD_QUEUE_POLICY, "queue ordering", key, QUEUE_KEYS)
            ok = False
    if not ok:
        return None
    words = [key.text for key in keys]
    if len(set(words)) != len(words):
        ctx.error(scope, codes.BAD_QUEUE_POLICY, "a queue ordering is named twice", keys[0].span)
        return None
    tie_breakers = [word for word in words if word in ("fifo", "lifo")]
    if len(tie_breakers) != 1 or words[-1] not in ("fifo", "lifo"):
        ctx.error(
            scope,
            codes.BAD_QUEUE_POLICY,
            "a queue policy ends with exactly one of fifo or lifo",
            keys[0].span,
            hint="for example `queue priority fifo`: highest priority first, then first come",
        )
        return None
    return ctx.ir.QueuePolicy(keys=tuple(words))
