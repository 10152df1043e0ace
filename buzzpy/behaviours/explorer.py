"""A guide's navigation: frontier exploration with a preferred direction, and going to
a point (home, a target) on its known map (research/MISSION.md §3).

Frontier utility for guide i with preferred direction theta_i:
    U(f) = w_g size(f)/size_max - w_d path(f)/L - w_h |f - home|/L + w_p cos(angle(f - home) - theta_i)
           - w_o sum_j exp(-|f - g_j|^2 / R^2)
where g_j are the other guides' goals. Paths are planned on the known-free map with
obstacles inflated by the robot's radius plus a margin (unknown cells cost extra when
going somewhere, and are not entered when exploring), and followed by pure pursuit with
the paper's obstacle potential. A guide that has searched for ``Params.long_search_s``
also weighs frontiers reached only between the walls, and gives up frontiers it reached
without seeing beyond them.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Callable

import numpy as np

from buzzpy.behaviours.grid import OccupancyGrid
from buzzpy.behaviours.planning import (astar_field, clear_line, cost_field, inflate, nearest_open, nearest_reached,
                                        path_to, shortcut)
from buzzpy.behaviours.sgba import wrap


# A way no longer than this many times the arrival tolerance counts as in plain view
# (``Explorer._short_way``): round a cell-thick corner, not round a wall.
SHORT_WAY = 1.5


@dataclass(frozen=True)
class Params:
    cell_m: float = 0.2
    inflate_m: float = 0.15          # robot radius + margin
    speed_mps: float = 0.6
    turn_radps: float = 1.5
    lookahead_m: float = 0.5
    goal_tol_m: float = 0.3
    replan_s: float = 5.0
    w_gain: float = 1.0
    w_dist: float = 1.0
    w_home: float = 0.2
    w_pref: float = 0.5
    w_others: float = 1.0
    others_radius_m: float = 3.0
    potential_m: float = 0.5         # the paper's obstacle potential: d_t = 0.5 m, k = 0.2
    potential_k: float = 0.2
    unknown_cost: float = 5.0
    min_frontier_cells: int = 3
    stall_s: float = 15.0            # no progress toward a goal for this long: give it up
    go_stall_s: float = 10.0         # no progress on a go_to for this long: plan around the spot
    banned_radius_m: float = 1.5     # and avoid frontiers this close to it
    stall_arrive_m: float = 3.0      # a go_to stalled this close to its destination counts as arrived
    keep_goal_bonus: float = 0.25    # utility bonus of the frontier being pursued (no flip-flopping)
    same_goal_m: float = 1.0         # a frontier this close to the one pursued is the same goal: it keeps
                                     # the bonus, and the stall timer runs on (cells of one frontier
                                     # take turns as its best cell while the robot is stuck before it)
    clearance_m: float = 0.45        # paths keep this far from walls when they can ...
    clearance_cost: float = 2.0      # ... at this extra price per cell nearer than that
    wedged_m: float = 0.05           # an obstacle this close ahead: back off ...
    backoff_steps: int = 8           # ... for this many control steps
    closed_m: float = 0.3            # stuck on a path: the spot this far ahead is closed for planning ...
    closed_s: float = 120.0          # ... for this long (a squeeze between trees the robot cannot pass)
    # A long search: an hour, twice the paper's slowest mean mission (1,606 s, 60 m forest,
    # 2 guides), so that missions going as the paper's go are never touched by what follows.
    # A guide that has searched this long (1) also weighs the frontiers reached only between
    # the walls: the margin shuts gaps a robot fits through, and a source behind them is never
    # found while frontiers in reach remain elsewhere (a 60 m forest has hundreds); (2) gives up
    # a frontier it reached and still cannot see into (the inside of a building, through a
    # break in its outline): a street map's guide went to and fro between two such for hours.
    long_search_s: float = 3600.0
    squeeze_price_m: float = 9.0     # (1) as if their way were this much longer: what a squeeze that does
                                     # not let it through costs it (stall_s at speed_mps) before it gives up


@dataclass
class NothingFound:
    """A search that found nothing, remembered with the situation it searched in: asked again
    in the same situation, it answers None without searching (a robot with nowhere to go
    asks every step)."""

    situation: tuple | None = None

    def search(self, situation: tuple, find: Callable[[], Any]) -> Any:
        if situation == self.situation:
            return None
        found = find()
        self.situation = None if found else situation
        return found


@dataclass
class Explorer:
    size_m: float
    home: tuple[float, float]
    preferred_rad: float
    params: Params = field(default_factory=Params)

    def __post_init__(self) -> None:
        self.grid = OccupancyGrid(self.size_m, self.params.cell_m)
        self.path: list[tuple[float, float]] = []
        self.goal: tuple[float, float] | None = None
        self.destination: tuple[float, float] | None = None   # set by go_to
        self.path_end: tuple[float, float] | None = None      # where the last go_to path ends
        self.planned_at = -math.inf
        self.exhausted = False
        self.banned: list[tuple[float, float]] = []
        self._go_progress = (math.inf, 0.0)
        self._last_go = -math.inf
        self._progress = (math.inf, 0.0)   # best distance to the goal so far, and when
        self._backoff, self._backoff_turn = 0, 0.0   # control steps left reversing off a wall, and the turn
        self.closed: list[tuple[int, int, float]] = []   # (cell x, cell y, until): squeezes found impassable
        self._no_frontier = NothingFound()      # when no frontier could be reached ...
        self._no_way = NothingFound()           # ... and when no path led to the destination
        self._last_cell: tuple[int, int] | None = None          # where the last scan was taken

    # ---------------------------------------------------------------- map
    def observe(self, x: float, y: float, yaw: float, scan: np.ndarray, max_m: float) -> None:
        self.grid.integrate_scan(x, y, yaw, np.asarray(scan, dtype=float), max_m)
        self._visit(x, y)

    def _visit(self, x: float, y: float) -> None:
        """Mark the robot's cell as visited. Scans come a few centimetres apart, so the cells
        visited in turn touch; a diagonal move also marks the side cell the robot crossed
        (its previous x with its new y, or the other way round, whichever its centre was
        nearer), so that the visited cells connect without cutting a corner."""
        cell = self.grid.cell(x, y)
        last = self._last_cell
        self._last_cell = cell
        if cell == last:
            return
        self.grid.visit(cell)
        if last is not None and abs(cell[0] - last[0]) == 1 and abs(cell[1] - last[1]) == 1:
            cx, cy = self.grid.centre(*cell)
            self.grid.visit((last[0], cell[1]) if abs(x - cx) > abs(y - cy) else (cell[0], last[1]))

    def _blocked(self, unknown_blocks: bool, at: tuple[float, float] | None = None,
                 grown: bool = True, track: bool = False) -> np.ndarray:
        """Cells a path may not enter: walls grown by the robot's radius and a margin, or the
        walls alone when not ``grown`` (and unknown cells if asked). Around ``at``, the robot's
        own position, only the walls themselves count: a robot squeezed between trees stands
        inside their margins and must still get out. With ``track``, the cells the robot has
        been in are open whatever the map says (a last resort: paths along them hug walls).
        Closed squeezes block too."""
        g = self.grid
        cells = max(1, int(math.ceil(self.params.inflate_m / g.cell_m)))
        occupied = g.occupied()
        blocked = inflate(occupied, cells) if grown else occupied.copy()
        if at is not None:
            ax, ay = g.cell(*at)
            r = cells + 1
            window = (slice(max(ay - r, 0), ay + r + 1), slice(max(ax - r, 0), ax + r + 1))
            blocked[window] &= occupied[window]
        if track:
            blocked &= ~g.visited
        for cx, cy, _ in self.closed:
            blocked[max(cy - 1, 0):cy + 2, max(cx - 1, 0):cx + 2] = True
        if at is not None:
            # never close the robot in
            blocked[ay, ax] = occupied[ay, ax] and not (track and g.visited[ay, ax])
        if unknown_blocks:
            blocked |= ~(g.known() | g.visited) if track else ~g.known()
        return blocked

    def _planning_state(self, x: float, y: float) -> tuple:
        """What every path from (x, y) depends on: the map's classes, the robot's cell, the
        closed squeezes and the visited cells (which only grow: their number tells them apart)."""
        return (self.grid.classes(), self.grid.cell(x, y), tuple((cx, cy) for cx, cy, _ in self.closed),
                self.grid.visited_cells)

    def _near_walls(self) -> np.ndarray:
        """Cells closer to a wall than the clearance: passable, but paths avoid them when a
        slightly longer way keeps the robot off the walls (wall ends are where robots snag)."""
        g = self.grid
        return inflate(g.occupied(), max(1, int(math.ceil(self.params.clearance_m / g.cell_m))))

    # ---------------------------------------------------------------- exploring
    def choose_frontier(self, x: float, y: float, others: list[tuple[float, float]],
                        squeeze: bool = False) -> tuple[float, float] | None:
        """The best frontier reachable with walls grown by the margin (with ``squeeze``, or one
        reachable only between the walls, at ``squeeze_price_m`` more); failing that, one
        reachable between the walls themselves (a guide in a pocket between trees); failing
        both, the same along its own track too (a gap it came through closed on its map).

        A guide with no frontier in reach turns on the spot and asks again every step; the
        answer is None again as long as nothing it depends on changed: the map's classes, the
        robot's cell, the closed squeezes and the banned goals (the other guides' goals only
        weigh the frontiers that can be reached)."""
        return self._no_frontier.search(
            self._planning_state(x, y) + (tuple(self.banned), squeeze),
            lambda: (self._choose_frontier_on(x, y, others, True, squeeze=squeeze)
                     or self._choose_frontier_on(x, y, others, False)
                     or self._choose_frontier_on(x, y, others, True, track=True)
                     or self._choose_frontier_on(x, y, others, False, track=True)))

    def _frontier_field(self, x: float, y: float, grown: bool, track: bool) -> tuple[np.ndarray, np.ndarray]:
        """The cost field from the robot to every cell a frontier choice may reach, and the
        cells its paths keep off (for shortcuts)."""
        blocked = self._blocked(unknown_blocks=True, at=(x, y), grown=grown, track=track)
        near_walls = self._near_walls()
        field_ = cost_field(blocked, self.grid.cell(x, y),
                            extra_cost=np.where(near_walls, self.params.clearance_cost, 0.0))
        return field_, blocked | near_walls

    def _choose_frontier_on(self, x: float, y: float, others: list[tuple[float, float]],
                            grown: bool, track: bool = False, squeeze: bool = False) -> tuple[float, float] | None:
        p, g = self.params, self.grid
        clusters = g.frontiers(self.params.min_frontier_cells)
        if not clusters:
            return None
        fields = [self._frontier_field(x, y, grown, track)]
        goals = _goal_cells(fields[0][0], clusters)
        chosen_on = [0] * len(goals)         # which field reaches each cluster's goal
        if squeeze and grown and None in goals:    # a second field only for clusters the margin shuts off
            fields.append(self._frontier_field(x, y, False, track))
            price = p.squeeze_price_m / g.cell_m
            for k, squeezed in enumerate(_goal_cells(fields[1][0], clusters)):
                if goals[k] is None and squeezed is not None:
                    goals[k], chosen_on[k] = (squeezed[0], squeezed[1], squeezed[2] + price), 1
        size_max = max(len(c) for c in clusters)
        hx, hy = self.home
        best, best_u, best_on = None, -math.inf, 0
        banned = self.banned
        for c, goal, on in zip(clusters, goals, chosen_on):
            if goal is None:
                continue            # no cell of it, nor beside it, can be reached
            ix, iy, cost = goal
            fx, fy = g.centre(ix, iy)
            if any((fx - bx) ** 2 + (fy - by) ** 2 < p.banned_radius_m ** 2 for bx, by in banned):
                continue
            path_m = cost * g.cell_m
            u = (p.w_gain * len(c) / size_max - p.w_dist * path_m / self.size_m
                 - p.w_home * math.hypot(fx - hx, fy - hy) / self.size_m
                 + p.w_pref * math.cos(math.atan2(fy - hy, fx - hx) - self.preferred_rad)
                 - p.w_others * sum(math.exp(-((fx - ox) ** 2 + (fy - oy) ** 2) / p.others_radius_m ** 2)
                                    for ox, oy in others))
            if self._same_goal((fx, fy)):
                u += p.keep_goal_bonus
            if u > best_u:
                best, best_u, best_on = (fx, fy), u, on
                self._best_cell = (ix, iy)
        self._last_field, self._last_blocked = fields[best_on]      # the path is read off it
        return best

    def explore_step(self, x: float, y: float, yaw: float, t: float, near: list[float],
                     others: list[tuple[float, float]] = ()) -> tuple[float, float]:
        """(forward, turn) toward the best frontier; (0, 0) and ``exhausted`` when none is left."""
        p = self.params
        # a squeeze closed while exploring opens again in time, as it does while going places:
        # it may be the only way out of the pocket the guide squeezed into
        self._expire_closed(t)
        if self.goal is not None:
            d = self._remaining(x, y) if self.path else math.hypot(x - self.goal[0], y - self.goal[1])
            if d < self._progress[0] - 0.2:
                self._progress = (d, t)
            elif t - self._progress[1] > p.stall_s:
                self.banned.append(self.goal)      # we are not getting there: try elsewhere
                self._close_ahead(x, y, yaw, t)
                self.goal, self.path = None, []
        reached = self.goal is not None and math.hypot(x - self.goal[0], y - self.goal[1]) < p.goal_tol_m
        need_plan = not self.path or self.goal is None or t - self.planned_at > p.replan_s or reached
        if need_plan:
            self.planned_at = t
            long_search = t >= p.long_search_s
            if reached and long_search and self._frontier_near(self.goal):
                self.banned.append(self.goal)      # standing at it did not show what lies beyond
            goal = self.choose_frontier(x, y, list(others), long_search)
            if goal is None and self.banned and self.grid.frontiers(p.min_frontier_cells):
                # every frontier in reach was given up (a street map's guides stood still for
                # hours): try them again, another way or from elsewhere they may be reached
                self.banned = []
                goal = self.choose_frontier(x, y, list(others), long_search)
            if goal is None:
                # finished only when no frontier is left at all; unreachable ones may open up
                self.exhausted = not self.grid.frontiers()
                self.path = []
                self.goal = None
                return (0.0, 0.0) if self.exhausted else (0.0, self.params.turn_radps / 2)
            self.exhausted = False
            if not self._same_goal(goal):
                self._progress = (math.inf, t)
            self.goal = goal
            self.path = self._path_from_field(goal)
            if not self.path:
                self.goal = None
                return 0.0, p.turn_radps / 2
        return self._follow(x, y, yaw, near, p.speed_mps)

    def _frontier_near(self, point: tuple[float, float]) -> bool:
        """Whether a frontier cell lies within ``same_goal_m`` of ``point``."""
        g, r = self.grid, self.params.same_goal_m
        clusters = g.frontiers(self.params.min_frontier_cells)
        if not clusters:
            return False
        centres = (np.concatenate(clusters) + 0.5) * g.cell_m
        return bool((((centres[:, 0] - point[0]) ** 2 + (centres[:, 1] - point[1]) ** 2) < r * r).any())

    def _same_goal(self, goal: tuple[float, float]) -> bool:
        return self.goal is not None and math.hypot(goal[0] - self.goal[0], goal[1] - self.goal[1]) < self.params.same_goal_m

    # ---------------------------------------------------------------- going places
    def go_to_step(self, x: float, y: float, yaw: float, t: float, dest: tuple[float, float], near: list[float],
                   speed_mps: float | None = None, tolerance_m: float | None = None,
                   stall_arrive_m: float | None = None, sight_m: float = 0.0,
                   tolerance_needs_sight: bool = False) -> tuple[float, float, bool]:
        """(forward, turn, arrived) along a path to ``dest`` on the known map; arrived within
        ``tolerance_m`` (default: the goal tolerance; with ``tolerance_needs_sight``, only with
        no mapped wall in between), or when no progress is made within
        ``stall_arrive_m`` (default ``Params.stall_arrive_m``) with no wall in between on the
        map (other robots crowding a spot can keep a robot from it; a wall means a detour).
        Within ``sight_m`` of ``dest`` with no wall in between also counts as arrived."""
        p = self.params
        self._expire_closed(t)
        d = math.hypot(x - dest[0], y - dest[1])
        if self.destination == dest and self.path_end is not None:
            d_end = math.hypot(x - self.path_end[0], y - self.path_end[1])   # the reachable end of the way
        else:
            d_end = d
        tolerance = tolerance_m or p.goal_tol_m
        close = min(d, d_end) < tolerance
        if close and tolerance_needs_sight:
            close = self.sees(x, y, dest) or self._short_way(x, y, dest, tolerance)
        if close or (d < sight_m and self.sees(x, y, dest)):
            self.path = []
            return 0.0, 0.0, True
        resumed = t - self._last_go > 1.0
        self._last_go = t
        # Progress is measured along the planned way, never against the straight line: in a
        # maze the way home is often four times the crow's distance, and a guide that compared
        # the two saw no progress for ten seconds, closed the corridor ahead of it as a
        # squeeze and turned on the spot (MovingAI maze 0 with 10 guides: four guides, 800 s).
        # With no way planned yet, the first plan sets the mark.
        left = self._remaining(x, y) if self.path and self.destination == dest else math.inf
        if self.destination != dest or resumed:
            self._go_progress = (left, t)      # a new destination, or resuming after a pause
        elif left < self._go_progress[0] - 0.2:
            self._go_progress = (left, t)
        elif t - self._go_progress[1] > p.go_stall_s:
            near_enough = d < (p.stall_arrive_m if stall_arrive_m is None else stall_arrive_m)
            if near_enough and self.sees(x, y, dest):
                self.path = []
                return 0.0, 0.0, True       # as close as it gets (the spot itself may be out of reach)
            if self.path:
                # far away: stuck on this plan, so plan around the spot (with no plan there is
                # no spot: a robot turning on the spot would close cells all round it)
                self._close_ahead(x, y, yaw, t)
            self.path = []
            self._go_progress = (math.inf, t)
        if self.destination != dest or not self.path or t - self.planned_at > p.replan_s:
            self.destination = dest
            self.planned_at = t
            self.path = self._plan(x, y, dest)
            if not self.path:
                return 0.0, p.turn_radps / 2, False
        v, w = self._follow(x, y, yaw, near, speed_mps or p.speed_mps)
        return v, w, False

    def _close_ahead(self, x: float, y: float, yaw: float, t: float) -> None:
        """Close the spot the robot is stuck at for a while: toward the next waypoint (or
        straight ahead), ``closed_m`` away."""
        p = self.params
        if self.path:
            yaw = math.atan2(self.path[0][1] - y, self.path[0][0] - x)
        cx, cy = self.grid.cell(x + p.closed_m * math.cos(yaw), y + p.closed_m * math.sin(yaw))
        self._expire_closed(t)
        self.closed.append((cx, cy, t + p.closed_s))

    def _expire_closed(self, t: float) -> None:
        """Drop the closures whose time is up (they are in the order they expire)."""
        if self.closed and self.closed[0][2] <= t:
            self.closed = [c for c in self.closed if c[2] > t]

    def sees(self, x: float, y: float, dest: tuple[float, float]) -> bool:
        """No mapped wall on the straight line from (x, y) to ``dest``."""
        g = self.grid
        a, b = g.cell(x, y), g.cell(*dest)
        return clear_line(a, b, g.occupied())

    def _short_way(self, x: float, y: float, dest: tuple[float, float], tolerance: float) -> bool:
        """The way planned to ``dest`` is nearly straight and short: as good as in plain view.
        Walls on a map are as thick as the cells they touch, so in a cluttered spot the line
        of sight crosses a mapped wall corner though the way round it is a metre; behind a
        real wall (a maze) the way round is long."""
        return bool(self.path) and self.destination == dest and self._remaining(x, y) <= SHORT_WAY * tolerance

    def _remaining(self, x: float, y: float) -> float:
        """Length left along the current path: progress in a maze is measured along the way
        there, since the way home may first lead away from home."""
        total, px, py = 0.0, x, y
        for wx, wy in self.path:
            total += math.hypot(wx - px, wy - py)
            px, py = wx, wy
        return total

    def _path_from_field(self, goal: tuple[float, float]) -> list[tuple[float, float]]:
        """The path to the chosen frontier, read off the field that chose it (no second search)."""
        g = self.grid
        cells = path_to(self._last_field, self._best_cell)
        if cells is None:
            # the chosen cell was judged from a neighbour: go to that neighbour
            bx, by = self._best_cell
            rows, cols = self._last_field.shape
            around = [(bx + dx, by + dy) for dx in (-1, 0, 1) for dy in (-1, 0, 1)
                      if 0 <= bx + dx < cols and 0 <= by + dy < rows]
            nearest = min(around, key=lambda c: self._last_field[c[1], c[0]])
            cells = path_to(self._last_field, nearest)
            if cells is None:
                return []
        cells = shortcut(cells, self._last_blocked, keep_clear=True)
        return [g.centre(cx, cy) for cx, cy in cells[1:]] or [goal]

    def _plan(self, x: float, y: float, goal: tuple[float, float]) -> list[tuple[float, float]]:
        """A path through mapped free space, which the robot has seen to be open (in a maze a
        short cut through unknown cells is usually a dead end); failing that, one that may
        cross unknown cells at a price; failing both, one between the walls themselves, which
        only a pocket between trees needs (the clearance cost still keeps it off them); failing
        all, the same two along its own track too (``_blocked``'s ``track``: the map closed a
        gap the robot drove through).

        A robot with no way to its destination asks again every step; as in
        ``choose_frontier``, the answer stays "none" until its map's classes, its cell, the
        closed squeezes or the destination change."""
        return self._no_way.search(
            self._planning_state(x, y) + (goal,),
            lambda: (self._plan_on(x, y, goal, known_only=True) or self._plan_on(x, y, goal, known_only=False)
                     or self._plan_on(x, y, goal, known_only=False, grown=False)
                     or self._plan_on(x, y, goal, known_only=False, track=True)
                     or self._plan_on(x, y, goal, known_only=False, grown=False, track=True))) or []

    def _plan_on(self, x: float, y: float, goal: tuple[float, float], known_only: bool,
                 grown: bool = True, track: bool = False) -> list[tuple[float, float]]:
        g = self.grid
        blocked = self._blocked(unknown_blocks=known_only, at=(x, y), grown=grown, track=track)
        near_walls = self._near_walls()
        extra = np.where(g.known(), 0.0, self.params.unknown_cost) + np.where(near_walls, self.params.clearance_cost, 0.0)
        radius = int(math.ceil(self.params.stall_arrive_m / g.cell_m))
        if track:
            # the track may pass near the goal without reaching it (a guide's track starts at
            # its spot near home): then the tracked cell nearest the goal that can be reached
            field_ = cost_field(blocked, g.cell(x, y), extra_cost=extra)
            end = nearest_reached(field_, g.cell(*goal), radius, among=g.visited)
        else:
            end = nearest_open(blocked, g.cell(*goal), radius, walls=g.occupied())
            field_ = astar_field(blocked, g.cell(x, y), end, extra_cost=extra) if end is not None else None
        if end is None:
            return []
        cells = path_to(field_, end)
        if cells is None:
            return []
        cells = shortcut(cells, blocked | near_walls, keep_clear=True)
        waypoints = [g.centre(cx, cy) for cx, cy in cells[1:-1]]
        # end at the destination itself, or, when it lies against a wall, at the open cell nearest it
        self.path_end = goal if end == g.cell(*goal) else g.centre(*end)
        return waypoints + [self.path_end]

    def _follow(self, x: float, y: float, yaw: float, near: list[float], speed: float) -> tuple[float, float]:
        """Pure pursuit to the path, plus a repulsive turn from obstacles nearer than d_t."""
        p = self.params
        if self._backoff > 0:
            self._backoff -= 1
            return -0.15, self._backoff_turn
        ahead = min(near[0], near[1], near[-1]) if len(near) >= 3 else math.inf
        if ahead < p.wedged_m:
            # wedged against a wall end: reverse, turning toward the freer side
            self._backoff = p.backoff_steps
            self._backoff_turn = p.turn_radps / 2 if near[1] > near[-1] else -p.turn_radps / 2
            return -0.15, self._backoff_turn
        while len(self.path) > 1 and math.hypot(self.path[0][0] - x, self.path[0][1] - y) < p.lookahead_m:
            self.path.pop(0)
        tx, ty = self.path[0]
        if len(self.path) == 1 and math.hypot(tx - x, ty - y) < p.goal_tol_m:
            self.path = []
            return 0.0, 0.0
        err = wrap(math.atan2(ty - y, tx - x) - yaw)
        w = max(-p.turn_radps, min(p.turn_radps, 2.5 * err))
        v = speed * max(0.0, math.cos(err)) ** 2
        # obstacle potential phi(d) = k d^3 / (2|d|) for d < d_t, from the 8 proximity directions
        push = 0.0
        for k, d in enumerate(near):
            if d < p.potential_m:
                angle = math.radians(45 * k)
                strength = p.potential_k * (p.potential_m - d) ** 2 / (2 * max(d, 0.02)) * 10
                push -= math.sin(angle) * strength
                if abs(wrap(angle)) < math.pi / 3:
                    v *= max(0.2, d / p.potential_m)
        # The push steers a robot that drives; one that turns on the spot (a round robot can)
        # must not have its turn cancelled by it, or it stays facing the wall for ever.
        push *= min(1.0, v / max(speed, 1e-9))
        return v, max(-p.turn_radps, min(p.turn_radps, w + push))


def _goal_cells(field_: np.ndarray, clusters: list[np.ndarray]) -> list[tuple[int, int, float] | None]:
    """Each frontier cluster's goal: of its cells that can be reached, the first nearest its
    centroid, and the cost there; None when none can. A cluster none of whose cells
    can be reached (an inflated wall may cover a frontier) is judged from the cells beside
    them instead. All clusters at once: a guide's map at 60 m has a hundred or more."""
    sizes = np.array([len(c) for c in clusters])
    starts = np.concatenate([[0], np.cumsum(sizes)[:-1]])
    cells = np.concatenate(clusters)
    costs = field_[cells[:, 1], cells[:, 0]]
    reached = np.isfinite(costs)
    judged_beside = np.repeat(~np.logical_or.reduceat(reached, starts), sizes)
    if judged_beside.any():
        padded = np.pad(field_, 1, constant_values=math.inf)
        costs[judged_beside] = _near_cost(padded, cells[judged_beside])
        reached = np.isfinite(costs)
    # centroids from whole-number sums: exact, as each cluster's own mean would be
    cx = np.repeat(np.add.reduceat(cells[:, 0], starts) / sizes, sizes)
    cy = np.repeat(np.add.reduceat(cells[:, 1], starts) / sizes, sizes)
    d2 = np.where(reached, (cells[:, 0] - cx) ** 2 + (cells[:, 1] - cy) ** 2, np.inf)
    nearest = np.minimum.reduceat(d2, starts)
    goals = []
    for a, n, d in zip(starts.tolist(), sizes.tolist(), nearest.tolist()):
        if d == math.inf:
            goals.append(None)
            continue
        k = a + int(np.argmax(d2[a:a + n] == d))      # the first of the nearest
        goals.append((int(cells[k, 0]), int(cells[k, 1]), float(costs[k])))
    return goals


