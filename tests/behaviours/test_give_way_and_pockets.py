"""Robots holding still make way; a guide between trees still finds a way out; a squeeze
it is stuck at is planned around; robots start in view of home."""
from __future__ import annotations

import math

import numpy as np

from buzzpy.behaviours.explorer import Explorer, Params
from buzzpy.behaviours.give_way import GiveWayParams, give_way
from buzzpy.sim.arena import Arena
from buzzpy.sim.world import start_positions

CLEAR = [9.0] * 8


def _known_free(size_m: float) -> Explorer:
    """A guide at home (1, 1) whose map of a square arena of ``size_m`` is all known free."""
    ex = Explorer(size_m, home=(1.0, 1.0), preferred_rad=0.0)
    ex.grid.logodds[:, :] = -5
    return ex


def test_nobody_close_means_standing_still():
    assert give_way([(1.0, 0.0), (0.5, 2.0)], CLEAR) == (0.0, 0.0)


def test_a_robot_coming_from_ahead_pushes_a_waiting_one_back_and_to_one_side():
    v, w = give_way([(0.2, 0.0)], CLEAR)
    assert v < 0.0            # backs away from the robot in front ...
    assert w != 0.0           # ... turning, so that it slides out of the line between them


def test_the_side_is_the_same_for_both_robots_of_a_meeting():
    # each slides to its own left as it faces the other, as traffic keeps to one side, so they pass
    params = GiveWayParams(side_rad=1.0)
    v, w = give_way([(0.2, -math.pi / 2)], CLEAR, params)  # a robot on my right: facing it, my left is ahead
    assert v > 0.0 and w > 0.0                              # forward, turning left
    v, w = give_way([(0.2, math.pi / 2)], CLEAR, params)   # on my left: facing it, my left is behind me
    assert v < 0.0


def test_an_obstacle_in_the_way_stops_the_motion_but_not_the_turn():
    near = [9.0] * 8
    near[4] = 0.02            # something right behind
    v, w = give_way([(0.2, 0.0)], near)
    assert v == 0.0 and w != 0.0


def _pocket_explorer() -> Explorer:
    """A 6 m map, all known free, with a ring of single-cell 'trees' round (3, 3) whose
    gaps are one cell wide: closed once walls are grown, open between the walls."""
    ex = _known_free(6.0)
    g = ex.grid
    c = int(3.0 / g.cell_m)
    for k in range(-4, 5, 2):
        for (x, y) in ((c + k, c - 4), (c + k, c + 4), (c - 4, c + k), (c + 4, c + k)):
            g.logodds[y, x] = 50
    return ex


def test_a_guide_in_a_pocket_between_trees_plans_between_the_walls_themselves():
    ex = _pocket_explorer()
    assert ex._plan_on(3.0, 3.0, (0.5, 0.5), known_only=False) == []    # sealed by the grown walls
    path = ex._plan(3.0, 3.0, (0.5, 0.5))
    assert path and path[-1] == (0.5, 0.5)


def test_a_squeeze_the_guide_is_stuck_at_is_closed_for_a_while():
    ex = _known_free(6.0)
    ex.path = [(3.0, 1.0)]
    ex._close_ahead(1.0, 1.0, 0.0, t=10.0)
    cx, cy, until = ex.closed[0]
    assert (cx, cy) == ex.grid.cell(1.0 + ex.params.closed_m, 1.0) and until == 10.0 + ex.params.closed_s
    blocked = ex._blocked(unknown_blocks=False, at=(1.0, 1.0))
    assert blocked[cy, cx] and not blocked[ex.grid.cell(1.0, 1.0)[::-1]]   # never the robot's own cell
    ex.go_to_step(1.0, 1.0, 0.0, until + 1.0, (5.0, 5.0), CLEAR)
    assert ex.closed == []                                                     # expired


def test_a_squeeze_closed_while_exploring_opens_again_in_time():
    """It may be the only way out of the pocket the guide squeezed into: a guide that kept
    it closed turned on the spot for the rest of a 60 m mission."""
    ex = _known_free(6.0)
    ex.grid.logodds[:, int(5.0 / ex.grid.cell_m):] = 0      # unknown beyond x = 5 m: frontiers
    ex._close_ahead(1.0, 1.0, 0.0, t=10.0)
    until = ex.closed[0][2]
    ex.explore_step(1.0, 1.0, 0.0, until - 1.0, CLEAR)
    assert len(ex.closed) == 1                                                 # still closed
    ex.explore_step(1.0, 1.0, 0.0, until + 1.0, CLEAR)
    assert ex.closed == []


