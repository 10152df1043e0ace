"""Chain following: a follower keeps to its parent's path round a corner instead of cutting it."""
import math

import pytest

from buzzpy.behaviours.sgba import FAR, Ranges
from buzzpy.behaviours.trail import Odometry, TrailFollower

OPEN = Ranges(FAR, FAR, FAR, FAR)
# something 0.5 m ahead all the time (as in a corridor with the parent round a bend):
# the parent is not in clear view, so the follower must keep to the trail
HEMMED = Ranges(0.5, FAR, FAR, FAR, front_left=0.5, front_right=0.5)
DT = 0.1


def parent_path(t: float) -> tuple[float, float]:
    """East for 3 m, then north, at 0.3 m/s."""
    s = 0.3 * t
    return (s, 0.0) if s <= 3.0 else (3.0, min(s - 3.0, 3.0))


def run_follower(seconds: float, ranges: Ranges = HEMMED, stop_m: float = 0.7):
    follower = TrailFollower()
    x, y, yaw = -0.8, 0.0, 0.0
    trace = []
    for k in range(int(seconds / DT)):
        px, py = parent_path(k * DT)
        distance = math.hypot(px - x, py - y)
        bearing = math.atan2(py - y, px - x) - yaw
        follower.observe(7, distance, bearing)
        v, w = follower.step(distance, ranges, stop_m, bearing)
        # the robot moves; its odometry sees the same displacement in its own frame
        nyaw = yaw + w * DT
        dx, dy = v * DT * math.cos(yaw), v * DT * math.sin(yaw)
        c, s = math.cos(yaw), math.sin(yaw)
        follower.odometry.advance(c * dx + s * dy, -s * dx + c * dy, follower.odometry.yaw + w * DT)
        x, y, yaw = x + dx, y + dy, nyaw
        trace.append((x, y))
    return trace, (x, y)


@pytest.mark.parametrize("ranges", [HEMMED, OPEN], ids=["walls-seen", "wall-end-missed"])
def test_follower_goes_round_the_corner_the_parent_turned(ranges):
    # OPEN: the range sensors see nothing, as when a thin wall's end lies between two of
    # their rays; the bend in the trail alone must keep the follower off the corner
    trace, end = run_follower(30.0, ranges)
    # the corner is at (3, 0): the follower passes near it instead of cutting across
    assert min(math.hypot(tx - 3.0, ty) for tx, ty in trace) < 0.35
    assert all(not (1.0 < tx < 2.6 and 0.5 < ty) for tx, ty in trace)    # never inside the bend
    # and it ends behind the parent, about the stop distance away
    assert 0.5 < math.hypot(end[0] - 3.0, end[1] - 3.0) < 1.1


def test_in_clear_view_a_straight_trail_is_cut_to_its_end():
    for ranges, crumbs_left in ((OPEN, 1), (HEMMED, 8)):   # HEMMED: something in the way
        follower = TrailFollower()
        for k in range(8):                   # the parent, 1.7 m ahead, drove on 0.2 m a step
            follower.observe(7, 0.3 + 0.2 * k, 0.0)
        follower.step(1.7, ranges, 0.7, 0.0)
        assert len(follower.crumbs) == crumbs_left


def test_in_clear_view_a_trail_that_loops_away_is_dropped_for_the_parent():
    # the parent wove 3 m away and back (round parked robots, say) and is now 0.9 m ahead,
    # the trail's first crumb 3 m off: the follower heads for the parent, not the loop
    follower = TrailFollower()
    for x, y in ((3.0, 0.0), (3.0, 1.0), (2.0, 1.0), (1.0, 0.5), (0.9, 0.0)):
        follower.observe(7, math.hypot(x, y), math.atan2(y, x))
    follower.step(0.9, OPEN, 0.7, 0.0)
    assert list(follower.crumbs) == [(0.9, 0.0)]


