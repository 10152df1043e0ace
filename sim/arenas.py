"""Building arenas by kind: the ``ARENAS`` registry (a plug-in point) and ``build``."""
from __future__ import annotations

import os
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from buzzpy.sim import generators
from buzzpy.sim.arena import Arena, finish
from buzzpy.sim.maps import read_movingai, scale_to, shipped_maps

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


# Kinds made of the MovingAI maps buzzpy ships (sim/movingai), by folder: the seed picks the
# map, so that a sweep's seeds go through every map in turn, as the paper ran every map of a set.
SHIPPED_KINDS = {"street": "street", "mazes": "maze"}


def _map_file(spec: ArenaSpec) -> tuple[str, str] | None:
    """(path, name) of the MovingAI file an arena is made of, or None for a generated kind."""
    if spec.kind.endswith((".map", ".map.gz")) or os.path.sep in spec.kind:
        return spec.kind, os.path.basename(spec.kind)
    folder = SHIPPED_KINDS.get(spec.kind)
    if folder is None:
        return None
    maps = shipped_maps(folder)
    path = maps[spec.seed % len(maps)]
    return path, f"{folder}:{os.path.basename(path).split('.')[0]}"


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
}


def build(spec: ArenaSpec) -> Arena:
    """An arena ready to simulate: border closed, home placed, pockets sealed, targets placed."""
    if spec.size_m <= 0:
        raise ValueError("the arena size must be positive")
    rng = np.random.default_rng(spec.seed)
    map_file = _map_file(spec)
    if map_file is not None:
        path, name = map_file
        grid, cell = scale_to(read_movingai(path), spec.size_m)
        trees: list = []
    elif spec.kind in ARENAS:
        grid, cell, trees = ARENAS[spec.kind](spec, rng)
        name = spec.kind
    else:
        kinds = ", ".join([*ARENAS, *SHIPPED_KINDS])
        raise ValueError(f"unknown arena {spec.kind!r}: use one of {kinds} or a .map file")
    return finish(grid, cell, f"{name}-{spec.size_m:g}m", home=spec.home, n_targets=spec.targets,
                  target_angles_deg=spec.angles(), cylinders=trees)
