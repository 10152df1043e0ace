"""MovingAI ``.map`` files (octile format), scaled as the paper does.

One file spans 30 m; 60 m tiles it 2x2, 120 m 4x4, and 15 m keeps its central half.
``.``, ``G``, ``S`` and ``W`` are free; ``@``, ``O`` and ``T`` are obstacles.
"""
from __future__ import annotations

import gzip
import os

import numpy as np

FREE, BLOCKED = set(".GSW"), set("@OT")
FILE_SPAN_M = 30.0
SHIPPED = os.path.join(os.path.dirname(__file__), "movingai")   # maps that come with buzzpy


def shipped_maps(folder: str) -> list[str]:
    """The shipped maps of one set (``street`` or ``maze``), in name order."""
    where = os.path.join(SHIPPED, folder)
    return sorted(os.path.join(where, name) for name in os.listdir(where) if name.endswith((".map", ".map.gz")))


class MapFormatError(ValueError):
    """A malformed map file; the message names the file and line."""


def read_movingai(path: str) -> np.ndarray:
    """The obstacle grid of a map file, flipped so that row 0 is the bottom (south)."""
    try:
        opener = gzip.open if path.endswith(".gz") else open
        with opener(path, "rt", encoding="ascii", errors="strict") as f:
            lines = f.read().splitlines()
    except (OSError, UnicodeDecodeError) as err:
        raise MapFormatError(f"{path}: cannot read map: {err}") from None
    header: dict[str, str] = {}
    i = 0
    while i < len(lines) and lines[i].strip() != "map":
        parts = lines[i].split()
        if len(parts) != 2:
            raise MapFormatError(f"{path}:{i + 1}: expected 'type octile', 'height H', 'width W' or 'map'")
        header[parts[0]] = parts[1]
        i += 1
    if i == len(lines):
        raise MapFormatError(f"{path}: no 'map' line")
    try:
        height, width = int(header["height"]), int(header["width"])
    except (KeyError, ValueError):
        raise MapFormatError(f"{path}: the header needs integer 'height' and 'width'") from None
    if header.get("type", "octile") != "octile":
        raise MapFormatError(f"{path}: only octile maps are supported, not {header['type']!r}")
    rows = lines[i + 1:i + 1 + height]
    if len(rows) != height:
        raise MapFormatError(f"{path}: {len(rows)} map rows, the header says {height}")
    grid = np.zeros((height, width), dtype=bool)
    for r, row in enumerate(rows):
        if len(row) != width:
            raise MapFormatError(f"{path}:{i + 2 + r}: {len(row)} columns, the header says {width}")
        bad = set(row) - FREE - BLOCKED
        if bad:
            raise MapFormatError(f"{path}:{i + 2 + r}: unknown map character {sorted(bad)[0]!r}")
        grid[r] = [c in BLOCKED for c in row]
    return grid[::-1].copy()


def scale_to(grid: np.ndarray, size_m: float) -> tuple[np.ndarray, float]:
    """(grid, cell size) for an arena of ``size_m`` metres built from a 30 m file."""
    cell = FILE_SPAN_M / grid.shape[1]
    if size_m == 30:
        return grid, cell
    if size_m == 15:
        h, w = grid.shape
        return grid[h // 4:h // 4 + h // 2, w // 4:w // 4 + w // 2].copy(), cell
    if size_m in (60, 120):
        k = int(size_m // 30)
        return open_seams(np.tile(grid, (k, k)), grid.shape, k, door_cells=max(2, int(round(0.8 / cell)))), cell
    raise ValueError(f"MovingAI arenas come in 15, 30, 60 or 120 m, not {size_m}")


def open_seams(tiled: np.ndarray, tile_shape: tuple[int, int], k: int, door_cells: int) -> np.ndarray:
    """Open a door in every stretch of tile seam that is walled shut.

    Maze files wall only two of their edges, so tiled copies would be sealed off
    from each other; a door is cut where free cells face each other across the wall.
    """
    grid = tiled.copy()
    h, w = tile_shape
    for axis_grid in (grid, grid.T):  # vertical seams, then horizontal ones (on the transpose)
        th, tw = (h, w) if axis_grid is grid else (w, h)
        for seam in range(1, k):
            x = seam * tw
            for j in range(k):
                rows = range(j * th, (j + 1) * th)
                wall = axis_grid[rows.start:rows.stop, x - 1:x + 1].any(axis=1)
                if wall.mean() < 0.9:
                    continue  # this stretch of seam is already passable
                _cut_door(axis_grid, rows, x, door_cells)
    return grid


def _cut_door(g: np.ndarray, rows: range, x: int, door: int) -> None:
    """Clear a run of ``door`` rows across columns x-1..x, as near the middle as free cells allow."""
    lo, hi = max(x - 3, 0), min(x + 3, g.shape[1] - 1)
    mid = (rows.start + rows.stop) // 2
    for offset in range(0, (rows.stop - rows.start) // 2 - door):
        for start in (mid + offset, mid - offset):
            band = slice(start, start + door)
            if not g[band, lo].any() and not g[band, hi].any():
                g[band, lo + 1:hi] = False
                return
