"""Interpreter benchmark: compute-heavy Buzz programs, instructions per second and wall time.

    python bench/run.py [--repeat N] [PROGRAM ...]

Prints, for each program in bench/programs/, the VM instructions executed, the best wall
time of N runs (compilation excluded), instructions per second, and the ratio to the C
reference (about 6 million instructions per second on these machines; fib(25) in 0.56 s).
A ratio below 1 means buzzpy is slower; the target is no worse than 1/3.
"""
from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))

from buzzpy.compiler.driver import compile_file  # noqa: E402
from buzzpy.vm.api import VM  # noqa: E402

REFERENCE_IPS = 6.0e6
REFERENCE_SECONDS = {"fib": 0.56}


def run_once(program) -> tuple[float, int, list[str]]:
    out: list[str] = []
    vm = VM(output=out.append)
    vm.load(program)
    start = time.perf_counter()
    vm.run_script()
    return time.perf_counter() - start, vm.instructions, out


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("programs", nargs="*", help="names in bench/programs (default: all)")
    args = parser.parse_args()
    names = args.programs or sorted(p.stem for p in (HERE / "programs").glob("*.bzz"))
    print(f"{'program':10} {'instructions':>13} {'seconds':>8} {'instr/s':>11} {'vs C (ips)':>11} {'vs C (time)':>11}")
    worst = float("inf")
    for name in names:
        program = compile_file(str(HERE / "programs" / f"{name}.bzz"))
        best, count = min((run_once(program)[:2] for _ in range(args.repeat)), key=lambda r: r[0])
        ips = count / best
        ratio = ips / REFERENCE_IPS
        ref_time = REFERENCE_SECONDS.get(name)
        time_ratio = f"{ref_time / best:11.2f}" if ref_time else f"{'-':>11}"
        worst = min(worst, ratio)
        print(f"{name:10} {count:13,d} {best:8.3f} {ips:11,.0f} {ratio:11.2f} {time_ratio}")
    print(f"worst ratio to the C reference: {worst:.2f} (target: at least 0.33)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
