"""Simulator benchmark: simulated seconds per wall second, and where the time goes.

    python bench/sim_speed.py [--seconds S] [--repeat N]

Runs bench/sim/wander.bzz (drive a slow arc, avoid walls, broadcast a small table each
step) on 12 robots in a 30 m urban arena and on 128 robots in a 120 m urban arena, at
10 Hz, with the robots spread over the arena (as in the ARGoS comparison) and packed
around home (everyone hears everyone), and prints the speed-up over real time. Shared
cores make single timings vary by tens of per cent; ``--repeat`` reports the best of N.
"""
from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))

from buzzpy.compiler.driver import compile_file  # noqa: E402
from buzzpy.sim.arenas import ArenaSpec  # noqa: E402
from buzzpy.sim.scenario import Scenario  # noqa: E402
from buzzpy.sim.world import World  # noqa: E402

CASES = [("12 robots, urban 30 m", 30, 2, 10, "random", 200),
         ("128 robots, urban 120 m", 120, 8, 120, "random", 20),
         ("12 robots at home, 30 m", 30, 2, 10, "home", 200),
         ("128 robots at home, 120 m", 120, 8, 120, "home", 20)]


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=60.0, help="simulated seconds per case")
    parser.add_argument("--repeat", type=int, default=1, help="runs per case; the fastest is reported")
    args = parser.parse_args()
    program = compile_file(str(HERE / "sim" / "wander.bzz"))
    print(f"{'case':26} {'sim s':>6} {'wall s':>7} {'x real time':>12} {'goal':>6}")
    for name, size, guides, workers, placement, goal in CASES:
        scenario = Scenario(script="wander.bzz", arena=ArenaSpec("urban", size, seed=1), guides=guides,
                            workers=workers, seed=1, placement=placement)
        wall = min(_time_run(scenario, program, args.seconds) for _ in range(max(1, args.repeat)))
        print(f"{name:26} {args.seconds:6.0f} {wall:7.2f} {args.seconds / wall:12.1f} {goal:6d}x")
    return 0


def _time_run(scenario: Scenario, program, seconds: float) -> float:
    world = World(scenario, program)
    steps = int(seconds * scenario.step_hz)
    start = time.perf_counter()
    for _ in range(steps):
        world.step()
    return time.perf_counter() - start


if __name__ == "__main__":
    sys.exit(main())
