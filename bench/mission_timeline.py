"""When each robot of a mission changes state: where a mission's time goes, phase by phase.

    python bench/mission_timeline.py KIND SEED GUIDES [name=value ...]

Runs the mission (30 m arena of KIND, 10 workers, hierarchical control, the given seed and
number of guides, scenario parameters such as chain_speed=0.5) and prints a line each time a
guide, the first worker or the last worker changes (state, mission), then the outcome.
"""
from __future__ import annotations

import sys
from pathlib import Path

from buzzpy.compiler.driver import compile_file
from buzzpy.sim.arenas import ArenaSpec
from buzzpy.sim.runner import build_world
from buzzpy.sim.scenario import Scenario

MISSION = str(Path(__file__).resolve().parent.parent / "scripts" / "mission.bzz")


def number(text: str):
    return float(text) if "." in text else int(text)


def main(argv: list[str]) -> int:
    if len(argv) < 3:
        print(__doc__.strip(), file=sys.stderr)
        return 2
    kind, seed, guides = argv[0], int(argv[1]), int(argv[2])
    params = {k: number(v) for k, v in (a.split("=", 1) for a in argv[3:])}
    scenario = Scenario(script=MISSION, arena=ArenaSpec(kind, 30, seed=seed), guides=guides, workers=10, seed=seed,
                        params={"strategy": "hierarchical", **params}, time_limit_s=3000)
    world, criteria = build_world(scenario, compile_file(MISSION))
    shown = {guides, guides + 9} | set(range(guides))
    last: dict[int, tuple] = {}
    outcome = None
    while outcome is None and world.steps < scenario.time_limit_s * scenario.step_hz:
        world.step()
        for r in world.robots:
            if r.rid in shown:
                now = (r.robot.vm.get_global("state"), r.robot.vm.get_global("mission"))
                if last.get(r.rid) != now:
                    last[r.rid] = now
                    print(f"{world.time_s:7.1f} s  robot {r.rid:2d}  state {now[0]}, mission {now[1]}")
        outcome = criteria.check(world)
    print(f"{outcome} at {world.time_s:.1f} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
