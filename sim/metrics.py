"""The paper's per-run metrics, measured while the world steps (MISSION.md §5).

Two reporters watch every run, whatever the script:

- ``CoverageReporter`` keeps, for each cell of a coarse grid, the time a robot
  first entered it. That one array answers both "explored area" (visited free
  cells over free cells) and "incremental coverage" (the share of the free
  area first visited in each time window), and it is exact at every step,
  where the sampled trajectories could skip cells.
- ``NeighbourReporter`` samples the mean distance to, and the mean number of,
  the neighbours each robot has within communication range.

The functions below them are pure, so tests can check them on hand-made grids
and trajectories with known answers.
"""
from __future__ import annotations

import math

import numpy as np

NORMALISING_TIME_S = 3.33 * 3600       # the paper's longest hierarchical mission and its time limit


def free_blocks(obstacles: np.ndarray, k: int) -> np.ndarray:
    """Blocks of k x k arena cells that hold at least one free cell (rows and columns that
    do not fill a whole block are left out)."""
    rows, cols = obstacles.shape
    free = ~obstacles[:rows - rows % k, :cols - cols % k]
    return free.reshape(rows // k, k, cols // k, k).any(axis=(1, 3))


def explored_fraction(first_visit_s: np.ndarray, free: np.ndarray) -> float:
    """Visited free cells over free cells."""
    total = int(free.sum())
    return float((np.isfinite(first_visit_s) & free).sum() / total) if total else 0.0


def coverage_increments(first_visit_s: np.ndarray, free: np.ndarray, window_s: float, end_s: float) -> list[float]:
    """The share of the free area first visited in each window [k w, (k+1) w) up to ``end_s``;
    the values add up to the explored fraction."""
    if window_s <= 0:
        raise ValueError("the coverage window must be positive")
    total = int(free.sum())
    n_windows = max(1, int(math.ceil(end_s / window_s)))
    times = first_visit_s[free & np.isfinite(first_visit_s)]
    counts = np.bincount(np.minimum((times // window_s).astype(int), n_windows - 1), minlength=n_windows)
    return [float(c / total) if total else 0.0 for c in counts]


def neighbour_stats(positions: np.ndarray, range_m: float) -> tuple[float | None, float]:
    """For one instant: the mean distance between robots within ``range_m`` of each other
    (None when no robot has a neighbour) and the mean number of neighbours per robot."""
    n = len(positions)
    if n < 2:
        return None, 0.0
    d = np.hypot(*(positions[:, None, :] - positions[None, :, :]).transpose(2, 0, 1))
    close = (d <= range_m) & ~np.eye(n, dtype=bool)
    pairs = int(close.sum())
    return (float(d[close].mean()) if pairs else None), pairs / n


def normalised_time(time_s: float) -> float:
    """Mission time as a fraction of 3.33 h, the paper's unit."""
    return time_s / NORMALISING_TIME_S


PAPER_CELL_M = 1.0        # the paper's grid: 520 to 640 free cells at 30 m, as its tables' fractions imply
PAPER_FOOTPRINT_M = 1.0   # a robot covers the cells whose centres come within one cell of it
FINE_CELL_M = 0.5
MOVED_M = 0.01            # a robot's footprint is placed again once it has moved this far


class CoverageReporter:
    """Reporter: the first time a robot covered each cell of a ``cell_m`` grid.

    With ``footprint_m = 0`` a robot covers the cell its centre is in; with a footprint, every
    cell whose centre lies within ``footprint_m`` of it. The paper's explored area is the
    second on 1 m cells with a 1 m footprint (``paper``): re-scoring our trajectories that way
    gives its Table 4 values within a few per cent, where 0.5 m cells and the centre alone
    (``fine``, kept as ``explored_area_fine``) give about a third of them."""

    few_robots = 32     # up to this many robots, cells are placed by a Python loop (same result)

    def __init__(self, world, cell_m: float = FINE_CELL_M, footprint_m: float = 0.0):
        self.k = max(1, int(round(cell_m / world.arena.cell_m)))
        self.block_m = self.k * world.arena.cell_m
        self.free = free_blocks(world.arena.grid, self.k)
        self.first_visit_s = np.full(self.free.shape, np.inf)
        self.footprint_m = footprint_m
        reach = int(math.ceil(footprint_m / self.block_m))      # cells around the robot's own, each way
        span = np.arange(-reach, reach + 1)
        self._offsets = np.array([(dx, dy) for dy in span for dx in span])      # [K, 2]
        self._placed: np.ndarray | list | None = None   # where each robot last covered cells
        self._offset_list = self._offsets.tolist()
        self._covered: set[int] = set()            # cells holding a time (the loop's shortcut)

    @classmethod
    def paper(cls, world) -> "CoverageReporter":
        return cls(world, PAPER_CELL_M, PAPER_FOOTPRINT_M)

    def record(self, world) -> None:
        if self.footprint_m > 0:
            self._record_footprint(world)
            return
        rows, cols = self.first_visit_s.shape
        if len(world.poses) <= self.few_robots:  # then a Python loop is cheaper than numpy's calls
            # times only grow: a cell entered before keeps its time, so only new cells are written
            first, t, block, covered = self.first_visit_s, world.time_s, self.block_m, self._covered
            for x, y in world.poses[:, :2].tolist():
                ix, iy = min(max(int(x / block), 0), cols - 1), min(max(int(y / block), 0), rows - 1)
                at = iy * cols + ix
                if at not in covered:
                    covered.add(at)
                    first[iy, ix] = t
            return
        cells = (world.poses[:, :2] / self.block_m).astype(np.int64)
        ix = np.minimum(np.maximum(cells[:, 0], 0), cols - 1)   # np.clip's wrapper costs more than this
        iy = np.minimum(np.maximum(cells[:, 1], 0), rows - 1)
        flat = self.first_visit_s.reshape(-1)
        at = iy * cols + ix
        flat[at] = np.minimum(flat[at], world.time_s)

    def _record_footprint(self, world) -> None:
        """Robots that moved more than MOVED_M since they last covered cells (a parked robot
        covers nothing new: its cells hold earlier times already)."""
        rows, cols = self.first_visit_s.shape
        xy = world.poses[:, :2]
        if len(xy) <= self.few_robots:     # then a Python loop is cheaper than numpy's calls
            if self._placed is None or len(self._placed) != len(xy):
                self._placed = [(math.inf, math.inf)] * len(xy)    # a list: read one by one
            self._record_footprint_few(world.time_s, xy.tolist(), rows, cols)
            return
        if self._placed is None or len(self._placed) != len(xy):
            self._placed = np.full((len(xy), 2), np.inf)
        moved = ((xy - self._placed) ** 2).sum(axis=1) > MOVED_M ** 2
        if not moved.any():
            return
        self._placed[moved] = xy[moved]
        xy = xy[moved] / self.block_m                                    # in cells
        cells = np.floor(xy).astype(np.int64)[:, None, :] + self._offsets[None, :, :]   # [N, K, 2]
        centres = cells + 0.5
        near = ((centres - xy[:, None, :]) ** 2).sum(axis=2) <= (self.footprint_m / self.block_m) ** 2
        inside = near & (cells[:, :, 0] >= 0) & (cells[:, :, 0] < cols) & (cells[:, :, 1] >= 0) & (cells[:, :, 1] < rows)
        at = (cells[:, :, 1] * cols + cells[:, :, 0])[inside]
        flat = self.first_visit_s.reshape(-1)
        flat[at] = np.minimum(flat[at], world.time_s)

    def _record_footprint_few(self, t: float, xy: list, rows: int, cols: int) -> None:
        """``_record_footprint``'s arithmetic one robot at a time. Times only grow, so a cell
        holding a time already keeps it: only cells never covered are tested."""
        placed, first = self._placed, self.first_visit_s.reshape(-1)
        block, reach2 = self.block_m, (self.footprint_m / self.block_m) ** 2
        moved2, offsets = MOVED_M ** 2, self._offset_list
        covered = self._covered
        for k, (x, y) in enumerate(xy):
            px, py = placed[k]
            dx, dy = x - px, y - py
            if not dx * dx + dy * dy > moved2:
                continue
            placed[k] = (x, y)
            fx, fy = x / block, y / block
            ix, iy = math.floor(fx), math.floor(fy)
            for ox, oy in offsets:
                cx, cy = ix + ox, iy + oy
                at = cy * cols + cx
                if at in covered or not (0 <= cx < cols and 0 <= cy < rows):
                    continue
                ex, ey = (cx + 0.5) - fx, (cy + 0.5) - fy
                if ex * ex + ey * ey <= reach2:
                    covered.add(at)
                    first[at] = t

    def explored(self) -> float:
        return explored_fraction(self.first_visit_s, self.free)

    def metrics(self, end_s: float, window_s: float) -> dict:
        return {"explored_area": round(self.explored(), 4), "coverage_window_s": window_s,
                "coverage_increments": [round(v, 5) for v in
                                        coverage_increments(self.first_visit_s, self.free, window_s, end_s)]}


class NeighbourReporter:
    """Reporter: neighbour distance and count, sampled every ``every_s`` simulated seconds."""

    def __init__(self, world, every_s: float = 1.0):
        self.range_m = world.scenario.comm_range_m
        self.every = max(1, int(round(every_s * world.scenario.step_hz)))
        self.distances: list[float] = []
        self.counts: list[float] = []

    def record(self, world) -> None:
        if world.steps % self.every:
            return
        distance, count = neighbour_stats(world.poses[:, :2], self.range_m)
        if distance is not None:
            self.distances.append(distance)
        self.counts.append(count)

    def metrics(self) -> dict:
        return {"mean_neighbour_distance_m": round(float(np.mean(self.distances)), 3) if self.distances else None,
                "mean_neighbour_count": round(float(np.mean(self.counts)), 3) if self.counts else 0.0}
