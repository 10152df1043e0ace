"""The mission script's chain election and chain movement, through the harness without physics.

Natives stand in for the behaviours: guide 0 finds the target at once and every robot can
hear every other (a full topology), so what is tested is the Buzz protocol itself: lowest-
cost election of one worker after another, the chain's end, and the wait/move messages.
"""
from __future__ import annotations

import math
from pathlib import Path

from buzzpy.compiler.driver import compile_file
from buzzpy.harness import graph_harness

MISSION = Path(__file__).resolve().parents[2] / "scripts" / "mission.bzz"
N_WORKERS = 10


def _hold(rid=None):
    """``hold()`` and ``hold(rid)`` stand in: staying put is all the protocol needs of them."""
    return None


class Stand_ins:
    def __init__(self):
        self.go_to_calls = 0
        self.far: set[int] = set()      # followers that report being too far from their parent

    def for_robot(self, robot):
        vm = robot.vm
        guide = robot.rid == 0
        vm.set_global("robot_type", "guide" if guide else "worker")
        vm.set_global("n_guides", 1)
        vm.set_global("radiation", {"detected": 1, "intensity": 0.9})   # free workers ignore it; members close up on it
        vm.set_global("pose", {"position": {"x": 1.0, "y": 2.0}, "orientation": {"yaw": 0.0}})
        natives = {
            "hold": _hold,
            "explore": lambda: 1,
            "seek_target": lambda: 1,
            "target_estimate": lambda: {"x": 20.0, "y": 20.0},
            "go_home": lambda: 1,
            "approach_home": lambda: None,
            "forget_target": lambda: None,
            "go_to": self.go_to,
            "follow": lambda rid, stop, speed=None: 400.0 if robot.rid in self.far else 60.0,   # 4 m: beyond WAIT_CM
            "retrace": lambda speed=None: None,     # out of hearing, the trail is at its end at once
            "sgba_explore": lambda: "forward",
            "sgba_home": lambda: 1,
        }
        for name, fn in natives.items():
            vm.register(name, fn)

    def go_to(self, x, y, speed=None, in_sight=None):
        self.go_to_calls += 1
        return 1 if self.go_to_calls > 30 else 0


def run_protocol(stand_ins: Stand_ins, steps: int):
    harness = graph_harness(compile_file(str(MISSION)), 1 + N_WORKERS, "full", seed=3, setup=stand_ins.for_robot)
    harness.run(steps)
    assert harness.errors == []
    return harness


def test_workers_are_elected_one_after_another_into_a_single_chain():
    h = run_protocol(Stand_ins(), 700)
    g = {rid: r.vm.globals for rid, r in h.robots.items()}
    assert g[0]["state"] in ("lead", "done")      # leading the chain, or it has held the target
    workers = [rid for rid in g if rid != 0]
    assert all(g[w]["state"] == "committed" for w in workers)
    slots = sorted(g[w]["slot"] for w in workers)
    assert slots == list(range(1, N_WORKERS + 1))
    # following parents from the last slot leads back to the guide, through every worker once
    by_slot = {g[w]["slot"]: w for w in workers}
    rid, seen = by_slot[N_WORKERS], []
    while rid != 0:
        seen.append(rid)
        rid = g[rid]["parent"]
    assert sorted(seen) == sorted(workers)
    assert all(g[rid]["chain_go"] == 1 for rid in g)


def test_the_lowest_cost_worker_wins_a_slot():
    h = run_protocol(Stand_ins(), 700)
    first = next(rid for rid, r in h.robots.items() if r.vm.globals.get("slot") == 1)
    # slot 1's cost is the distance to the guide: on the full topology's circle, a neighbour of robot 0
    costs = {rid: int(h.medium.geometry(rid, 0)[0]) for rid in h.robots if rid != 0}   # bids are whole cm
    assert costs[first] == min(costs.values())
    assert first == min(rid for rid, c in costs.items() if c == costs[first])       # ties: the lower id


def test_followers_left_behind_make_the_leader_wait_until_they_catch_up():
    stand_ins = Stand_ins()
    stand_ins.far = set(range(1, N_WORKERS + 1))   # every follower reports it is too far behind
    h = run_protocol(stand_ins, 1)
    leader = h.robots[0].vm.globals
    while leader["state"] != "lead":
        h.run(1)
    h.run(100)
    assert leader["waiting"] == 1 and leader["arrived"] == 0
    calls_while_waiting = stand_ins.go_to_calls
    h.run(50)
    assert stand_ins.go_to_calls == calls_while_waiting            # it did not move
    stand_ins.far.clear()                                           # they caught up
    h.run(60)
    assert leader["waiting"] == 0 and leader["arrived"] == 1        # it moved on and arrived
    assert all(r.vm.globals["arrived"] == 1 for r in h.robots.values())   # and everyone heard


