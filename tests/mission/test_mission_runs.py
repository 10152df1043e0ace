"""The mission end to end in the simulator: a small arena, each strategy."""
from __future__ import annotations

from pathlib import Path

import pytest

from buzzpy.sim.arenas import ArenaSpec
from buzzpy.sim.runner import run_scenario
from buzzpy.sim.scenario import Scenario

MISSION = str(Path(__file__).resolve().parents[2] / "scripts" / "mission.bzz")


def mission(strategy: str, guides: int, workers: int, time_limit_s: float, seed: int = 1, kind: str = "urban"):
    return run_scenario(Scenario(script=MISSION, arena=ArenaSpec(kind, 15, seed=seed), guides=guides, workers=workers,
                                 seed=seed, params={"strategy": strategy}, time_limit_s=time_limit_s))


def test_hierarchical_mission_succeeds_in_a_small_urban_arena():
    record = mission("hierarchical", 2, 10, 1500)
    assert record["outcome"] == {"status": "success", "reason": "the required workers reached every target"}
    m = record["metrics"]
    assert m["workers_at_targets"][0] >= 10
    assert m["first_detection_s"] is not None and m["first_detection_s"] <= record["sim_time_s"]
    # the one target's find time is the first detection, read to the second
    assert list(m["target_found_s"]) == [0]
    assert m["first_detection_s"] <= m["target_found_s"][0] <= m["first_detection_s"] + 1.0
    assert 0 < m["explored_area"] <= 1
    assert all(r["error"] is None for r in record["robots"])
    assert record["traffic"]["malformed_packets"] == 0


@pytest.mark.parametrize("strategy, guides, workers", [("egalitarian", 0, 16), ("heterogeneous", 2, 10)])
def test_other_strategies_end_in_success_or_a_recorded_cause(strategy, guides, workers):
    record = mission(strategy, guides, workers, 300)
    outcome = record["outcome"]
    assert outcome["status"] in ("success", "failure")
    if outcome["status"] == "failure":
        assert outcome["reason"] == "no target found" or outcome["reason"].startswith(("timeout", "robot errors"))
    assert all(r["error"] is None for r in record["robots"])


def test_a_timeout_says_how_many_workers_reached_the_zone_before_they_drifted_out():
    """A chain can reach the target and drift out of its zone over hours; the failure then
    says so, instead of reading like a chain that never got there."""
    from types import SimpleNamespace

    import numpy as np

    from buzzpy.sim.arena import Arena
    from buzzpy.sim.mission import Detection, MissionHost

    host = MissionHost()
    host.first_detection = Detection(10.0, 0)
    robots = [SimpleNamespace(kind=SimpleNamespace(name="worker"), robot=SimpleNamespace(alive=True)) for _ in range(10)]
    world = SimpleNamespace(steps=10, time_s=1.0, robots=robots, arena=Arena(np.zeros((60, 60), dtype=bool), 1.0, targets=[(0.5, 0.5)]),
                            scenario=SimpleNamespace(time_limit_s=3.0, step_hz=10.0), poses=np.zeros((10, 3)),
                            sensing_m=np.full(10, 5.0))
    world.poses[6:, 0] = 50.0                               # six in the zone, four far away
    assert host.check(world) is None
    world.steps, world.poses[:, 0] = 20, 50.0               # at the limit: all have drifted out
    outcome = host.check(world)
    assert outcome.status == "failure"
    assert outcome.reason == "timeout: 0 of 10 workers at the target (6 at most, earlier)"
    assert host.metrics(world)["most_workers_at_targets"] == [6]


def test_the_record_says_how_far_from_the_source_the_finders_estimate_lay():
    """The chain is led to the place the first guide to find the source gives for it, refined
    on its way home: the record follows that guide's latest estimate, and not another guide's."""
    from types import SimpleNamespace

    import numpy as np

    from buzzpy.sim.arena import Arena
    from buzzpy.sim.mission import MissionHost

    host = MissionHost()
    finder, other = SimpleNamespace(source_estimate=None), SimpleNamespace(source_estimate=None)
    host.agents = {0: finder, 1: other}
    worker = SimpleNamespace(kind=SimpleNamespace(name="worker"), robot=SimpleNamespace(alive=True))
    world = SimpleNamespace(steps=10, time_s=1.0, robots=[worker], poses=np.zeros((1, 3)), sensing_m=np.full(1, 5.0),
                            arena=Arena(np.zeros((30, 30), dtype=bool), 1.0, targets=[(20.0, 20.0), (5.0, 5.0)]),
                            scenario=SimpleNamespace(time_limit_s=100.0, step_hz=10.0))
    host.check(world)
    assert host._estimate_error(world) is None
    finder.source_estimate = (23.0, 24.0)                   # 5 m from the nearer source
    world.steps = 20
    host.check(world)
    other.source_estimate = (20.0, 20.5)
    world.steps = 30
    host.check(world)
    assert host._estimate_error(world) == 5.0
    finder.source_estimate = (20.0, 21.0)                   # the finder's fix on its way home
    assert host._estimate_error(world) == 1.0


def test_a_run_that_ends_when_every_target_is_found_stops_at_the_last_find():
    """With several targets the paper measures the time to find them; ``ends_when = found``
    ends the run at the last find (each find time is what it would be in a longer run), and a
    timeout says how many were found."""
    from types import SimpleNamespace

    import numpy as np

    from buzzpy.sim.arena import Arena
    from buzzpy.sim.mission import MissionHost, MissionParams

    def world_with_robot_at(x: float, steps: int):
        robots = [SimpleNamespace(kind=SimpleNamespace(name="guide"), robot=SimpleNamespace(alive=True))]
        return SimpleNamespace(steps=steps, time_s=steps / 10, robots=robots, poses=np.array([[x, 5.0, 0.0]]),
                               sensing_m=np.full(1, 5.0), scenario=SimpleNamespace(time_limit_s=100.0, step_hz=10.0),
                               arena=Arena(np.zeros((30, 30), dtype=bool), 1.0, targets=[(5.0, 5.0), (25.0, 5.0)]))

    host = MissionHost(MissionParams(ends_when="found"))
    assert host.check(world_with_robot_at(5.0, 10)) is None            # one of two found
    outcome = host.check(world_with_robot_at(25.0, 20))
    assert (outcome.status, outcome.reason) == ("success", "every target was found")
    assert host.found_at == {0: 1.0, 1: 2.0}
    # the default mission goes on until the workers reach the targets
    cleaned = MissionHost()
    cleaned.check(world_with_robot_at(5.0, 10))
    assert cleaned.check(world_with_robot_at(25.0, 20)) is None
    timed_out = MissionHost(MissionParams(ends_when="found"))
    timed_out.first_detection.time_s = 1.0
    timed_out.check(world_with_robot_at(5.0, 10))
    outcome = timed_out.check(world_with_robot_at(5.0, 990))
    assert (outcome.status, outcome.reason) == ("failure", "timeout: 1 of 2 targets found")


def test_an_unknown_ends_when_is_a_scenario_error():
    from buzzpy.sim.scenario import ScenarioError

    with pytest.raises(ScenarioError, match="ends_when 'all'"):
        run_scenario(Scenario(script=MISSION, arena=ArenaSpec("urban", 15, seed=1), guides=2, workers=2,
                              params={"ends_when": "all"}, time_limit_s=1))
