"""The planner's shortcuts give the answers the plain computation gives.

A guide's map is mostly unknown; planning searches only the window of open cells, finds
frontier clusters from the frontier cells alone, and does not search again while nothing
that decides the answer has changed. Each of these must leave the answers unchanged (the
mission's trajectories are compared bit for bit between versions)."""
from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from buzzpy.behaviours.explorer import Explorer, _goal_cells
from buzzpy.behaviours.grid import OccupancyGrid, _clusters
from buzzpy.behaviours import planning
from buzzpy.behaviours.planning import _evenly, astar_field, cost_field

grids = st.integers(0, 2**32 - 1).map(lambda seed: np.random.default_rng(seed))


def _random_blocked(rng: np.random.Generator, rows: int, cols: int) -> np.ndarray:
    return rng.random((rows, cols)) < rng.uniform(0.1, 0.5)


@settings(max_examples=60, deadline=None)
@given(grids, st.integers(1, 6), st.integers(1, 6), st.booleans())
def test_a_field_does_not_depend_on_the_blocked_cells_around_the_open_ones(rng, pad_y, pad_x, with_goal):
    """The same open cells inside a bigger, blocked grid give the same costs, to the bit."""
    small = _random_blocked(rng, 12, 15)
    extra = np.where(rng.random(small.shape) < 0.3, 2.0, 0.0)
    start = (int(rng.integers(1, 14)), int(rng.integers(1, 11)))   # a start's neighbours are opened
    goal = (int(rng.integers(15)), int(rng.integers(12)))
    big = np.ones((12 + 2 * pad_y, 15 + 2 * pad_x), dtype=bool)
    big[pad_y:pad_y + 12, pad_x:pad_x + 15] = small
    big_extra = np.zeros(big.shape)
    big_extra[pad_y:pad_y + 12, pad_x:pad_x + 15] = extra
    if with_goal:
        inner = astar_field(small, start, goal, extra)
        outer = astar_field(big, (start[0] + pad_x, start[1] + pad_y), (goal[0] + pad_x, goal[1] + pad_y), big_extra)
    else:
        inner = cost_field(small, start, extra)
        outer = cost_field(big, (start[0] + pad_x, start[1] + pad_y), big_extra)
    assert np.array_equal(outer[pad_y:pad_y + 12, pad_x:pad_x + 15], inner)
    outside = np.ones(big.shape, dtype=bool)
    outside[pad_y:pad_y + 12, pad_x:pad_x + 15] = False
    assert np.isinf(outer[outside]).all()


@settings(max_examples=80, deadline=None)
@given(grids, st.sampled_from([(12, 15), (40, 50)]))
def test_a_goal_closed_off_from_the_start_is_found_unreachable_without_searching_the_map(rng, shape):
    """A* says "no way" exactly when the full cost field does: the check from the goal's side
    (a small region closed off, or a blocked goal) answers for it, and a goal in a region
    too big to check is left to A*."""
    rows, cols = shape
    blocked = _random_blocked(rng, rows, cols)
    start = (int(rng.integers(cols)), int(rng.integers(rows)))
    goal = (int(rng.integers(cols)), int(rng.integers(rows)))
    everywhere = cost_field(blocked, start)[goal[1], goal[0]]
    to_goal = astar_field(blocked, start, goal)[goal[1], goal[0]]
    assert math.isinf(to_goal) == math.isinf(everywhere)
    if math.isfinite(everywhere):
        assert math.isclose(to_goal, everywhere)


@settings(max_examples=60, deadline=None)
@given(grids, st.sampled_from([(12, 15), (40, 50)]))
def test_the_compiled_field_is_the_python_one_to_the_bit(rng, shape):
    """A host with scipy and one without plan the same paths: the fields are equal to the
    bit, prices beside walls included (a last-bit difference breaks frontier ties apart)."""
    if planning.compiled_dijkstra is None:
        pytest.skip("scipy is not installed: only the Python search runs")
    rows, cols = shape
    blocked = _random_blocked(rng, rows, cols)
    extra = np.where(rng.random(shape) < 0.3, 2.0, 0.0) + np.where(rng.random(shape) < 0.2, 5.0, 0.0)
    start = (int(rng.integers(cols)), int(rng.integers(rows)))
    compiled = cost_field(blocked, start, extra)
    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(planning, "compiled_dijkstra", None)
        python = cost_field(blocked, start, extra)
    assert np.array_equal(compiled, python)


def _clusters_cell_by_cell(mask: np.ndarray) -> list[list[tuple[int, int]]]:
    """8-connected components, depth first from each unseen cell in row order, neighbours
    by dy then dx: the order the planner's choice of goal cell depends on."""
    rows, cols = mask.shape
    seen = np.zeros_like(mask)
    out = []
    for iy in range(rows):
        for ix in range(cols):
            if not mask[iy, ix] or seen[iy, ix]:
                continue
            seen[iy, ix] = True
            stack, members = [(iy, ix)], []
            while stack:
                y, x = stack.pop()
                members.append((x, y))
                for dy in (-1, 0, 1):
                    for dx in (-1, 0, 1):
                        ny, nx = y + dy, x + dx
                        if 0 <= ny < rows and 0 <= nx < cols and mask[ny, nx] and not seen[ny, nx]:
                            seen[ny, nx] = True
                            stack.append((ny, nx))
            out.append(members)
    out.sort(key=len, reverse=True)
    return out