def test_a_follower_stuck_for_good_does_not_freeze_the_chain():
    stand_ins = Stand_ins()
    stand_ins.far = set(range(1, N_WORKERS + 1))   # no follower ever catches up
    h = run_protocol(stand_ins, 1)
    leader = h.robots[0].vm.globals
    while leader["state"] != "lead":
        h.run(1)
    h.run(50)
    calls = stand_ins.go_to_calls
    assert leader["waiting"] == 1
    wait_timeout = h.robots[0].vm.globals["WAIT_TIMEOUT"]
    h.run(2 * wait_timeout)
    assert stand_ins.go_to_calls > calls and leader["arrived"] == 1   # it went on without it


def test_egalitarian_workers_reaching_the_zone_behind_a_neighbour_go_on_to_the_source():
    """Robot 0 detects the source and beckons; robot 1 hears it and seeks it; on detecting
    radiation itself robot 1 seeks the source before beckoning (from the zone's edge it would
    keep the robots behind it outside the zone)."""
    detected = {0: 1, 1: 0}
    seek_calls: list[int] = []

    def setup(robot):
        vm = robot.vm
        vm.set_global("robot_type", "worker")
        vm.set_global("strategy", "egalitarian")
        vm.set_global("radiation", {"detected": detected[robot.rid], "intensity": 0.5})

        def seek_target():
            seek_calls.append(robot.rid)
            return 1 if len([r for r in seek_calls if r == robot.rid]) > 5 else 0

        for name, fn in {"hold": _hold, "seek_target": seek_target,
                         "sgba_explore": lambda: "forward", "seek_neighbor": lambda rid, stop: 150.0}.items():
            vm.register(name, fn)

    harness = graph_harness(compile_file(str(MISSION)), 2, "full", seed=1, setup=setup)
    harness.run(20)
    g = {rid: r.vm.globals for rid, r in harness.robots.items()}
    assert g[0]["state"] == "beckon" and g[1]["state"] == "neighbour_seek"
    harness.robots[1].vm.set_global("radiation", {"detected": 1, "intensity": 0.5})
    harness.run(1)
    assert g[1]["state"] == "seek"
    harness.run(10)
    assert g[1]["state"] == "beckon" and 1 in seek_calls


def chain_of(h, alive):
    """Following parents from every committed robot ends at the guide, through live robots only."""
    g = {rid: r.vm.globals for rid, r in h.robots.items()}
    for rid in alive:
        seen = set()
        while rid != 0:
            assert rid in alive and rid not in seen, f"robot {rid} follows a dead or looping chain"
            seen.add(rid)
            rid = g[rid]["parent"]
    return g


def test_the_chain_forms_under_message_loss():
    stand_ins = Stand_ins()
    harness = graph_harness(compile_file(str(MISSION)), 1 + N_WORKERS, "full", seed=5, loss=0.2,
                            setup=stand_ins.for_robot)
    harness.run(1500)
    assert harness.errors == []
    g = chain_of(harness, set(range(1, N_WORKERS + 1)))
    assert sorted(g[w]["slot"] for w in range(1, N_WORKERS + 1)) == list(range(1, N_WORKERS + 1))
    assert all(g[rid]["chain_go"] == 1 for rid in g)


def test_a_worker_lost_while_the_chain_forms_is_replaced_by_the_spare():
    from buzzpy.sim.faults import Fault
    stand_ins = Stand_ins()
    n = N_WORKERS + 1                                   # one spare
    harness = graph_harness(compile_file(str(MISSION)), 1 + n, "full", seed=3, setup=stand_ins.for_robot,
                            faults=[Fault(1, 1.5, "kill")])   # the first elected (lowest cost), collecting bids for slot 2
    harness.run(1500)
    alive = set(range(2, n + 1))
    g = chain_of(harness, {w for w in alive if harness.robots[w].vm.globals["state"] == "committed"})
    committed = [w for w in alive if g[w]["state"] == "committed"]
    assert len(committed) == N_WORKERS and all(g[rid]["chain_go"] == 1 for rid in alive | {0})


