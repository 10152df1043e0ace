"""``buzzpy run X.bzz``: run a script on robots (the swarm harness and simulator hosts)."""
from __future__ import annotations

import sys


def add_arguments(p) -> None:
    p.add_argument("script", help="the .bzz script every robot runs")


def run(args) -> int:
    print("buzzpy run: the swarm harness is not implemented yet; use 'buzzpy exec' for one robot",
          file=sys.stderr)
    return 2
