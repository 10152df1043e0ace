"""A guide's cost field: buzzpy's Dijkstra in Python against scipy's compiled one, side by side.

    python bench/cost_field.py [--sizes 30 60 120] [--repeat 3]

At 60 m a guide's frontier choice (one cost field from where it stands, every 5 s) was
about a third of a mission's time in Python; ``buzzpy.behaviours.planning`` uses scipy's
Dijkstra when scipy is installed and its own search otherwise. The grid is a street map at
the guides' 0.2 m cells, fully known (the largest field a guide computes), walls'
neighbours priced as the guides price them. Prints each search's best time, their ratio,
and whether the two fields are the same to the bit (they should be: both add a move and a
cell's price first, then the cost so far).
"""
from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))

from buzzpy.behaviours import planning  # noqa: E402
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


def python_field(blocked: np.ndarray, start: tuple[int, int], extra: np.ndarray) -> np.ndarray:
    """The field as a robot's host without scipy computes it."""
    compiled, planning.compiled_dijkstra = planning.compiled_dijkstra, None
    try:
        return planning.cost_field(blocked, start, extra)
    finally:
        planning.compiled_dijkstra = compiled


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
    if planning.compiled_dijkstra is None:
        print("scipy is not installed: only buzzpy's Python search can be timed")
    print(f"{'arena':>8} {'cells':>8} {'open':>8} {'python ms':>10} {'scipy ms':>9} {'ratio':>6} {'same bits':>9}")
    for size in args.sizes:
        blocked, extra, start = guide_grid(size)
        ours_s, ours = best_of(args.repeat, python_field, blocked, start, extra)
        line = f"{size:>6g} m {blocked.size:>8} {int((~blocked).sum()):>8} {ours_s * 1e3:>10.1f}"
        if planning.compiled_dijkstra is not None:
            theirs_s, theirs = best_of(args.repeat, planning.cost_field, blocked, start, extra)
            same = np.array_equal(ours, theirs)
            line += f" {theirs_s * 1e3:>9.1f} {ours_s / theirs_s:>6.1f} {'yes' if same else 'NO':>9}"
            if not same:
                print(line)
                return 1
        print(line)
    return 0


if __name__ == "__main__":
    sys.exit(main())
