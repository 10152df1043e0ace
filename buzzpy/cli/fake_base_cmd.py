"""``buzzpy fake-base``: a robot base emulated on a pseudo-terminal, for bench tests.

Prints ``fake base on PORT`` (a pty path to give ``buzzpy robot --base PORT``), then
answers the serial protocol (hal/frames.py) until interrupted, and prints its counters.
"""
from __future__ import annotations

import signal
import sys


def add_arguments(p) -> None:
    p.add_argument("--link", metavar="PATH", help="also make PATH a link to the pty (a stable name)")
    p.add_argument("--rate", type=float, default=20.0, help="SENSORS frames per second (default 20)")
    p.add_argument("--timeout", type=float, default=0.5, help="stop the wheels after this long without "
                   "a frame from the host (default 0.5 s)")
    p.add_argument("--garbage", type=float, default=0.0, metavar="P",
                   help="probability of random bytes before a frame")
    p.add_argument("--drop", type=float, default=0.0, metavar="P", help="probability of dropping a frame")
    p.add_argument("--silent-after", type=float, metavar="S", help="stop sending after S seconds")
    p.add_argument("--duration", type=float, metavar="S", help="exit after S seconds")
    p.add_argument("--seed", type=int, default=0)


def run(args) -> int:
    from buzzpy.hal.fake_base import FakeBase, serve
    if not (0 <= args.garbage <= 1 and 0 <= args.drop <= 1) or args.rate <= 0:
        print("buzzpy fake-base: --garbage and --drop are probabilities, --rate must be positive", file=sys.stderr)
        return 2
    base = FakeBase(timeout_s=args.timeout, garbage=args.garbage, drop=args.drop,
                    silent_after_s=args.silent_after, seed=args.seed, link=args.link)
    running = [True]

    def stop(signum, frame):
        running[0] = False

    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, stop)
    print(f"fake base on {base.port}", flush=True)
    try:
        serve(base, args.rate, args.duration, lambda: running[0])
    finally:
        stats = base.stats()
        base.close()
    print("fake base: " + ", ".join(f"{k} {v}" for k, v in stats.items()), flush=True)
    return 0
