"""Building arenas by kind: the ``ARENAS`` registry (a plug-in point) and ``build``."""
from __future__ import annotations

import os
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from buzzpy.sim import generators
from buzzpy.sim.arena import Arena, finish
from buzzpy.sim.maps import read_movingai, scale_to

SIZES_M = (15, 30, 60, 120)


@dataclass(frozen=True)
class ArenaSpec:
    """What arena to build. ``kind`` is a registry name or a path to a ``.map`` file."""

    kind: str = "urban"
    size_m: float = 30
    seed: int = 0
    targets: int = 1
    target_angles_deg: tuple[float, ...] | None = None
    home: tuple[float, float] | None = None
    options: dict = field(default_factory=dict)   # generator parameters (corridor_m, density, radius_m, ...)

    def angles(self) -> list[float]:
        """The targets' bearings: as given, else the paper's; a single target's corner turns
        with the seed (the paper placed it at random), so that it is not always where the
        first guide's preferred direction (45 degrees) points."""
        if self.target_angles_deg is not None:
            return list(self.target_angles_deg)
        from buzzpy.sim.arena import target_angles
        return target_angles(self.targets, corner=self.seed % 4)


def _movingai(spec: ArenaSpec, rng: np.random.Generator) -> tuple[np.ndarray, float, list]:
    grid, cell = scale_to(read_movingai(spec.kind), spec.size_m)
    return grid, cell, []


def _shipped(folder: str) -> Callable:
    """A kind made of the maps buzzpy ships (sim/movingai): the seed picks the map, so that a
    sweep's seeds go through every map in turn, as the paper ran every map of a set."""
    def build(spec: ArenaSpec, rng: np.random.Generator):
        from buzzpy.sim.maps import shipped_maps
        maps = shipped_maps(folder)
        path = maps[spec.seed % len(maps)]
        grid, cell = scale_to(read_movingai(path), spec.size_m)
        return grid, cell, [], f"{folder}:{os.path.basename(path).split('.')[0]}"
    return build


def _generated(make: Callable) -> Callable:
    def build(spec: ArenaSpec, rng: np.random.Generator):
        cell = spec.options.get("cell_m", generators.CELL_M)
        options = {k: v for k, v in spec.options.items() if k != "cell_m"}
        result = make(spec.size_m, rng, cell_m=cell, **options)
        if isinstance(result, tuple):
            return result[0], cell, result[1]
        return result, cell, []
    return build


def _forest(spec: ArenaSpec, rng: np.random.Generator):
    size = spec.size_m
    home = spec.home or (size / 2, size / 2)
    # keep home and the likely target spots clear of trees
    import math
    keep = [home]
    for a in spec.angles():
        r = size / 2 - 1.0
        c, s = math.cos(math.radians(a)), math.sin(math.radians(a))
        t = min(r / abs(c) if abs(c) > 1e-9 else math.inf, r / abs(s) if abs(s) > 1e-9 else math.inf)
        keep.append((size / 2 + t * c, size / 2 + t * s))
    cell = spec.options.get("cell_m", generators.CELL_M)
    options = {k: v for k, v in spec.options.items() if k != "cell_m"}
    grid, trees = generators.forest(size, rng, cell_m=cell, keep_clear=keep, **options)
    return grid, cell, trees


ARENAS: dict[str, Callable] = {
    "empty": _generated(generators.empty),
    "urban": _generated(generators.urban),
    "maze": _generated(generators.maze),
    "forest": _forest,
    "street": _shipped("street"),    # MovingAI city maps, as the paper's urban arenas
    "mazes": _shipped("maze"),       # MovingAI maze512-32 mazes, as the paper's maze arenas
}


def build(spec: ArenaSpec) -> Arena:
    """An arena ready to simulate: border closed, home placed, pockets sealed, targets placed."""
    if spec.size_m <= 0:
        raise ValueError("the arena size must be positive")
    rng = np.random.default_rng(spec.seed)
    if spec.kind.endswith((".map", ".map.gz")) or os.path.sep in spec.kind:
        grid, cell, trees = _movingai(spec, rng)
        name = os.path.basename(spec.kind)
    elif spec.kind in ARENAS:
        made = ARENAS[spec.kind](spec, rng)    # (grid, cell, trees[, name])
        grid, cell, trees = made[:3]
        name = made[3] if len(made) > 3 else spec.kind
    else:
        raise ValueError(f"unknown arena {spec.kind!r}: use one of {', '.join(ARENAS)} or a .map file")
    return finish(grid, cell, f"{name}-{spec.size_m:g}m", home=spec.home, n_targets=spec.targets,
                  target_angles_deg=spec.angles(), cylinders=trees)
