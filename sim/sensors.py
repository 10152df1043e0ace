"""Sensors, computed for all robots at once with numpy.

Rays march over the arena's occupancy grid from the robot's body surface; other
robots block rays too (exact ray-circle intersection). Readings are distances in
metres (``math.inf`` for nothing in range) before any noise; ``buzzpy.publish`` turns
them into the Buzz tables a script sees.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from buzzpy.sim.arena import Arena


def cast_rays(arena: Arena, origins: np.ndarray, angles: np.ndarray, start_m: float, range_m: float,
              step_m: float | None = None) -> np.ndarray:
    """Distance from ``start_m`` along each ray to the first obstacle cell, up to ``range_m``.

    ``origins`` is [N, 2], ``angles`` [N, R] (world frame); the result is [N, R] with
    ``inf`` where nothing is hit. The arena's border is always walled, so a ray
    stops there before it could leave the grid (points beyond are clamped to it).
    """
    n, r = angles.shape
    if n == 0 or r == 0:
        return np.full((n, r), np.inf)
    cell = arena.cell_m
    step = step_m or min(cell / 2, range_m / 20)
    ts = _samples(start_m, step, range_m, cell)                      # [K], in cells
    rows, cols = arena.grid.shape
    # Robots with no obstacle within the rays' reach see nothing: march only the others'
    # rays (most robots, most of the time, for the short infrared and sonar rings).
    at = (_clamped((origins[:, 1] / cell).astype(np.int64), rows) * cols
          + _clamped((origins[:, 0] / cell).astype(np.int64), cols))
    marched = arena.near_obstacles(int(math.ceil(ts[-1])) + 1)[at]
    if not marched.all():
        out = np.full((n, r), np.inf)
        if marched.any():
            out[marched] = _march(arena, origins[marched], angles[marched], start_m, step, ts)
        return out
    return _march(arena, origins, angles, start_m, step, ts)


def _march(arena: Arena, origins: np.ndarray, angles: np.ndarray, start_m: float, step: float,
           ts: np.ndarray) -> np.ndarray:
    cell = arena.cell_m
    rows, cols = arena.grid.shape
    ox, oy = origins[:, 0, None, None] / cell, origins[:, 1, None, None] / cell
    ix = (ox + np.cos(angles)[..., None] * ts).astype(np.int32)      # [N, R, K]
    iy = (oy + np.sin(angles)[..., None] * ts).astype(np.int32)
    hit = arena.flat_grid[_clamped(iy, rows) * cols + _clamped(ix, cols)]
    first = hit.argmax(axis=2)
    dist = ts[first] * cell - start_m - step / 2
    any_hit = (first > 0) | hit[:, :, 0]  # argmax is 0 both for a hit at 0 and for no hit
    return np.where(any_hit, np.maximum(dist, 0.0), np.inf)


def _clamped(index: np.ndarray, n: int) -> np.ndarray:
    """Indices held inside 0..n-1, in place (np.clip's Python wrapper costs more than the work)."""
    return np.minimum(np.maximum(index, 0, out=index), n - 1, out=index)


@lru_cache(maxsize=64)
def _samples(start_m: float, step_m: float, range_m: float, cell_m: float) -> np.ndarray:
    """Where a ray is sampled, in cells from the robot's centre (the same few rings every step)."""
    k = max(1, int(math.ceil(range_m / step_m)))
    ts = (start_m + step_m * np.arange(1, k + 1)) / cell_m
    ts.flags.writeable = False
    return ts


def robot_occlusion(positions: np.ndarray, angles: np.ndarray, start_m: float, range_m: float,
                    radius_m: float, pairs: tuple[np.ndarray, np.ndarray]) -> np.ndarray:
    """Distance along each ray (from ``start_m``) to the nearest other robot, [N, R], inf if none.

    ``pairs`` are (i, j) index arrays of robots close enough to matter (i's rays, j's body).
    """
    n, r = angles.shape
    out = np.full((n, r), np.inf)
    i, j = pairs
    if len(i) == 0:
        return out
    cx = positions[j, 0] - positions[i, 0]                          # [P]
    cy = positions[j, 1] - positions[i, 1]
    dx, dy = np.cos(angles[i]), np.sin(angles[i])                   # [P, R]
    along = dx * cx[:, None] + dy * cy[:, None]
    perp2 = (cx ** 2 + cy ** 2)[:, None] - along ** 2
    half = np.sqrt(np.maximum(radius_m ** 2 - perp2, 0.0))
    t = along - half - start_m
    valid = (perp2 <= radius_m ** 2) & (along > 0) & (t >= -1e-9) & (t <= range_m)
    t = np.where(valid, np.maximum(t, 0.0), np.inf)
    np.minimum.at(out, i, t)
    return out


@dataclass(frozen=True)
class RangerSpec:
    """A ring of range sensors: bearings in the robot frame (radians), range window, noise."""

    angles: tuple[float, ...]
    min_m: float
    max_m: float
    noise_m: float = 0.0


IR = RangerSpec(tuple(math.radians(a) for a in range(0, 360, 45)), 0.0, 0.25)
ULTRASOUND = RangerSpec(tuple(math.radians(a) for a in (0, 45, 90, -90, -45)), 0.25, 2.0)


def rangers(arena: Arena, poses: np.ndarray, spec: RangerSpec, radius_m: float, pairs,
            rng: np.random.Generator | None = None) -> np.ndarray:
    """Readings of one ranger ring on every robot: [N, R] distances, inf outside the window."""
    angles = poses[:, 2, None] + np.asarray(spec.angles)[None, :]
    d = cast_rays(arena, poses[:, :2], angles, radius_m, spec.max_m)
    d = np.minimum(d, robot_occlusion(poses[:, :2], angles, radius_m, spec.max_m, radius_m, pairs))
    if spec.noise_m and rng is not None:
        d = d + rng.normal(0.0, spec.noise_m, d.shape)
    return np.where((d >= spec.min_m) & (d <= spec.max_m), np.maximum(d, 0.0), np.inf)


def lidar(arena: Arena, poses: np.ndarray, n_rays: int, range_m: float, radius_m: float, pairs,
          rng: np.random.Generator | None = None, noise_m: float = 0.0) -> np.ndarray:
    """[N, n_rays] ranges over 360 degrees (ray 0 straight ahead, counter-clockwise); inf = nothing."""
    spec = RangerSpec(tuple(2 * math.pi * k / n_rays for k in range(n_rays)), 0.0, range_m, noise_m)
    return rangers(arena, poses, spec, radius_m, pairs, rng)


def close_pairs(positions: np.ndarray, within_m: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """All ordered pairs (i, j), i != j, closer than ``within_m``, and their distances."""
    dx = positions[:, 0, None] - positions[None, :, 0]
    dy = positions[:, 1, None] - positions[None, :, 1]
    d = np.sqrt(dx * dx + dy * dy)
    np.fill_diagonal(d, np.inf)
    i, j = np.nonzero(d < within_m)
    return i, j, d[i, j]


def radiation(positions: np.ndarray, targets: list[tuple[float, float]],
              range_m: float | np.ndarray = 5.0) -> tuple[np.ndarray, np.ndarray]:
    """(detected [N] bool, intensity [N] in 0..1): intensity 1/(1 + d^2) of the nearest target
    within range (one range for all, or one per robot)."""
    if not targets:
        n = len(positions)
        return np.zeros(n, bool), np.zeros(n)
    t = np.asarray(targets)
    d = np.sqrt(((positions[:, None, :2] - t[None, :, :]) ** 2).sum(axis=2)).min(axis=1)
    detected = d <= range_m
    return detected, np.where(detected, 1.0 / (1.0 + d * d), 0.0)


def beacon(positions: np.ndarray, home: tuple[float, float], rng: np.random.Generator | None,
           p0_db: float = 40.0, exponent: float = 2.0, noise_db: float = 0.0) -> np.ndarray:
    """Home-beacon signal strength in |dBm| (log-distance model): lower is closer."""
    d = np.hypot(positions[:, 0] - home[0], positions[:, 1] - home[1])
    rssi = p0_db + 10.0 * exponent * np.log10(np.maximum(d, 0.1))
    if noise_db and rng is not None:
        rssi = rssi + rng.normal(0.0, noise_db, rssi.shape)
    return rssi


def line_of_sight(arena: Arena, a: np.ndarray, b: np.ndarray, step_m: float | None = None) -> np.ndarray:
    """For segment pairs a[P,2] -> b[P,2]: True where no obstacle cell lies between them.

    Each segment is sampled every ``step_m`` (half a cell by default), all with as many
    samples as the longest needs, and is clear when no sample falls in an obstacle cell.
    Most segments cross open ground: those are found clear first from a few samples on the
    grid of cells near an obstacle (``_surely_clear``), and only the others are sampled."""
    if len(a) == 0:
        return np.zeros(0, bool)
    diff = b - a
    length = np.hypot(diff[:, 0], diff[:, 1])
    step = step_m or arena.cell_m / 2
    k = max(1, int(math.ceil(length.max() / step)))    # samples per segment, the same for all
    inside = _well_inside(arena, a, b)
    if len(a) < SURE_MIN_SEGMENTS:
        return _sampled_clear(arena, a, diff, k, inside)
    clear = _surely_clear(arena, a, diff, length, inside)
    if clear.all():
        return clear
    doubt = np.flatnonzero(~clear)
    clear[doubt] = _sampled_clear(arena, a[doubt], diff[doubt], k, inside)
    return clear


def _well_inside(arena: Arena, a: np.ndarray, b: np.ndarray) -> bool:
    """Whether every end lies a cell or more inside the grid: the points between two such
    ends need no clamping to the grid (rounding moves them by far less than a cell)."""
    rows, cols = arena.grid.shape
    cell = arena.cell_m
    return bool(min(a.min(), b.min()) >= cell and max(a[:, 0].max(), b[:, 0].max()) < (cols - 1) * cell
                and max(a[:, 1].max(), b[:, 1].max()) < (rows - 1) * cell)


# Reach, in cells, of the coarse test: segments are sampled every 2 * (reach - 1) cells.
SURE_REACH_CELLS = 3
# Fewer segments than this are sampled finely at once: the coarse test's own numpy calls
# then cost more than it saves (12 robots among obstacles: 34 segments, a quarter surely clear).
SURE_MIN_SEGMENTS = 64


def _surely_clear(arena: Arena, a: np.ndarray, diff: np.ndarray, length: np.ndarray, inside: bool) -> np.ndarray:
    """True for segments that certainly cross no obstacle cell; False means "sample it".

    Samples ``spacing`` apart leave every point of the segment within ``spacing / 2`` of
    one, along both axes, so within ``reach`` cells of a sample's cell. Where no obstacle
    lies within ``reach`` cells of any sample's cell (``Arena.near_obstacles``), no point of
    the segment, and so none of ``_sampled_clear``'s samples, is in an obstacle cell: the
    answer is the same as sampling it finely, at a tenth of the samples."""
    reach = SURE_REACH_CELLS
    cell = arena.cell_m
    spacing = 2 * (reach - 1) * cell
    m = max(1, int(math.ceil(length.max() / spacing)))
    f = (np.arange(m + 1) / m)[None, :]                                   # [1, M+1], ends included
    return ~arena.near_obstacles(reach)[_flat_cells(arena, a, diff, f, inside)].any(axis=1)


def _sampled_clear(arena: Arena, a: np.ndarray, diff: np.ndarray, k: int, inside: bool) -> np.ndarray:
    """True where none of the k - 1 inner points a + diff * i / k falls in an obstacle cell."""
    f = (np.arange(1, k) / k)[None, :]                                   # [1, K-1] fractions
    return ~arena.flat_grid[_flat_cells(arena, a, diff, f, inside)].any(axis=1)


def _flat_cells(arena: Arena, a: np.ndarray, diff: np.ndarray, f: np.ndarray, inside: bool) -> np.ndarray:
    """[P, F] flat grid indices of the points a + diff * f, clamped to the grid unless the
    segments' ends are ``inside`` it (``_well_inside``: clamping is a third of the work)."""
    rows, cols = arena.grid.shape
    cell = arena.cell_m
    px = diff[:, 0, None] * f                 # in place from here: (a + diff * f) / cell
    px += a[:, 0, None]
    px /= cell
    py = diff[:, 1, None] * f
    py += a[:, 1, None]
    py /= cell
    if inside:
        iy = py.astype(np.int64)
        iy *= cols
        iy += px.astype(np.int64)
        return iy
    iy = _clamped(py.astype(np.int64), rows)
    iy *= cols
    iy += _clamped(px.astype(np.int64), cols)
    return iy