def test_a_new_parent_starts_a_new_trail_and_odometry_is_in_the_robots_frame():
    f = TrailFollower()
    f.observe(1, 2.0, 0.0)
    f.observe(1, 3.0, 0.0)
    assert len(f.crumbs) == 2
    f.observe(2, 1.0, math.pi / 2)
    assert list(f.crumbs) == [(0.0, 1.0)] or math.dist(f.crumbs[0], (0.0, 1.0)) < 1e-9
    o = Odometry()
    o.advance(1.0, 0.0, math.pi / 2)        # 1 m ahead, then facing left
    o.advance(1.0, 0.0, math.pi / 2)        # 1 m in the new heading
    assert math.dist((o.x, o.y), (1.0, 1.0)) < 1e-9
    assert abs(o.to_local(1.0, 2.0)[1]) < 1e-9   # a point straight ahead has bearing 0


def test_a_pinned_follower_backs_off_and_tries_again():
    f = TrailFollower()
    f.observe(1, 2.0, 0.0)
    commands = [f.step(2.0, OPEN, 0.7, 0.3) for _ in range(f.params.stuck_steps + 3)]   # it never moves
    assert any(v < 0 for v, _ in commands)


def test_a_follower_given_a_top_speed_keeps_to_it():
    follower = TrailFollower()
    follower.observe(7, 3.0, 0.0)
    default = follower.step(3.0, OPEN, 0.7, 0.0)[0]
    assert math.isclose(default, follower.params.speed_mps, rel_tol=0.05)
    faster = follower.step(3.0, OPEN, 0.7, 0.0, speed_mps=0.75)[0]
    assert math.isclose(faster, 0.75, rel_tol=0.05) and faster > default


def test_out_of_its_parents_hearing_a_follower_retraces_the_trail_to_its_end():
    follower = TrailFollower()
    for k in range(1, 21):
        follower.observe(7, 0.1 * k + 1.0, 0.0)              # the parent drove away, straight ahead
    x = 0.0
    for _ in range(200):
        along = follower.retrace(OPEN)
        if along is None:
            break
        (v, _), left = along
        x += v * DT
        follower.odometry.advance(v * DT, 0.0, 0.0)
    last_seen = follower.crumbs[-1][0]                     # 2.9 m: crumbs are 0.15 m apart at least
    assert along is None and abs(x - last_seen) < follower.params.reached_m + 0.05
    assert TrailFollower().retrace(OPEN) is None                                  # no trail: nowhere to go


def _worker_pinned_by_a_wall():
    """A worker whose parent was last heard 2 m away beyond a wall 0.1 m ahead of it, and
    nothing else round it: its agent, VM, devices, and how long it is pinned before it sets
    off round the wall."""
    from buzzpy.behaviours.agent import DETOUR_AFTER_ROUNDS, MissionAgent, MissionConfig
    from buzzpy.vm.api import VM
    from tests.unit.test_host_contract import worker_devices   # a wall 0.1 m ahead on its proximity ring

    devices = worker_devices()
    agent = MissionAgent(MissionConfig(role="worker", rid=3, n_guides=1, n_workers=4), devices)
    vm = VM()                                  # no neighbour in the way: what holds it is a wall
    agent.trail.observe(7, 2.0, 0.4)           # the parent, 2 m away beyond the wall
    params = agent.trail.params
    pinned_s = DETOUR_AFTER_ROUNDS * (params.stuck_steps + 1 + params.backoff_steps) * devices.clock.dt_s
    return agent, vm, devices, pinned_s


def test_a_follower_no_nearer_its_crumb_goes_round_what_is_in_the_way():
    """Parents are heard through walls, so a chain's first crumb may lie beyond a building
    (Boston_0 with 10 guides: the chain's first worker pressed against it, and the chain
    never left). Backed off twice without passing a crumb, the follower steers bug-style
    toward the crumb for 5 s, then follows the trail again, judging its progress afresh."""
    from buzzpy.behaviours.agent import DETOUR_S
    from buzzpy.behaviours.sgba import wrap

    agent, vm, devices, pinned_s = _worker_pinned_by_a_wall()
    clock, started = devices.clock, None
    while clock.t < pinned_s + 1.0:            # pinned: the robot does not move
        agent._along_trail(vm, 2.0, 0.4, 0.7, None)
        if started is None and agent.detour_until > clock.t:
            started = clock.t
        clock.t += clock.dt_s
    assert started is not None and pinned_s - 1.5 <= started <= pinned_s + 0.2
    _, crumb_bearing = agent.trail.chased()
    assert math.isclose(agent.follower.wanted, wrap(devices.compass.yaw + crumb_bearing))
    clock.t = started + DETOUR_S + 0.05         # the detour is over: the trail again, from scratch
    agent._along_trail(vm, 2.0, 0.4, 0.7, None)
    assert agent.detour_until == -math.inf and agent.trail.stuck_rounds == 0


