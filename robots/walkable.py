"""Where people can walk: an occupancy grid of the static world and A* paths through it.

People are posed kinematically, so without this they would walk through walls.  The grid
marks walls, boxes, cylinders and target posts, grown by a person's clearance; `plan` finds
an 8-connected A* path and prunes it to the few waypoints a person walks between.
"""

from __future__ import annotations

import heapq
import math
from collections.abc import Sequence

import cv2
import numpy as np

from .specs import Point, WorldSpec

RESOLUTION = 0.1  # m per cell
CLEARANCE = 0.2  # m kept between a person's centre line and an obstacle
GREED = 1.5  # weighted A*: paths within 1.5x of the shortest, found with far fewer expansions


class WalkableGrid:
    """`free[row, col]` is True where a person's centre may be; row = y, col = x."""

    def __init__(
        self, spec: WorldSpec, resolution: float = RESOLUTION, clearance: float = CLEARANCE
    ) -> None:
        self.resolution = resolution
        xmin, ymin, xmax, ymax = spec.bounds
        self.origin = (xmin, ymin)
        self.cols = max(1, math.ceil((xmax - xmin) / resolution))
        self.rows = max(1, math.ceil((ymax - ymin) / resolution))
        blocked = np.zeros((self.rows, self.cols), dtype=np.uint8)
        for wall in spec.walls:
            (x0, y0), (x1, y1) = wall.start, wall.end
            length = math.hypot(x1 - x0, y1 - y0)
            self._rectangle(
                blocked,
                ((x0 + x1) / 2, (y0 + y1) / 2),
                length / 2 + wall.thickness / 2 + clearance,
                wall.thickness / 2 + clearance,
                math.atan2(y1 - y0, x1 - x0),
            )
        for box in spec.boxes:
            self._rectangle(
                blocked,
                box.center,
                box.size[0] / 2 + clearance,
                box.size[1] / 2 + clearance,
                box.yaw,
            )
        for cyl in spec.cylinders:
            self._circle(blocked, cyl.center, cyl.radius + clearance)
        for target in spec.targets:
            self._circle(blocked, target.position, target.radius * math.sqrt(2) + clearance)
        self.free = blocked == 0
        self._flat_free: list[bool] = self.free.ravel().tolist()

    # ------------------------------------------------------------------ drawing

    def _cell_xy(self, p: Point) -> tuple[float, float]:
        return (
            (p[0] - self.origin[0]) / self.resolution - 0.5,
            (p[1] - self.origin[1]) / self.resolution - 0.5,
        )

    def _rectangle(
        self, image: np.ndarray, centre: Point, half_x: float, half_y: float, yaw: float
    ) -> None:
        c, s = math.cos(yaw), math.sin(yaw)
        corners = [
            (centre[0] + c * dx - s * dy, centre[1] + s * dx + c * dy)
            for dx, dy in (
                (-half_x, -half_y),
                (half_x, -half_y),
                (half_x, half_y),
                (-half_x, half_y),
            )
        ]
        points = np.array([self._cell_xy(p) for p in corners]) * 16
        cv2.fillConvexPoly(image, np.round(points).astype(np.int32), 1, cv2.LINE_8, shift=4)

    def _circle(self, image: np.ndarray, centre: Point, radius: float) -> None:
        cx, cy = self._cell_xy(centre)
        cv2.circle(
            image,
            (round(cx * 16), round(cy * 16)),
            round(radius / self.resolution * 16),
            1,
            -1,
            cv2.LINE_8,
            shift=4,
        )

    # ------------------------------------------------------------------ queries

    def cell(self, p: Point) -> tuple[int, int]:
        col = math.floor((p[0] - self.origin[0]) / self.resolution)
        row = math.floor((p[1] - self.origin[1]) / self.resolution)
        return min(max(row, 0), self.rows - 1), min(max(col, 0), self.cols - 1)

    def centre(self, cell: tuple[int, int]) -> Point:
        row, col = cell
        return (
            self.origin[0] + (col + 0.5) * self.resolution,
            self.origin[1] + (row + 0.5) * self.resolution,
        )

    def is_free(self, p: Point) -> bool:
        row, col = self.cell(p)
        return bool(self.free[row, col])

    def line_is_free(self, a: Point, b: Point) -> bool:
        """True when every point of the segment a-b (sampled at half a cell) is walkable."""
        return bool(self.lines_are_free(a, [b])[0])

    def lines_are_free(self, a: Point, ends: Sequence[Point]) -> np.ndarray:
        """`line_is_free(a, b)` for every b of `ends` at once (a bool per end): a route's
        look-ahead tries dozens of lines per control tick, and one numpy pass over all of
        them costs what one line alone did.  Each line is sampled as `np.linspace(0, 1,
        steps + 1)` would sample it, the shorter ones padded with their own end point."""
        b = np.asarray(ends, dtype=float).reshape(-1, 2)
        if not len(b):
            return np.zeros(0, dtype=bool)
        dx, dy = b[:, 0] - a[0], b[:, 1] - a[1]
        steps = np.maximum(1, np.ceil(np.hypot(dx, dy) / (self.resolution / 2))).astype(np.int64)
        index = np.arange(int(steps.max()) + 1)
        # linspace's samples, i * (1 / steps), ending on 1.0 exactly; past a line's own end
        # its end point again.
        t = np.where(index < steps[:, None], index * (1.0 / steps)[:, None], 1.0)
        cols = np.floor((a[0] + dx[:, None] * t - self.origin[0]) / self.resolution)
        rows = np.floor((a[1] + dy[:, None] * t - self.origin[1]) / self.resolution)
        cols = np.clip(cols.astype(np.int64), 0, self.cols - 1)
        rows = np.clip(rows.astype(np.int64), 0, self.rows - 1)
        return self.free[rows, cols].all(axis=1)

    def nearest_free(self, cell: tuple[int, int], limit: int = 20) -> tuple[int, int] | None:
        """The free cell nearest `cell` within `limit` cells (Chebyshev rings)."""
        row, col = cell
        if self.free[row, col]:
            return cell
        best: tuple[float, tuple[int, int]] | None = None
        for ring in range(1, limit + 1):
            r0, r1 = max(row - ring, 0), min(row + ring, self.rows - 1)
            c0, c1 = max(col - ring, 0), min(col + ring, self.cols - 1)
            window = self.free[r0 : r1 + 1, c0 : c1 + 1]
            if window.any():
                for r, c in zip(*np.nonzero(window), strict=True):
                    d = math.hypot(r0 + r - row, c0 + c - col)
                    if best is None or d < best[0]:
                        best = (d, (int(r0 + r), int(c0 + c)))
                return best[1] if best else None
        return None

    def plan(self, start: Point, goal: Point) -> list[Point] | None:
        """Waypoints from `start` to `goal` (the last one is `goal` itself when it is free),
        or None when there is no walkable way."""
        if self.line_is_free(start, goal):
            return [goal]
        s = self.nearest_free(self.cell(start))
        g = self.nearest_free(self.cell(goal))
        if s is None or g is None:
            return None
        cells = self._astar(s, g)
        if cells is None:
            return None
        points = [self.centre(c) for c in cells]
        if self.is_free(goal):
            points[-1] = goal
        return self._prune(start, points)

    def _astar(self, start: tuple[int, int], goal: tuple[int, int]) -> list[tuple[int, int]] | None:
        """8-connected A* (no corner cutting) on flat cell indices, octile heuristic."""
        cols = self.cols
        free = self._flat_free
        s = start[0] * cols + start[1]
        g = goal[0] * cols + goal[1]
        gr, gc = goal
        diagonal = math.sqrt(2.0)
        corner = diagonal - 2.0
        best = {s: 0.0}
        parent: dict[int, int] = {}
        frontier = [(0.0, 0.0, s)]
        straight = ((-cols, 0), (cols, 0), (-1, -1), (1, 1))  # (offset, column change)
        diagonals = (
            (-cols - 1, -cols, -1),
            (-cols + 1, -cols, 1),
            (cols - 1, cols, -1),
            (cols + 1, cols, 1),
        )
        push, pop = heapq.heappush, heapq.heappop
        while frontier:
            _, cost, cell = pop(frontier)
            if cell == g:
                path = [cell]
                while cell in parent:
                    cell = parent[cell]
                    path.append(cell)
                return [divmod(c, cols) for c in reversed(path)]
            if cost > best[cell]:
                continue
            col = cell % cols
            candidates = []
            for offset, dc in straight:
                if (dc < 0 and col == 0) or (dc > 0 and col == cols - 1):
                    continue
                candidates.append((cell + offset, 1.0))
            for offset, vertical, dc in diagonals:
                if (dc < 0 and col == 0) or (dc > 0 and col == cols - 1):
                    continue
                n = cell + offset
                if 0 <= n < len(free) and free[cell + vertical] and free[cell + dc]:
                    candidates.append((n, diagonal))
            for n, step in candidates:
                if not (0 <= n < len(free)) or not free[n]:
                    continue
                new = cost + step
                if new < best.get(n, math.inf):
                    best[n] = new
                    parent[n] = cell
                    dr, dcol = abs(n // cols - gr), abs(n % cols - gc)
                    estimate = dr + dcol + corner * min(dr, dcol)
                    push(frontier, (new + GREED * estimate, new, n))
        return None

    def _prune(self, start: Point, points: list[Point]) -> list[Point]:
        """Drop waypoints a straight walk can skip: from each kept point, walk on to the last
        one before the straight line first hits an obstacle."""
        kept: list[Point] = []
        here = start
        i = 0
        while i < len(points):
            j = i + self._straight_run(here, points[i + 1 :])
            kept.append(points[j])
            here = points[j]
            i = j + 1
        return kept

    def _straight_run(self, start: Point, points: list[Point], chunk: int = 16) -> int:
        """How many of `points`, in order, a straight walk from `start` reaches before the
        first blocked line (lines tried `chunk` at a time: a long route stops early)."""
        for first in range(0, len(points), chunk):
            free = self.lines_are_free(start, points[first : first + chunk])
            if not free.all():
                return first + int(np.argmin(free))
        return len(points)


_NEIGHBOURS = (
    (-1, 0, 1.0),
    (1, 0, 1.0),
    (0, -1, 1.0),
    (0, 1, 1.0),
    (-1, -1, math.sqrt(2.0)),
    (-1, 1, math.sqrt(2.0)),
    (1, -1, math.sqrt(2.0)),
    (1, 1, math.sqrt(2.0)),
)


class RouteField:
    """The way to one goal from anywhere on a grid: geodesic distances to the goal, and the
    farthest point down their slope that is in a straight line of free cells (a robot's map
    navigation, the wavefront planner of Player/Stage in spirit)."""

    def __init__(self, grid: WalkableGrid, goal: Point) -> None:
        self.grid = grid
        self.goal = goal
        self.distance = self._wavefront(goal)

    def _wavefront(self, goal: Point) -> np.ndarray:
        grid = self.grid
        distance = np.full((grid.rows, grid.cols), np.inf)
        start = grid.nearest_free(grid.cell(goal))
        if start is None:
            return distance
        distance[start] = 0.0
        free = grid.free
        padded = np.full((grid.rows + 2, grid.cols + 2), np.inf)
        for _ in range(grid.rows * grid.cols):
            padded[1:-1, 1:-1] = distance
            best = distance.copy()
            for dr, dc, cost in _NEIGHBOURS:
                np.minimum(
                    best,
                    padded[1 + dr : grid.rows + 1 + dr, 1 + dc : grid.cols + 1 + dc]
                    + cost * grid.resolution,
                    out=best,
                )
            best[~free] = np.inf
            best[start] = 0.0
            if np.array_equal(best, distance):
                break
            distance = best
        return distance

    def waypoint(self, start: Point, lookahead: float = 3.0) -> Point | None:
        """Where to head from `start`: the farthest point, at most `lookahead` metres down the
        route, reachable in a straight line of free cells; the goal itself once it is in
        reach; None where the goal cannot be reached."""
        grid = self.grid
        cell = grid.nearest_free(grid.cell(start), limit=8)
        if cell is None or not math.isfinite(self.distance[cell]):
            return None
        chain = [cell]
        for _ in range(round(lookahead / grid.resolution)):
            row, col = chain[-1]
            here = self.distance[row, col]
            best, best_cell = here, None
            for dr, dc, _cost in _NEIGHBOURS:
                r, c = row + dr, col + dc
                if 0 <= r < grid.rows and 0 <= c < grid.cols and self.distance[r, c] < best:
                    best, best_cell = self.distance[r, c], (r, c)
            if best_cell is None:
                break  # at the goal's cell
            chain.append(best_cell)
        if self.distance[chain[-1]] == 0.0 and grid.line_is_free(start, self.goal):
            return self.goal
        points = [grid.centre(cell) for cell in chain[1:]]
        if not points:
            return self.goal
        reachable = np.flatnonzero(grid.lines_are_free(start, points))
        return points[int(reachable[-1])] if reachable.size else points[0]
