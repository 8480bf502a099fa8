"""Shape model (paper section V.C.1, eq. 5): where a posture's silhouette usually is.

Each training blob is normalised in position and height and quantised into square blocks:
the blob's height is 32 blocks, so a block is h/32 pixels on a side; horizontally the grid is
centred on the blob's *axis* (the median column of its pixels).  A block is foreground in
frame k (fg_k(i) = 1) when more than half its pixels are.  p_shape(i) = (1/N) sum_k fg_k(i).
The map is accumulated 32 blocks wide and cut at the end of training to `w` blocks, where w
follows the blob's median height-to-width ratio (see `shape_width`).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import cv2
import numpy as np

from .background import Blob

#: Rows of the shape map, and bands of the color model.
N_ROWS = 32
#: Width, in blocks, of the map while it is accumulated (a person is never wider than tall).
FULL_WIDTH = 32
#: Width in pixels of the column the detector examines (paper section V.D).
COLUMN_PX = 16


def blob_axis(blob: Blob) -> float:
    """The blob's vertical axis: the median column of its foreground pixels.

    The median stays on the body for symmetric figures (raised arms, both legs) and moves
    only a little towards a limb on one side, which the detector's refinement absorbs.

    Args:
        blob: a foreground component.
    Returns:
        Column (float, blob coordinates) of the axis.
    """
    counts = blob.mask.sum(axis=0).astype(np.float64)
    cum = np.cumsum(counts)
    half = 0.5 * cum[-1]
    i = int(np.searchsorted(cum, half))
    before = cum[i - 1] if i > 0 else 0.0
    return float(i + (half - before) / max(counts[i], 1.0) - 0.5)


def quantise_blob(blob: Blob, *, axis: float | None = None) -> np.ndarray:
    """Blocks of a blob that are foreground, in a 32 x 32 grid centred on its axis.

    Args:
        blob: a foreground component.
        axis: the column (blob coordinates) to centre on; `blob_axis(blob)` if None.
    Returns:
        (32, 32) bool, True where more than half of the block's pixels are foreground.
    """
    h, w = blob.mask.shape
    centre = blob_axis(blob) if axis is None else axis
    canvas = np.zeros((h, h), np.float32)
    # Canvas column h/2 is the blob's axis.
    offset = round(h / 2.0 - centre)
    src0 = max(0, -offset)
    src1 = min(w, h - offset)
    if src1 > src0:
        canvas[:, src0 + offset : src1 + offset] = blob.mask[:, src0:src1]
    blocks = cv2.resize(canvas, (FULL_WIDTH, N_ROWS), interpolation=cv2.INTER_AREA)
    return blocks > 0.5


def column_extent(
    blob: Blob, *, axis: float, column_px: int = COLUMN_PX, fill: float = 0.25
) -> tuple[float, float] | None:
    """Vertical extent of the blob inside the detector's column, as fractions of its height.

    Args:
        blob: a foreground component.
        axis: column (blob coordinates) the column is centred on.
        column_px: column width in pixels.
        fill: a row is inside when more than this fraction of the column is foreground.
    Returns:
        (top, bottom) fractions of the blob height in [0, 1], or None if no row qualifies.
    """
    h, w = blob.mask.shape
    c0 = max(0, round(axis - column_px / 2))
    c1 = min(w, c0 + column_px)
    rows = blob.mask[:, c0:c1].sum(axis=1) / float(column_px)
    inside = np.flatnonzero(rows > fill)
    if inside.size == 0:
        return None
    return float(inside[0]) / h, float(inside[-1] + 1) / h


def shape_width(height_to_width: float) -> int:
    """Width in blocks of the final shape map for a blob of this height-to-width ratio.

    The blob is 32 / ratio blocks wide; the map keeps that plus one block of margin on each
    side, rounded up to an even number so that the axis sits between two blocks, and at most 32.
    """
    ratio = max(height_to_width, 1e-6)
    w = int(np.ceil(N_ROWS / ratio)) + 2
    w += w % 2
    return int(min(FULL_WIDTH, max(2, w)))


def crop_width(shape_map: np.ndarray, width: int) -> np.ndarray:
    """The central `width` columns of a (32, 32) map."""
    start = (shape_map.shape[1] - width) // 2
    return shape_map[:, start : start + width]


@dataclass
class ShapeAccumulator:
    """Running eq. 5 over training blobs.

    Attributes:
        counts: (32, 32) int64, the number of frames in which each block was foreground.
        frames: N, the number of blobs added.
        ratios: height-to-width ratio of every blob.
        extents: (top, bottom) column extent of every blob (see `column_extent`).
    """

    counts: np.ndarray = field(default_factory=lambda: np.zeros((N_ROWS, FULL_WIDTH), np.int64))
    frames: int = 0
    ratios: list[float] = field(default_factory=list)
    extents: list[tuple[float, float]] = field(default_factory=list)

    def add(self, blob: Blob) -> None:
        """Add one training blob."""
        axis = blob_axis(blob)
        self.counts += quantise_blob(blob, axis=axis)
        self.frames += 1
        self.ratios.append(blob.height / max(1, blob.width))
        ext = column_extent(blob, axis=axis)
        if ext is not None:
            self.extents.append(ext)

    def full_map(self) -> np.ndarray:
        """(32, 32) float64 p_shape so far (zeros before any blob)."""
        return self.counts / max(1, self.frames)

    def result(self) -> tuple[np.ndarray, tuple[float, float]]:
        """The final map and the mean column extent.

        Returns:
            ((32, w) float32 p_shape, (top, bottom) fractions of the figure's height).
        """
        width = shape_width(float(np.median(self.ratios)) if self.ratios else 1.0)
        p = crop_width(self.full_map(), width).astype(np.float32)
        if self.extents:
            ext = np.asarray(self.extents).mean(axis=0)
            extent = (float(ext[0]), float(ext[1]))
        else:
            extent = (0.0, 1.0)
        return p, extent