def _lost_follower_detouring():
    """The pinned worker out of its parent's hearing (retracing the trail), once it has set
    off round the wall: its agent, VM and devices."""
    agent, vm, devices, pinned_s = _worker_pinned_by_a_wall()
    clock = devices.clock
    while clock.t < pinned_s + 1.0 and agent.detour_until == -math.inf:
        agent._retrace(vm, [None])
        clock.t += clock.dt_s
    assert agent.detour_until > clock.t
    return agent, vm, devices


def test_out_of_hearing_a_pinned_follower_goes_round_until_it_is_nearer_its_crumb():
    """60 m maze, seed 1: three workers on the far side of a thin wall from the guide leading
    them, its end 4 m away, pressed into a corner of it for good once the guide was out of
    hearing, their trail 0.6 m beyond the wall; going round for 5 s at a time never got them
    round it."""
    from buzzpy.behaviours.agent import DETOUR_GAIN_M, DETOUR_S
    from buzzpy.behaviours.sgba import wrap

    agent, vm, devices = _lost_follower_detouring()
    devices.clock.t += 4 * DETOUR_S            # along the wall, and no nearer the crumb yet
    agent._retrace(vm, [None])
    crumb_distance, crumb_bearing = agent.trail.chased()
    assert agent.detour_until > devices.clock.t
    assert math.isclose(agent.follower.wanted, wrap(devices.compass.yaw + crumb_bearing))
    agent.trail.odometry.x += (DETOUR_GAIN_M + 0.05) * math.cos(crumb_bearing)   # round the wall's end
    agent.trail.odometry.y += (DETOUR_GAIN_M + 0.05) * math.sin(crumb_bearing)
    agent._retrace(vm, [None])
    assert agent.detour_until == -math.inf and agent.trail.stuck_rounds == 0     # the trail again
    assert not agent.follower.reverse_next


def test_a_lost_followers_detour_that_gets_no_nearer_ends_and_the_next_goes_the_other_way():
    from buzzpy.behaviours.agent import DETOUR_MAX_S

    agent, vm, devices = _lost_follower_detouring()
    devices.clock.t += DETOUR_MAX_S + 0.05
    agent._retrace(vm, [None])
    assert agent.detour_until == -math.inf
    assert agent.follower.reverse_next           # the next wall it follows, it keeps on its other side


def test_a_follower_held_up_by_a_robot_waits_instead_of_going_round():
    """A chain closing up at the target: the robot ahead is what holds the follower, and
    it will move on; going round it only sent followers astray."""
    from buzzpy.behaviours.agent import MissionAgent, MissionConfig
    from buzzpy.stdlib import neighborslib
    from buzzpy.vm.api import VM
    from tests.unit.test_host_contract import worker_devices

    devices = worker_devices()
    agent = MissionAgent(MissionConfig(role="worker", rid=3, n_guides=1, n_workers=4), devices)
    vm = VM()
    neighborslib.install(vm)
    neighborslib.set_neighbors(vm, {5: (25.0, 0.3, 0.0)})  # a robot 25 cm away, toward the crumb
    agent.trail.observe(7, 2.0, 0.4)
    clock = devices.clock
    while clock.t < 20.0:
        agent._along_trail(vm, 2.0, 0.4, 0.7, None)
        assert agent.detour_until == -math.inf
        clock.t += clock.dt_s
    assert agent.trail.stuck_rounds >= 2       # pinned all along, and it waited


