"""Swarm harness benchmark: steps per second for 100 robots on a random geometric graph.

    python bench/swarm_steps.py [--robots N] [--steps S]

Each robot broadcasts a small table every step and writes one stigmergy key every 10
steps (bench/swarm/chatter.bzz). Prints swarm steps per second, robot steps per second,
and where the time goes (VM vs. message handling), measured with cProfile on a second run.
"""
from __future__ import annotations

import argparse
import cProfile
import pstats
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))

from buzzpy.compiler.driver import compile_file  # noqa: E402
from buzzpy.harness import graph_harness  # noqa: E402


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--robots", type=int, default=100)
    parser.add_argument("--steps", type=int, default=100)
    parser.add_argument("--profile", action="store_true", help="also print the top functions by time")
    args = parser.parse_args()
    program = compile_file(str(HERE / "swarm" / "chatter.bzz"))
    harness = graph_harness(program, args.robots, "random", seed=1)
    degree = sum(len(v) for v in harness.medium.topology.links.values()) / args.robots
    start = time.perf_counter()
    harness.run(args.steps)
    elapsed = time.perf_counter() - start
    total = harness.totals()
    print(f"{args.robots} robots, mean degree {degree:.1f}, {args.steps} steps in {elapsed:.2f} s: "
          f"{args.steps / elapsed:.1f} swarm steps/s, {args.robots * args.steps / elapsed:,.0f} robot steps/s")
    print(f"traffic: {total.bytes_sent / (args.robots * args.steps):.1f} bytes sent per robot per step, "
          f"{total.received[0] / (args.robots * args.steps):.1f} broadcasts received per robot per step")
    if args.profile:
        profiler = cProfile.Profile()
        profiler.enable()
        harness.run(max(args.steps // 4, 5))
        profiler.disable()
        pstats.Stats(profiler).sort_stats("tottime").print_stats(12)
    return 0


if __name__ == "__main__":
    sys.exit(main())
