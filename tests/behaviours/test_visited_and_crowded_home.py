"""A guide's own track opens a way its map has closed, and a crowded home counts as reached.

Both from the street map Boston_0 with 6 guides: its home is a junction among small
buildings, where the map's walls (as thick as the 0.2 m cells their surface touches) closed
the gaps the guides had driven out through. Five guides stood still "homing", with no path
home even between the walls themselves, and the mission failed."""
from __future__ import annotations

import numpy as np

from buzzpy.behaviours.explorer import SHORT_WAY, Explorer

CLEAR = [9.0] * 8


def _walled_in() -> Explorer:
    """A 6 m map, all known free, with a wall across x = 3 m: the map says there is no way
    from the left half to the right one."""
    ex = Explorer(6.0, home=(1.0, 3.0), preferred_rad=0.0)
    ex.grid.logodds[:, :] = -5
    ex.grid.logodds[:, int(3.0 / ex.grid.cell_m)] = 5
    return ex


def _drive(ex: Explorer, start: tuple[float, float], end: tuple[float, float], steps: int = 100) -> None:
    for k in range(steps + 1):
        f = k / steps
        ex._visit(start[0] + (end[0] - start[0]) * f, start[1] + (end[1] - start[1]) * f)


def test_a_gap_the_guide_drove_through_stays_open_though_its_map_closes_it():
    ex = _walled_in()
    assert ex._plan(5.0, 3.0, (1.0, 3.0)) == []                 # shut out of home by its map
    _drive(ex, (1.0, 3.0), (5.0, 3.0))                          # the way it came (through the "wall")
    path = ex._plan(5.0, 3.0, (1.0, 3.0))
    assert path and path[-1] == (1.0, 3.0)


def test_a_diagonal_track_connects_without_cutting_a_corner():
    ex = _walled_in()
    _drive(ex, (1.0, 1.0), (5.0, 5.0), steps=400)               # crosses the wall diagonally
    ys, xs = np.nonzero(ex.grid.visited)
    cells = set(zip(xs.tolist(), ys.tolist()))
    for cx, cy in cells:                                        # each visited cell but the last has a
        if (cx, cy) == ex.grid.cell(5.0, 5.0):                  # side neighbour further along the track
            continue
        assert (cx + 1, cy) in cells or (cx, cy + 1) in cells
    assert ex._plan(5.0, 5.0, (1.0, 1.0))


def test_the_track_does_not_open_a_squeeze_found_impassable():
    ex = _walled_in()
    _drive(ex, (1.0, 3.0), (5.0, 3.0))
    ex.path = [(2.0, 3.0)]
    ex._close_ahead(2.7, 3.0, 0.0, t=0.0)                       # stuck at the gap
    blocked = ex._blocked(unknown_blocks=False, at=(5.0, 3.0), track=True)
    cx, cy, _ = ex.closed[0]
    assert blocked[cy, cx]


def test_home_in_a_crowded_cluttered_spot_counts_as_reached_by_a_short_way():
    """Within the arrival tolerance, a mapped wall corner between the guide and home hides
    home from view; a short way round it is as good as plain view."""
    ex = Explorer(6.0, home=(3.0, 3.0), preferred_rad=0.0)
    ex.grid.logodds[:, :] = -5
    ex.grid.logodds[int(3.0 / 0.2), int(2.6 / 0.2)] = 5         # one wall cell on the line to home
    x, y = 2.3, 3.0
    assert not ex.sees(x, y, (3.0, 3.0))
    v, w, arrived = ex.go_to_step(x, y, 0.0, 0.0, (3.0, 3.0), CLEAR, tolerance_m=2.0, tolerance_needs_sight=True)
    assert not arrived                       # no way planned yet: its length is not known
    v, w, arrived = ex.go_to_step(x, y, 0.0, 0.1, (3.0, 3.0), CLEAR, tolerance_m=2.0, tolerance_needs_sight=True)
    assert arrived


def test_home_behind_a_real_wall_is_not_reached_by_being_close():
    ex = _walled_in()
    ex.grid.logodds[int(5.5 / 0.2):, int(3.0 / 0.2)] = -5       # the wall has a gap far up
    x, y = 3.5, 3.0                                             # 2.5 m from home, the wall between
    ex.go_to_step(x, y, 0.0, 0.0, (1.0, 3.0), CLEAR, tolerance_m=3.0, tolerance_needs_sight=True)
    assert ex.path and ex._remaining(x, y) > SHORT_WAY * 3.0
    v, w, arrived = ex.go_to_step(x, y, 0.0, 0.1, (1.0, 3.0), CLEAR, tolerance_m=3.0, tolerance_needs_sight=True)
    assert not arrived


def test_the_track_is_a_last_resort_paths_keep_off_it_while_the_map_has_a_way():
    """Paths along the track hug walls: a leader led its chain through its own track in a
    cluttered home and crawled there for 20 minutes, where the map had a way round."""
    ex = _walled_in()
    ex.grid.logodds[int(5.5 / 0.2):, int(3.0 / 0.2)] = -5       # a gap in the wall, far up
    _drive(ex, (1.0, 3.0), (5.0, 3.0))                          # and a track through the wall
    path = ex._plan(5.0, 3.0, (1.0, 3.0))
    assert path and max(py for _, py in path) > 5.0             # round by the gap, not along the track


def test_a_track_that_starts_near_home_leads_there_when_the_map_shuts_home_in():
    """A guide starts at a spot near home, not at home: when home's surroundings are closed
    on its map, its track still leads back to that spot, which is home enough."""
    ex = Explorer(6.0, home=(1.0, 3.0), preferred_rad=0.0)
    g = ex.grid
    g.logodds[:, :] = -5
    c = g.cell(1.0, 3.0)
    g.logodds[c[1] - 3:c[1] + 4, c[0] - 3:c[0] + 4] = 5          # home walled in on the map ...
    g.logodds[c[1] - 2:c[1] + 3, c[0] - 2:c[0] + 3] = -5          # ... round a small open square
    assert ex._plan(5.0, 3.0, (1.0, 3.0)) == []
    _drive(ex, (2.6, 3.0), (5.0, 3.0))                            # its start spot, 1.6 m from home
    path = ex._plan(5.0, 3.0, (1.0, 3.0))
    assert path and abs(path[-1][0] - 2.6) < 0.2 and abs(path[-1][1] - 3.0) < 0.2


def test_a_guide_with_no_way_closes_nothing_while_it_waits():
    """Street map Paris_1 with 4 guides (seed 7): the finder, with no way home, turned on the
    spot; every stall timeout closed the spot ahead of wherever it faced, and a dozen
    closures all round shut it in for good. With no path there is no spot to plan around."""
    ex = _walled_in()                                            # no way from the right half home
    t, yaw = 0.0, 0.0
    for _ in range(400):                                         # 40 s of asking, 4 stall timeouts
        v, w, arrived = ex.go_to_step(5.0, 3.0, yaw, t, (1.0, 3.0), CLEAR)
        assert (v, arrived) == (0.0, False)
        t, yaw = t + 0.1, yaw + w * 0.1
    assert ex.closed == []


def test_a_guide_stuck_on_its_path_still_closes_the_spot():
    ex = _walled_in()
    ex.grid.logodds[:, int(3.0 / ex.grid.cell_m)] = -5           # the wall gone: a way home
    t = 0.0
    for _ in range(200):                                         # 20 s on a path without moving
        ex.go_to_step(5.0, 3.0, 0.0, t, (1.0, 3.0), CLEAR)
        t += 0.1
    assert ex.closed
