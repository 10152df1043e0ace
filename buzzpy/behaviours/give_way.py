"""Giving way while waiting: a robot that holds its place (parked at home, waiting in a
chain) edges away from a neighbour that comes too close, so that a guide leading a chain
out of a crowd of parked workers finds a gap instead of a wall of robots.

Only what a robot senses is used: range and bearing to its neighbours and its own
proximity ring. The push is away from every neighbour closer than ``radius_m``, stronger
the closer it is, turned by ``side_rad`` toward the robot's left as it faces the other:
straight away from a robot that comes at it, a waiting robot would only be pushed ahead
of it, while sliding to one side (the same side for everyone, as traffic keeps to one
side of the road) clears the way. The robot drives
forward or backward, whichever is nearer the push, turning to line up with it, and does
not drive into an obstacle its proximity ring sees.
"""
from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass
class GiveWayParams:
    radius_m: float = 0.4        # a neighbour nearer than this (centre to centre) is too close
    # In a radiation zone, only one nearer than this is: below the 25 cm a chain closes up to
    # there (scripts/mission.bzz, CLEANUP_CM). With 40 cm, every member a follower had closed
    # up to edged away from it, the follower came after it, and the crowd at the source crept
    # on for hours, until it had left the zone, where the spacing widens and it came to rest
    # (a MovingAI street map at 60 m: 8 workers at the source at 5,000 s, 2 at 3.33 h).
    zone_radius_m: float = 0.2
    speed_mps: float = 0.2
    turn_gain: float = 2.0       # rad/s per unit of sideways push
    side_rad: float = 1.0        # the push turned this far toward the robot's left as it faces the other
    blocked_m: float = 0.05      # a proximity reading this short in the way stops the motion


def give_way(neighbours: list[tuple[float, float]], near: list[float],
             params: GiveWayParams = GiveWayParams()) -> tuple[float, float]:
    """(forward m/s, turn rad/s) away from close neighbours, given as (distance m, bearing
    rad) in the robot's frame; ``near`` is the proximity ring, sensor k at k * 2π/len(near)
    from straight ahead. (0, 0) when nobody is too close."""
    px = py = 0.0
    for distance, bearing in neighbours:
        if distance < params.radius_m:
            weight = params.radius_m - distance
            px -= weight * math.cos(bearing)
            py -= weight * math.sin(bearing)
    if px == 0.0 and py == 0.0:
        return 0.0, 0.0
    angle = math.atan2(py, px) - params.side_rad
    forward = math.cos(angle) >= 0.0
    v = params.speed_mps * math.cos(angle)
    w = params.turn_gain * math.sin(angle) * (1.0 if forward else -1.0)
    if _blocked(near, 0.0 if forward else math.pi, params.blocked_m):
        v = 0.0
    return v, w


def _blocked(near: list[float], heading: float, within_m: float) -> bool:
    """Any of the three proximity sensors around ``heading`` reads closer than ``within_m``."""
    n = len(near)
    if n == 0:
        return False
    centre = int(round(heading / (2 * math.pi / n))) % n
    return any(near[(centre + k) % n] < within_m for k in (-1, 0, 1))
