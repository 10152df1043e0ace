"""Shortest paths on a grid: a Dijkstra cost field from a start, and paths read off it.

Blocked cells (obstacles inflated by the robot's radius and a margin) cannot be
entered; moves are 8-connected without cutting corners; diagonal steps cost sqrt(2).
One field serves many queries: the cost to every frontier, and the path to any goal.
"""
from __future__ import annotations

import heapq
import math

import numpy as np

SQRT2 = math.sqrt(2.0)
STEPS = [(1, 0, 1.0), (-1, 0, 1.0), (0, 1, 1.0), (0, -1, 1.0),
         (1, 1, SQRT2), (1, -1, SQRT2), (-1, 1, SQRT2), (-1, -1, SQRT2)]


def inflate(blocked: np.ndarray, cells: int) -> np.ndarray:
    """Grow obstacles by ``cells`` in every direction (a square structuring element)."""
    out = blocked.copy()
    for _ in range(cells):
        grown = out.copy()
        grown[1:, :] |= out[:-1, :]
        grown[:-1, :] |= out[1:, :]
        grown[:, 1:] |= out[:, :-1]
        grown[:, :-1] |= out[:, 1:]
        out = grown
    return out


def cost_field(blocked: np.ndarray, start: tuple[int, int], extra_cost: np.ndarray | None = None,
               max_cost: float = math.inf) -> np.ndarray:
    """Path cost (in cells) from ``start`` (ix, iy) to every cell; inf where unreachable.

    ``extra_cost`` adds a per-cell price for entering it (e.g. unknown cells).
    """
    rows, cols = blocked.shape
    dist = np.full((rows, cols), np.inf)
    sx, sy = start
    if blocked[max(sy - 1, 0):sy + 2, max(sx - 1, 0):sx + 2].any():
        blocked = blocked.copy()   # a robot standing on or beside an inflated cell may still leave it
        blocked[max(sy - 1, 0):sy + 2, max(sx - 1, 0):sx + 2] = False
    dist[sy, sx] = 0.0
    heap = [(0.0, sx, sy)]
    block = blocked.tolist()
    extra = extra_cost.tolist() if extra_cost is not None else None
    d = dist.tolist()
    while heap:
        c, x, y = heapq.heappop(heap)
        if c > d[y][x] or c > max_cost:
            continue
        for dx, dy, step in STEPS:
            nx, ny = x + dx, y + dy
            if not (0 <= nx < cols and 0 <= ny < rows) or block[ny][nx]:
                continue
            if dx and dy and (block[y][nx] or block[ny][x]):
                continue  # no corner cutting
            nc = c + step + (extra[ny][nx] if extra is not None else 0.0)
            if nc < d[ny][nx]:
                d[ny][nx] = nc
                heapq.heappush(heap, (nc, nx, ny))
    return np.array(d)


def path_to(field: np.ndarray, goal: tuple[int, int]) -> list[tuple[int, int]] | None:
    """The cells from the field's start to ``goal`` (descending the cost field), or None."""
    gx, gy = goal
    if not math.isfinite(field[gy, gx]):
        return None
    rows, cols = field.shape
    path = [(gx, gy)]
    x, y = gx, gy
    while field[y, x] > 0:
        best = None
        for dx, dy, step in STEPS:
            nx, ny = x + dx, y + dy
            if 0 <= nx < cols and 0 <= ny < rows and field[ny, nx] < field[y, x]:
                if best is None or field[ny, nx] < field[best[1], best[0]]:
                    best = (nx, ny)
        if best is None:
            return None
        x, y = best
        path.append(best)
    path.reverse()
    return path


def shortcut(path: list[tuple[int, int]], blocked: np.ndarray) -> list[tuple[int, int]]:
    """Fewer waypoints: drop those a straight, unblocked line can skip."""
    if len(path) <= 2:
        return path
    out = [path[0]]
    i = 0
    while i < len(path) - 1:
        j = len(path) - 1
        while j > i + 1 and not _clear(path[i], path[j], blocked):
            j -= 1
        out.append(path[j])
        i = j
    return out


def _clear(a: tuple[int, int], b: tuple[int, int], blocked: np.ndarray) -> bool:
    n = int(max(abs(b[0] - a[0]), abs(b[1] - a[1]))) * 2 + 1
    xs = np.linspace(a[0], b[0], n).round().astype(int)
    ys = np.linspace(a[1], b[1], n).round().astype(int)
    return not blocked[ys, xs].any()
