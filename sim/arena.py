"""Arena: an occupancy grid in metres, with home and targets.

``grid[iy, ix]`` is True where the cell is an obstacle; cell ``(ix, iy)`` covers
``x in [ix * cell_m, (ix + 1) * cell_m)`` and ``y`` likewise, with y pointing up
(north). Everything the simulator knows of the static world is this grid (and,
for forests, the exact cylinders), so physics, sensors and coverage agree.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from buzzpy.sim.robots import RADIUS_M


@dataclass
class Arena:
    grid: np.ndarray                     # bool, [rows (y), cols (x)], True = obstacle
    cell_m: float
    name: str = "arena"
    home: tuple[float, float] = (0.0, 0.0)
    targets: list[tuple[float, float]] = field(default_factory=list)
    cylinders: list[tuple[float, float, float]] = field(default_factory=list)  # (x, y, radius)
    _near: dict = field(default_factory=dict, repr=False, compare=False)

    def near_obstacles(self, cells: int) -> np.ndarray:
        """Flat bool grid: True where an obstacle (or the outside) is within ``cells`` cells
        along both axes. From any other cell, nothing closer than ``cells - 1`` cells can be
        hit, so a short ray cast from there need not be marched. Made once per reach (the
        grid does not change once the arena is built)."""
        found = self._near.get(cells)
        if found is None:
            found = self._near[cells] = _grown(self.grid, cells).ravel()
        return found

    @property
    def flat_grid(self) -> np.ndarray:
        """The grid as one flat array (index ``iy * cols + ix``), for fast look-ups."""
        return self.grid.ravel()

    @property
    def size_m(self) -> float:
        return self.grid.shape[1] * self.cell_m

    @property
    def shape(self) -> tuple[int, int]:
        return self.grid.shape

    def cell_of(self, x: float, y: float) -> tuple[int, int]:
        """(ix, iy) of a point, clamped to the grid."""
        rows, cols = self.grid.shape
        return (min(max(int(x / self.cell_m), 0), cols - 1), min(max(int(y / self.cell_m), 0), rows - 1))

    def centre_of(self, ix: int, iy: int) -> tuple[float, float]:
        return ((ix + 0.5) * self.cell_m, (iy + 0.5) * self.cell_m)

    def is_free(self, x: float, y: float) -> bool:
        rows, cols = self.grid.shape
        ix, iy = int(math.floor(x / self.cell_m)), int(math.floor(y / self.cell_m))
        return 0 <= ix < cols and 0 <= iy < rows and not self.grid[iy, ix]

    def free_cells(self) -> int:
        return int((~self.grid).sum())


def add_border(grid: np.ndarray) -> np.ndarray:
    grid = grid.copy()
    grid[0, :] = grid[-1, :] = True
    grid[:, 0] = grid[:, -1] = True
    return grid


def reachable_from(grid: np.ndarray, start: tuple[int, int]) -> np.ndarray:
    """Cells reachable from ``start`` (ix, iy) through free 4-connected cells.

    Works on runs of free cells along rows rather than on cells (a 120 m arena has 1.4
    million cells but some tens of thousands of runs): numpy finds the runs and which runs
    of neighbouring rows touch, a breadth-first search walks the runs, numpy paints them."""
    rows, cols = grid.shape
    seen = np.zeros((rows, cols), dtype=bool)
    sx, sy = start
    if grid[sy, sx]:
        return seen
    free = np.zeros((rows, cols + 2), dtype=np.int8)
    free[:, 1:-1] = ~grid
    edges = np.diff(free, axis=1)                      # +1 where a run starts, -1 past its end
    run_row, run_start = np.nonzero(edges == 1)        # row-major: by row, then column
    run_end = np.nonzero(edges == -1)[1]               # exclusive
    width = cols + 2
    start_key, end_key = run_row * width + run_start, run_row * width + run_end
    # runs of row r + 1 that share a column with run a of row r: start_b < end_a and end_b > start_a
    lo = np.searchsorted(end_key, (run_row + 1) * width + run_start, side="right")
    hi = np.searchsorted(start_key, (run_row + 1) * width + run_end, side="left")
    counts = np.maximum(hi - lo, 0)
    a = np.repeat(np.arange(len(run_row)), counts)
    b = np.repeat(lo, counts) + np.arange(counts.sum()) - np.repeat(np.cumsum(counts) - counts, counts)
    neighbours = _adjacency(len(run_row), np.concatenate([a, b]), np.concatenate([b, a]))
    first = np.searchsorted(start_key, sy * width + sx + 1, side="right") - 1   # the run holding start
    reached = _walk(neighbours, int(first))
    paint = np.zeros((rows, cols + 1), dtype=np.int32)
    np.add.at(paint, (run_row[reached], run_start[reached]), 1)
    np.add.at(paint, (run_row[reached], run_end[reached]), -1)
    return np.cumsum(paint, axis=1)[:, :cols] > 0


def _adjacency(n: int, src: np.ndarray, dst: np.ndarray) -> list[list[int]]:
    order = np.argsort(src, kind="stable")
    bounds = np.searchsorted(src[order], np.arange(n + 1)).tolist()
    targets = dst[order].tolist()
    return [targets[bounds[k]:bounds[k + 1]] for k in range(n)]


def _walk(neighbours: list[list[int]], first: int) -> np.ndarray:
    seen = bytearray(len(neighbours))
    seen[first] = 1
    todo = [first]
    while todo:
        for other in neighbours[todo.pop()]:
            if not seen[other]:
                seen[other] = 1
                todo.append(other)
    return np.flatnonzero(np.frombuffer(bytes(seen), dtype=np.uint8))


def nearest_free_cell(grid: np.ndarray, start: tuple[int, int], clearance: int = 0,
                      allowed: np.ndarray | None = None) -> tuple[int, int]:
    """The free cell nearest to ``start`` (ix, iy) whose ``clearance``-cell neighbourhood is
    free too (and which ``allowed`` marks, if given and any such cell is)."""
    rows, cols = grid.shape
    blocked = _grown(grid, clearance) if clearance > 0 else grid
    free = np.argwhere(~blocked & allowed) if allowed is not None else None
    if free is None or len(free) == 0:
        free = np.argwhere(~blocked)
    if len(free) == 0:
        free = np.argwhere(~grid)
        if len(free) == 0:
            raise ValueError("the arena has no free cell")
    sx, sy = start
    d = (free[:, 1] - sx) ** 2 + (free[:, 0] - sy) ** 2
    iy, ix = free[int(np.argmin(d))]
    return int(ix), int(iy)


def _grown(grid: np.ndarray, cells: int) -> np.ndarray:
    """Cells with an obstacle (or the outside) within ``cells`` along both axes: a square
    neighbourhood, taken as a row pass then a column pass."""
    rows, cols = grid.shape
    padded = np.pad(grid, cells, constant_values=True)
    across = np.zeros((rows + 2 * cells, cols), dtype=bool)
    for k in range(2 * cells + 1):
        across |= padded[:, k:k + cols]
    grown = np.zeros((rows, cols), dtype=bool)
    for k in range(2 * cells + 1):
        grown |= across[k:k + rows, :]
    return grown


def target_angles(n: int, corner: int = 0) -> list[float]:
    """The paper's target bearings from the centre, in degrees: one target sits in a corner,
    ``corner`` 0-3 counter-clockwise from the north-east (45); several take 0, 180, 90, 270,
    45, 135, 225, 315, 22.5, ... in that order."""
    if n == 1:
        return [45.0 + 90.0 * (corner % 4)]
    angles = [0.0, 180.0, 90.0, 270.0]
    step = 90.0
    while len(angles) < n:
        step /= 2
        angles += [a for a in np.arange(step, 360.0, 2 * step).tolist()]
    return angles[:n]


# A passage is one where free space is left once obstacles grow by a robot's radius (one
# cell of the MovingAI maps at 0.12 m): about 0.3 m wide or more.
# Home must lead to at least this share of the free space through such passages.
HOME_REACH_SHARE = 0.5
HOME_TRIES = 20


def finish(grid: np.ndarray, cell_m: float, name: str, home: tuple[float, float] | None = None,
           n_targets: int = 1, target_angles_deg: list[float] | None = None, target_margin_m: float = 1.0,
           cylinders: list | None = None) -> Arena:
    """Close the border, put home (default: the centre), seal unreachable pockets, place targets."""
    grid = add_border(grid)
    size = grid.shape[1] * cell_m
    clearance = max(1, int(math.ceil(0.25 / cell_m)))
    hx, hy = home if home is not None else (size / 2, size / 2)
    body = _grown(grid, max(1, int(math.ceil(RADIUS_M / cell_m))))
    home_cell, passable = _home_in_the_open(grid, body, (int(hx / cell_m), int(hy / cell_m)), clearance)
    reach = reachable_from(grid, home_cell)
    grid = grid | ~reach  # unreachable pockets become obstacles
    home_xy = ((home_cell[0] + 0.5) * cell_m, (home_cell[1] + 0.5) * cell_m)
    arena = Arena(grid, cell_m, name, home_xy, cylinders=cylinders or [])
    angles = target_angles_deg if target_angles_deg is not None else target_angles(n_targets)
    arena.targets = [place_target(arena, a, target_margin_m, passable) for a in angles]
    return arena


def _home_in_the_open(grid: np.ndarray, body: np.ndarray, wanted: tuple[int, int],
                      clearance: int) -> tuple[tuple[int, int], np.ndarray]:
    """The free cell with ``clearance`` nearest ``wanted`` from which a robot's body can reach
    most of the free space, and the cells it can reach from there. On the MovingAI street
    map London_0 tiled 2x2, the cell nearest the centre lay in a pocket between buildings
    whose ways out were 23 cm wide: a worker starting there never got out of it. Almost
    everywhere the nearest cell is already in the open, and home does not move."""
    free_cells = int((~body).sum())
    cell = nearest_free_cell(grid, wanted, clearance)
    first = (cell, reachable_from(body, cell))
    passable = first[1]
    excluded = np.zeros_like(grid)
    for _ in range(HOME_TRIES):
        if passable.sum() >= HOME_REACH_SHARE * free_cells:
            return cell, passable
        excluded |= _grown(passable, clearance)       # a pocket: look beyond it and its margin
        excluded[cell[1], cell[0]] = True
        if (grid | excluded).all():
            break
        cell = nearest_free_cell(grid | excluded, wanted, clearance)
        passable = reachable_from(body, cell)
    return first      # no open region that large: home where it always was


def way_m(arena: Arena, start: tuple[float, float], goal: tuple[float, float]) -> float | None:
    """The length of the shortest way a robot's body can drive from ``start`` to ``goal`` on
    the true map (8-connected cells, no corner cutting), or None when there is none.

    Times are comparable across maps only against this: from home to a corner, a 30 m
    MovingAI maze's way is 35 to 190 m where a street map's is 20 to 30 m, and a chain walks
    all of it."""
    from buzzpy.behaviours.planning import astar_field
    # the robot's centre keeps to cell centres: walls one cell further than its radius reaches,
    # but a coarse map's corridor one cell wide still lets it through
    body = _grown(arena.grid, max(0, int(math.ceil(RADIUS_M / arena.cell_m - 0.5))))
    goal_cell = arena.cell_of(*goal)
    body[goal_cell[1], goal_cell[0]] = False
    cost = astar_field(body, arena.cell_of(*start), goal_cell)[goal_cell[1], goal_cell[0]]
    return float(cost * arena.cell_m) if math.isfinite(cost) else None


def place_target(arena: Arena, angle_deg: float, margin_m: float,
                 passable: np.ndarray | None = None) -> tuple[float, float]:
    """Where the ray from the centre at this bearing meets the border (inset by a margin),
    moved to the nearest reachable free cell (one a robot's body can reach from home, when
    ``passable`` marks those)."""
    size = arena.size_m
    cx = cy = size / 2
    a = math.radians(angle_deg)
    dx, dy = math.cos(a), math.sin(a)
    half = size / 2 - margin_m
    t = min(half / abs(dx) if abs(dx) > 1e-9 else math.inf, half / abs(dy) if abs(dy) > 1e-9 else math.inf)
    x, y = cx + t * dx, cy + t * dy
    clearance = max(1, int(math.ceil(0.25 / arena.cell_m)))
    ix, iy = nearest_free_cell(arena.grid, arena.cell_of(x, y), clearance, allowed=passable)
    return arena.centre_of(ix, iy)
