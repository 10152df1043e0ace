"""Behaviours without the simulator: SGBA transitions, frontiers, planning, map merging."""
from __future__ import annotations

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from buzzpy.behaviours.explorer import Explorer
from buzzpy.behaviours.grid import OccupancyGrid
from buzzpy.behaviours.planning import (cost_field, inflate, nearest_open, path_to, shortcut,
                                       shortcut_line_by_line)
from buzzpy.behaviours.sgba import FAR, FORWARD, ROTATE_TO_GOAL, SGBA, WALL_FOLLOWING, Ranges, fuse

OPEN = Ranges(front=FAR + 1, left=FAR + 1, right=FAR + 1, back=FAR + 1)


def test_sgba_turns_to_its_preferred_heading_then_drives_forward():
    bug = SGBA(preferred_rad=1.0)
    v, w = bug.step(OPEN, heading=0.0, dt=0.1)
    assert bug.state == ROTATE_TO_GOAL and v == 0 and w > 0
    bug.step(OPEN, heading=1.0, dt=0.1)
    assert bug.state == FORWARD
    v, w = bug.step(OPEN, heading=1.0, dt=0.1)
    assert v > 0 and abs(w) < 0.1


def test_sgba_in_a_corridor_follows_the_nearer_wall_and_leaves_it_when_the_way_is_free():
    bug = SGBA(preferred_rad=0.0)
    bug.step(OPEN, 0.0, 0.1)                     # aligned: forward
    blocked = Ranges(front=0.3, left=0.4, right=1.5, back=FAR + 1)
    bug.step(blocked, 0.0, 0.1)
    assert bug.state == WALL_FOLLOWING and bug.direction == -1   # the left wall is nearer: keep it on the left
    along = Ranges(front=FAR + 1, left=0.3, right=1.5, back=FAR + 1)
    v, w = bug.step(along, math.pi / 2, 0.1)     # heading along the wall, at the reference distance
    assert v > 0 and abs(w) < 0.2
    for _ in range(20):                          # the preferred heading (0) is to the right, the free side
        bug.step(along, 0.5, 0.1)
    assert bug.state == ROTATE_TO_GOAL


def test_sgba_loop_detection_reverses_the_next_wall_direction():
    bug = SGBA(preferred_rad=0.0)
    bug.state, bug.direction = WALL_FOLLOWING, 1
    bug.hit_point, bug.hit_wanted = (0.0, 0.0), 0.0
    bug.x, bug.y = -1.0, 0.05                    # came round to the far side of the hit point
    bug.step(Ranges(front=0.3, left=FAR + 1, right=0.3, back=FAR + 1), math.pi, 0.1)
    assert bug.reverse_next
    bug.state = FORWARD
    bug.step(Ranges(front=0.3, left=1.0, right=0.5, back=FAR + 1), 0.0, 0.1)
    assert bug.state == WALL_FOLLOWING and bug.direction == -1


def _circle(bug: SGBA, seconds: float, radius_m: float = 0.5) -> None:
    """Drive the bug round a small circle (what a robot going round one block looks like to
    its dead reckoning), in 0.1 s steps."""
    for k in range(int(seconds / 0.1)):
        a = 0.1 * k / 2.0
        bug.x, bug.y = radius_m * math.cos(a), radius_m * math.sin(a)
        bug.step(Ranges(front=FAR + 1, left=FAR + 1, right=0.3, back=FAR + 1), a, 0.1)


def test_sgba_outbound_and_circling_for_a_minute_turns_its_preferred_heading():
    """A bug with a fixed heading can go round one block for ever (on the street maps, 12 of
    16 egalitarian workers did, for the whole 3.3 h run)."""
    bug = SGBA(preferred_rad=0.5)
    _circle(bug, bug.params.stall_s - 1.0)
    assert bug.wanted == 0.5                              # not yet a minute
    _circle(bug, 2.0)
    assert math.isclose(bug.wanted, 0.5 + bug.params.stall_turn_rad) and bug.state == ROTATE_TO_GOAL


