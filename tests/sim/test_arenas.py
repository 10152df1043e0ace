"""Arenas: the MovingAI loader, tiling and cropping, generators, home, targets, sealed pockets."""
from __future__ import annotations

import math
import os

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from buzzpy.sim.arena import reachable_from, target_angles
from buzzpy.sim.arenas import ArenaSpec, build
from buzzpy.sim.maps import MapFormatError, read_movingai, scale_to
from tests.conftest import NO_SHARED, SHARED

MAPS = SHARED / "maps" if SHARED else None
needs_maps = pytest.mark.skipif(MAPS is None or not MAPS.is_dir(), reason=NO_SHARED)


def write_map(path, rows, header=None):
    h, w = len(rows), len(rows[0])
    path.write_text((header or f"type octile\nheight {h}\nwidth {w}\nmap\n") + "\n".join(rows) + "\n")
    return str(path)


def test_map_characters_and_orientation(tmp_path):
    path = write_map(tmp_path / "tiny.map", ["@..T", ".GS.", "W..O"])
    grid = read_movingai(path)
    # row 0 of the file is the north edge: it becomes the last row of the grid
    assert grid.tolist() == [[False, False, False, True], [False, False, False, False], [True, False, False, True]]


@pytest.mark.parametrize("rows, header, words", [
    (["..", ".."], "type octile\nheight 3\nwidth 2\nmap\n", "2 map rows"),
    (["...", ".."], "type octile\nheight 2\nwidth 3\nmap\n", "2 columns"),
    (["..", ".x"], None, "unknown map character 'x'"),
    (["..", ".."], "type octile\nheight two\nwidth 2\nmap\n", "integer"),
])
def test_malformed_maps_are_clear_errors(tmp_path, rows, header, words):
    path = write_map(tmp_path / "bad.map", rows, header)
    with pytest.raises(MapFormatError, match=words):
        read_movingai(path)


def test_a_map_file_without_its_grid_is_a_clear_error(tmp_path):
    path = tmp_path / "header_only.map"
    path.write_text("type octile\nheight 2\nwidth 2\n")
    with pytest.raises(MapFormatError, match="no 'map' line"):
        read_movingai(str(path))


def test_a_line_that_is_not_a_header_is_a_clear_error(tmp_path):
    path = write_map(tmp_path / "bad.map", ["..", ".."], "type octile\nheight 2\nwidth 2\n")
    with pytest.raises(MapFormatError, match="bad.map:4: expected 'type octile'"):
        read_movingai(path)


def test_tiling_and_cropping_sizes():
    grid = np.zeros((256, 256), dtype=bool)
    for size, cells in ((15, 128), (30, 256), (60, 512), (120, 1024)):
        scaled, cell = scale_to(grid, size)
        assert scaled.shape == (cells, cells)
        assert math.isclose(scaled.shape[0] * cell, size)


@needs_maps
@pytest.mark.parametrize("name", ["street/Berlin_0_256.map", "street/Paris_1_512.map", "maze/maze512-32-0.map"])
@pytest.mark.parametrize("size", [15, 30, 60, 120])
def test_shared_maps_build_into_connected_arenas(name, size):
    arena = build(ArenaSpec(str(MAPS / name), size))
    assert math.isclose(arena.size_m, size)
    reach = reachable_from(arena.grid, arena.cell_of(*arena.home))
    assert reach.sum() == arena.free_cells()          # unreachable pockets were sealed
    assert arena.free_cells() > 0.4 * arena.grid.size  # and tiles are joined, not sealed off
    assert all(arena.is_free(*t) for t in arena.targets)


@pytest.mark.parametrize("kind, folder", [("street", "street"), ("mazes", "maze")])
def test_shipped_maps_are_picked_by_the_seed_and_tiled(kind, folder):
    from buzzpy.sim.maps import shipped_maps
    maps = shipped_maps(folder)
    assert len(maps) >= 7
    names = [build(ArenaSpec(kind, 30, seed=seed)).name for seed in range(len(maps) + 1)]
    assert len(set(names[:-1])) == len(maps)            # every seed of a cycle, another map
    assert names[-1] == names[0]                          # then round again
    assert names[1] == f"{folder}:{os.path.basename(maps[1]).split('.')[0]}-30m"
    small, tiled = build(ArenaSpec(kind, 30, seed=1)), build(ArenaSpec(kind, 60, seed=1))
    assert np.array_equal(small.grid, read_movingai(maps[1]) | small.grid)   # the file, plus sealed pockets
    assert tiled.grid.shape == (2 * small.grid.shape[0], 2 * small.grid.shape[1])
    reach = reachable_from(tiled.grid, tiled.cell_of(*tiled.home))
    assert reach.sum() == tiled.free_cells() > 0.3 * tiled.grid.size
    assert all(tiled.is_free(*t) for t in tiled.targets)


@pytest.mark.parametrize("kind", ["urban", "maze", "forest", "empty"])
def test_generated_arenas_are_seeded_and_reachable(kind):
    a, b = build(ArenaSpec(kind, 30, seed=4)), build(ArenaSpec(kind, 30, seed=4))
    assert np.array_equal(a.grid, b.grid)
    reach = reachable_from(a.grid, a.cell_of(*a.home))
    assert reach.sum() == a.free_cells()
    assert a.is_free(*a.home) and all(a.is_free(*t) for t in a.targets)
    if kind != "empty":
        assert not np.array_equal(a.grid, build(ArenaSpec(kind, 30, seed=5)).grid)


