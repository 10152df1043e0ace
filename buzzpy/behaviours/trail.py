"""Following a neighbour along the way it went, not straight at it.

A worker in a chain sees its parent only by range and bearing. Heading straight
for it works in the open, but in a maze the parent turns a corner and the
straight line runs into the wall end. So the follower drops breadcrumbs: each
step it turns the parent's range and bearing into a point of its own odometry
frame (wheel odometry: where the follower has moved since it started, in its own
frame; no map and no positioning), and drives from crumb to crumb. The crumbs
are the parent's own path, which went round the corner. Out of the parent's
hearing, the follower can still drive along the crumbs it has, to where the
parent was last heard.
"""
from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass, field

from buzzpy.behaviours.seeking import toward
from buzzpy.behaviours.sgba import Ranges, wrap


@dataclass(frozen=True)
class TrailParams:
    spacing_m: float = 0.15        # a new crumb when the parent has moved this far
    reached_m: float = 0.25        # a crumb this close is passed
    max_crumbs: int = 400          # 60 m of trail at 0.15 m
    speed_mps: float = 0.4
    stuck_steps: int = 30          # no closer to the crumb in this many steps: stuck ...
    backoff_steps: int = 10        # ... so reverse, turning, for this many
    # In clear view, crumbs this close to the straight line to a later crumb are skipped.
    # About the robot's radius (0.07 m): the crumbs round a wall end are the parent's centre,
    # which passed the end a radius off or more, so a straight line on which the follower
    # would strike the end lies farther than that from some of them, and the bend is kept
    # (measured on the 30 m series, bench/RESULTS.md). The simulator's range and bearing carry no
    # noise by default; with noisy readings (hardware) this must stay above the noise, or
    # no cut is ever made and the follower keeps to every wiggle of its parent's path.
    straight_m: float = 0.1
    max_cut_crumbs: int = 40       # how far along the trail a cut looks (bounds the work a step)


@dataclass
class Odometry:
    """The robot's position in its own starting frame, from how it moved each step."""

    x: float = 0.0
    y: float = 0.0
    yaw: float = 0.0

    def advance(self, forward_m: float, left_m: float, yaw: float) -> None:
        """Add one step's displacement, measured in the robot's frame, and the new heading."""
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        self.x += c * forward_m - s * left_m
        self.y += s * forward_m + c * left_m
        self.yaw = yaw

    def to_local(self, px: float, py: float) -> tuple[float, float]:
        """A point of the odometry frame as (distance, bearing) from the robot."""
        dx, dy = px - self.x, py - self.y
        return math.hypot(dx, dy), wrap(math.atan2(dy, dx) - self.yaw)


