"""The Swarm Gradient Bug Algorithm for a differential-drive robot (research/MISSION.md §1).

States: ROTATE_TO_GOAL (turn to the preferred heading), FORWARD, WALL_FOLLOWING (keep
the wall on one side at ``ref_m``; leave it when the preferred heading is free again),
and MOVE_OUT_OF_WAY (back away from a close robot with priority). Loop detection uses
dead reckoning from the robot's own motion and heading (workers have no positioning):
once the robot has come around to the far side of where it hit the obstacle, the next
obstacle is followed the other way. Inbound, the preferred heading is estimated from
the home beacon with the 8-bin gradient histogram of the original.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

FAR = 2.0


def wrap(a: float) -> float:
    return math.remainder(a, 2 * math.pi)


@dataclass(frozen=True)
class Params:
    ref_m: float = 0.30            # distance kept to a followed wall
    ahead_m: float = 0.50          # an obstacle closer than this ahead starts wall following
    leave_clear_m: float = 0.70    # clearance ahead needed to leave the wall
    speed_mps: float = 0.5
    turn_radps: float = 1.0
    heading_tol_rad: float = 0.1
    leave_window_rad: float = 1.5
    loop_window_rad: float = 1.0
    gradient_sample_m: float = 1.0
    histogram_cap: int = 5
    yield_m: float = 0.5           # a higher-priority robot this close: move out of its way
    clear_m: float = 1.0           # ... until it is this far
    home_rssi: float = 41.0        # beacon reading (|dBm|) that means "home"
    # Outbound, a robot that got less than stall_m from where it was stall_s ago is circling
    # (a bug algorithm with a fixed heading can go round one block for ever: on the street
    # maps, 12 of 16 egalitarian workers did, for 3 h): it turns its preferred heading by
    # stall_turn_rad, about the spacing of the original SGBA's preferred headings.
    # math.inf turns it off.
    stall_s: float = 60.0
    stall_m: float = 2.0
    stall_turn_rad: float = 2.4


ROTATE_TO_GOAL, FORWARD, WALL_FOLLOWING, MOVE_OUT_OF_WAY = "rotate_to_goal", "forward", "wall_following", "move_out_of_way"
BIN_ANGLES = [math.radians(a) for a in (-135, -90, -45, 0, 45, 90, 135, 180)]


@dataclass
class Ranges:
    """Fused range readings in metres (``FAR`` or more when nothing is seen)."""

    front: float
    left: float
    right: float
    back: float
    front_left: float = FAR
    front_right: float = FAR


@dataclass
class SGBA:
    preferred_rad: float
    params: Params = field(default_factory=Params)
    state: str = ROTATE_TO_GOAL
    direction: int = 1             # +1: wall on the right, -1: wall on the left
    x: float = 0.0                 # dead-reckoned position (m), from the robot's own commands
    y: float = 0.0
    reverse_next: bool = False
    hit_point: tuple[float, float] | None = None
    hit_wanted: float = 0.0
    wall_time: float = 0.0
    histogram: list[int] = field(default_factory=lambda: [0] * 8)
    sample_start: tuple[float, float, float] | None = None   # x, y, beacon at the start of a sample
    outbound: bool = True
    elapsed_s: float = 0.0
    stall_mark: tuple[float, float, float] | None = None   # time, x, y at the window's start

    def __post_init__(self) -> None:
        self.wanted = wrap(self.preferred_rad)

    def _turn_if_circling(self) -> None:
        """A new preferred heading when the last ``stall_s`` got the robot nowhere (see Params)."""
        p, mark = self.params, self.stall_mark
        if mark is None or not self.outbound:
            self.stall_mark = (self.elapsed_s, self.x, self.y)
        elif self.elapsed_s - mark[0] >= p.stall_s:
            if math.hypot(self.x - mark[1], self.y - mark[2]) < p.stall_m:
                self.wanted = wrap(self.wanted + p.stall_turn_rad)
                self.state = ROTATE_TO_GOAL
            self.stall_mark = (self.elapsed_s, self.x, self.y)

    # ----------------------------------------------------------- control
    def go_inbound(self) -> None:
        """Turn back: the preferred heading reverses, and the beacon gradient refines it."""
        if self.outbound:
            self.outbound = False
            self.wanted = wrap(self.wanted + math.pi)
            self.histogram = [0] * 8
            self.state = ROTATE_TO_GOAL

    def step(self, r: Ranges, heading: float, dt: float, beacon: float | None = None,
             yield_to: float | None = None) -> tuple[float, float]:
        """One control step: (forward m/s, turn rad/s). ``yield_to`` is the distance to the
        nearest robot that has priority over this one, if any."""
        p = self.params
        if p.stall_s != math.inf:
            self.elapsed_s += dt
            self._turn_if_circling()
        if yield_to is not None and yield_to < p.yield_m and self.state != MOVE_OUT_OF_WAY:
            self.state = MOVE_OUT_OF_WAY
        if self.state == MOVE_OUT_OF_WAY:
            v, w = self._move_out_of_way(r)
            if yield_to is None or yield_to > p.clear_m:
                self.state = ROTATE_TO_GOAL
        elif self.state == ROTATE_TO_GOAL:
            v, w = self._rotate_to_goal(r, heading)
        elif self.state == FORWARD:
            v, w = self._forward(r, heading)
        else:
            v, w = self._wall_following(r, heading, dt, beacon)
        self.x += v * math.cos(heading) * dt
        self.y += v * math.sin(heading) * dt
        return v, w

    def _rotate_to_goal(self, r: Ranges, heading: float) -> tuple[float, float]:
        p = self.params
        err = wrap(self.wanted - heading)
        if abs(err) < p.heading_tol_rad:
            self.state = FORWARD
            return p.speed_mps, 0.0
        if r.front < p.ref_m and abs(err) < math.pi / 2:
            self._start_wall(r)
            return 0.0, 0.0
        return 0.0, math.copysign(p.turn_radps, err)

    def _forward(self, r: Ranges, heading: float) -> tuple[float, float]:
        p = self.params
        if min(r.front, r.front_left + 0.1, r.front_right + 0.1) < p.ahead_m:
            self._start_wall(r)
            return 0.0, 0.0
        err = wrap(self.wanted - heading)
        w = max(-p.turn_radps, min(p.turn_radps, 2.0 * err))
        if r.left < p.ref_m:
            w -= 0.5
        elif r.right < p.ref_m:
            w += 0.5
        return p.speed_mps, w

    def _start_wall(self, r: Ranges) -> None:
        if self.reverse_next:
            self.direction = -self.direction
            self.reverse_next = False
        elif r.left < r.right and r.left < FAR:
            self.direction = -1
        elif r.right < r.left and r.right < FAR:
            self.direction = 1
        self.state = WALL_FOLLOWING
        self.hit_point = (self.x, self.y)
        self.hit_wanted = self.wanted
        self.wall_time = 0.0
        self.sample_start = None

    def _wall_following(self, r: Ranges, heading: float, dt: float, beacon: float | None) -> tuple[float, float]:
        p = self.params
        self.wall_time += dt
        side = r.right if self.direction == 1 else r.left
        front = min(r.front, (r.front_right if self.direction == 1 else r.front_left) + 0.05)
        # loop detection: back on the far side of the hit point from where we wanted to go
        if self.hit_point is not None:
            dx, dy = self.x - self.hit_point[0], self.y - self.hit_point[1]
            if math.hypot(dx, dy) > 0.5:
                loop_angle = math.atan2(dy, dx)
                if abs(wrap(self.hit_wanted + math.pi - loop_angle)) < p.loop_window_rad:
                    self.reverse_next = True
        # leave the wall when the preferred heading is free
        bearing = wrap(self.wanted - heading)
        free_side = (0 < bearing < p.leave_window_rad) if self.direction == 1 else (-p.leave_window_rad < bearing < 0)
        if self.wall_time > 1.0 and free_side and r.front > p.leave_clear_m:
            self.state = ROTATE_TO_GOAL
            return 0.0, 0.0
        if not self.outbound and beacon is not None:
            self._sample_gradient(heading, beacon)
        away = self.direction  # turning away from the wall: left (+) for a right-hand wall
        if front < p.ref_m + 0.15:
            return 0.0, away * p.turn_radps                       # corner ahead: turn on the spot
        if side > p.ref_m + 0.4:
            return 0.6 * p.speed_mps, -away * 0.6 * p.speed_mps / (p.ref_m + 0.1)  # lost the wall: arc round
        err = side - p.ref_m
        w = -away * max(-p.turn_radps, min(p.turn_radps, 3.0 * err))
        return p.speed_mps, w

    def _sample_gradient(self, heading: float, beacon: float) -> None:
        p = self.params
        if self.sample_start is None:
            self.sample_start = (self.x, self.y, beacon)
            return
        x0, y0, b0 = self.sample_start
        if math.hypot(self.x - x0, self.y - y0) < p.gradient_sample_m:
            return
        diff = b0 - beacon                       # > 0: the signal got stronger, we went homewards
        k = min(range(8), key=lambda i: abs(wrap(BIN_ANGLES[i] - heading)))
        opposite = (k + 4) % 8
        h = self.histogram
        if diff > 0:
            h[k] += 1
            h[opposite] = max(0, h[opposite] - 1)
        elif diff < 0:
            h[k] = max(0, h[k] - 1)
            h[opposite] += 1
        if max(h) > p.histogram_cap:
            for i in range(8):
                if h[i] > 0:
                    h[i] -= 1
        sx = sum(n * math.sin(a) for n, a in zip(h, BIN_ANGLES))
        cx = sum(n * math.cos(a) for n, a in zip(h, BIN_ANGLES))
        if sx or cx:
            self.wanted = math.atan2(sx, cx)
        self.sample_start = (self.x, self.y, beacon)

    def _move_out_of_way(self, r: Ranges) -> tuple[float, float]:
        p = self.params
        if r.front < r.back:
            return -0.5 * p.speed_mps, 0.0
        return 0.5 * p.speed_mps, 0.3 if r.left > r.right else -0.3

    def at_home(self, beacon: float) -> bool:
        return beacon < self.params.home_rssi


def fuse(ir: list[float], us: list[float]) -> Ranges:
    """SGBA's four ranges from the 8 infrared (0-0.25 m) and 5 ultrasound (0.25-2 m) readings.

    ``ir`` at 0, 45, ..., 315 degrees; ``us`` at 0, +45, +90, -90, -45; inf = nothing seen.
    """
    def pick(i: float, u: float) -> float:
        if i < 0.25:
            return i
        if 0.25 <= u <= FAR:
            return u
        return FAR + 1.0

    return Ranges(front=pick(ir[0], us[0]), left=pick(ir[2], us[2]), right=pick(ir[6], us[3]),
                  back=ir[4] if ir[4] < 0.25 else FAR + 1.0,
                  front_left=pick(ir[1], us[1]), front_right=pick(ir[7], us[4]))