def test_a_chain_member_that_dies_is_bypassed():
    from buzzpy.sim.faults import Fault
    stand_ins = Stand_ins()
    harness = None

    def setup(robot):
        stand_ins.for_robot(robot)
        robot.vm.register("follow", lambda rid, stop, speed=None: None if rid in harness.down else 60.0)

    harness = graph_harness(compile_file(str(MISSION)), 1 + N_WORKERS, "full", seed=3, setup=setup)
    harness.run(700)                                    # the chain is complete and moving
    g = {rid: r.vm.globals for rid, r in harness.robots.items()}
    middle = next(w for w in g if w and g[w].get("slot") == 5)
    behind = next(w for w in g if w and g[w].get("slot") == 6)
    assert g[behind]["parent"] == middle
    harness.pending.append((harness.step_count + 1, middle, "kill"))
    harness.run(300)
    assert g[behind]["parent"] == g[middle]["parent"]   # it follows the robot ahead of the dead one


def moving_chain_of_two_guides(natives):
    """Guide 0 leads a moving chain (it never arrives), guide 1 is left out at its end.
    ``natives(robot, down)`` gives extra or replacing natives for each robot; ``down()`` is
    the set of robots killed so far."""
    stand_ins = Stand_ins()
    made = []

    def down() -> set:
        return made[0].down if made else set()

    def setup(robot):
        stand_ins.for_robot(robot)
        vm = robot.vm
        vm.set_global("n_guides", 2)
        if robot.rid == 1:                                  # a second guide, which finds nothing
            vm.set_global("robot_type", "guide")
            vm.set_global("radiation", {"detected": 0, "intensity": 0.0})
        vm.register("go_to", lambda x, y, speed=None: 0)   # the chain never arrives: it keeps moving
        for name, fn in natives(robot, down).items():
            vm.register(name, fn)

    harness = graph_harness(compile_file(str(MISSION)), 2 + N_WORKERS, "full", seed=3, setup=setup)
    made.append(harness)
    g = {rid: r.vm.globals for rid, r in harness.robots.items()}
    for _ in range(1500):
        harness.step()
        if g[0].get("state") == "lead" and g[1].get("state") == "committed":
            break
    assert g[0]["state"] == "lead" and g[1]["state"] == "committed"   # the left-out guide is at the end
    return harness, g


def test_a_chain_that_loses_its_leader_turns_round_behind_the_other_guide():
    harness, g = moving_chain_of_two_guides(
        lambda robot, down: {"follow": lambda rid, stop, speed=None: None if rid in down() else 60.0})
    harness.run(50)
    harness.pending.append((harness.step_count + 1, 0, "kill"))
    harness.run(int(g[2]["LEADER_TIMEOUT"]) + 100)
    assert g[1]["state"] == "lead"
    workers = [w for w in g if w >= 2]
    head = next(w for w in workers if g[w]["slot"] == 1)
    tail = next(w for w in workers if g[w]["slot"] == N_WORKERS)
    assert g[tail]["parent"] == 1 and g[head]["parent"] != 0        # the chain follows the new leader
    rid, seen = head, set()
    while rid != 1:                                         # from the old head back to the new leader
        assert rid in workers and rid not in seen
        seen.add(rid)
        rid = g[rid]["parent"]
    assert seen == set(workers)


def test_the_part_of_a_chain_left_out_of_hearing_turns_round_behind_its_guide():
    """A member held up until the chain ahead is out of range (one worker going round a
    building) hears neither its parent nor the robot ahead of it: its part of the chain turns
    round behind the guide at the end, which leads it on; the chain ahead keeps its leader."""
    deaf: set[int] = set()          # robots that hear nobody ahead of them ...
    retracing: set[int] = set()     # ... and still have some of their parent's trail ahead
    harness, g = moving_chain_of_two_guides(lambda robot, down: {
        "follow": lambda rid, stop, speed=None: None if robot.rid in deaf else 60.0,
        "retrace": lambda speed=None: 120.0 if robot.rid in retracing else None})
    workers = [w for w in g if w >= 2]
    by_slot = {g[w]["slot"]: w for w in workers}
    left_out, ahead = by_slot[5], [by_slot[s] for s in range(1, 5)]
    parents_ahead = {w: g[w]["parent"] for w in ahead}
    retracing.add(left_out)
    deaf.add(left_out)
    links = harness.medium.topology.links
    for front in [0] + ahead:                                # out of range both ways
        links[front].discard(left_out)
        links[left_out].discard(front)
    harness.run(20)
    assert g[left_out]["reversed_at"] < 0                    # it goes the way its parent went ...
    retracing.clear()                                        # ... to the trail's end
    harness.run(int(g[2]["PARENT_TIMEOUT"]) + int(g[2]["LEADER_TIMEOUT"]) + 100)
    assert harness.errors == []
    assert g[1]["state"] == "lead" and g[0]["state"] == "lead"          # two chains, each led
    assert g[by_slot[N_WORKERS]]["parent"] == 1                          # the part behind follows guide 1
    assert g[left_out]["parent"] == by_slot[6]
    assert {w: g[w]["parent"] for w in ahead} == parents_ahead           # the chain ahead goes on
    assert all(g[w]["reversed_at"] < 0 for w in ahead)


