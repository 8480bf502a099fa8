"""Shape maps (eq. 5): quantisation of blobs into 32 x w square blocks."""

from __future__ import annotations

import numpy as np
import pytest

from bnet.perception.background import Blob
from bnet.perception.shape import (
    ShapeAccumulator,
    blob_axis,
    column_extent,
    quantise_blob,
    shape_width,
)


def rect_blob(h: int, w: int) -> Blob:
    return Blob(mask=np.ones((h, w), bool), x=10, y=5, area=h * w)


def test_a_rectangle_fills_the_central_blocks():
    blocks = quantise_blob(rect_blob(64, 16))  # 64 px high: a block is 2 px; 16 px = 8 blocks
    assert blocks.shape == (32, 32)
    assert blocks[:, 12:20].all()
    assert not blocks[:, :12].any() and not blocks[:, 20:].any()


def test_axis_is_the_median_column():
    mask = np.zeros((40, 20), bool)
    mask[:, 2:6] = True  # 160 pixels
    mask[:10, 12:14] = True  # 20 pixels: the median (90th pixel) is a quarter into column 4
    assert blob_axis(Blob(mask, 0, 0, int(mask.sum()))) == pytest.approx(3.75)
    arms_up = np.zeros((60, 21), bool)
    arms_up[15:, 7:14] = True  # body
    arms_up[:30, 2:4] = True  # raised arms, one each side
    arms_up[:30, 17:19] = True
    assert blob_axis(Blob(arms_up, 0, 0, int(arms_up.sum()))) == pytest.approx(10.0)


def test_eq5_is_the_fraction_of_frames_a_block_is_foreground():
    acc = ShapeAccumulator()
    wide, narrow = rect_blob(64, 16), rect_blob(64, 8)
    for blob in (wide, narrow, wide, narrow):
        acc.add(blob)
    p = acc.full_map()
    assert p[:, 14:18] == pytest.approx(1.0)  # in both
    assert p[:, 12:14] == pytest.approx(0.5)  # only in the wide one
    assert p[:, 18:20] == pytest.approx(0.5)
    assert p[:, :12].max() == 0.0
    shape_map, extent = acc.result()
    # median ratio 64 / 12 -> 32 / 5.33 = 6 blocks + 2 margin = 8
    assert shape_map.shape == (32, 8)
    assert shape_map.dtype == np.float32
    assert extent == pytest.approx((0.0, 1.0))


@pytest.mark.parametrize(("ratio", "width"), [(4.0, 10), (3.0, 14), (1.0, 32), (16.0, 4)])
def test_width_follows_the_height_to_width_ratio(ratio, width):
    assert shape_width(ratio) == width


def test_column_extent_of_a_figure_with_raised_arms():
    mask = np.zeros((100, 40), bool)
    mask[20:, 14:26] = True  # head and body
    mask[:20, 2:6] = True  # arms
    mask[:20, 34:38] = True
    top, bottom = column_extent(Blob(mask, 0, 0, int(mask.sum())), axis=20.0)
    assert top == pytest.approx(0.2) and bottom == pytest.approx(1.0)
