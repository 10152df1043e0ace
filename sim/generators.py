"""Seeded arena generators: urban street grids, mazes, forests and empty arenas.

Each returns an obstacle grid and its cell size; ``sim.arenas.build`` closes the
border, places home and targets, and seals unreachable pockets.
"""
from __future__ import annotations

import math

import numpy as np

CELL_M = 0.1


def cells(size_m: float, cell_m: float = CELL_M) -> int:
    return int(round(size_m / cell_m))


def empty(size_m: float, rng: np.random.Generator, cell_m: float = CELL_M, **_) -> np.ndarray:
    n = cells(size_m, cell_m)
    return np.zeros((n, n), dtype=bool)


def urban(size_m: float, rng: np.random.Generator, cell_m: float = CELL_M, block_m: tuple[float, float] = (3.0, 8.0),
          street_m: tuple[float, float] = (1.0, 2.5), **_) -> np.ndarray:
    """City blocks of random sizes separated by streets of random widths, on a grid."""
    n = cells(size_m, cell_m)
    grid = np.zeros((n, n), dtype=bool)

    def cuts() -> list[tuple[int, int]]:
        spans, pos = [], cells(rng.uniform(*street_m), cell_m)
        while pos < n:
            length = cells(rng.uniform(*block_m), cell_m)
            spans.append((pos, min(pos + length, n)))
            pos += length + cells(rng.uniform(*street_m), cell_m)
        return spans

    for y0, y1 in cuts():
        for x0, x1 in cuts():
            grid[y0:y1, x0:x1] = True
    return grid


def maze(size_m: float, rng: np.random.Generator, cell_m: float = CELL_M, corridor_m: float = 1.9,
         wall_m: float = 0.2, **_) -> np.ndarray:
    """A perfect maze (depth-first carving) with corridors ``corridor_m`` wide."""
    n = cells(size_m, cell_m)
    pitch = corridor_m + wall_m
    k = max(1, int(size_m // pitch))
    grid = np.ones((n, n), dtype=bool)
    wall = max(1, cells(wall_m, cell_m))

    def span(i: int) -> tuple[int, int]:
        start = int(round(i * pitch / cell_m)) + wall
        return start, min(int(round((i + 1) * pitch / cell_m)), n)

    visited = np.zeros((k, k), dtype=bool)
    stack = [(int(rng.integers(k)), int(rng.integers(k)))]
    visited[stack[0][1], stack[0][0]] = True
    while stack:
        cx, cy = stack[-1]
        x0, x1 = span(cx)
        y0, y1 = span(cy)
        grid[y0:y1, x0:x1] = False
        options = [(cx + dx, cy + dy) for dx, dy in ((1, 0), (-1, 0), (0, 1), (0, -1))
                   if 0 <= cx + dx < k and 0 <= cy + dy < k and not visited[cy + dy, cx + dx]]
        if not options:
            stack.pop()
            continue
        nx, ny = options[int(rng.integers(len(options)))]
        visited[ny, nx] = True
        # open the wall between the two cells
        if nx != cx:
            lo = span(min(cx, nx))[1] - wall
            grid[y0:y1, lo:span(max(cx, nx))[0]] = False
        else:
            lo = span(min(cy, ny))[1] - wall
            grid[lo:span(max(cy, ny))[0], x0:x1] = False
        stack.append((nx, ny))
    return grid


def forest(size_m: float, rng: np.random.Generator, cell_m: float = CELL_M, density: float = 0.1,
           radius_m: float = 0.2, keep_clear: list[tuple[float, float]] | None = None, clear_m: float = 1.5,
           **_) -> tuple[np.ndarray, list[tuple[float, float, float]]]:
    """Cylinders placed uniformly at random covering ``density`` of the area."""
    n = cells(size_m, cell_m)
    grid = np.zeros((n, n), dtype=bool)
    count = int(round(density * size_m * size_m / (math.pi * radius_m ** 2)))
    keep_clear = keep_clear or []
    trees: list[tuple[float, float, float]] = []
    ys, xs = np.mgrid[0:n, 0:n]
    centres_x, centres_y = (xs + 0.5) * cell_m, (ys + 0.5) * cell_m
    attempts = 0
    while len(trees) < count and attempts < count * 20:
        attempts += 1
        x, y = rng.uniform(radius_m, size_m - radius_m, size=2)
        if any((x - cx) ** 2 + (y - cy) ** 2 < (clear_m + radius_m) ** 2 for cx, cy in keep_clear):
            continue
        trees.append((float(x), float(y), radius_m))
        r = int(math.ceil(radius_m / cell_m)) + 1
        ix, iy = int(x / cell_m), int(y / cell_m)
        sl = (slice(max(iy - r, 0), iy + r + 1), slice(max(ix - r, 0), ix + r + 1))
        grid[sl] |= (centres_x[sl] - x) ** 2 + (centres_y[sl] - y) ** 2 <= radius_m ** 2
    return grid, trees