def test_a_member_waiting_for_the_robot_behind_it_follows_its_parent_once_left():
    """A member waits for the robot behind it while its parent waits too; but a parent whose
    wait timed out moves on, and the member waiting on lost it round a building (a street map,
    6 guides: it was pinned for good heading for the robot ahead through the building). Once
    the parent is LEFT_CM off, the member follows it; nearer, it goes on waiting."""
    far: set[int] = set()           # followers that report being too far from their parent
    followed: list[int] = []        # who called follow(), step by step

    def follow_for(robot):
        def follow(rid, stop, speed=None):
            followed.append(robot.rid)
            return 400.0 if robot.rid in far else 60.0
        return follow

    harness, g = moving_chain_of_two_guides(lambda robot, down: {"follow": follow_for(robot)})
    workers = [w for w in g if w >= 2]
    by_slot = {g[w]["slot"]: w for w in workers}
    member, behind, ahead = by_slot[5], by_slot[6], by_slot[4]
    far.add(behind)                                          # the robot behind fell back
    harness.run(20)
    assert g[member]["waiting"] == 1
    followed.clear()
    harness.run(50)
    assert g[member]["waiting"] == 1 and member not in followed   # parent near: it waits, still
    x, y = harness.medium.topology.positions[member]
    left_m = g[member]["LEFT_CM"] / 100.0
    harness.medium.topology.positions[ahead] = (x + left_m + 1.0, y)   # the parent moved on
    harness.run(20)
    assert harness.errors == []
    assert g[member]["waiting"] == 0 and member in followed
    assert g[member]["parent"] == ahead                     # the same chain, the same parent


def test_a_member_whose_parent_turned_round_without_it_turns_round_too():
    """In a maze, the part of a chain behind a break turned round while one worker was out of
    hearing of the relay: its parent now followed it, it still followed its parent, and the
    two (and the robots behind) stood still for the rest of the mission. A member that hears
    its parent call it parent turns round too, and its part follows the guide at the end."""
    harness, g = moving_chain_of_two_guides(lambda robot, down: {})
    workers = [w for w in g if w >= 2]
    by_slot = {g[w]["slot"]: w for w in workers}
    turned, missed = by_slot[4], by_slot[5]
    vm = harness.robots[turned].vm
    vm.set_global("parent", missed)                         # turned round, the relay over
    vm.set_global("grand", -1)
    vm.set_global("reversed_at", g[turned]["t"] - g[turned]["REVERSE_STEPS"] - 1)
    harness.run(int(g[2]["REVERSE_STEPS"]) + 50)
    assert harness.errors == []
    assert g[missed]["reversed_at"] >= 0
    assert g[missed]["parent"] == by_slot[6]
    assert g[by_slot[N_WORKERS]]["parent"] == 1 and g[1]["state"] == "lead"


def test_a_guide_stranded_in_a_turned_chain_leads_on_to_the_target_itself():
    """In a maze, the parent of a guide in a chain that had turned round went on out of
    hearing; the guide, and the guide and workers behind it, waited at the end of its trail
    for the rest of the mission. Now a guide so stranded leads the robots behind it to the
    target; a worker, which has no map, still waits."""
    stand_ins = Stand_ins()
    stand_ins.go_to_calls = -10 ** 6                  # never arrives
    silent = 50                                        # a parent nobody hears

    def setup(robot):
        stand_ins.for_robot(robot)
        robot.vm.set_global("workers_needed", 2)
        robot.vm.register("follow", lambda rid, stop, speed=None: None if rid == silent else 60.0)

    h = graph_harness(compile_file(str(MISSION)), 3, "full", seed=3, setup=setup)
    h.run(400)                                         # guide 0 leads a chain of robots 1 and 2
    g = {rid: r.vm.globals for rid, r in h.robots.items()}
    assert g[0]["state"] == "lead"
    h.robots[1].vm.set_global("robot_type", "guide")   # robot 1 now a guide in the chain's middle
    h.robots[1].vm.set_global("is_guide", 1)
    for rid in (1, 2):                                 # both turned round once, then lost their parent
        vm = h.robots[rid].vm
        vm.set_global("parent", silent)
        vm.set_global("grand", -1)
        vm.set_global("reversed_at", g[rid]["t"])
        vm.set_global("parent_seen", g[rid]["t"])
    leader_timeout = g[1]["LEADER_TIMEOUT"]
    h.run(leader_timeout - 5)
    assert g[1]["state"] == "committed" and g[2]["state"] == "committed"    # not before the timeout
    h.run(20)
    assert h.errors == []
    assert g[1]["state"] == "lead" and g[1]["leader"] == 1 and g[1]["parent"] == -1
    assert g[2]["state"] == "committed" and g[2]["parent"] == silent       # a worker waits