@dataclass
class TrailFollower:
    params: TrailParams = field(default_factory=TrailParams)
    odometry: Odometry = field(default_factory=Odometry)
    crumbs: deque = field(default_factory=deque)   # bounded by params.max_crumbs (oldest dropped)
    parent: int | None = None
    _best: float = math.inf        # nearest the robot has been to the crumb it chases
    _since: int = 0                # steps since it last got nearer
    _backoff: int = 0              # steps left reversing
    _turn: float = 0.8             # the backing turn; alternates, so two stuck robots part
    stuck_rounds: int = 0          # backings-off since the robot last passed a crumb

    def observe(self, parent: int, distance_m: float, bearing: float) -> None:
        """Where the parent is now (range and bearing): a crumb if it has moved on."""
        if parent != self.parent:                 # a new parent: its old trail means nothing
            self.parent, self.crumbs = parent, deque(maxlen=self.params.max_crumbs)
        o = self.odometry
        heading = o.yaw + bearing
        point = (o.x + distance_m * math.cos(heading), o.y + distance_m * math.sin(heading))
        if not self.crumbs or math.dist(point, self.crumbs[-1]) >= self.params.spacing_m:
            self.crumbs.append(point)

    def step(self, distance_m: float, r: Ranges, stop_m: float, bearing: float = math.pi,
             speed_mps: float | None = None) -> tuple[float, float]:
        """(forward, turn) along the trail; stops ``stop_m`` from the parent (call observe first).
        ``bearing`` is the parent's: when it is nearly ahead with nothing nearer in the way,
        the robot heads straight for it. ``speed_mps`` overrides the parameters' top speed."""
        if distance_m <= stop_m:
            return 0.0, 0.0
        o, p = self.odometry, self.params
        if self._in_clear_view(distance_m, bearing, r):
            self._cut_trail(distance_m)
        # passed crumbs, and crumbs the robot is nearer to a later one than to them, are done
        while len(self.crumbs) > 1:
            d0 = math.dist((o.x, o.y), self.crumbs[0])
            if d0 < p.reached_m or math.dist((o.x, o.y), self.crumbs[1]) < d0 - 0.05:
                self.crumbs.popleft()
                self._best, self._since, self.stuck_rounds = math.inf, 0, 0
            else:
                break
        cx, cy = self.crumbs[-1] if len(self.crumbs) == 1 else self.crumbs[0]
        crumb_distance, crumb_bearing = o.to_local(cx, cy)
        if self._backoff > 0:
            self._backoff -= 1
            return -0.1, self._turn
        if crumb_distance < self._best - 0.05:
            self._best, self._since = crumb_distance, 0
        else:
            self._since += 1
            if self._since > p.stuck_steps:       # pinned by a wall end or another robot
                self._best, self._since = math.inf, 0
                self._backoff = p.backoff_steps
                self._turn = -self._turn
                self.stuck_rounds += 1
                return -0.1, self._turn
        # slow down as the parent gets near, whatever crumb is being chased
        scale = min(1.0, (distance_m - stop_m) / 0.5)
        top = p.speed_mps if speed_mps is None else speed_mps
        return toward(max(crumb_distance, stop_m + 0.5), crumb_bearing, r, stop_m, speed_mps=top * max(scale, 0.2))

    def chased(self) -> tuple[float, float] | None:
        """(distance, bearing) from the robot of the crumb it is heading for, None with none."""
        if not self.crumbs:
            return None
        return self.odometry.to_local(*self.crumbs[0])

    def restart_progress(self) -> None:
        """Judge progress afresh (the robot went round something, not along the trail)."""
        self._best, self._since, self._backoff, self.stuck_rounds = math.inf, 0, 0, 0

    def retrace(self, r: Ranges, speed_mps: float | None = None) -> tuple[tuple[float, float], float] | None:
        """((forward, turn), distance left) along the trail to where the parent was last heard,
        or None at the trail's end: a follower held up while the chain moved on out of its
        hearing goes the way the parent went, where the chain may be heard again."""
        left = self.left_m()
        if left is None:
            return None
        return self.step(left, r, 0.0, math.pi, speed_mps), left

    def left_m(self) -> float | None:
        """How far the trail's end (where the parent was last heard) is; None with no trail,
        or at its end."""
        if not self.crumbs:
            return None
        left, _ = self.odometry.to_local(*self.crumbs[-1])
        return None if left < self.params.reached_m else left

    def _cut_trail(self, parent_m: float) -> None:
        """Skip what of the trail a robot with its parent in clear view need not drive."""
        for _ in range(self._skippable(parent_m)):
            self.crumbs.popleft()

    def _skippable(self, parent_m: float) -> int:
        """How many leading crumbs a robot with its parent in clear view can skip.

        The range sensors look along a few rays only, so "nothing seen" does not mean
        "nothing there": a thin wall's end between two rays is invisible, and the parent
        went round it. So only the crumbs up to the furthest one the robot can reach in a
        straight line along the trail are skipped: where the parent drove straight all of
        them go, where it bent round something the bend stays. But a crumb farther off than
        the parent itself marks a loop (the parent wove through a crowd, or came back):
        there the whole trail goes, and the robot heads for the parent."""
        c, here = self.crumbs, (self.odometry.x, self.odometry.y)
        if len(c) < 2:
            return 0
        if math.dist(here, c[0]) > parent_m:
            return len(c) - 1
        tol = self.params.straight_m
        for k in range(min(len(c) - 1, self.params.max_cut_crumbs), 0, -1):
            if all(_off_segment(c[i], here, c[k]) <= tol for i in range(k)):
                return k
        return 0

    @staticmethod
    def _in_clear_view(distance_m: float, bearing: float, r: Ranges) -> bool:
        """The parent is close, nearly straight ahead, and the range sensors see nothing nearer."""
        if distance_m > 2.0 or abs(bearing) > math.radians(25):
            return False
        return min(r.front, r.front_left if bearing > 0 else r.front_right) > distance_m - 0.1


def _off_segment(p: tuple[float, float], a: tuple[float, float], b: tuple[float, float]) -> float:
    """How far point p is from the segment a-b."""
    dx, dy = b[0] - a[0], b[1] - a[1]
    length2 = dx * dx + dy * dy
    t = 0.0 if length2 == 0 else max(0.0, min(1.0, ((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / length2))
    return math.hypot(p[0] - a[0] - t * dx, p[1] - a[1] - t * dy)
