"""One seed, one independent numpy Generator per named noise source.

A source's stream depends only on the seed and its name, so adding a sensor does not change
the noise any other sensor sees.
"""

from __future__ import annotations

import zlib

import numpy as np


def generator(seed: int, source: str) -> np.random.Generator:
    """The Generator for noise `source` (e.g. ``"laser"``) under `seed`."""
    return np.random.default_rng(
        np.random.SeedSequence([seed & 0xFFFFFFFF, zlib.crc32(source.encode())])
    )