def test_once_the_leader_has_arrived_members_outside_the_zone_close_up_too():
    """At the chain's spacing the tail of a chain whose leader stopped short of the source
    stood still just outside the zone (the last worker 5.1 m from the source, the zone 5 m)."""
    stand_ins = Stand_ins()
    stops: dict[int, float] = {}

    def recording(robot):
        stand_ins.for_robot(robot)
        rid = robot.rid

        def follow(parent, stop, speed=None):
            stops[rid] = stop
            return 60.0
        robot.vm.register("follow", follow)

    harness = graph_harness(compile_file(str(MISSION)), 1 + N_WORKERS, "full", seed=3, setup=recording)
    leader = harness.robots[0].vm.globals
    while leader["state"] != "lead":
        harness.run(1)
    harness.run(5)
    cleanup_cm, follow_cm = leader["CLEANUP_CM"], leader["FOLLOW_CM"]
    assert leader["arrived"] == 0 and set(stops.values()) == {follow_cm}     # on the way: the chain's spacing
    harness.run(60)
    assert leader["arrived"] == 1 and harness.errors == []
    stops.clear()
    harness.run(3)
    workers = [rid for rid in harness.robots if rid != 0]
    # the workers detect nothing (outside the zone), yet close up behind the arrived leader
    assert sorted(stops) == workers and set(stops.values()) == {cleanup_cm}


class Refining_stand_ins(Stand_ins):
    """The finder's first estimate is 4 m off; on its way home (three steps, in the zone) its
    estimate becomes the source's place."""

    def __init__(self):
        super().__init__()
        self.estimates = 0
        self.home_calls = 0
        self.led_to: set[tuple[float, float]] = set()

    def for_robot(self, robot):
        super().for_robot(robot)
        if robot.rid == 0:
            robot.vm.register("target_estimate", self.target_estimate)
            robot.vm.register("go_home", self.go_home)

    def target_estimate(self):
        self.estimates += 1
        return {"x": 16.0, "y": 20.0} if self.estimates == 1 else {"x": 20.0, "y": 20.0}

    def go_home(self):
        self.home_calls += 1
        return 1 if self.home_calls > 3 else 0

    def go_to(self, x, y, speed=None, in_sight=None):
        self.led_to.add((round(x, 3), round(y, 3)))
        return super().go_to(x, y, speed)


def test_the_chain_is_led_to_the_estimate_the_finder_refined_on_its_way_home():
    stand_ins = Refining_stand_ins()
    h = run_protocol(stand_ins, 700)
    assert stand_ins.estimates > 1                  # it measured again on its way home
    assert stand_ins.led_to == {(20.0, 20.0)}       # the leader never went to the first place
    assert h.robots[0].vm.globals["state"] in ("lead", "done")


def _guide_vm(estimate):
    """One guide's VM running the mission script with stand-in natives, between steps."""
    def setup(robot):
        vm = robot.vm
        vm.set_global("robot_type", "guide")
        vm.set_global("n_guides", 2)
        vm.set_global("n_targets", 4)
        vm.set_global("radiation", {"detected": 0, "intensity": 0.0})
        vm.set_global("pose", {"position": {"x": 30.0, "y": 30.0}, "orientation": {"yaw": 0.0}})
        for name, fn in {"hold": _hold, "explore": lambda: 1, "seek_target": lambda: 0,
                         "target_estimate": lambda: estimate, "go_home": lambda: 0,
                         "approach_home": lambda: None, "forget_target": lambda: None,
                         "go_to": lambda x, y, speed=None: 0}.items():
            vm.register(name, fn)
    harness = graph_harness(compile_file(str(MISSION)), 1, "full", setup=setup)
    harness.run(2)
    assert harness.errors == []
    return harness.robots[0].vm


