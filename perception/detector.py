"""Detecting trained people and postures in a frame (paper section V.D), all models at once.

Per frame:

1. the 15-bit color index of every pixel is computed once;
2. one gather from the stacked lookup tables of all M models (compiled with every color
   spread along its brightness, `shading`) gives p_color for every pixel and model,
   (H, W, M); one reduction sums it per column, (W, M);
3. the smoothed column sums' local maxima above `min_pixels` are the promising x positions
   (at most `max_candidates` per model, `min_separation` apart);
4. in a 16-pixel column at each candidate, each row's pixels are looked up in the model's
   regions; rows where more than `fill` of the column is in any region (the largest of the
   six region probabilities, precomputed per color) form the figure's run (gaps up to
   `max_gap` rows closed, the longest run kept).  Rows at the run's top in none of the colors
   of the upper half of the figure (regions of bands 0-15), and rows at its bottom in none
   of the lower half's, are trimmed: a light wall above the head in the color of the shoes
   is not the figure.  The run's top and bottom, with the model's `column_extent`, give the
   figure's top, height and block size.  For the detections
   finally reported, the per-region row sums in that column give the vertical extent of each
   color region;
5. the model's shape map is laid over the image there, with `margin_top` / `margin_side` extra
   blocks of expected background.  In every block the evidence e is the mean probability of the
   region that the block's band belongs to (`samples` x `samples` pixels per block), and f, in
   the margin rows above the map, the largest probability of a region of the figure's upper
   half (what is above a head can pass for the figure only in the colors of its upper part;
   with `spill_expected=False`, f is of any region and in every block);
6. score = coverage - `spill_weight` * spill - `top_weight` * above, where
   coverage = sum(p_shape * e) / sum(p_shape) (the expected colors are where the shape map
   expects the person), spill = sum((1 - p_shape) * e) / sum(1 - p_shape) (the band's own
   colors where the shape map expects background; f with `spill_expected=False`) and
   above = the mean f over the margin rows above the map, within its width (e.g. raised
   arms over a standing model: thin, so diluted in spill, but plain here).  A placement is
   rejected where any color region holding at least `region_share` of the shape map's mass
   is covered less than `region_floor` (the coverage over that region's bands alone):
   every large region must be seen;
7. with the frame's floor geometry, a candidate whose figure is not within `height_tolerance`
   of its model's height in metres is dropped (scoring is blind to scale);
8. one user's postures competing for one person, within `composition_margin` of the best of
   them, are checked for the proportions of their colors:
   in every band of the shape map, the figure's pixels (blocks where p_shape >= 0.5, each
   weighted by p_shape) that some component of the band's mixture explains (squared
   Mahalanobis distance within `composition_cutoff`) are shared among the components by
   their posterior responsibilities; the Bhattacharyya coefficient between those shares and
   the band's mixture weights, BC = sum_k sqrt(w_k q_k), averaged over the bands by explained
   mass, ranks them by score - `composition_weight` * (1 - BC).  Coverage asks only
   whether each pixel has one of the expected colors, so a model whose bands mix two colors
   (a shirt and a parcel held in front of it) covers a figure showing just one of them (the
   shirt alone) as well as the figure's own model does; the proportions tell them apart.
   The threshold stays on the score alone: a figure seen from another side than in
   training (walking across the view) shows other proportions, yet is its posture;
9. in that order, a candidate that overlaps a better one (intersection over the smaller box
   above `overlap`) is the same person and dropped; the rest are detections: the best
   posture per person, or nobody.

Steps 4-6 are batched over all candidates of all models; steps 5-6 are repeated at `refine`
horizontal shifts of each candidate and the best placement kept.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace

import cv2
import numpy as np

from .color import MAX_REGIONS, N_BANDS, centres
from .errors import PerceptionError
from .geometry import GroundCamera
from .images import N_COLORS, check_frame, color_index
from .lut import COLOR_MAX, REGION_MAX, ColorLUT, compile_lut
from .model import PostureModel


@dataclass(frozen=True)
class Detection:
    """One recognised person in one frame.

    Attributes:
        user: the user's name.
        posture: the posture's name.
        score: similarity score of the best model (coverage - spill_weight * spill - ...).
        composition: how well the figure's color proportions agree with the model's (the
            Bhattacharyya coefficient of step 8; 1 when they agree or when not checked).
        box: (x0, y0, x1, y1) image box in pixels, x1 and y1 exclusive (may reach outside).
        column: image column of the body axis.
        feet_row: image row of the bottom of the figure (the feet on the floor).
        regions: vertical extent (top row, bottom row exclusive) of each color region in the
            16-pixel column, or None where the region was not seen.
        bearing: bearing in radians, positive to the left (None without a camera).
        distance: floor distance in metres (None without a camera or above the horizon).
        track_id: identity kept by the tracker (None before tracking).
    """

    user: str
    posture: str
    score: float
    box: tuple[int, int, int, int]
    column: float
    feet_row: float
    regions: tuple[tuple[int, int] | None, ...] = ()
    composition: float = 1.0
    bearing: float | None = None
    distance: float | None = None
    track_id: int | None = None

    def with_(self, **changes: object) -> Detection:
        """A copy with some fields changed."""
        return replace(self, **changes)  # type: ignore[arg-type]


@dataclass(frozen=True)
class Candidates:
    """Scored hypotheses of one frame, one row per (model, column) pair; arrays of shape (N,).

    Attributes:
        model: index of the model.
        column: body-axis column.
        top: top row of the figure (float).
        height: figure height in pixels.
        score, coverage, spill: see the module docstring (spill is NaN, and the score
            -inf, where every shift was rejected by the region floor).
        run: (N, 2) top and bottom (exclusive) of the run inside the column.
    """

    model: np.ndarray
    column: np.ndarray
    top: np.ndarray
    height: np.ndarray
    score: np.ndarray
    coverage: np.ndarray
    spill: np.ndarray
    run: np.ndarray


class PostureDetector:
    """Finds the best posture of every trained person in a frame, or nobody.

    Args:
        models: the posture models (any users, any postures); each is compiled once.
        threshold: least score of a detection.
        max_candidates: most promising columns examined per model.
        min_pixels: least smoothed column sum, in fully model-colored pixels, of a candidate.
        min_separation: least distance in pixels between two candidates of one model.
        smooth: width in pixels of the box filter applied to the column sums.
        column_px: width of the column examined at each candidate (16 in the paper, and at
            most 16).
        fill: fraction of the column that must be in the model's colors (any region) for a
            row to be part of the figure; also the per-region level for region extents.
        max_gap: longest gap in rows closed inside the figure's run.
        gap_share: longest gap, as a share of the joined run, between a candidate's run and
            the run above it for the two joined to be scored as well.
        min_height: shortest run, in rows, considered a figure.
        samples: pixels sampled per block side when scoring.
        margin_top: blocks of expected background above the shape map.
        margin_side: blocks of expected background left and right of the shape map.
        spill_weight: weight of the spill term in the score.
        top_weight: weight of the term for model colors above the figure.
        overlap: intersection over the smaller box above which two boxes are one person.
        region_floor: least coverage of every required region (0 disables): a placement where
            any required region's coverage (its part of the coverage sum over its own shape
            mass) is lower is rejected.
        region_share: least share of the shape map's mass for a region to be required.
        spill_expected: beside the shape map, count as spill only the probability of the
            region expected in that band (False: of any region, as above the map).
        refine: horizontal shifts, in whole blocks, at which each candidate is also scored; the
            best placement is kept (the column-sum peak can sit a few pixels off the body axis).
        composition_weight: weight of the color-proportion term in the ranking (0 disables
            it).
        composition_cutoff: squared Mahalanobis distance beyond which a pixel is explained by
            none of a band's components (16.3: 99.9 % of a 3-D Gaussian).
        composition_margin: the proportions are checked for one user's postures competing
            for one person whose scores are within this of the group's best; a rival further
            below loses to them.
        height_tolerance: with a camera, the largest relative difference between a
            placement's figure height in metres and its model's `figure_height` (None: no
            check).  Scoring is blind to scale, so without it a standing figure whose gray
            trousers run into a gray cabinet behind can fit a kneeling model, 1.25 m tall.
        shading: relative brightness spread given to every color component when the lookup
            tables are compiled (`lut.compile_lut`; 0: eq. 6 as written).  Shading scales a
            surface's RGB: a face or raised forearm turned a little further from the light
            than in training (a person at the side of the view facing the robot) is seen
            5-8 % darker, several of the fitted sigmas (5 levels at about 160) away, and the
            region it forms went unseen.
        floor, saturation: see `lut.compile_lut`.
    """

    def __init__(
        self,
        models: Sequence[PostureModel],
        *,
        threshold: float = 0.3,
        max_candidates: int = 3,
        min_pixels: float = 12.0,
        min_separation: int = 12,
        smooth: int = 7,
        column_px: int = 16,
        fill: float = 0.3,
        max_gap: int = 3,
        gap_share: float = 0.15,
        min_height: int = 20,
        samples: int = 2,
        margin_top: int = 4,
        margin_side: int = 2,
        spill_weight: float = 0.5,
        top_weight: float = 1.0,
        overlap: float = 0.4,
        refine: tuple[int, ...] = (-1, 0, 1),
        region_floor: float = 0.2,
        region_share: float = 0.05,
        spill_expected: bool = True,
        composition_weight: float = 2.0,
        composition_cutoff: float = 16.3,
        composition_margin: float = 0.15,
        height_tolerance: float | None = 0.15,
        shading: float = 0.05,
        floor: float = 0.01,
        saturation: float = 0.5,
    ) -> None:
        if not models:
            raise PerceptionError("the detector needs at least one posture model")
        if not 1 <= column_px <= 16:
            raise PerceptionError(f"column_px must be 1 to 16 pixels, got {column_px}")
        self.models = list(models)
        self.threshold = threshold
        self.max_candidates = max_candidates
        self.min_pixels = min_pixels
        self.min_separation = min_separation
        self.smooth = smooth
        self.column_px = column_px
        self.fill = fill
        self.max_gap = max_gap
        self.gap_share = gap_share
        self.min_height = min_height
        self.samples = samples
        self.margin_top = margin_top
        self.margin_side = margin_side
        self.spill_weight = spill_weight
        self.top_weight = top_weight
        self.overlap = overlap
        self.refine = tuple(refine)
        self.region_floor = region_floor
        self.spill_expected = spill_expected
        self.region_share = region_share
        self.composition_weight = composition_weight
        self.composition_cutoff = composition_cutoff
        self.height_tolerance = height_tolerance
        self.composition_margin = composition_margin
        self.shading = shading
        self.luts: list[ColorLUT] = [
            compile_lut(m, floor=floor, saturation=saturation, shading=shading) for m in self.models
        ]
        self._stack()

    @property
    def nbytes(self) -> int:
        """Memory of all the models' lookup tables in bytes (262,144 per model).

        The detector also keeps working copies stacked for the batched lookups: the tables
        again, and per color and model a 1-byte any-region and upper-half maximum and the
        4-byte word of the figure's row profiles.
        """
        return sum(lut.nbytes for lut in self.luts)

    def _stack(self) -> None:
        m = len(self.models)
        # The color tables side by side, each color's row padded to 2, 4, 8 or 16 models: as
        # one 4- to 32-byte item the row is gathered by numpy's fixed-size copy, and the
        # (H, W) image of rows is a plain 2-D array for the column sums.
        width = next((p for p in (1, 2, 4, 8, 16) if p >= m), m)
        color = np.zeros((N_COLORS, width), np.uint16)
        color[:, :m] = np.stack([lut.color for lut in self.luts], axis=1)
        self._color_width = width
        self._color = color.view(np.dtype((np.void, 2 * width))).reshape(-1)
        regions = np.stack([lut.regions for lut in self.luts], axis=1)  # (32768, M, 6)
        # One extra all-zero color row: samples outside the image point at it.
        self._outside = N_COLORS
        pad = np.zeros((1, m, MAX_REGIONS), np.uint8)
        self._regions = np.ascontiguousarray(np.concatenate([regions, pad]))
        # The gathers of the figure's rows and of scoring read model-major copies, entry
        # (model * 6 + region) * (32768 + 1) + color: a sample's index is then its color plus
        # one offset per candidate (and grid row), added in one pass.
        self._n_rows = n_rows = len(self._regions)
        self._regions_mm = np.ascontiguousarray(self._regions.transpose(1, 2, 0)).reshape(-1)
        any_region = self._regions.max(axis=2)  # (colors, M)
        # For the region extents, each (color, model)'s six values padded to one 8-byte item.
        eight = np.zeros((n_rows, m, 8), np.uint8)
        eight[:, :, :MAX_REGIONS] = self._regions
        self._regions8 = eight.view(np.uint64).reshape(-1)
        self._any_mm = np.ascontiguousarray(any_region.T).reshape(-1)
        # Per color and model, the largest probability of a region of the figure's upper half
        # and of its lower half (see `figure_runs`; the upper one also for `score`'s f).
        halves = np.zeros((len(self._regions), m, 2), np.uint8)
        for i, mod in enumerate(self.models):
            for half, bands in enumerate((slice(0, N_BANDS // 2), slice(N_BANDS // 2, None))):
                used = np.unique(mod.band_region[bands])
                halves[:, i, half] = self._regions[:, i, used].max(axis=1)
        self._upper_mm = np.ascontiguousarray(halves[:, :, 0].T).reshape(-1)
        # For the figure's rows, one 32-bit word per color and model holds the any-region
        # probability (bits 0-11) and 5 bits of each half's (bits 12-20 lower, 21-29 upper),
        # each in a field wide enough for the sum over a 16-pixel column: one gather and one
        # sum give all three row profiles.  The halves are rounded up, so that a row the
        # any-region profile keeps is not trimmed for the rounding (white shoes at 0.16 fell
        # from 0.32 of the column to 0.26 when rounded to 4 bits).
        nibbles = np.ceil(halves.astype(np.float32) * (_NIBBLE / REGION_MAX)).astype(np.uint32)
        words = (
            any_region.astype(np.uint32)
            | (nibbles[:, :, 1] << _LOWER_SHIFT)
            | (nibbles[:, :, 0] << _UPPER_SHIFT)
        )
        self._rows_mm = np.ascontiguousarray(words.T).reshape(-1)
        self._model_offset = np.arange(m, dtype=np.intp) * n_rows
        widths = np.array([mod.shape_map.shape[1] for mod in self.models])
        cols = int(widths.max()) + 2 * self.margin_side
        cols += cols % 2
        rows = N_BANDS + self.margin_top
        shape = np.zeros((m, N_BANDS, cols), np.float32)
        valid = np.zeros((m, rows, cols), np.float32)
        row_region = np.zeros((m, rows), np.intp)
        box_cols = np.zeros((m, 2))
        for i, mod in enumerate(self.models):
            w = mod.shape_map.shape[1]
            c0 = (cols - w) // 2
            shape[i, :, c0 : c0 + w] = mod.shape_map
            valid[i, :, c0 - self.margin_side : c0 + w + self.margin_side] = 1.0
            row_region[i, self.margin_top :] = mod.band_region
            used = np.flatnonzero(mod.shape_map.max(axis=0) >= 0.5)
            lo, hi = (used[0], used[-1] + 1) if used.size else (0, w)
            box_cols[i] = (lo - w / 2.0, hi - w / 2.0)
        background = (1.0 - np.pad(shape, ((0, 0), (self.margin_top, 0), (0, 0)))) * valid
        top = np.zeros((m, rows, cols), np.float32)
        for i, mod in enumerate(self.models):
            w = mod.shape_map.shape[1]
            c0 = (cols - w) // 2
            top[i, : self.margin_top, c0 : c0 + w] = 1.0
        self._top = top
        self._top_sum = np.maximum(top.sum(axis=(1, 2)), 1e-6)
        self._grid_cols = cols
        self._shape = shape
        self._shape_sum = np.maximum(shape.sum(axis=(1, 2)), 1e-6)
        self._background = background
        self._background_sum = np.maximum(background.sum(axis=(1, 2)), 1e-6)
        self._row_region = row_region
        # Per model, which region each band belongs to (one-hot), each region's share of the
        # shape map, and which regions are large enough to be required.
        onehot = np.zeros((m, N_BANDS, MAX_REGIONS), np.float32)
        for i, mod in enumerate(self.models):
            onehot[i, np.arange(N_BANDS), mod.band_region] = 1.0
        mass = np.einsum("mr,mrk->mk", shape.sum(axis=2), onehot)
        self._band_onehot = onehot
        self._region_mass = np.maximum(mass, 1e-6)
        self._region_required = mass >= self.region_share * mass.sum(axis=1, keepdims=True)
        self._box_cols = box_cols
        self._extent = np.array([mod.column_extent for mod in self.models], np.float64)
        self._mix = _Mixtures.of(self.models, cols)
        users = sorted({mod.user for mod in self.models})
        self._user_of_model = np.array([users.index(mod.user) for mod in self.models])

    # -- steps 2-3 -----------------------------------------------------------------------
    def column_profiles(self, idx: np.ndarray) -> np.ndarray:
        """Smoothed per-column sums of p_color for every model.

        Args:
            idx: (H, W) uint16 color indices.
        Returns:
            (W, M) float32, in fully model-colored pixels.
        """
        h, w = idx.shape
        p = np.take(self._color, idx).view(np.uint16).reshape(h, -1)  # (H, W * padded M)
        if h * COLOR_MAX < 1 << 24:
            # Sums of at most 2^24 are exact in float32, and OpenCV's reduction is faster.
            sums: np.ndarray = cv2.reduce(p, 0, cv2.REDUCE_SUM, dtype=cv2.CV_32F)
        else:
            sums = p.sum(axis=0, dtype=np.uint32).astype(np.float32)
        sums = sums.reshape(w, self._color_width)
        sums *= 1.0 / COLOR_MAX
        if self.smooth > 1:
            sums = cv2.blur(sums, (1, self.smooth), borderType=cv2.BORDER_REPLICATE)
        return np.ascontiguousarray(sums[:, : len(self.models)])

    def candidate_columns(self, profiles: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Promising (model, column) pairs from the column profiles.

        Args:
            profiles: (W, M) smoothed column sums.
        Returns:
            (models (N,) intp, columns (N,) intp), grouped by model, strongest first.
        """
        v = profiles
        peak = np.zeros(v.shape, bool)
        peak[1:-1] = (v[1:-1] >= v[:-2]) & (v[1:-1] > v[2:]) & (v[1:-1] >= self.min_pixels)
        xs, ms = np.nonzero(peak)
        if xs.size == 0:
            return ms.astype(np.intp), xs.astype(np.intp)
        order = np.lexsort((-v[xs, ms], ms))
        keep_m: list[int] = []
        keep_x: list[int] = []
        current, kept = -1, list[int]()
        for x, m in zip(xs[order].tolist(), ms[order].tolist(), strict=True):
            if m != current:
                current, kept = m, list[int]()
            if len(kept) >= self.max_candidates:
                continue
            if all(abs(x - k) >= self.min_separation for k in kept):
                kept.append(x)
                keep_m.append(m)
                keep_x.append(x)
        return np.array(keep_m, np.intp), np.array(keep_x, np.intp)

    # -- step 4 --------------------------------------------------------------------------
    def _column(self, width: int, columns: np.ndarray) -> np.ndarray:
        """(N, 16) image columns of the 16-pixel column at each candidate."""
        n = min(self.column_px, width)
        c0 = np.minimum(np.maximum(columns - self.column_px // 2, 0), width - n)  # np.clip: slow
        return c0[:, None] + np.arange(n)[None, :]

    def figure_profiles(
        self, idx: np.ndarray, models: np.ndarray, columns: np.ndarray
    ) -> np.ndarray:
        """Per row, the fraction of the 16-pixel column in any of the model's regions, in a
        region of the figure's upper half, and in one of its lower half.

        Returns:
            (H, N, 3) float32 in [0, 1]: any, upper half, lower half.
        """
        cols = self._column(idx.shape[1], columns)
        offset = self._model_offset[models][None, :, None]
        flat = np.add(np.take(idx, cols, axis=1), offset, dtype=np.intp)  # (H, N, 16)
        k = flat.shape[2]  # at most 16: the packed fields hold sums over 16 pixels
        sums = _sum_by_halving(np.take(self._rows_mm, flat), axis=-1)
        out = np.empty((*flat.shape[:2], 3), np.float32)
        out[:, :, 0] = (sums & 0xFFF) * (1.0 / (REGION_MAX * k))
        out[:, :, 1] = (sums >> _UPPER_SHIFT) * (1.0 / (_NIBBLE * k))
        out[:, :, 2] = ((sums >> _LOWER_SHIFT) & 0x1FF) * (1.0 / (_NIBBLE * k))
        return out

    def figure_runs(self, presence: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The figure's run of rows in each candidate's column, and another where it may have
        been cut in two.

        Each candidate's longest run of figure rows is its run.  Where the nearest run above it
        is separated by a gap of at most `gap_share` of the two together (a face paler than
        the model's skin leaves the column between hair and shirt), the two joined are scored
        as a second hypothesis of the same candidate.  The ends of every run are trimmed to
        the rows in the colors of the figure's upper and lower half.

        Args:
            presence: (H, N, 3) figure profiles (`figure_profiles`); a row belongs when its
                any-region fraction is above `fill`.
        Returns:
            runs: (K, 2) intp top and bottom (exclusive) rows; (0, 0) where there is no run.
            owner: (K,) intp, the candidate of each run (the first N are 0..N-1 in order).
        """
        h, n, _ = presence.shape
        # The runs of every column, from the steps of the column padded with a row of zeros at
        # each end; candidate by candidate, top to bottom.
        steps = np.zeros((n, h + 2), np.int8)
        steps[:, 1:-1] = (presence[:, :, 0] > self.fill).T
        steps = np.diff(steps, axis=1)  # (N, H + 1): 1 at a run's top, -1 below its bottom
        cand, top = np.nonzero(steps == 1)
        bottom = np.nonzero(steps == -1)[1]
        if self.max_gap > 0 and cand.size:
            # A closing by a (gap + 1)-row kernel, on the runs: a run joins the one above when
            # the gap between them is at most max_gap rows.  As a dilation anchored `a` rows
            # down and an erosion anchored max_gap - a rows down, outside the image 0 (the
            # anchors mirrored: OpenCV's MORPH_CLOSE, with an even kernel, moved every run a
            # row down), a run within max_gap - a rows of the image top, or a rows of its
            # bottom, also loses those rows.
            g = self.max_gap
            a = (g + 1) // 2
            first = np.ones(cand.size, bool)
            first[1:] = (cand[1:] != cand[:-1]) | (top[1:] - bottom[:-1] > g)
            starts = np.flatnonzero(first)
            ends = np.append(starts[1:], cand.size) - 1
            cand, top, bottom = cand[starts], top[starts], bottom[ends]
            top = np.maximum(top, g - a)
            bottom = np.minimum(bottom, h - a)
            kept = bottom > top
            cand, top, bottom = cand[kept], top[kept], bottom[kept]
        runs = np.zeros((n, 2), np.intp)
        owner = np.arange(n)
        if cand.size == 0:
            return runs, owner
        order = np.lexsort((bottom - top, cand))  # per candidate, longest last
        last = np.append(cand[order][1:] != cand[order][:-1], True)
        runs[cand[order[last]]] = np.stack([top[order[last]], bottom[order[last]]], axis=1)
        # The nearest run above each candidate's best one.
        above = bottom <= runs[cand, 0]
        order = np.lexsort((bottom, cand))
        order = order[above[order]]
        if order.size == 0:
            return self._trimmed(presence, runs, owner), owner
        last = np.append(cand[order][1:] != cand[order][:-1], True)
        upper = order[last]
        who = cand[upper]
        joined = np.stack([top[upper], runs[who, 1]], axis=1)
        gap = runs[who, 0] - bottom[upper]
        close = gap <= self.gap_share * (joined[:, 1] - joined[:, 0])
        runs = np.concatenate([runs, joined[close]])
        owner = np.concatenate([owner, who[close]])
        return self._trimmed(presence, runs, owner), owner

    def _trimmed(self, presence: np.ndarray, runs: np.ndarray, owner: np.ndarray) -> np.ndarray:
        """`runs` with rows at the top in none of the upper half's colors, and rows at the
        bottom in none of the lower half's, cut off."""
        h = presence.shape[0]
        upper = presence[:, :, 1] > self.fill
        lower = presence[:, :, 2] > self.fill
        top, bottom = runs[:, 0], np.maximum(runs[:, 1] - 1, 0)
        # Most runs already start and end in their halves' colors (or have no run).
        cut = (runs[:, 1] > runs[:, 0]) & ~(upper[top, owner] & lower[bottom, owner])
        if not cut.any():
            return runs
        which = np.flatnonzero(cut)
        rows = np.arange(h)[:, None]
        inside = (rows >= runs[which, 0]) & (rows < runs[which, 1])
        up = inside & upper[:, owner[which]]
        low = inside & lower[:, owner[which]]
        # Where a half's colors are not in the column at all (raised arms beside it), the run
        # keeps that end.
        new_top = np.where(up.any(axis=0), up.argmax(axis=0), runs[which, 0])
        new_bottom = np.where(low.any(axis=0), h - low[::-1].argmax(axis=0), runs[which, 1])
        ok = new_bottom > new_top
        out = runs.copy()
        out[which[ok], 0], out[which[ok], 1] = new_top[ok], new_bottom[ok]
        return out

    # -- steps 5-6 -----------------------------------------------------------------------
    def score(
        self, idx: np.ndarray, models: np.ndarray, columns: np.ndarray, runs: np.ndarray
    ) -> Candidates:
        """Lay each candidate's shape map over the image and score it, batched.

        The grid is sampled `refine` shifts wider than the map, so that every whole-block
        shift in `refine` is scored from the same samples; the best shift is kept.
        """
        h, w = idx.shape
        ext = self._extent[models]
        run_len = (runs[:, 1] - runs[:, 0]).astype(np.float64)
        height = run_len / np.maximum(ext[:, 1] - ext[:, 0], 1e-3)
        top = runs[:, 0] - ext[:, 0] * height
        s = height / N_BANDS
        k = self.samples
        rows = N_BANDS + self.margin_top
        cols = self._grid_cols
        shifts = np.asarray(self.refine, np.intp)
        lo, hi = int(min(0, shifts.min())), int(max(0, shifts.max()))
        wide = cols + hi - lo
        off = (np.arange(k) + 0.5) / k
        r_pos = (np.arange(rows)[:, None] - self.margin_top + off[None, :]).ravel()
        c_pos = (np.arange(wide)[:, None] + lo - cols / 2.0 + off[None, :]).ravel()
        ys = np.floor(top[:, None] + r_pos[None, :] * s[:, None]).astype(np.intp)  # (N, rows*k)
        xs = np.floor(columns[:, None] + c_pos[None, :] * s[:, None]).astype(np.intp)
        # Samples outside the image read the extra row or column of a padded index image,
        # which holds the all-zero color row of the tables.
        padded = np.full((h + 1, w + 1), self._outside, np.uint16)
        padded[:h, :w] = idx
        ys = np.where((ys >= 0) & (ys < h), ys, h) * (w + 1)
        xs = np.where((xs >= 0) & (xs < w), xs, w)
        lin = ys[:, :, None] + xs[:, None, :]  # (N, rows*k, wide*k)
        cell = np.take(padded.reshape(-1), lin)  # (N, rows*k, wide*k) uint16 colors
        offset = self._model_offset[models][:, None, None]
        mt = self.margin_top
        # e on the map's bands (and, with spill_expected=False, on the margin rows above).
        first = mt if self.spill_expected else 0  # the first grid row where e is gathered
        region = np.repeat(self._row_region[models, first:], k, axis=1)  # (N, rows*k)
        region_offset = (models[:, None] * MAX_REGIONS + region) * self._n_rows
        body = np.add(cell[:, first * k :], region_offset[:, :, None], dtype=np.intp)
        expected = np.take(self._regions_mm, body)
        n = len(models)
        scale = 1.0 / (REGION_MAX * k * k)
        e = _block_sums(expected, k)  # (N, rows - first, wide)
        e = e[:, mt - first :].astype(np.float32) * scale
        shape = self._shape[models]
        rows_cov = np.stack(
            [np.einsum("nrc,nrc->nr", shape, e[:, :, o - lo : o - lo + cols]) for o in shifts]
        )  # (shifts, N, bands)
        cov = rows_cov.sum(axis=2) / self._shape_sum[models]
        if self.region_floor > 0:
            # Every large region must be there: a stranger who shares a user's trousers and
            # hair but not the shirt covers most of the map, yet none of the shirt's bands.
            per_region = np.einsum("snr,nrk->snk", rows_cov, self._band_onehot[models])
            per_region /= self._region_mass[models]
            per_region = np.where(self._region_required[models], per_region, np.inf)
            rejected = per_region.min(axis=2) < self.region_floor  # (shifts, N)
        else:
            rejected = np.zeros(cov.shape, bool)
        # Spill and the colors above are only worth gathering where some shift passed the
        # region floor (about a third of the candidates); elsewhere they stay NaN.
        live = np.flatnonzero(~rejected.all(axis=0))
        spill = np.full(cov.shape, np.nan)
        total = np.full(cov.shape, -np.inf)
        if live.size:
            lm = models[live]
            if self.spill_expected:
                # f is only needed above the map, and there only the upper half's colors
                # count.
                above_cells = np.add(cell[live, : mt * k], offset[live], dtype=np.intp)
                anyr = np.take(self._upper_mm, above_cells)
            else:
                anyr = np.take(self._any_mm, np.add(cell[live], offset[live], dtype=np.intp))
            f = _block_sums(anyr, k).astype(np.float32) * scale
            el = e[live]
            bg = self._background[lm]
            if self.spill_expected:
                # Beside the map only the colors of the band's own region count as spill (a
                # brown shelf beside the shirt is no sign of a wrong fit); above it, any
                # region's.
                bg_top, bg_bands = bg[:, :mt], bg[:, mt:]
                spill_l = (
                    np.stack(
                        [
                            np.einsum("nrc,nrc->n", bg_top, f[:, :mt, o - lo : o - lo + cols])
                            + np.einsum("nrc,nrc->n", bg_bands, el[:, :, o - lo : o - lo + cols])
                            for o in shifts
                        ]
                    )
                    / self._background_sum[lm]
                )
            else:
                spill_l = (
                    np.stack(
                        [
                            np.einsum("nrc,nrc->n", bg, f[:, :, o - lo : o - lo + cols])
                            for o in shifts
                        ]
                    )
                    / self._background_sum[lm]
                )
            total_l = cov[:, live] - self.spill_weight * spill_l  # (shifts, live)
            if self.top_weight:
                top_mask = self._top[lm, :mt]
                above = (
                    np.stack(
                        [
                            np.einsum("nrc,nrc->n", top_mask, f[:, :mt, o - lo : o - lo + cols])
                            for o in shifts
                        ]
                    )
                    / self._top_sum[lm]
                )
                total_l -= self.top_weight * above
            spill[:, live] = spill_l
            total[:, live] = total_l
        total = np.where(rejected, -np.inf, total)
        best = np.argmax(total, axis=0)
        pick = (best, np.arange(n))
        score = np.where(run_len >= self.min_height, total[pick], -np.inf)
        column = columns + shifts[best] * s
        return Candidates(models, column, top, height, score, cov[pick], spill[pick], runs)

    # -- whole frame ---------------------------------------------------------------------
    def candidates(self, frame: np.ndarray) -> tuple[Candidates, np.ndarray]:
        """All scored candidates of a frame, and the frame's (H, W) uint16 color indices."""
        check_frame(frame)
        idx = color_index(frame)
        models, columns = self.candidate_columns(self.column_profiles(idx))
        if models.size == 0:
            none = np.zeros(0)
            empty = Candidates(
                models, none, none, none, none, none, none, np.zeros((0, 2), np.intp)
            )
            return empty, idx
        runs, owner = self.figure_runs(self.figure_profiles(idx, models, columns))
        return self.score(idx, models[owner], columns[owner], runs), idx

    def detect(self, frame: np.ndarray, camera: GroundCamera | None = None) -> list[Detection]:
        """The best posture of every trained person in `frame`.

        Args:
            frame: (H, W, 3) uint8 RGB.
            camera: the frame's floor geometry; with it, a placement whose figure is not as
                tall in metres as its model's (`height_tolerance`) is rejected.
        Returns:
            Detections sorted by column, left to right; no bearing, distance or track id.
        """
        cands, idx = self.candidates(frame)
        return self.select(cands, idx, camera)

    def figure_height(self, cands: Candidates, i: int, camera: GroundCamera) -> float | None:
        """Height in metres of candidate `i`'s figure, its feet on the floor; None when the
        feet row is above the horizon."""
        column = float(cands.column[i])
        feet = camera.range_bearing(column, float(cands.top[i] + cands.height[i]))
        if feet is None:
            return None
        return camera.height_at(column, float(cands.top[i]), feet[0])

    def _tall_enough(
        self, cands: Candidates, good: np.ndarray, camera: GroundCamera | None
    ) -> np.ndarray:
        """The candidates of `good` whose figure height agrees with their model's."""
        if camera is None or self.height_tolerance is None:
            return good
        keep = []
        for i in good.tolist():
            expected = self.models[int(cands.model[i])].figure_height
            height = self.figure_height(cands, i, camera) if expected else None
            if (
                height is None
                or expected is None
                or abs(height / expected - 1.0) <= self.height_tolerance
            ):
                keep.append(i)
        return np.array(keep, np.intp)

    def select(
        self, cands: Candidates, idx: np.ndarray, camera: GroundCamera | None = None
    ) -> list[Detection]:
        """Check figure heights and color proportions, suppress overlapping candidates and
        keep those above the threshold (steps 7-9)."""
        # A candidate is only ever suppressed by a better one, so the ones below the threshold
        # can be dropped before the suppression without changing the result.
        good = np.flatnonzero(cands.score >= self.threshold)
        good = self._tall_enough(cands, good, camera)
        good = good[np.argsort(-cands.score[good], kind="stable")]
        boxes = np.array([self._box(cands, i) for i in good.tolist()]).reshape(-1, 4)
        overlapping = _overlaps(boxes) > self.overlap
        model = cands.model[good]
        # A placement overlapping a better one of its own model is that one's worse fit.
        same = overlapping & (model[:, None] == model[None, :])
        first = ~np.tril(same, k=-1).any(axis=1)
        good, boxes, model = good[first], boxes[first], model[first]
        overlapping = overlapping[np.ix_(first, first)]
        composition = np.ones(len(cands.score))
        unchecked_rival = np.zeros(len(good), bool)
        if self.composition_weight > 0 and good.size > 1:
            # Proportions only rank one user's postures competing for one person (what the
            # score cannot tell apart); elsewhere the rank changes nothing worth the cost.
            user = self._user_of_model[model]
            rivals = overlapping & (user[:, None] == user[None, :])
            np.fill_diagonal(rivals, False)
            # Only near ties are worth the check: a rival more than `composition_margin` below
            # the best of its group loses as it would anyway (it is ranked as if its colors
            # agreed not at all, and reported unchecked).
            score = cands.score[good]
            best = np.where(rivals, score[None, :], -np.inf).max(axis=1)
            near = rivals.any(axis=1) & (score >= np.maximum(best, score) - self.composition_margin)
            unchecked_rival = rivals.any(axis=1) & ~near
            composition[good[near]] = self.compositions(idx, cands, good[near])
        rank = cands.score[good] - self.composition_weight * (1.0 - composition[good])
        rank[unchecked_rival] -= self.composition_weight  # ranked as if no color agreed
        kept: list[int] = []  # positions in `good`
        for pos in np.argsort(-rank, kind="stable").tolist():
            if not any(overlapping[pos, other] for other in kept):
                kept.append(pos)
        chosen = good[kept] if kept else np.zeros(0, np.intp)
        extents = self.region_extents(idx, cands, chosen)
        out = []
        for i, box, regions in zip(chosen.tolist(), boxes[kept], extents, strict=True):
            mod = self.models[int(cands.model[i])]
            out.append(
                Detection(
                    user=mod.user,
                    posture=mod.posture,
                    score=float(cands.score[i]),
                    composition=float(composition[i]),
                    box=tuple(round(v) for v in box),
                    column=float(cands.column[i]),
                    feet_row=float(cands.top[i] + cands.height[i]),
                    regions=regions,
                )
            )
        return sorted(out, key=lambda d: d.column)

    def composition(self, idx: np.ndarray, cands: Candidates, i: int) -> float:
        """Bhattacharyya coefficient between the color proportions of candidate `i`'s figure
        and its model's mixture weights, band by band (step 8); 1 when they agree."""
        return float(self.compositions(idx, cands, np.array([i], np.intp))[0])

    def compositions(self, idx: np.ndarray, cands: Candidates, which: np.ndarray) -> np.ndarray:
        """`composition` of the candidates `which`, batched: (len(which),) float64."""
        n = len(which)
        if n == 0:
            return np.zeros(0)
        mix = self._mix
        parts = [mix.blocks[int(cands.model[i])] for i in which]
        sizes = np.array([len(p[0]) for p in parts])
        owner = np.repeat(np.arange(n), sizes)
        band = np.concatenate([p[0] for p in parts])
        row = np.concatenate([p[1] for p in parts])
        col = np.concatenate([p[2] for p in parts])
        weight = np.concatenate([p[3] for p in parts])
        scale = (cands.height[which] / N_BANDS)[owner]
        ys = np.floor(cands.top[which][owner] + row * scale).astype(np.intp)
        xs = np.floor(cands.column[which][owner] + col * scale).astype(np.intp)
        h, w = idx.shape
        inside = (ys >= 0) & (ys < h) & (xs >= 0) & (xs < w)
        owner, band, weight = owner[inside], band[inside], weight[inside]
        mixture = cands.model[which][owner] * N_BANDS + band  # row of the stacked mixtures
        rgb = centres()[idx[ys[inside], xs[inside]]]  # (S, 3)
        z = (rgb[:, None, :] - mix.means[mixture]) * mix.inv_sigma[mixture]
        d2 = np.einsum("skc,skc->sk", z, z)
        d2 = np.where(mix.used[mixture], d2, np.inf)
        # Posterior responsibilities: components of one color fitted twice share its pixels as
        # they shared the training pixels.
        log_p = mix.log_weight_norm[mixture] - 0.5 * d2
        log_p -= log_p.max(axis=1, keepdims=True)
        resp = np.exp(log_p)
        resp /= resp.sum(axis=1, keepdims=True)
        # Only the pixels some component explains: a pixel of another color (the background
        # where the figure is narrower than the map) is coverage's business, not proportion's.
        explained = weight * (d2.min(axis=1) <= self.composition_cutoff)
        resp *= explained[:, None]
        k = mix.weights.shape[1]
        cell = owner * N_BANDS + band  # (candidate, band)
        shares = np.bincount(
            (cell[:, None] * k + np.arange(k)).ravel(),
            weights=resp.ravel(),
            minlength=n * N_BANDS * k,
        ).reshape(n * N_BANDS, k)
        mass = np.bincount(cell, weights=explained, minlength=n * N_BANDS)
        rows = (cands.model[which][:, None] * N_BANDS + np.arange(N_BANDS)).ravel()
        with np.errstate(invalid="ignore", divide="ignore"):
            bc = np.sqrt(mix.weights[rows] * shares / mass[:, None]).sum(axis=1)
        bc = np.where(mass > 0, bc, 0.0).reshape(n, N_BANDS)
        mass = mass.reshape(n, N_BANDS)
        total = mass.sum(axis=1)
        return np.where(total > 0, (bc * mass).sum(axis=1) / np.maximum(total, 1e-12), 0.0)

    def _box(self, cands: Candidates, i: int) -> tuple[float, float, float, float]:
        s = cands.height[i] / N_BANDS
        lo, hi = self._box_cols[int(cands.model[i])]
        x = float(cands.column[i])
        top = float(cands.top[i])
        return x + lo * s, top, x + hi * s, top + float(cands.height[i])

    def region_extents(
        self, idx: np.ndarray, cands: Candidates, which: np.ndarray
    ) -> list[tuple[tuple[int, int] | None, ...]]:
        """Each region's rows (top, bottom exclusive) inside the run of each candidate of
        `which`, from the per-region row sums in its 16-pixel column (None where a region is
        not seen); batched over the candidates."""
        if which.size == 0:
            return []
        runs = cands.run[which]
        lo, hi = int(runs[:, 0].min()), int(runs[:, 1].max())  # the rows of any run
        columns = np.rint(cands.column[which]).astype(np.intp)
        cols = self._column(idx.shape[1], columns)
        cell = np.take(idx[lo:hi], cols, axis=1).astype(np.intp)  # (R, K, 16)
        cell *= len(self.models)
        cell += cands.model[which][None, :, None]
        vals = np.take(self._regions8, cell).view(np.uint8).reshape(*cell.shape, 8)
        sums = _sum_by_halving(vals, axis=2, dtype=np.uint16)[:, :, :MAX_REGIONS]  # (R, K, 6)
        prof = sums * (1.0 / (REGION_MAX * cols.shape[1]))
        rows = np.arange(lo, hi)[:, None]
        inside = (rows >= runs[:, 0]) & (rows < runs[:, 1])  # (R, K)
        seen = (prof > self.fill) & inside[:, :, None]  # (R, K, 6)
        any_row = seen.any(axis=0)
        first = lo + seen.argmax(axis=0)
        last = hi - seen[::-1].argmax(axis=0)
        out = []
        for k, i in enumerate(which.tolist()):
            n = self.models[int(cands.model[i])].n_regions
            out.append(
                tuple(
                    (int(first[k, r]), int(last[k, r])) if any_row[k, r] else None for r in range(n)
                )
            )
        return out


@dataclass(frozen=True)
class _Mixtures:
    """All models' band mixtures stacked (row m * 32 + band), and each model's figure blocks
    (p_shape >= 0.5) as sample points, for the composition check (step 8).

    Attributes:
        blocks: per model, (band, row, col, weight) arrays: each sampled block's band, its
            centre in block units from the figure's top and body axis, and its p_shape.  One
            sample per block, every other block.
        weights, means, inv_sigma, used, log_weight_norm: (M * 32, K[, 3]).
    """

    blocks: list[tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]]
    weights: np.ndarray
    means: np.ndarray
    inv_sigma: np.ndarray
    used: np.ndarray
    log_weight_norm: np.ndarray

    @classmethod
    def of(cls, models: Sequence[PostureModel], grid_cols: int) -> _Mixtures:
        k = max(mod.band_weights.shape[1] for mod in models)
        rows = len(models) * N_BANDS
        weights = np.zeros((rows, k))
        means = np.zeros((rows, k, 3))
        sigmas = np.ones((rows, k, 3))
        blocks = []
        for m, mod in enumerate(models):
            kk = mod.band_weights.shape[1]
            weights[m * N_BANDS : (m + 1) * N_BANDS, :kk] = mod.band_weights
            means[m * N_BANDS : (m + 1) * N_BANDS, :kk] = mod.band_means
            sigmas[m * N_BANDS : (m + 1) * N_BANDS, :kk] = mod.band_sigmas
            shape = mod.shape_map
            # The same placement as the scoring grid: the map centred in `grid_cols` columns.
            c0 = (grid_cols - shape.shape[1]) // 2 - grid_cols / 2.0
            # Every other block, as on a checkerboard: proportions need no more, and the
            # check costs in proportion to its samples.
            checker = np.indices(shape.shape).sum(axis=0) % 2 == 0
            band, col = np.nonzero((shape >= 0.5) & checker)
            blocks.append(
                (
                    band.astype(np.intp),
                    band + 0.5,
                    col + c0 + 0.5,
                    shape[band, col].astype(np.float64),
                )
            )
        used = weights > 0
        sigmas = np.where(used[:, :, None], sigmas, 1.0)
        with np.errstate(divide="ignore"):
            log_weight_norm = np.where(
                used, np.log(np.where(used, weights, 1.0)) - np.log(sigmas).sum(axis=2), -np.inf
            )
        return cls(blocks, weights, means, 1.0 / sigmas, used, log_weight_norm)


_NIBBLE = 31  # the largest 5-bit value: a probability of 1 in the halves' fields
_LOWER_SHIFT = 12  # bit of `_rows_flat` where the lower half's field starts
_UPPER_SHIFT = 21


def _sum_by_halving(a: np.ndarray, axis: int, dtype: type | None = None) -> np.ndarray:
    """`a.sum(axis=axis, dtype=dtype)` (in `a`'s dtype by default) for a short axis, by adding
    neighbours in turn: numpy's reduction over a short axis is more than twice as slow, and
    adding neighbours is faster than adding the two halves."""
    lead = (slice(None),) * (axis % a.ndim)
    while a.shape[axis] > 1:
        pairs = a.shape[axis] // 2 * 2
        odd = a[(*lead, slice(pairs, None))]
        a = np.add(a[(*lead, slice(0, pairs, 2))], a[(*lead, slice(1, pairs, 2))], dtype=dtype)
        if odd.size:
            a[(*lead, slice(0, 1))] += odd
    last: tuple[slice | int, ...] = (*lead, 0)
    out = a[last]
    return out if dtype is None else out.astype(dtype, copy=False)


def _block_sums(a: np.ndarray, k: int) -> np.ndarray:
    """Sums of k x k blocks over the last two axes of (N, R*k, C*k) uint8; (N, R, C) uint16."""
    if k == 1:
        return a.astype(np.uint16)
    out = a[:, 0::k].astype(np.uint16)
    for i in range(1, k):
        out += a[:, i::k]
    acc = out[:, :, 0::k].copy()
    for j in range(1, k):
        acc += out[:, :, j::k]
    return acc


def _overlaps(boxes: np.ndarray) -> np.ndarray:
    """Intersection over the smaller box's area of every pair of (N, 4) boxes: (N, N)."""
    x0, y0, x1, y1 = (boxes[:, i] for i in range(4))
    iw = np.minimum(x1[:, None], x1[None, :]) - np.maximum(x0[:, None], x0[None, :])
    ih = np.minimum(y1[:, None], y1[None, :]) - np.maximum(y0[:, None], y0[None, :])
    area = (x1 - x0) * (y1 - y0)
    smaller = np.maximum(np.minimum(area[:, None], area[None, :]), 1e-9)
    return np.where((iw > 0) & (ih > 0), iw * ih / smaller, 0.0)