@settings(max_examples=60, deadline=None)
@given(grids)
def test_frontier_clusters_keep_their_cells_in_search_order(rng):
    mask = rng.random((int(rng.integers(1, 20)), int(rng.integers(1, 20)))) < rng.uniform(0.05, 0.6)
    found = [[tuple(cell) for cell in c.tolist()] for c in _clusters(mask)]
    assert found == _clusters_cell_by_cell(mask)


def _walled_in_explorer() -> Explorer:
    """A guide in a closed room of known free cells; unknown space lies beyond the walls."""
    ex = Explorer(size_m=12.0, home=(1.0, 1.0), preferred_rad=0.0)
    g = ex.grid
    g.logodds[:, :] = 0
    g.logodds[2:13, 2:13] = 5            # walls ...
    g.logodds[3:12, 3:12] = -5           # ... around a free room
    g.logodds[5:10, 12] = -5             # a doorway, still closed by the wall's inflation
    g.logodds[5:10, 13] = -5             # and the free cells beyond it, next to unknown space
    g.logodds[4:11, 12] = 5
    return ex


def test_a_guide_asks_again_for_a_frontier_only_when_its_map_has_changed():
    ex = _walled_in_explorer()
    g = ex.grid
    x, y = 1.5, 1.5
    assert ex.choose_frontier(x, y, []) is None
    assert ex.choose_frontier(x, y, []) is None          # nothing changed: the same answer
    g.logodds[g.logodds > 0] = 10                         # confidence grows, the classes stay
    assert ex.choose_frontier(x, y, []) is None
    g.logodds[4:11, 12] = -5                              # the doorway seen open: a way out
    goal = ex.choose_frontier(x, y, [])
    assert goal is not None and goal[0] > 2.4


def test_a_destination_out_of_reach_is_planned_again_once_the_map_opens():
    ex = _walled_in_explorer()
    g = ex.grid
    dest = (10.0, 10.0)                                   # in unknown space, beyond the room's walls
    assert ex._plan(1.5, 1.5, dest) == []
    assert ex._plan(1.5, 1.5, dest) == []
    g.logodds[4:11, 12] = -5                              # the doorway seen open
    path = ex._plan(1.5, 1.5, dest)
    assert path and math.dist(path[-1], dest) < 0.3


def test_frontiers_follow_the_map_when_cells_are_written_directly():
    g = OccupancyGrid(2.0, 0.2)
    g.logodds[:, :5] = -5
    first = g.frontiers(min_size=1)
    assert len(first) == 1 and set(first[0][:, 0].tolist()) == {4}
    g.logodds[:, 5:7] = -5
    again = g.frontiers(min_size=1)
    assert len(again) == 1 and set(again[0][:, 0].tolist()) == {6}


@settings(max_examples=300, deadline=None)
@given(st.integers(0, 700), st.integers(0, 700), st.integers(1, 1401))
def test_lines_are_sampled_as_linspace_samples_them(start, stop, n):
    """Which cells a straight line crosses decides shortcuts; the samples must be linspace's."""
    assert np.array_equal(_evenly(start, stop, n), np.linspace(start, stop, n))


def _goal_cell_one_by_one(field_: np.ndarray, c: np.ndarray):
    """One cluster's goal as the planner first judged it: the reachable cells' first nearest
    the centroid, or, with none reachable, the same among cells with a reachable neighbour."""
    costs = field_[c[:, 1], c[:, 0]]
    if not np.isfinite(costs).any():
        rows, cols = field_.shape
        costs = np.array([min(field_[y + dy, x + dx] for dy in (-1, 0, 1) for dx in (-1, 0, 1)
                              if 0 <= x + dx < cols and 0 <= y + dy < rows) for x, y in c.tolist()])
    ok = np.isfinite(costs)
    if not ok.any():
        return None
    cand = c[ok]
    k = int(np.argmin((cand[:, 0] - c[:, 0].mean()) ** 2 + (cand[:, 1] - c[:, 1].mean()) ** 2))
    return int(cand[k, 0]), int(cand[k, 1]), float(costs[ok][k])


@settings(max_examples=60, deadline=None)
@given(grids)
def test_frontier_goals_for_all_clusters_at_once_are_each_clusters_own(rng):
    shape = (int(rng.integers(3, 25)), int(rng.integers(3, 25)))
    field_ = np.where(rng.random(shape) < 0.6, np.inf, np.round(rng.random(shape) * 20, 1))
    clusters = _clusters(rng.random(shape) < 0.4)
    if not clusters:
        return
    for c, goal in zip(clusters, _goal_cells(field_, clusters)):
        assert goal == _goal_cell_one_by_one(field_, c)
