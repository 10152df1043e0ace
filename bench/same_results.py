"""Do two builds of buzzpy give the same runs? Checks a speed change for exactness.

    python bench/same_results.py --save before.json [--pythonpath DIR] [--cases a12,mission]
    python bench/same_results.py --compare before.json [--pythonpath DIR]

Runs a fixed set of cases as whole processes (``buzzpy run ... --json``): the four ARGoS
comparison worlds (shortened), the default mission, the mission in a generated maze, a
MovingAI maze, a forest and a 120 m street map, the mission with lost packets and a robot
killed. The run records are kept without what may differ between equal runs (wall time,
speed, the script's path).
``--save`` writes them; ``--compare`` runs again and names every case whose record differs
and the first fields that do. A record holds every robot's final pose (to 1 mm) and
distance travelled, the bytes and packets sent and received and the mission's outcome,
times and coverage, so a change anywhere in a run shows. ``--pythonpath`` runs another
build, as in ``bench/argos_worlds.py``.
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
MISSION = str(HERE.parent / "scripts" / "mission.bzz")
MISSION_ARGS = ["--no-render", "--param", "workers_needed=10"]

# name -> (arguments after "buzzpy run", folder to run in: None = the scenarios' folder)
CASES: dict[str, list[str]] = {
    "a12": ["--scenario", "a12.toml", "--time-limit", "120"],
    "a12p": ["--scenario", "a12p.toml", "--time-limit", "120"],
    "b128": ["--scenario", "b128.toml", "--time-limit", "30"],
    "b128p": ["--scenario", "b128p.toml", "--time-limit", "5"],
    "mission": [MISSION, "--no-render"],
    "maze": [MISSION, *MISSION_ARGS, "--arena", "maze", "--seed", "3", "--time-limit", "900"],
    "forest": [MISSION, *MISSION_ARGS, "--arena", "forest", "--seed", "1", "--time-limit", "900"],
    # a MovingAI maze, as the paper's sweeps run them: long winding paths to plan and smooth
    "mazes": [MISSION, *MISSION_ARGS, "--arena", "mazes", "--seed", "4", "--guides", "4", "--time-limit", "400"],
    "street120": [MISSION, *MISSION_ARGS, "--arena", "street", "--size", "120", "--guides", "4",
                  "--workers", "20", "--seed", "3", "--time-limit", "300"],
    "faults": [MISSION, *MISSION_ARGS, "--seed", "2", "--loss", "0.2", "--fault", "5:kill@120",
               "--time-limit", "900"],
}
UNSTABLE = ("wall_time_s", "speedup")


def worlds_folder() -> Path:
    shared = os.environ.get("BUZZPY_SHARED")
    root = Path(shared) if shared else HERE.parent.parent / "shared"
    return root / "research" / "argos-worlds" / "scen"


def run_case(args: list[str], pythonpath: str | None) -> tuple[dict, float]:
    env = dict(os.environ)
    env.pop("PYTHONDONTWRITEBYTECODE", None)
    if pythonpath:
        env["PYTHONPATH"] = pythonpath
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "run.json"
        start = time.perf_counter()
        done = subprocess.run([sys.executable, "-m", "buzzpy", "run", *args, "--quiet", "--no-progress",
                               "--json", str(out)], cwd=worlds_folder(), env=env, capture_output=True,
                              text=True, timeout=3600)
        wall = time.perf_counter() - start
        if not out.exists():
            raise SystemExit(f"buzzpy run {' '.join(args)} failed: {done.stderr.strip()[-2000:]}")
        record = json.loads(out.read_text())
    for key in UNSTABLE:
        record.pop(key, None)
    record.get("scenario", {}).pop("script", None)
    return record, wall


def differences(a, b, path: str = "") -> list[str]:
    """The paths where two JSON values differ (the first few)."""
    if type(a) is not type(b):
        return [f"{path or '.'}: {a!r} -> {b!r}"]
    if isinstance(a, dict):
        found = []
        for key in sorted(set(a) | set(b), key=str):
            found += differences(a.get(key), b.get(key), f"{path}.{key}")
        return found
    if isinstance(a, list):
        if len(a) != len(b):
            return [f"{path}: {len(a)} items -> {len(b)}"]
        found = []
        for k, (x, y) in enumerate(zip(a, b)):
            found += differences(x, y, f"{path}[{k}]")
        return found
    return [] if a == b else [f"{path}: {a!r} -> {b!r}"]


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    what = p.add_mutually_exclusive_group(required=True)
    what.add_argument("--save", metavar="FILE", help="run the cases and write their records here")
    what.add_argument("--compare", metavar="FILE", help="run the cases and compare with these records")
    p.add_argument("--pythonpath", help="run another build of buzzpy (see bench/argos_worlds.py)")
    p.add_argument("--cases", help=f"comma-separated subset of {','.join(CASES)}")
    args = p.parse_args(argv)
    names = args.cases.split(",") if args.cases else list(CASES)
    unknown = [n for n in names if n not in CASES]
    if unknown:
        p.error(f"unknown cases {unknown}; choose from {','.join(CASES)}")
    saved = json.loads(Path(args.compare).read_text()) if args.compare else {}
    records, changed = {}, 0
    for name in names:
        record, wall = run_case(CASES[name], args.pythonpath)
        records[name] = record
        if args.compare:
            if name not in saved:
                print(f"{name:10s} {wall:6.1f} s  not in {args.compare}")
                continue
            diff = differences(saved[name], record)
            changed += bool(diff)
            print(f"{name:10s} {wall:6.1f} s  {'same' if not diff else 'DIFFERENT'}")
            for line in diff[:8]:
                print(f"    {line}")
        else:
            print(f"{name:10s} {wall:6.1f} s  {record['outcome']['status']} at {record['sim_time_s']} s")
    if args.save:
        Path(args.save).write_text(json.dumps(records, indent=1, sort_keys=True))
        return 0
    print(f"{changed} of {len(names)} cases differ")
    return 1 if changed else 0


if __name__ == "__main__":
    sys.exit(main())
