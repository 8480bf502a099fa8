"""The one shared input check for frames, and the 15-bit color index used by every lookup.

Frames everywhere in perception are numpy arrays of shape (H, W, 3), dtype uint8, RGB order.
"""

from __future__ import annotations

import numpy as np

from .errors import PerceptionError

#: Bits kept per color channel; the color space is quantised to 32 x 32 x 32 cells.
CHANNEL_BITS = 5
#: Cells per channel.
LEVELS = 1 << CHANNEL_BITS
#: Number of quantised colors (32768).
N_COLORS = LEVELS**3
_SHIFT = 8 - CHANNEL_BITS


def check_frame(frame: object, *, name: str = "frame") -> np.ndarray:
    """Return `frame` if it is an (H, W, 3) uint8 RGB image, else raise PerceptionError.

    Args:
        frame: the candidate image.
        name: how to call it in the message (e.g. a file name or "training frame 12").
    Returns:
        The same array, shape (H, W, 3), dtype uint8.
    """
    if not isinstance(frame, np.ndarray):
        raise PerceptionError(f"{name} is a {type(frame).__name__}, not a numpy image array")
    if frame.ndim != 3 or frame.shape[2] != 3:
        raise PerceptionError(
            f"{name} has shape {frame.shape}; expected (height, width, 3) RGB",
            hint="convert RGBA or grayscale frames to RGB once, where they enter the program",
        )
    if frame.dtype != np.uint8:
        raise PerceptionError(f"{name} has dtype {frame.dtype}; expected uint8")
    if frame.shape[0] == 0 or frame.shape[1] == 0:
        raise PerceptionError(f"{name} is empty ({frame.shape[1]}x{frame.shape[0]} pixels)")
    return frame


def color_index(frame: np.ndarray) -> np.ndarray:
    """The 15-bit quantised color of every pixel: (r >> 3) << 10 | (g >> 3) << 5 | (b >> 3).

    Args:
        frame: (H, W, 3) uint8 RGB.
    Returns:
        (H, W) uint16 indices in [0, 32768).
    """
    q = frame >> _SHIFT
    idx = q[..., 0].astype(np.uint16) << (2 * CHANNEL_BITS)
    idx |= q[..., 1].astype(np.uint16) << CHANNEL_BITS
    idx |= q[..., 2]
    return idx


def cell_centres() -> np.ndarray:
    """RGB value at the centre of every quantised color cell.

    Returns:
        (32768, 3) float64, row k is the centre of the cell whose color index is k.
    """
    step = 1 << _SHIFT
    levels = np.arange(LEVELS, dtype=np.float64) * step + (step - 1) / 2.0
    r, g, b = np.meshgrid(levels, levels, levels, indexing="ij")
    return np.stack([r.ravel(), g.ravel(), b.ravel()], axis=1)