def test_with_several_targets_a_guide_waiting_for_a_gone_chain_keeps_its_find_for_the_next_round():
    """Two guides out of range of each other both put their find as round 0's target; the
    chain cleans up the other one. When the next round reaches the guide still waiting at
    home, its find becomes that round's target and it takes it to the chain; a find where the
    chain cleaned up is no news."""
    vm = _guide_vm({"x": 30.0, "y": 58.0})              # this guide's find: the north target
    vm.set_global("state", "recruit")
    vm.call("note_cleaned", 58.0, 30.0)                   # the chain cleaned up the east one
    assert vm.call("near_cleaned", 57.0, 31.0) == 1 and vm.call("near_cleaned", 30.0, 58.0) == 0
    vm.set_global("pose", {"position": {"x": 30.0, "y": 57.0}, "orientation": {"yaw": 0.0}})
    assert vm.call("near_known_target") == 0               # nothing known there yet
    vm.call("start_round", 1)
    assert vm.get_global("state") == "report" and vm.get_global("round") == 1
    assert vm.call("near_known_target") == 1               # its find is round 1's target now
    again = _guide_vm({"x": 57.5, "y": 30.5})           # a guide that found the cleaned one
    again.set_global("state", "recruit")
    again.call("note_cleaned", 58.0, 30.0)
    again.call("start_round", 1)
    assert again.get_global("state") == "explore"


def test_a_finder_taking_its_find_to_the_chain_does_not_move_it_onto_the_cleaned_target():
    """Traced (60 m street, 8 targets): a finder reporting to the chain at the last target read
    that target's radiation, its estimate moved there, and it moved its round's target onto
    the cleaned one; the chain "cleaned" one place four rounds running."""
    estimate = {"x": 30.0, "y": 58.0}
    vm = _guide_vm(estimate)
    vm.set_global("state", "recruit")
    vm.call("note_cleaned", 58.0, 30.0)
    vm.call("start_round", 1)
    assert vm.get_global("state") == "report"
    estimate.update(x=57.0, y=31.0)                        # readings of the cleaned target
    vm.set_global("pose", {"position": {"x": 56.0, "y": 31.0}, "orientation": {"yaw": 0.0}})
    vm.call("refine_estimate")
    vm.set_global("pose", {"position": {"x": 30.0, "y": 56.0}, "orientation": {"yaw": 0.0}})
    assert vm.call("near_known_target") == 1               # its own find is still round 1's target
    estimate.update(x=30.0, y=52.0)                        # near its own find, it refines as before
    vm.set_global("pose", {"position": {"x": 30.0, "y": 53.0}, "orientation": {"yaw": 0.0}})
    vm.call("refine_estimate")
    vm.set_global("pose", {"position": {"x": 30.0, "y": 46.0}, "orientation": {"yaw": 0.0}})
    assert vm.call("near_known_target") == 1               # 6 m from the refined place, 12 m from the first


def test_a_spare_guide_of_the_chain_takes_the_next_round_home():
    vm = _guide_vm(None)
    vm.set_global("state", "committed")
    vm.call("start_round", 1)
    assert vm.get_global("state") == "herald" and vm.get_global("mission") == "search"