def test_sgba_that_gets_somewhere_or_is_homing_keeps_its_heading():
    travelling = SGBA(preferred_rad=0.0)
    for k in range(int(2 * travelling.params.stall_s / 0.1)):
        travelling.step(OPEN, 0.0, 0.1)                   # straight ahead, 0.5 m/s
    assert travelling.wanted == 0.0 and travelling.x > 2 * travelling.params.stall_m
    homing = SGBA(preferred_rad=0.0)
    homing.go_inbound()
    wanted = homing.wanted
    homing.histogram = [0] * 8                            # no gradient to follow: only the stall rule could turn it
    _circle(homing, 2 * homing.params.stall_s)
    assert homing.wanted == wanted


def test_inbound_gradient_histogram_points_the_way_home():
    bug = SGBA(preferred_rad=0.0)
    bug.go_inbound()
    assert math.isclose(abs(bug.wanted), math.pi)
    beacon = 60.0
    bug.state = WALL_FOLLOWING
    for _ in range(40):                          # along a wall heading north, the beacon improves
        bug.x, bug.y = 0.0, bug.y + 0.05
        beacon -= 0.2
        bug._sample_gradient(math.pi / 2, beacon)
    assert abs(bug.wanted - math.pi / 2) < 0.3


def test_range_fusion_prefers_infrared_up_close_and_ultrasound_beyond():
    ir = [0.1, math.inf, math.inf, math.inf, 0.2, math.inf, math.inf, math.inf]
    us = [0.9, math.inf, 1.5, 0.3, math.inf]
    r = fuse(ir, us)
    assert (r.front, r.left, r.right, r.back) == (0.1, 1.5, 0.3, 0.2)
    assert fuse([math.inf] * 8, [math.inf] * 5).front > FAR


def small_grid(rows: list[str], cell=1.0) -> OccupancyGrid:
    """'#' occupied, '.' free, ' ' unknown; the first row is the north edge."""
    g = OccupancyGrid(len(rows[0]) * cell, cell)
    for r, line in enumerate(reversed(rows)):
        for c, ch in enumerate(line):
            g.logodds[r, c] = {"#": 5, ".": -5, " ": 0}[ch]
    return g


def test_frontiers_are_free_cells_next_to_unknown_grouped_8_connected():
    g = small_grid(["#######",
                    "#...  #",
                    "#...  #",
                    "#######"])
    clusters = g.frontiers(min_size=1)
    assert len(clusters) == 1 and sorted(map(tuple, clusters[0].tolist())) == [(3, 1), (3, 2)]


def test_frontier_choice_follows_the_preferred_direction_between_equal_frontiers():
    # frontier cells need at least 1 cell: min_size=1 for this tiny map
    rows = ["############",
            "  ........  ",   # a corridor (3 cells wide: walls are inflated by a cell)
            "  ........  ",   # whose two ends open onto unknown space
            "  ........  ",
            "############"]
    g = small_grid(rows)
    assert len(g.frontiers(min_size=1)) == 2
    for preferred, expect_east in ((0.0, True), (math.pi, False)):
        ex = Explorer(12.0, home=(6.0, 2.5), preferred_rad=preferred)
        ex.grid = g
        ex.params = type(ex.params)(cell_m=1.0, inflate_m=0.1, w_pref=2.0, min_frontier_cells=1)
        goal = ex.choose_frontier(6.0, 2.5, [])
        assert (goal[0] > 6.0) == expect_east


def test_planning_goes_round_walls_and_reports_unreachable_goals():
    blocked = np.zeros((5, 7), dtype=bool)
    blocked[0:4, 3] = True                       # a wall with a gap at the top row
    field = cost_field(blocked, (0, 0))
    path = path_to(field, (6, 0))
    assert path[0] == (0, 0) and path[-1] == (6, 0)
    assert all(not blocked[y, x] for x, y in path) and any(y == 4 for _, y in path)
    blocked[4, 3] = True
    assert path_to(cost_field(blocked, (0, 0)), (6, 0)) is None
    assert inflate(np.eye(3, dtype=bool), 1).all()