def test_forest_density_is_an_area_fraction():
    arena = build(ArenaSpec("forest", 30, seed=2, options={"density": 0.1, "radius_m": 0.2}))
    covered = sum(math.pi * r * r for _, _, r in arena.cylinders) / 30 ** 2
    assert 0.08 <= covered <= 0.1


def test_home_at_centre_and_targets_on_the_border_at_the_papers_angles():
    arena = build(ArenaSpec("empty", 30, targets=4))
    assert np.allclose(arena.home, (15, 15), atol=0.1)
    bearings = [math.degrees(math.atan2(y - 15, x - 15)) % 360 for x, y in arena.targets]
    assert np.allclose(bearings, [0, 180, 90, 270], atol=1.0)
    assert all(max(abs(x - 15), abs(y - 15)) > 13 for x, y in arena.targets)
    one = build(ArenaSpec("empty", 30, targets=1)).targets[0]
    assert one[0] > 28 and one[1] > 28  # a single target sits in a corner
    assert target_angles(8)[4:] == [45.0, 135.0, 225.0, 315.0]


def test_home_leaves_a_pocket_whose_ways_out_are_narrower_than_a_robot():
    """A 20 m arena whose centre lies in a 3 m box of walls with one 0.2 m gap (a robot is
    0.14 m across: the MovingAI map London_0 tiled 2x2 had such a pocket at its centre, and
    a worker that started in it never got out). Home moves to the open beside it; a target
    sealed off the same way is placed where robots can reach."""
    from buzzpy.sim.arena import finish
    cell = 0.1
    grid = np.zeros((200, 200), dtype=bool)
    grid[85, 85:116] = grid[115, 85:116] = True        # the box round the centre (8.5-11.5 m)
    grid[85:116, 85] = grid[85:116, 115] = True
    grid[115, 99:101] = False                          # its only gap: two cells, 0.2 m
    grid[170, 160:200] = grid[160:200, 170] = True     # the corner a target goes to ...
    grid[170, 184:186] = False                         # ... behind another 0.2 m gap
    arena = finish(grid, cell, "pocket", n_targets=1)
    hx, hy = arena.home
    assert not (8.5 <= hx <= 11.5 and 8.5 <= hy <= 11.5)            # out of the box
    assert math.hypot(hx - 10, hy - 10) < 2.5                        # and still near the centre
    tx, ty = arena.targets[0]
    assert not (tx > 17 and ty > 17)                                 # not in the sealed corner
    open_home = finish(np.zeros((200, 200), dtype=bool), cell, "open", n_targets=1)
    assert np.allclose(open_home.home, (10.05, 10.05))               # in the open, home stays put
    assert open_home.targets[0][0] > 18 and open_home.targets[0][1] > 18


def test_the_way_to_a_target_goes_round_walls_and_through_gaps_a_robot_fits():
    """A wall across a 10 m arena at x = 5 m, open only at its north end: the way from
    (2, 2) to (8, 2) goes up and down again, about 16 m against 6 m in a straight line. A
    gap narrower than a robot (0.14 m across) is no way at all."""
    from buzzpy.sim.arena import Arena, way_m
    cell = 0.1
    grid = np.zeros((100, 100), dtype=bool)
    grid[:90, 50] = True                                  # the wall, 9 m of 10 m
    arena = Arena(grid, cell)
    assert way_m(arena, (2, 2), (2, 8)) == pytest.approx(6.0, abs=0.15)          # same side: straight
    assert 15.0 < way_m(arena, (2, 2), (8, 2)) < 17.0                            # round the wall's end
    grid[90:, 50] = True
    grid[95, 50] = False                                  # now only a 0.1 m slit
    assert way_m(Arena(grid, cell), (2, 2), (8, 2)) is None
    coarse = np.ones((5, 5), dtype=bool)                  # 1 m cells: a corridor one cell wide
    coarse[2, :] = False
    assert way_m(Arena(coarse, 1.0), (0.5, 2.5), (4.5, 2.5)) == pytest.approx(4.0)


def test_unknown_arena_kind_is_a_clear_error():
    with pytest.raises(ValueError, match="unknown arena 'moon'"):
        build(ArenaSpec("moon", 30))


def _breadth_first(grid, start):
    """Cell by cell, the plain way: what reachable_from's runs must agree with."""
    from collections import deque
    rows, cols = grid.shape
    seen = np.zeros_like(grid, dtype=bool)
    sx, sy = start
    if grid[sy, sx]:
        return seen
    queue, seen[sy, sx] = deque([(sx, sy)]), True
    while queue:
        x, y = queue.popleft()
        for nx, ny in ((x + 1, y), (x - 1, y), (x, y + 1), (x, y - 1)):
            if 0 <= nx < cols and 0 <= ny < rows and not seen[ny, nx] and not grid[ny, nx]:
                seen[ny, nx] = True
                queue.append((nx, ny))
    return seen


@settings(max_examples=200, deadline=None)
@given(st.integers(1, 40), st.integers(1, 40), st.floats(0.05, 0.8), st.integers(0, 2**32 - 1), st.data())
def test_reachable_cells_are_those_a_cell_by_cell_search_reaches(rows, cols, density, seed, data):
    grid = np.random.default_rng(seed).random((rows, cols)) < density
    start = (data.draw(st.integers(0, cols - 1)), data.draw(st.integers(0, rows - 1)))
    assert np.array_equal(reachable_from(grid, start), _breadth_first(grid, start))
