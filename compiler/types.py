"""Value types, units of measure and named colors of the language."""

from __future__ import annotations

import math

# Physical types carry a unit; entity types name things of the program or the world.
PHYSICAL_TYPES = ("length", "time", "angle", "speed")
NUMERIC_TYPES = ("number", *PHYSICAL_TYPES)
ENTITY_TYPES = ("target", "object", "posture", "task", "user", "color")
VALUE_TYPES = ("bool", *NUMERIC_TYPES, *ENTITY_TYPES)

# unit -> (type, factor to SI)
UNITS: dict[str, tuple[str, float]] = {
    "m": ("length", 1.0),
    "cm": ("length", 0.01),
    "mm": ("length", 0.001),
    "s": ("time", 1.0),
    "ms": ("time", 0.001),
    "min": ("time", 60.0),
    "deg": ("angle", math.pi / 180.0),
    "rad": ("angle", 1.0),
    "m/s": ("speed", 1.0),
}

EXAMPLE_UNIT = {"length": "m", "time": "s", "angle": "deg", "speed": "m/s"}


def describe(type_name: str) -> str:
    article = "an" if type_name[0] in "aeiou" else "a"
    if type_name in EXAMPLE_UNIT:
        return f"{article} {type_name} (in {EXAMPLE_UNIT[type_name]} or another {type_name} unit)"
    return f"{article} {type_name}"


# The palette users name clothing, markers and obstacles with; rgb(r, g, b) for others.
COLORS: dict[str, tuple[int, int, int]] = {
    "black": (20, 20, 20),
    "white": (245, 245, 245),
    "gray": (128, 128, 128),
    "grey": (128, 128, 128),
    "silver": (192, 192, 192),
    "red": (200, 30, 30),
    "dark_red": (120, 10, 10),
    "orange": (240, 130, 20),
    "yellow": (240, 220, 30),
    "olive": (110, 110, 20),
    "green": (30, 160, 50),
    "dark_green": (10, 90, 30),
    "teal": (20, 130, 130),
    "cyan": (40, 200, 220),
    "blue": (30, 60, 200),
    "navy": (20, 30, 100),
    "purple": (120, 40, 150),
    "magenta": (210, 40, 170),
    "pink": (240, 150, 180),
    "brown": (110, 70, 30),
    "beige": (220, 200, 160),
    "tan": (210, 170, 120),
}