def _near_cost(padded: np.ndarray, cells: np.ndarray) -> np.ndarray:
    """The cheapest cost among each cell (ix, iy) and its 8 neighbours, on a cost field
    padded with a border of inf."""
    x, y = cells[:, 0] + 1, cells[:, 1] + 1
    return np.min([padded[y + dy, x + dx] for dy in (-1, 0, 1) for dx in (-1, 0, 1)], axis=0)


def trilaterate(samples: list[tuple[float, float, float]]) -> tuple[float, float] | None:
    """The point whose distances to the sample positions best match the measured ones
    (linear least squares); when the samples lie along one line (a guide that drove straight
    at the source, or down a corridor), the point on that line nearest the source; None with
    too few samples or too little spread."""
    if len(samples) < 3:
        return None
    pts = np.array(samples[-60:])
    x0, y0, d0 = pts[0]
    a = 2 * (pts[1:, :2] - pts[0, :2])
    b = (pts[1:, 0] ** 2 - x0 ** 2) + (pts[1:, 1] ** 2 - y0 ** 2) - (pts[1:, 2] ** 2 - d0 ** 2)
    if np.linalg.matrix_rank(a, tol=0.2) < 2:
        return _fix_on_line(pts)
    solution, *_ = np.linalg.lstsq(a, b, rcond=None)
    return float(solution[0]), float(solution[1])


# Samples spread less than this along their line say too little of where the source lies.
LINE_SPREAD_M = 0.5


def _fix_on_line(pts: np.ndarray) -> tuple[float, float] | None:
    """The foot of the source on the samples' line. Distances from points on a line fix the
    source's place along it, and its distance h off the line but not the side; the foot is h
    from the source, never farther than the nearest sample (which is the fallback otherwise)."""
    centre = pts[:, :2].mean(axis=0)
    offsets = pts[:, :2] - centre
    direction = np.linalg.svd(offsets, full_matrices=False)[2][0]
    s = offsets @ direction                             # each sample's place along the line
    if s.max() - s.min() < LINE_SPREAD_M:
        return None
    # d^2 = (s - s0)^2 + h^2  is linear in s0 and c = s0^2 + h^2:  d^2 - s^2 = -2 s s0 + c
    a = np.column_stack((-2 * s, np.ones_like(s)))
    (s0, _), *_ = np.linalg.lstsq(a, pts[:, 2] ** 2 - s ** 2, rcond=None)
    foot = centre + s0 * direction
    return float(foot[0]), float(foot[1])
