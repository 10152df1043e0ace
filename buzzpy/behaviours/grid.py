"""A guide's occupancy grid, built from its lidar and merged with other guides' maps.

Cells hold int8 log-odds: > 0 occupied, < 0 free, 0 unknown (clamped to +-10). A scan
marks the cells along each ray free and the hit cell occupied. ``frontiers`` finds the
known-free cells next to unknown ones, grouped 8-connected (Yamauchi 1997).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

FREE_STEP, OCC_STEP, CLAMP = -1, 3, 10


@dataclass
class OccupancyGrid:
    size_m: float
    cell_m: float = 0.2

    def __post_init__(self) -> None:
        n = int(math.ceil(self.size_m / self.cell_m))
        self.logodds = np.zeros((n, n), dtype=np.int8)
        self.changed = np.zeros((n, n), dtype=bool)   # cells changed since the last map exchange
        self._scratch = np.zeros(n * n, dtype=bool)   # all False between scans
        self._frontiers: tuple[bytes, int, list[np.ndarray]] | None = None   # the last answer, and its map
        # Cells the robot's centre has been in: open for its paths whatever the log-odds say.
        # Walls here are as thick as the cells their surface touches, so a gap the robot
        # drove through can close on the map, and the robot would be shut in (or out of home).
        # Its own: not exchanged with other guides.
        self.visited = np.zeros((n, n), dtype=bool)
        self.visited_cells = 0      # they only grow: their number tells two sets apart

    @property
    def shape(self) -> tuple[int, int]:
        return self.logodds.shape

    def cell(self, x: float, y: float) -> tuple[int, int]:
        n = self.logodds.shape[0]
        return min(max(int(x / self.cell_m), 0), n - 1), min(max(int(y / self.cell_m), 0), n - 1)

    def centre(self, ix: int, iy: int) -> tuple[float, float]:
        return (ix + 0.5) * self.cell_m, (iy + 0.5) * self.cell_m

    def visit(self, cell: tuple[int, int]) -> None:
        ix, iy = cell
        if not self.visited[iy, ix]:
            self.visited[iy, ix] = True
            self.visited_cells += 1

    def free(self) -> np.ndarray:
        return self.logodds < 0

    def occupied(self) -> np.ndarray:
        return self.logodds > 0

    def known(self) -> np.ndarray:
        return self.logodds != 0

    def classes(self) -> bytes:
        """Every cell's class (-1 free, 0 unknown, 1 occupied) as bytes: all that frontiers
        and paths depend on. Two equal answers mean the same map for planning, however
        the log-odds themselves moved."""
        return np.sign(self.logodds).tobytes()

    def integrate_scan(self, x: float, y: float, yaw: float, ranges: np.ndarray, max_m: float) -> None:
        """Update from one 360-degree scan taken at (x, y, yaw); ray 0 ahead, counter-clockwise."""
        n_rays = len(ranges)
        angles = yaw + 2 * math.pi * np.arange(n_rays) / n_rays
        hit = ranges < max_m - 1e-6
        dist = np.minimum(ranges, max_m)
        step = self.cell_m / 2
        k = int(math.ceil(max_m / step))
        ts = step * np.arange(k)
        along = ts[None, :] < dist[:, None] - step                   # [R, K] free samples
        px = x + np.cos(angles)[:, None] * ts[None, :]
        py = y + np.sin(angles)[:, None] * ts[None, :]
        n = self.logodds.shape[0]
        ix = _cells((px / self.cell_m).astype(np.int64), n)
        iy = _cells((py / self.cell_m).astype(np.int64), n)
        hx = _cells(((x + np.cos(angles[hit]) * dist[hit]) / self.cell_m).astype(np.int64), n)
        hy = _cells(((y + np.sin(angles[hit]) * dist[hit]) / self.cell_m).astype(np.int64), n)
        # Only the cells a ray touched change: work on their flat indices, not on the whole
        # grid (600 x 600 cells for a 120 m arena). A cell may come several times; each copy
        # gets the same new value.
        occupied = hy * n + hx
        free = iy[along] * n + ix[along]
        # a hit cell is not also freed: the hits are marked in an all-False scratch grid for a
        # moment, cheaper than searching them (np.isin sorts both arrays)
        hits = self._scratch
        hits[occupied] = True
        free = free[~hits[free]]
        hits[occupied] = False
        flat, changed = self.logodds.reshape(-1), self.changed.reshape(-1)
        for cells, step in ((free, FREE_STEP), (occupied, OCC_STEP)):
            old = flat[cells]
            new = np.clip(old.astype(np.int16) + step, -CLAMP, CLAMP).astype(np.int8)
            changed[cells[new != old]] = True
            flat[cells] = new

    def delta(self) -> tuple[np.ndarray, np.ndarray]:
        """The cells changed since the last call (flat indices, values), for a map exchange."""
        idx = np.flatnonzero(self.changed)
        self.changed[:] = False
        return idx, self.logodds.ravel()[idx].copy()

    def merge(self, idx: np.ndarray, values: np.ndarray) -> None:
        """Merge another guide's cells: confident occupied wins, then free, then unknown."""
        flat = self.logodds.ravel()
        mine = flat[idx]
        merged = np.where((values > 0) | (mine > 0), np.maximum(mine, values),
                          np.where((values < 0) | (mine < 0), np.minimum(mine, values), 0)).astype(np.int8)
        changed = merged != mine
        flat[idx] = merged
        self.changed.ravel()[idx[changed]] = True

    def frontiers(self, min_size: int = 3) -> list[np.ndarray]:
        """Clusters of frontier cells, each an [M, 2] array of (ix, iy), largest first (not to
        be modified: the list is kept, and given again while the map's classes stay the same;
        a guide asks several times a step, and its map's classes rarely change between steps)."""
        classes = self.classes()
        cached = self._frontiers
        if cached is not None and cached[1] == min_size and cached[0] == classes:
            return cached[2]
        found = self._find_frontiers(min_size)
        self._frontiers = (classes, min_size, found)
        return found

    def _find_frontiers(self, min_size: int) -> list[np.ndarray]:
        free = self.free()
        unknown = ~self.known()
        near_unknown = np.zeros_like(free)
        near_unknown[1:, :] |= unknown[:-1, :]
        near_unknown[:-1, :] |= unknown[1:, :]
        near_unknown[:, 1:] |= unknown[:, :-1]
        near_unknown[:, :-1] |= unknown[:, 1:]
        cells = free & near_unknown
        return [c for c in _clusters(cells) if len(c) >= min_size]


