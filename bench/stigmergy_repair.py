"""Lost stigmergy PUTs repaired: steps until every robot holds every entry.

    python bench/stigmergy_repair.py [--robots 50] [--loss 0.2] [--seeds 3]

Each robot of a line puts one entry of its own and then only listens. Without repair a PUT
lost on the air is never sent again; with it, every robot re-announces what it holds in its
packets' idle bytes, a few entries a step (``SwarmState.repairs_per_step``). Prints, for each
rate, the entries held at the end (of robots x robots), the step at which every robot held
every entry (the median over seeds), and the bytes sent per robot per step.
"""
from __future__ import annotations

import argparse
import statistics
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from buzzpy.compiler.driver import compile_source  # noqa: E402
from buzzpy.harness import graph_harness  # noqa: E402

SCRIPT = "function init() { s = stigmergy.create(1)  s.put(id, id * 10) }\nfunction step() { }\n"


def converge(n: int, loss: float, seed: int, rate: int, max_steps: int) -> tuple[int, int | None, float]:
    swarm = graph_harness(compile_source(SCRIPT, "put.bzz"), n, "line", loss=loss, seed=seed)
    for robot in swarm.robots.values():
        robot.swarm.repairs_per_step = rate
    held, done = 0, None
    for step in range(1, max_steps + 1):
        swarm.step()
        held = sum(len(r.swarm.stigmergies[1].entries) for r in swarm.robots.values())
        if held == n * n:
            done = step
            break
    return held, done, swarm.totals().bytes_sent / n / swarm.step_count


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--robots", type=int, default=50)
    parser.add_argument("--loss", type=float, default=0.2)
    parser.add_argument("--seeds", type=int, default=3)
    parser.add_argument("--max-steps", type=int, default=3000)
    args = parser.parse_args()
    n = args.robots
    print(f"{n} robots on a line, {args.loss:.0%} loss, {args.seeds} seeds")
    print(f"{'repairs/step':>12} {'entries held':>14} {'steps to all':>13} {'bytes/robot/step':>17}")
    for rate in (0, 1, 2, 4, 8):
        runs = [converge(n, args.loss, seed, rate, args.max_steps) for seed in range(args.seeds)]
        held = min(r[0] for r in runs)
        steps = [r[1] for r in runs]
        shown = "never" if None in steps else f"{statistics.median(steps):.0f}"
        print(f"{rate:12d} {held:8d}/{n * n:<5d} {shown:>13} {statistics.mean(r[2] for r in runs):17.1f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
