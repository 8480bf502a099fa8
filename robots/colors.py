"""Named colors for world specs and clothing, and the one place a color is parsed.

A color in a spec is a name from `PALETTE` (e.g. ``"red"``, ``"skin_light"``), a hex string
``"#rrggbb"``, or an RGB tuple of floats in [0, 1].
"""

from __future__ import annotations

import difflib
from collections.abc import Sequence

RGB = tuple[float, float, float]
Color = str | Sequence[float]
"""A color as a spec gives it: a palette name, "#rrggbb", or RGB floats in [0, 1]."""


def _hex(code: str) -> RGB:
    return (int(code[1:3], 16) / 255.0, int(code[3:5], 16) / 255.0, int(code[5:7], 16) / 255.0)


# Saturated, well-separated colors for markers and shirts (Fig. 6: red, orange, blue shirts
# for users, black and green for unknown people), plus skin and hair tones.
PALETTE: dict[str, RGB] = {
    "red": _hex("#d01c1c"),
    "orange": _hex("#f07f10"),
    "yellow": _hex("#f0d418"),
    "green": _hex("#1f9e3a"),
    "lime": _hex("#8fd12a"),
    "cyan": _hex("#1cc4d0"),
    "blue": _hex("#1f4fd0"),
    "navy": _hex("#1b2a5e"),
    "purple": _hex("#7a2ca8"),
    "magenta": _hex("#d02ab4"),
    "pink": _hex("#f29ac0"),
    "brown": _hex("#6b4423"),
    "beige": _hex("#d8c8a8"),
    "khaki": _hex("#b5a46a"),
    "denim": _hex("#3c5a82"),
    "black": _hex("#161616"),
    "white": _hex("#f2f2f2"),
    "gray": _hex("#808080"),
    "dark_gray": _hex("#404040"),
    "light_gray": _hex("#c4c4c4"),
    "skin_light": _hex("#f1c8a5"),
    "skin_medium": _hex("#c68e64"),
    "skin_dark": _hex("#7a4e31"),
    "hair_blond": _hex("#d9b65c"),
    "hair_brown": _hex("#4a2e17"),
    "hair_black": _hex("#1c1410"),
    "hair_red": _hex("#8f3a1b"),
    "wall": _hex("#e6e0d2"),
    "floor": _hex("#9c948a"),
    "wood": _hex("#a0713f"),
}


class ColorError(ValueError):
    """A color could not be parsed; world validation turns it into a `WorldError`."""


def parse_color(value: str | Sequence[float]) -> RGB:
    """Return the RGB triple (floats in [0, 1]) for a palette name, hex code or tuple."""
    if isinstance(value, str):
        name = value.strip().lower()
        if name in PALETTE:
            return PALETTE[name]
        if name.startswith("#") and len(name) == 7:
            try:
                return _hex(name)
            except ValueError:
                pass
        close = difflib.get_close_matches(name, PALETTE, n=1)
        suggestion = f"; did you mean {close[0]!r}?" if close else ""
        raise ColorError(f"unknown color {value!r}{suggestion}")
    try:
        triple = tuple(float(c) for c in value)
    except (TypeError, ValueError):
        raise ColorError(
            f"a color must be a name, '#rrggbb' or three numbers, not {value!r}"
        ) from None
    if len(triple) != 3 or not all(0.0 <= c <= 1.0 for c in triple):
        raise ColorError(f"an RGB color needs three values in [0, 1], not {value!r}")
    return (triple[0], triple[1], triple[2])


def rgba(value: Color, alpha: float = 1.0) -> list[float]:
    """The pybullet `rgbaColor` list for a color."""
    r, g, b = parse_color(value)
    return [r, g, b, alpha]