def test_a_worker_whose_seeking_stalls_explores_deaf_to_the_source_for_a_while():
    """Run and tumble up the radiation can be trapped behind a wall (traced with a 10 m
    sensing range: workers stood 5-10 m from the source for 1,000 s). A seeking worker that has
    not got nearer for SEEK_STALL_STEPS explores again and ignores the source for
    SEEK_DEAF_STEPS; one that gets nearer goes on seeking."""
    radiation = {"detected": 1, "intensity": 0.01}

    def setup(robot):
        vm = robot.vm
        vm.set_global("robot_type", "worker")
        vm.set_global("strategy", "egalitarian")
        vm.set_global("radiation", radiation)
        vm.set_global("pose", {"position": {"x": 5.0, "y": 5.0}, "orientation": {"yaw": 0.0}})
        for name, fn in {"hold": _hold, "sgba_explore": lambda: None, "seek_target": lambda: 0,
                         "seek_neighbor": lambda rid, cm: None}.items():
            vm.register(name, fn)

    harness = graph_harness(compile_file(str(MISSION)), 1, "full", setup=setup)
    vm = harness.robots[0].vm
    stall, deaf = vm.get_global("SEEK_STALL_STEPS"), vm.get_global("SEEK_DEAF_STEPS")
    harness.run(2)
    assert vm.get_global("state") == "seek"
    for _ in range(stall // 2):                     # getting nearer: 2.5 % more a step
        radiation["intensity"] *= 1.025
        vm.set_global("radiation", radiation)
        harness.run(1)
    assert vm.get_global("state") == "seek"
    harness.run(stall + 2)                           # no nearer since
    assert harness.errors == []
    assert vm.get_global("state") == "explore"
    harness.run(deaf - 10)
    assert vm.get_global("state") == "explore"       # deaf to the source it still senses
    harness.run(20)
    assert vm.get_global("state") == "seek"


def chain_with_a_lost_worker(lost_slot: int | None, needed: int = 3):
    """Guide 0 and workers 1..needed in a chain that reaches the target at once, except the
    worker in ``lost_slot``, which falls out of everyone's hearing once the chain moves (call
    the returned ``rejoin`` to bring it back in range) and never senses the source. Returns
    the harness, the robots' globals, that worker's id and ``rejoin``."""
    stand_ins = Stand_ins()
    stand_ins.go_to_calls = 29                          # the first go_to arrives

    def setup(robot):
        stand_ins.for_robot(robot)
        robot.vm.set_global("workers_needed", needed)

    h = graph_harness(compile_file(str(MISSION)), 1 + needed, "full", seed=3, setup=setup)
    g = {rid: r.vm.globals for rid, r in h.robots.items()}
    while g[0].get("state") != "lead":
        h.step()
    lost = next((w for w in g if w and g[w]["slot"] == lost_slot), None)
    if lost is not None:
        vm = h.robots[lost].vm
        vm.set_global("radiation", {"detected": 0, "intensity": 0.0})
        vm.register("follow", lambda rid, stop, speed=None: None if lost in h.deaf else 60.0)
        h.deaf.add(lost)
        h.mute.add(lost)

    def rejoin():
        h.deaf.discard(lost)
        h.mute.discard(lost)
    return h, g, lost, rejoin


def test_a_worker_lost_to_its_chain_goes_home_and_is_free_again():
    """In the 60 m mazes chains ended with workers waiting for good at the end of a silent
    parent's trail. After the chain's repairs (the robot ahead, turning round) have had
    their time, such a worker goes home by itself and is free to join a chain again."""
    h, g, lost, _ = chain_with_a_lost_worker(lost_slot=3)
    stray = int(g[lost]["STRAY_STEPS"])
    h.run(stray - 50)
    assert h.errors == []
    assert g[lost]["state"] == "committed"              # not before its time
    h.run(int(g[lost]["PARENT_TIMEOUT"]) + int(g[lost]["LEADER_TIMEOUT"]) + 100)
    assert g[lost]["state"] == "free" and g[lost]["parent"] == -1 and g[lost]["chain_go"] == 0


def test_the_robot_behind_a_worker_gone_home_lost_goes_home_too():
    """A 30 m maze: the two workers of a turned part lost their guide; the first went home,
    lost, and the one behind went on following it, 0.3 m behind, and the two stood 4.8 m
    from home to the end. The lost worker tells the robot behind it, which goes home too."""
    h, g, lost, rejoin = chain_with_a_lost_worker(lost_slot=2)
    rejoin()
    behind = next(w for w in g if w and g[w]["parent"] == lost)
    links = h.medium.topology.links
    for pair in (lost, behind):                          # the two hear each other only
        for other in list(links[pair]):
            if other not in (lost, behind):
                links[pair].discard(other)
                links[other].discard(pair)
    silent = 50
    h.robots[lost].vm.register("follow", lambda rid, stop, speed=None: None if rid == silent else 60.0)
    for rid, parent in ((lost, silent), (behind, lost)):   # a turned part whose guide went on
        vm = h.robots[rid].vm
        vm.set_global("parent", parent)
        vm.set_global("grand", -1)
        vm.set_global("reversed_at", g[rid]["t"])
        vm.set_global("parent_seen", g[rid]["t"])
    h.run(int(g[lost]["STRAY_STEPS"]) + 100)
    assert h.errors == []
    assert g[lost]["state"] == "free"
    assert g[behind]["state"] == "free" and g[behind]["slot"] == 0


def test_a_leader_short_of_workers_at_the_target_fetches_the_ones_gone_home():
    """The last round over with a worker missing, the leader tells the workers at the target
    to stay, goes home, and leads the one that came home there to the target in a chain of
    its own (a second trip, whose messages the first chain's stragglers do not take for theirs)."""
    h, g, lost, rejoin = chain_with_a_lost_worker(lost_slot=3)
    while g[0]["state"] != "fetch":
        h.step()
        assert h.step_count < 5000, "the leader never went to fetch the missing worker"
    assert g[lost]["state"] == "committed"              # the leader left before the worker gave up
    while g[lost]["state"] != "free":
        h.step()
        assert h.step_count < 10000, "the lost worker never came home"
    rejoin()                                             # home, within the leader's hearing
    for _ in range(2000):
        h.step()
        if g[lost]["state"] == "committed" and g[0]["state"] in ("lead", "done"):
            break
    assert h.errors == []
    assert all(g[w]["state"] == "settled" for w in (1, 2, 3) if w != lost)   # stayed at the target
    assert g[0]["trip"] == 1 and g[lost]["trip"] == 1 and g[lost]["parent"] == 0 and g[lost]["slot"] == 1
    h.run(100)
    assert g[0]["chain_go"] == 1 and g[lost]["chain_go"] == 1         # off to the target, a chain of one


def test_a_leader_with_every_worker_at_the_target_stays():
    h, g, _, _ = chain_with_a_lost_worker(lost_slot=None)   # nobody lost
    h.run(int(g[0]["LOCATE_STEPS"]) + int(g[0]["CLEANUP_STEPS"]) + int(g[0]["FETCH_WAIT"]) + 200)
    assert h.errors == []
    assert g[0]["state"] == "done" and g[0]["trip"] == 0
    assert all(g[w]["state"] == "committed" for w in (1, 2, 3))


def test_a_fetching_leader_goes_back_for_a_follower_that_falls_behind():
    """A worker that came home by the beacon (heard through walls) may stand behind a wall
    from the fetching guide; waiting for it, the guide waited in vain and went on. Now the
    leader of a fetch trip goes to where it hears the follower, by its own map."""
    h, g, lost, rejoin = chain_with_a_lost_worker(lost_slot=3)
    while g[lost]["state"] != "free":
        h.step()
        assert h.step_count < 10000, "the lost worker never came home"
    rejoin()
    h.robots[0].vm.register("go_to", lambda x, y, speed=None, in_sight=None: 0)   # this trip is a long one
    while not (g[lost]["state"] == "committed" and g[0]["state"] == "lead" and g[0]["chain_go"] == 1):
        h.step()
        assert h.step_count < 15000, "no fetch trip"
    h.robots[lost].vm.register("follow", lambda rid, stop, speed=None: 400.0)   # it falls behind
    x, y = h.medium.topology.positions[0]
    h.medium.topology.positions[lost] = (x - 3.0, y + 2.0)
    h.run(30)
    assert h.errors == []
    assert g[0]["state"] == "pickup"
    distance_cm, azimuth = h.medium.geometry(0, lost)      # the stand-in pose: (1, 2), heading 0
    assert abs(g[0]["pickup_x"] - (1.0 + distance_cm / 100 * math.cos(azimuth))) < 0.01
    assert abs(g[0]["pickup_y"] - (2.0 + distance_cm / 100 * math.sin(azimuth))) < 0.01
    h.run(int(g[0]["PICKUP_STEPS"]) + 10)                  # never near (the stand-ins do not move)
    assert g[0]["state"] == "lead" and g[0]["waiting"] == 0   # it gives up for a while and leads on


def test_a_worker_on_its_way_home_joins_a_fetching_guide_it_hears():
    """In a 30 m maze a lost worker homing by the beacon went to and fro along a corridor 5 m
    from home for good. A worker on its way home bids for a fetching guide's chain (only a
    fetch trip's: the first chain forms from the workers at home) and the guide goes to it."""
    h, g, lost, rejoin = chain_with_a_lost_worker(lost_slot=3)
    h.robots[lost].vm.register("sgba_home", lambda: 0)      # it never gets home
    while g[lost]["state"] != "homing":
        h.step()
        assert h.step_count < 10000, "the lost worker never left its chain"
    rejoin()                                                 # in hearing of home
    for _ in range(5000):
        h.step()
        if g[lost]["state"] == "committed":
            break
    assert h.errors == []
    assert g[lost]["state"] == "committed" and g[lost]["trip"] == 1 and g[lost]["parent"] == 0
