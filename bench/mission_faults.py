"""The mission under faults: successes over seeds, with message loss and with a robot killed.

    python bench/mission_faults.py [--seeds 10] [--workers 2] [--cases loss,worker,guide]

Urban 30 m, hierarchical control, 2 guides, the paper's time limit (3.33 h):
- loss: 10 workers, 20 % of packets lost per receiver;
- worker: 11 workers (one spare: the chain needs 10), one worker killed at a random time
  between 60 and 250 s (seeded), before the chain is complete;
- guide: 10 workers, the guide leading the chain killed 30 s after it sets off.
Prints each run's outcome and time, and the successes per case.
"""
from __future__ import annotations

import argparse
import random
import sys
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

MISSION = str(Path(__file__).resolve().parent.parent / "scripts" / "mission.bzz")


def scenario(case: str, seed: int):
    from buzzpy.sim.arenas import ArenaSpec
    from buzzpy.sim.faults import Fault
    from buzzpy.sim.scenario import Scenario
    base = dict(script=MISSION, arena=ArenaSpec("urban", 30, seed=seed), guides=2, workers=10, seed=seed)
    if case == "loss":
        return Scenario(**base, comm_loss=0.2), "20 % loss"
    if case == "worker":
        rng = random.Random(seed)
        victim, at = rng.randrange(2, 13), round(rng.uniform(60, 250), 1)
        return Scenario(**{**base, "workers": 11}, faults=(Fault(victim, at, "kill"),)), f"worker {victim} killed at {at} s"
    raise ValueError(case)


def run(case: str, seed: int) -> tuple[str, int, str, str, float]:
    from buzzpy.sim.runner import run_scenario
    if case == "guide":
        return run_leader_lost(seed)
    sc, what = scenario(case, seed)
    record = run_scenario(sc)
    return case, seed, what, record["outcome"]["status"], record["sim_time_s"]


def run_leader_lost(seed: int, after_s: float = 30.0) -> tuple[str, int, str, str, float]:
    """The guide that leads the chain is killed ``after_s`` into leading it."""
    from buzzpy.compiler.driver import compile_file
    from buzzpy.sim.arenas import ArenaSpec
    from buzzpy.sim.faults import apply
    from buzzpy.sim.runner import build_world
    from buzzpy.sim.scenario import Scenario
    sc = Scenario(script=MISSION, arena=ArenaSpec("urban", 30, seed=seed), guides=2, workers=10, seed=seed)
    world, host = build_world(sc, compile_file(MISSION))
    leading_since, what, outcome = {}, "no guide ever led", None
    max_steps = int(sc.time_limit_s * sc.step_hz)
    while outcome is None and world.steps < max_steps:
        world.step()
        for r in world.robots:
            if r.kind.name == "guide" and r.powered and r.robot.vm.globals.get("state") == "lead":
                since = leading_since.setdefault(r.rid, world.time_s)
                if world.time_s - since >= after_s and what == "no guide ever led":
                    apply(r, "kill")
                    what = f"leader {r.rid} killed at {world.time_s:.1f} s"
        outcome = host.check(world)
    status = outcome.status if outcome else "failure"
    return "guide", seed, what, status, world.time_s


def _use_script(path: str) -> None:
    global MISSION
    MISSION = path


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=10)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--cases", default="loss,worker,guide")
    parser.add_argument("--script", help="another mission script (to compare with an earlier version)")
    args = parser.parse_args()
    if args.script:
        global MISSION
        MISSION = str(Path(args.script).resolve())
    cases = args.cases.split(",")
    jobs = [(c, s) for c in cases for s in range(args.seeds)]
    wins: dict[str, int] = {c: 0 for c in cases}
    with ProcessPoolExecutor(args.workers, initializer=_use_script, initargs=(MISSION,)) as pool:
        for case, seed, what, status, t in pool.map(run, *zip(*jobs)):
            wins[case] += status == "success"
            print(f"{case:7} seed {seed}: {status:8} at {t:7.1f} s  ({what})", flush=True)
    for case in cases:
        print(f"{case}: {wins[case]} of {args.seeds} successes")
    return 0


if __name__ == "__main__":
    sys.exit(main())