def _cells(index: np.ndarray, n: int) -> np.ndarray:
    """Cell indices held inside the grid, in place (np.clip's Python wrapper costs more)."""
    return np.minimum(np.maximum(index, 0, out=index), n - 1, out=index)


def _clusters(mask: np.ndarray) -> list[np.ndarray]:
    """8-connected components of a boolean mask, as arrays of (ix, iy), largest first.

    Depth first from each unseen cell in row order, neighbours by dy then dx: the order
    of each component's cells is part of the result (a frontier's goal cell is the first
    of those nearest its centroid). The walk runs on flat indices of the mask padded with a
    False border, over a set of the mask's cells: a few hundred of a map's 360,000."""
    rows, cols = mask.shape
    w = cols + 2
    padded = np.zeros((rows + 2, w), dtype=bool)
    padded[1:-1, 1:-1] = mask
    cells = np.flatnonzero(padded).tolist()
    todo = set(cells)                   # in the mask and not reached yet
    around = (-w - 1, -w, -w + 1, -1, 1, w - 1, w, w + 1)
    order, bounds = [], [0]             # every component's cells, one after the other
    for first in cells:
        if first not in todo:
            continue
        todo.discard(first)
        stack = [first]
        while stack:
            i = stack.pop()
            order.append(i)
            for step in around:
                j = i + step
                if j in todo:
                    todo.discard(j)
                    stack.append(j)
        bounds.append(len(order))
    flat = np.array(order, dtype=np.int64)
    xy = np.stack([flat % w - 1, flat // w - 1], axis=1)
    out = [xy[a:b] for a, b in zip(bounds, bounds[1:])]
    out.sort(key=len, reverse=True)
    return out