def _waiting_worker(neighbours: dict, in_zone: bool):
    """A worker with nothing but its neighbours around (range cm, bearing, elevation, by id),
    inside or outside a radiation zone: its agent, VM and devices."""
    from buzzpy.behaviours.agent import MissionAgent, MissionConfig
    from buzzpy.stdlib import neighborslib
    from buzzpy.vm.api import VM
    from tests.unit.test_host_contract import worker_devices

    devices = worker_devices()
    devices.proximity.readings = [math.inf] * 8        # nothing but the other robots around
    devices.radiation.radiation = (in_zone, 0.5 if in_zone else 0.0)
    agent = MissionAgent(MissionConfig(role="worker", rid=3, n_guides=1, n_workers=4), devices)
    vm = VM()
    neighborslib.install(vm)
    neighborslib.set_neighbors(vm, neighbours)
    return agent, vm, devices


def test_in_a_radiation_zone_a_closed_up_chain_does_not_push_itself_along():
    """A chain closes up to 25 cm at the source. Giving way to anyone within 40 cm there, every
    member edged away from the follower behind it, which came after it: on a 60 m street map
    the crowd crept out of the zone over hours. In the zone a holding robot gives way only to
    a neighbour nearer than that spacing."""
    def hold_beside(distance_cm: float, in_zone: bool) -> tuple[float, float]:
        agent, vm, devices = _waiting_worker({4: (distance_cm, 2.5, 0.0)}, in_zone)   # the follower, behind
        agent._hold(vm, [])
        return devices.wheels.motion()

    assert hold_beside(25.0, in_zone=False) != (0.0, 0.0)    # at home: edges away
    assert hold_beside(25.0, in_zone=True) == (0.0, 0.0)     # at the source: stays put
    assert hold_beside(15.0, in_zone=True) != (0.0, 0.0)     # unless pressed closer still


def test_a_chain_closed_up_behind_its_arrived_leader_does_not_push_itself_along():
    """Behind an arrived leader the whole chain closes up to 25 cm, outside the zone too; a
    member holding there gives way only as it would in the zone, or the tail would creep
    off (an acceptance forest: 9 workers at the source, then 5)."""
    def wait_behind_parent(spacing_cm: float) -> tuple[float, float]:
        # outside the zone, the parent 22 cm ahead, the follower 25 cm behind
        agent, vm, devices = _waiting_worker({2: (22.0, 0.0, 0.0), 4: (25.0, 2.5, 0.0)}, in_zone=False)
        agent._follow(vm, [None, 2, spacing_cm])
        return devices.wheels.motion()

    assert wait_behind_parent(25.0) == (0.0, 0.0)     # closed up: stays put
    assert wait_behind_parent(70.0) != (0.0, 0.0)     # at the chain's spacing: edges away


def test_a_member_waiting_for_the_robot_behind_it_keeps_its_parents_trail():
    """A 60 m maze (seed 5): a worker waiting for the robot behind it saw its parent go on
    round a wall's end; moving on, it chased the crumb beyond the corner, straight across the
    wall, and the chain broke there. ``hold(rid)`` records the way the parent goes."""
    from buzzpy.behaviours.agent import MissionAgent, MissionConfig
    from buzzpy.stdlib import neighborslib
    from buzzpy.vm.api import VM
    from tests.unit.test_host_contract import worker_devices

    agent = MissionAgent(MissionConfig(role="worker", rid=3, n_guides=1, n_workers=4), worker_devices())
    vm = VM()
    neighborslib.install(vm)
    way = [(1.0 + 0.2 * k, 0.0) for k in range(8)] + [(2.4, 0.2 * k) for k in range(1, 8)]   # east, then north
    for px, py in way:                         # the parent goes on while this robot holds at (0, 0)
        neighborslib.set_neighbors(vm, {7: (100.0 * math.hypot(px, py), math.atan2(py, px), 0.0)})
        agent._hold(vm, [None, 7])
    crumbs = list(agent.trail.crumbs)
    assert math.dist(crumbs[-1], way[-1]) < 0.01                 # where the parent is now ...
    assert any(math.dist(c, (2.4, 0.0)) < 0.01 for c in crumbs)  # ... and the corner it turned
    other = MissionAgent(MissionConfig(role="worker", rid=4, n_guides=1, n_workers=4), worker_devices())
    other._hold(vm, [None])
    assert not other.trail.crumbs                                # a plain hold() keeps no trail
