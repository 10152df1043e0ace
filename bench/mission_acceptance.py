"""Mission acceptance: run the cleanup mission over several seeds and count successes.

    python bench/mission_acceptance.py --arena urban --size 30 --strategy hierarchical \\
        --seeds 0:10 [--time-limit 2000] [--processes 2]

Prints one line per run (arena, size, seed, strategy, outcome, reason, mission time,
wall time, first detection time) and the number of successes. Each seed builds its
own arena (generated kinds) and seeds the robots; egalitarian runs use 16 workers
and no guides, the other strategies 2 guides and 10 workers (the paper's equal cost).
"""
from __future__ import annotations

import argparse
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))


def run_one(job: tuple) -> tuple:
    kind, size, seed, strategy, guides, workers, limit = job
    from buzzpy.sim.arenas import ArenaSpec
    from buzzpy.sim.runner import run_scenario
    from buzzpy.sim.scenario import Scenario
    scenario = Scenario(script=str(ROOT / "scripts" / "mission.bzz"), arena=ArenaSpec(kind, size, seed=seed),
                        guides=guides, workers=workers, seed=seed, params={"strategy": strategy},
                        time_limit_s=limit)
    started = time.perf_counter()
    record = run_scenario(scenario)
    first = record["metrics"].get("first_detection_s")
    return (kind, size, seed, strategy, record["outcome"]["status"], record["outcome"]["reason"],
            round(record["sim_time_s"]), round(time.perf_counter() - started, 1),
            None if first is None else round(first, 1))


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--arena", default="urban")
    p.add_argument("--size", type=float, default=30)
    p.add_argument("--strategy", default="hierarchical", choices=["hierarchical", "egalitarian", "heterogeneous"])
    p.add_argument("--seeds", default="0:10", help="first:last (exclusive)")
    p.add_argument("--time-limit", type=float, default=12000.0)
    p.add_argument("--processes", type=int, default=2)
    args = p.parse_args()
    first, last = (int(v) for v in args.seeds.split(":"))
    guides, workers = (0, 16) if args.strategy == "egalitarian" else (2, 10)
    jobs = [(args.arena, args.size, s, args.strategy, guides, workers, args.time_limit) for s in range(first, last)]
    with ProcessPoolExecutor(args.processes) as pool:
        results = list(pool.map(run_one, jobs))
    for r in results:
        print(*r)
    print(f"successes {sum(r[4] == 'success' for r in results)} of {len(results)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