def test_a_scan_marks_free_space_and_hits_and_maps_merge():
    a, b = OccupancyGrid(10.0, 0.5), OccupancyGrid(10.0, 0.5)
    ranges = np.full(64, 4.0)
    ranges[0] = 2.0                               # a wall 2 m east of (5, 5)
    a.integrate_scan(5.0, 5.0, 0.0, ranges, 4.0)
    assert a.occupied()[10, 14] and a.free()[10, 12] and not a.known()[0, 0]
    idx, values = a.delta()
    b.merge(idx, values)
    assert np.array_equal(a.occupied(), b.occupied()) and np.array_equal(a.free(), b.free())


def test_a_destination_against_a_wall_is_reached_at_the_open_cell_nearest_it():
    blocked = np.zeros((5, 5), dtype=bool)
    blocked[:, 4] = True
    assert nearest_open(blocked, (4, 2), 2) == (3, 2)
    assert nearest_open(blocked, (1, 1), 2) == (1, 1)
    assert nearest_open(np.ones((3, 3), dtype=bool), (1, 1), 1) is None


def test_a_destination_beside_a_thin_wall_is_reached_on_its_own_side():
    """The open cell nearest home can lie across a thin maze wall (a long way round): a
    robot must stop on home's side of the wall, or nowhere on this map."""
    walls = np.zeros((7, 9), dtype=bool)
    walls[:, 4] = True                            # a thin wall down the middle
    blocked = walls.copy()
    blocked[:, 3:6] = True                        # grown by a cell each side
    blocked[1:6, 0:3] = True                      # and home's side unknown near home
    home = (3, 3)
    assert nearest_open(blocked, home, 3) == (6, 3)                   # without walls: across it
    assert nearest_open(blocked, home, 3, walls=walls) == (2, 0)      # with them: home's side
    assert nearest_open(blocked, home, 1, walls=walls) is None        # none on its side within reach
    assert nearest_open(blocked, (4, 3), 3, walls=walls) == (6, 3)    # a goal inside the wall: the nearest


def test_shortcuts_keep_off_walls_the_path_itself_kept_off():
    near_walls = np.zeros((5, 9), dtype=bool)
    near_walls[2, 4] = True                       # one cell near a wall, in the middle
    path = [(0, 2), (1, 1), (2, 1), (3, 1), (4, 1), (5, 1), (6, 1), (7, 1), (8, 2)]
    # the straight line (0,2)-(8,2) crosses the near-wall cell the path avoided: not taken
    assert (8, 2) != shortcut(path, near_walls, keep_clear=True)[1]
    path_through = [(x, 2) for x in range(9)]    # a path that had to pass it may be straightened
    assert shortcut(path_through, near_walls, keep_clear=True) == [(0, 2), (8, 2)]


@given(st.integers(0, 2**32 - 1), st.booleans())
@settings(max_examples=60)
def test_shortcuts_drawn_in_batches_are_the_line_by_line_ones(seed, keep_clear):
    rng = np.random.default_rng(seed)
    rows, cols = int(rng.integers(3, 40)), int(rng.integers(3, 40))
    blocked = rng.random((rows, cols)) < rng.uniform(0.0, 0.5)
    x, y = int(rng.integers(cols)), int(rng.integers(rows))
    path = [(x, y)]
    revisits = rng.random() < 0.2                          # no shortest path does, but shortcut allows it
    for _ in range(int(rng.integers(1, 200))):            # a winding walk
        steps = [(x + dx, y + dy) for dx in (-1, 0, 1) for dy in (-1, 0, 1)
                 if (dx or dy) and 0 <= x + dx < cols and 0 <= y + dy < rows
                 and (revisits or (x + dx, y + dy) not in path)]
        if not steps:
            break
        x, y = steps[int(rng.integers(len(steps)))]
        path.append((x, y))
    assert shortcut(path, blocked, keep_clear) == shortcut_line_by_line(path, blocked, keep_clear)


