"""A guide's cost field: buzzpy's Dijkstra against scipy's compiled one, side by side.

    python bench/cost_field.py [--sizes 30 60 120] [--repeat 3]

At 60 m a guide's frontier choice (one cost field from where it stands, every 5 s) is about
a third of a mission's time, so this is what a compiled search would win. The grid is a
street map at the guides' 0.2 m cells, fully known (the largest field a guide computes),
walls' neighbours priced as the guides price them. scipy is not a dependency: without it
the script says so. Prints each search's best time, their ratio, and how many cells get
bit for bit the same cost (scipy adds a step and a cell's price in one sum, buzzpy in two).
"""
from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))

from buzzpy.behaviours.planning import SQRT2, _prepare, cost_field  # noqa: E402
from buzzpy.sim.arenas import ArenaSpec, build  # noqa: E402

GUIDE_CELL_M = 0.2
CLEARANCE_COST = 2.0       # the guides' price for a cell beside a wall (explorer.Params)


def guide_grid(size_m: float) -> tuple[np.ndarray, np.ndarray, tuple[int, int]]:
    """A street map as a guide that has seen all of it maps it: blocked cells, prices, home."""
    arena = build(ArenaSpec(kind="street", size_m=size_m, seed=0))
    k = max(1, int(round(GUIDE_CELL_M / arena.cell_m)))
    rows, cols = (n // k * k for n in arena.grid.shape)
    blocked = arena.grid[:rows, :cols].reshape(rows // k, k, cols // k, k).any(axis=(1, 3))
    near = np.zeros_like(blocked)
    near[1:] |= blocked[:-1]
    near[:-1] |= blocked[1:]
    near[:, 1:] |= blocked[:, :-1]
    near[:, :-1] |= blocked[:, 1:]
    extra = np.where(near & ~blocked, CLEARANCE_COST, 0.0)
    hx, hy = arena.home
    start = (min(int(hx / (arena.cell_m * k)), blocked.shape[1] - 1), min(int(hy / (arena.cell_m * k)), blocked.shape[0] - 1))
    return blocked, extra, start


def scipy_field(blocked: np.ndarray, start: tuple[int, int], extra: np.ndarray):
    """The same field by scipy.sparse.csgraph: the 8-connected grid (no corner cutting) as a
    sparse graph with eight slots a cell, a missing move an infinite weight."""
    from scipy.sparse import csr_matrix
    from scipy.sparse.csgraph import dijkstra
    blocked = _prepare(blocked, start)
    rows, cols = blocked.shape
    w = cols + 2
    padded = np.ones((rows + 2, w), dtype=bool)
    padded[1:-1, 1:-1] = blocked
    open_ = ~padded.ravel()
    price = np.zeros((rows + 2, w))
    price[1:-1, 1:-1] = extra
    price = price.ravel()
    n = open_.size
    inner = np.arange(w + 1, n - w - 1)
    moves = [(1, 1.0, None), (-1, 1.0, None), (w, 1.0, None), (-w, 1.0, None),
             (w + 1, SQRT2, (1, w)), (w - 1, SQRT2, (-1, w)), (1 - w, SQRT2, (1, -w)), (-1 - w, SQRT2, (-1, -w))]
    targets = np.repeat(np.arange(n, dtype=np.int32)[:, None], 8, axis=1)
    weights = np.full((n, 8), np.inf)
    for slot, (offset, step, beside) in enumerate(moves):
        j = inner + offset
        ok = open_[inner] & open_[j]
        if beside is not None:
            ok &= open_[inner + beside[0]] & open_[inner + beside[1]]
        targets[inner, slot] = j
        weights[inner[ok], slot] = step + price[j[ok]]
    graph = csr_matrix((weights.ravel(), targets.ravel(), np.arange(0, 8 * n + 1, 8)), shape=(n, n))
    source = (start[1] + 1) * w + start[0] + 1
    return dijkstra(graph, indices=source).reshape(rows + 2, w)[1:-1, 1:-1]


def best_of(repeat: int, fn, *args):
    times, out = [], None
    for _ in range(repeat):
        t = time.perf_counter()
        out = fn(*args)
        times.append(time.perf_counter() - t)
    return min(times), out


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=float, nargs="+", default=[30, 60, 120])
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    try:
        import scipy  # noqa: F401
    except ImportError:
        print("scipy is not installed: only buzzpy's search can be timed")
        scipy = None
    print(f"{'arena':>8} {'cells':>8} {'open':>8} {'buzzpy ms':>10} {'scipy ms':>9} {'ratio':>6} {'same bits':>9}")
    for size in args.sizes:
        blocked, extra, start = guide_grid(size)
        ours_s, ours = best_of(args.repeat, cost_field, blocked, start, extra)
        line = f"{size:>6g} m {blocked.size:>8} {int((~blocked).sum()):>8} {ours_s * 1e3:>10.1f}"
        if scipy is not None:
            theirs_s, theirs = best_of(args.repeat, scipy_field, blocked, start, extra)
            reached = np.isfinite(ours)
            if (reached != np.isfinite(theirs)).any():
                print(f"{size:g} m: the two searches reach different cells")
                return 1
            same = float((ours[reached] == theirs[reached]).mean())
            line += f" {theirs_s * 1e3:>9.1f} {ours_s / theirs_s:>6.1f} {same:>9.4f}"
        print(line)
    return 0


if __name__ == "__main__":
    sys.exit(main())
