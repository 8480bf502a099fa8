"""Properties of small pure helpers, checked over many inputs."""

from __future__ import annotations

import itertools
import math

from hypothesis import given
from hypothesis import strategies as st

from bnet.common.angles import wrap_angle
from bnet.robots.colors import parse_color
from bnet.robots.pioneer import _ramp
from bnet.robots.render import band_rows


@given(st.integers(1, 2000), st.integers(1, 16))
def test_bands_tile_the_image(height, bands):
    rows = band_rows(height, bands)
    assert rows[0][0] == 0 and rows[-1][1] == height
    assert all(a[1] == b[0] for a, b in itertools.pairwise(rows))
    assert all(stop > start for start, stop in rows)
    assert len(rows) == min(bands, height)


@given(
    st.floats(-2, 2), st.floats(-2, 2), st.floats(0.01, 5), st.floats(0.01, 5), st.floats(1e-4, 0.1)
)
def test_ramp_never_exceeds_its_limits(current, target, up, down, dt):
    after = _ramp(current, target, up, down, dt)
    assert abs(after - current) <= max(up, down) * dt + 1e-12
    # it moves toward the target and never overshoots it
    assert min(current, target) - 1e-12 <= after <= max(current, target) + 1e-12


@given(st.floats(-100, 100))
def test_wrap_angle(a):
    w = wrap_angle(a)
    assert -math.pi <= w < math.pi
    assert math.isclose(math.cos(w), math.cos(a), abs_tol=1e-9)


@given(st.tuples(st.integers(0, 255), st.integers(0, 255), st.integers(0, 255)))
def test_hex_colors_parse(rgb):
    code = "#" + "".join(f"{c:02x}" for c in rgb)
    assert parse_color(code) == tuple(c / 255 for c in rgb)