def _corridor_explorer():
    """A 6 m x 6 m map, all seen free, with a wall across x = 3 m from y = 0 to 4 m."""
    ex = Explorer(6.0, home=(1.0, 1.0), preferred_rad=0.0)
    g = ex.grid
    g.logodds[:, :] = -5
    wall_x = int(3.0 / g.cell_m)
    g.logodds[: int(4.0 / g.cell_m), wall_x] = 50
    return ex


def test_sight_of_a_destination_needs_no_mapped_wall_in_between():
    ex = _corridor_explorer()
    assert ex.sees(1.0, 1.0, (2.0, 2.0))
    assert not ex.sees(2.0, 1.0, (4.0, 1.0))


def test_go_to_plans_round_the_wall_and_arrives_within_sight():
    ex = _corridor_explorer()
    path = ex._plan(1.0, 1.0, (5.0, 1.0))
    assert path[-1] == (5.0, 1.0)
    assert max(py for _, py in path) > 4.0            # round the end of the wall, not through it
    _, _, arrived = ex.go_to_step(2.5, 1.0, 0.0, 0.0, (4.0, 1.0), [9.0] * 8, sight_m=3.0)
    assert not arrived                                    # 1.5 m away but behind the wall
    _, _, arrived = ex.go_to_step(4.5, 2.5, 0.0, 1.0, (4.0, 1.0), [9.0] * 8, sight_m=3.0)
    assert arrived


def test_home_is_never_behind_a_mapped_wall():
    # within the tolerance but behind the wall: the guide's chain waits on the other side
    ex = _corridor_explorer()
    _, _, arrived = ex.go_to_step(2.5, 1.0, 0.0, 0.0, (3.5, 1.0), [9.0] * 8, tolerance_m=2.0)
    assert arrived
    ex = _corridor_explorer()
    _, _, arrived = ex.go_to_step(2.5, 1.0, 0.0, 0.0, (3.5, 1.0), [9.0] * 8, tolerance_m=2.0,
                                  tolerance_needs_sight=True)
    assert not arrived
    _, _, arrived = ex.go_to_step(3.6, 1.5, 0.0, 1.0, (3.5, 1.0), [9.0] * 8, tolerance_m=2.0,
                                  tolerance_needs_sight=True)
    assert arrived


def test_a_guide_making_way_round_a_wall_is_not_stalled():
    """Progress toward a destination is measured along the way planned, not the straight
    line: behind a wall the way is several times longer, and a guide that compared the two
    closed the corridor ahead of it as a squeeze after ten seconds of steady driving."""
    ex = _corridor_explorer()
    x, y, dest = 2.5, 1.0, (3.5, 1.0)        # 1 m apart, the wall between: about 7 m round it
    t, dt, speed = 0.0, 0.1, 0.4
    while t < 15.0:
        _, _, arrived = ex.go_to_step(x, y, 0.0, t, dest, [9.0] * 8)
        assert not arrived and ex.closed == [], f"stalled at {t:.1f} s, at ({x:.2f}, {y:.2f})"
        wx, wy = ex.path[0]
        step = min(speed * dt, math.hypot(wx - x, wy - y))
        heading = math.atan2(wy - y, wx - x)
        x, y = x + step * math.cos(heading), y + step * math.sin(heading)
        t += dt
    assert x > 3.2                            # round the wall's end, on the far side


def test_go_to_in_sight_asks_for_no_mapped_wall_between_it_and_the_destination():
    """The mission's pickup goes to a follower heard through a thin maze wall: ``go_to``'s
    fourth argument makes arriving within the tolerance need sight of the spot too."""
    from buzzpy.behaviours.agent import MissionAgent

    class Recorder:
        def __init__(self):
            self.options = []

        def _go(self, dest, **options):
            self.options.append((dest, options))
            return False

    r = Recorder()
    MissionAgent._go_to(r, None, [None, 3.0, 4.0])
    MissionAgent._go_to(r, None, [None, 3.0, 4.0, 0.5, 1])
    MissionAgent._go_to(r, None, [None, 3.0, 4.0, None, None])
    assert [o["tolerance_needs_sight"] for _, o in r.options] == [False, True, False]
    assert r.options[1] == ((3.0, 4.0), {"speed_mps": 0.5, "tolerance_needs_sight": True})
