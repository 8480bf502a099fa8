"""Compiling a posture model into a 32 x 32 x 32 color lookup table (paper section V.E).

Every quantised color c (15-bit index, 5 bits per channel, see `images.color_index`) gets one
entry holding

- `color[c]` (uint16): the model probability p_color of eq. 6 at the cell centre, and
- `regions[c, r]` (6 x uint8): the same sum restricted to the bands of region r,

so that one lookup per pixel gives p_color and all region probabilities.  Each value is stored
relative to its reference (the median over the training pixels, `PostureModel.color_reference`
and `region_reference`), saturated at 1 and quantised:

    color[c]     = round(65535 * min(1, p_color(c) / color_reference))
    regions[c,r] = round(255   * min(1, p_r(c)     / region_reference[r]))

A value of 1 thus means "at least as typical as the median training pixel", and a column sum
of `color / 65535` counts model-colored pixels.  Values below `floor` are set to 0: colors not
in the model have probability zero, as in the paper.  One entry is 2 + 6 = 8 bytes, so a table
takes 32768 x 64 bits = 262,144 bytes, the paper's "about 262 KB".

With `shading` > 0 the probabilities are eq. 6 with every Gaussian spread along its own
mean's direction in RGB (`color.gaussian_density`): a surface a little lighter or darker than
in training, as the same surface turned toward or away from the light is, keeps its model
probability.  The references are the trained ones either way.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .color import MAX_REGIONS, centres
from .model import PostureModel

COLOR_MAX = 65535
REGION_MAX = 255


@dataclass(frozen=True)
class ColorLUT:
    """The compiled lookup table of one model.

    Attributes:
        user: the model's user.
        posture: the model's posture.
        color: (32768,) uint16 scaled p_color.
        regions: (32768, 6) uint8 scaled region probabilities (zero past the model's regions).
        n_regions: number of color regions of the model.
    """

    user: str
    posture: str
    color: np.ndarray
    regions: np.ndarray
    n_regions: int

    @property
    def nbytes(self) -> int:
        """Memory taken by the table in bytes (262,144)."""
        return int(self.color.nbytes + self.regions.nbytes)


def compile_lut(
    model: PostureModel, *, floor: float = 0.01, saturation: float = 0.5, shading: float = 0.0
) -> ColorLUT:
    """Evaluate eq. 6 at every color-cell centre once and store it as a `ColorLUT`.

    Args:
        model: the posture model.
        floor: relative values below this become 0.
        saturation: values saturate at `saturation` times the reference (1: the median).
        shading: every Gaussian spread along its mean's direction by this relative
            brightness (`color.gaussian_density`), peak kept; 0: eq. 6 as written.
    """
    x = centres()
    dens = model.band_densities(x, shading=shading)  # (32768, 32)
    ref = saturation * (model.color_reference if model.color_reference > 0 else 1.0)
    rel = np.minimum(1.0, dens.mean(axis=1) / ref)
    rel[rel < floor] = 0.0
    color = np.rint(rel * COLOR_MAX).astype(np.uint16)
    regions = np.zeros((len(x), MAX_REGIONS), np.uint8)
    for r in range(model.n_regions):
        rref = saturation * float(model.region_reference[r])
        p = dens[:, model.region_bands(r)].mean(axis=1)
        rel_r = np.minimum(1.0, p / rref) if rref > 0 else np.zeros_like(p)
        rel_r[rel_r < floor] = 0.0
        regions[:, r] = np.rint(rel_r * REGION_MAX).astype(np.uint8)
    return ColorLUT(model.user, model.posture, color, regions, model.n_regions)
