"""How the camera's scene is lit: TinyRenderer's one light, its color and its coefficients.

TinyRenderer shades every pixel of a surface of color c as

    min(255, ambient * c + (diffuse * max(0, n . l) + specular * s) * c * light_color)

per channel, with n the surface normal, l the unit direction toward the light and s a
specular highlight term.  `Lighting` holds those knobs, plus a `brightness` that scales all
three coefficients (the one global scale the shader allows: the ambient term is not tinted
by the light's color, so a color cast comes from the diffuse light alone).  The default is
TinyRenderer's own setting, so default frames are the very pixels rendered before this hook
existed (tested).  Presets in `LIGHTING_PRESETS` let an evaluation ask for a condition by
name: ``Simulation(..., lighting="dim")`` or ``sim.set_lighting("warm_side")``.
"""

from __future__ import annotations

import difflib
import math
from dataclasses import dataclass

from .errors import WorldError

# TinyRenderer's built-in light direction, z up, as seen by a camera looking along +x
# (passing it, or the built-in coefficients below, changes no pixel: measured).
DEFAULT_LIGHT = (-50.0, 30.0, 100.0)


@dataclass(frozen=True)
class Lighting:
    """One light that turns with the camera's heading (see `render.light_direction`).

    Attributes:
        direction: toward the light, in the camera's heading frame (x along the heading,
            y to its left, z up); any non-zero length.  The default is behind-left, high.
        color: RGB of the light in [0, 1]; tints the diffuse and specular terms only.
        ambient, diffuse, specular: TinyRenderer's coefficients (0.6, 0.35, 0.05 built in).
        brightness: scales all three coefficients; 1 leaves them as given.
    """

    direction: tuple[float, float, float] = DEFAULT_LIGHT
    color: tuple[float, float, float] = (1.0, 1.0, 1.0)
    ambient: float = 0.6
    diffuse: float = 0.35
    specular: float = 0.05
    brightness: float = 1.0

    def coefficients(self) -> tuple[float, float, float]:
        """(ambient, diffuse, specular) as TinyRenderer is given them, brightness applied."""
        b = self.brightness
        return self.ambient * b, self.diffuse * b, self.specular * b

    def problems(self) -> list[str]:
        """What is wrong with this setting, in a user's words (empty when it is usable)."""
        found = []
        if len(self.direction) != 3 or not all(map(math.isfinite, self.direction)):
            found.append("lighting: direction must be three finite numbers")
        elif math.hypot(*self.direction) < 1e-9:
            found.append("lighting: direction cannot be the zero vector")
        if len(self.color) != 3 or not all(0.0 <= c <= 1.0 for c in self.color):
            found.append("lighting: color must be three numbers in [0, 1]")
        for name in ("ambient", "diffuse", "specular", "brightness"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0.0):
                found.append(f"lighting: {name} must be a finite number >= 0, got {value}")
        return found


# Named conditions for evaluating perception "under changed lighting".  Each changes one
# thing a color-based detector is sensitive to, so a drop in recognition can be pinned on it.
LIGHTING_PRESETS: dict[str, Lighting] = {
    # TinyRenderer's own light: the condition every model is trained under.
    "default": Lighting(),
    # Everything at half brightness, as in a room with the lights half off: colors keep
    # their hue but lose value (a shirt's red falls toward the trousers' dark tones).
    "dim": Lighting(brightness=0.5),
    # Everything a third brighter: light colors saturate at 255 and lose their hue.
    "bright": Lighting(brightness=1.35),
    # Low, warm light (about 3200 K, a lamp or a late sun) from behind the camera's left,
    # less ambient fill: a yellow-orange cast on whatever faces the camera, walls facing the
    # light bright and the others and the floor darker.
    "warm_side": Lighting(
        direction=(-60.0, 80.0, 40.0), color=(1.0, 0.78, 0.52), ambient=0.45, diffuse=0.55
    ),
}


def lighting_named(name: str) -> Lighting:
    """The preset called `name`; a `WorldError` that lists the presets otherwise."""
    try:
        return LIGHTING_PRESETS[name]
    except KeyError:
        close = difflib.get_close_matches(name, list(LIGHTING_PRESETS), n=1)
        hint = f"did you mean '{close[0]}'?" if close else None
        raise WorldError(
            f"no lighting preset '{name}'; there are: {', '.join(LIGHTING_PRESETS)}", hint=hint
        ) from None


def resolve_lighting(lighting: Lighting | str) -> Lighting:
    """A `Lighting` from itself or a preset name, checked."""
    chosen = lighting_named(lighting) if isinstance(lighting, str) else lighting
    problems = chosen.problems()
    if problems:
        raise WorldError(problems)
    return chosen