def test_a_stuck_guide_gives_up_a_frontier_whose_best_cell_keeps_changing():
    """Cells of one frontier take turns as its best cell while the guide is stuck before
    it; each turn used to restart the stall timer, and a forest guide stood 1,700 s before
    a frontier half a metre away."""
    ex = _known_free(6.0)
    cells = iter([(1.5, 1.2), (1.5, 1.0)] * 100)
    ex.choose_frontier = lambda x, y, others, squeeze=False: next(cells)
    ex._path_from_field = lambda goal: [goal]
    t = 0.0
    while t < ex.params.stall_s + 2 * ex.params.replan_s and not ex.banned:
        ex.explore_step(1.0, 1.0, 0.0, t, CLEAR)                              # the guide does not move
        t += 0.1
    assert ex.banned, "the stall timer never ran out"


def test_robots_start_in_plain_view_of_home_before_spots_behind_a_wall():
    grid = np.zeros((60, 60), dtype=bool)
    grid[10:50, 31] = True             # a wall just east of home at (3.0, 3.0)
    arena = Arena(grid=grid, cell_m=0.1, home=(3.0, 3.0), targets=[(5.5, 5.5)])
    spots = start_positions(arena, 9)
    assert all(x < 3.1 for x, _ in spots)            # nobody parked behind the wall


def test_a_guide_that_gave_up_every_frontier_in_reach_tries_them_again():
    """A street map's two guides had banned the last frontiers they could reach and stood
    turning on the spot for three hours, the target unfound."""
    ex = _known_free(6.0)
    ex.grid.logodds[:, int(5.0 / ex.grid.cell_m):] = 0      # unknown beyond x = 5 m: one frontier
    frontier = ex.choose_frontier(1.0, 1.0, [])
    ex.banned.append(frontier)                               # given up once
    assert ex.choose_frontier(1.0, 1.0, []) is None
    ex.explore_step(1.0, 1.0, 0.0, 0.0, CLEAR)
    assert ex.goal is not None and ex.banned == [] and not ex.exhausted


def _explorer_beside_a_tree_line() -> Explorer:
    """A 12 m map, known free west of a line of one-cell trees at x = 5 m whose gaps are one
    cell wide (shut once walls are grown); unknown east of x = 6 m, a big frontier behind the
    trees; and a small unknown patch in the north-west corner, in reach with the margin."""
    ex = _known_free(12.0)
    g = ex.grid
    line = int(5.0 / g.cell_m)
    g.logodds[::2, line] = 50
    g.logodds[:, int(6.0 / g.cell_m):] = 0
    g.logodds[int(11.4 / g.cell_m):, :int(1.0 / g.cell_m)] = 0
    return ex


def test_a_guide_searching_long_weighs_frontiers_behind_gaps_its_margin_shuts():
    """A 60 m forest's source lay behind gaps narrower than the guides' margin: with frontiers
    in reach elsewhere, two guides mapped 84 % of the forest in 3.33 h and never came near it."""
    ex = _explorer_beside_a_tree_line()
    assert ex.choose_frontier(4.0, 1.0, [])[0] < 1.0                    # the far corner, in reach
    ex = _explorer_beside_a_tree_line()
    assert ex.choose_frontier(4.0, 1.0, [], squeeze=True)[0] > 5.0      # behind the trees
    ex = _explorer_beside_a_tree_line()
    ex.explore_step(4.0, 1.0, 0.0, ex.params.long_search_s - 1.0, CLEAR)
    assert ex.goal[0] < 1.0
    ex = _explorer_beside_a_tree_line()
    ex.explore_step(4.0, 1.0, 0.0, ex.params.long_search_s, CLEAR)
    assert ex.goal[0] > 5.0 and ex.path and any(px > 5.0 for px, _ in ex.path)   # a way through a gap


def _explorer_at_a_frontier_it_cannot_see_into(t: float) -> Explorer:
    """A guide standing at the frontier it went to, its goal, which its scans did not clear
    (the inside of a building seen through a break in its outline), at time ``t``; another
    frontier, smaller, lies in the south-east corner."""
    ex = _known_free(6.0)
    g = ex.grid
    g.logodds[int(4.0 / g.cell_m):int(5.0 / g.cell_m), int(1.5 / g.cell_m):int(3.5 / g.cell_m)] = 0
    g.logodds[:int(0.6 / g.cell_m), int(5.4 / g.cell_m):] = 0
    goal = ex.choose_frontier(1.0, 1.0, [])
    ex.goal, ex.path, ex.planned_at = goal, [goal], t
    ex.explore_step(goal[0], goal[1], 0.0, t, CLEAR)
    return ex


def test_a_guide_searching_long_gives_up_a_frontier_it_reached_and_cannot_see_into():
    """A street map's guide went to and fro for hours between two frontiers into buildings."""
    before = _explorer_at_a_frontier_it_cannot_see_into(Params().long_search_s - 1.0)
    assert before.banned == []
    reached = _explorer_at_a_frontier_it_cannot_see_into(before.params.long_search_s)
    assert len(reached.banned) == 1 and reached.goal[0] > 5.0 and reached.goal[1] < 1.0     # the other one
