"""buzzpy against ARGoS3 + Buzz on ARGoS's own four worlds, as whole processes.

    python bench/argos_worlds.py [--repeat N] [--worlds a12,b128,...] [--pythonpath DIR]

Runs ``buzzpy run --scenario W.toml --quiet --no-render`` for each world of
``../shared/research/argos-worlds`` (or ``$BUZZPY_SHARED/research/argos-worlds``) in a fresh
process, start-up included as ARGoS's figures include it, and prints simulated seconds per
wall second, the ratio to ARGoS's figure and to the goal of twice ARGoS. ``--pythonpath``
runs another build of buzzpy for a side-by-side comparison: an installed copy of an older
commit, or its source tree (``git archive``) with ``buzzpy/sim`` and ``buzzpy/hal`` linked to
its ``sim/`` and ``hal/`` (checked: without them this project's simulator would run in their
place); ``--repeat`` keeps the best of N (these cores vary by tens of per cent).
"""
from __future__ import annotations

import argparse
import os
import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
ARGOS = {"a12": 143.0, "b128": 8.2, "a12p": 104.0, "b128p": 0.39}   # x real time, README of the worlds
SIM_SECONDS = {"a12": 600.0, "b128": 120.0, "a12p": 600.0, "b128p": 120.0}


def worlds_folder() -> Path:
    shared = os.environ.get("BUZZPY_SHARED")
    root = Path(shared) if shared else HERE.parent.parent / "shared"
    return root / "research" / "argos-worlds"


def run_world(folder: Path, world: str, pythonpath: str | None) -> float:
    env = dict(os.environ)
    # as a default Python installation runs: modules' bytecode cached between runs (a
    # machine with PYTHONDONTWRITEBYTECODE set compiles every module at every start-up)
    env.pop("PYTHONDONTWRITEBYTECODE", None)
    if pythonpath:
        env["PYTHONPATH"] = pythonpath
    start = time.perf_counter()
    done = subprocess.run([sys.executable, "-m", "buzzpy", "run", "--scenario", f"{world}.toml", "--quiet",
                           "--no-render", "--no-progress"], cwd=folder / "scen", env=env, capture_output=True,
                          text=True, timeout=3600)
    wall = time.perf_counter() - start
    if done.returncode not in (0, 1):
        raise SystemExit(f"{world}: buzzpy run failed: {done.stderr.strip()}")
    return wall


def check_other_build(root: Path) -> None:
    """A source tree keeps the simulator in ``sim/`` and the hardware layer in ``hal/``, and
    only the installation maps them to ``buzzpy.sim`` and ``buzzpy.hal``. Run from another
    tree, ``import buzzpy.sim`` would find this project's simulator, and the comparison would
    set the other build's VM against this simulator."""
    for part in ("sim", "hal"):
        if (root / part).is_dir() and not (root / "buzzpy" / part).exists():
            raise SystemExit(f"{root} is a source tree without buzzpy/{part}: link it first "
                             f"(ln -s ../{part} {root / 'buzzpy' / part}), or this project's "
                             f"buzzpy.{part} would run in its place")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=1)
    parser.add_argument("--worlds", default="a12,b128,a12p,b128p")
    parser.add_argument("--pythonpath", help="run the buzzpy found here instead of this one")
    args = parser.parse_args()
    if args.pythonpath:
        check_other_build(Path(args.pythonpath))
    folder = worlds_folder()
    if not folder.is_dir():
        print(f"no ARGoS worlds at {folder} (set BUZZPY_SHARED)", file=sys.stderr)
        return 2
    print(f"{'world':6} {'wall s':>7} {'x real time':>12} {'ARGoS':>7} {'vs ARGoS':>9} {'vs goal (2x)':>13}")
    for world in args.worlds.split(","):
        wall = min(run_world(folder, world, args.pythonpath) for _ in range(args.repeat))
        speed = SIM_SECONDS[world] / wall
        print(f"{world:6} {wall:7.2f} {speed:11.1f}x {ARGOS[world]:6.2f}x {speed / ARGOS[world]:8.2f}x "
              f"{speed / (2 * ARGOS[world]):12.2f}x")
    return 0


if __name__ == "__main__":
    sys.exit(main())
