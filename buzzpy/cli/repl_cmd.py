"""``buzzpy repl [SCRIPT.bzz]``: a Buzz prompt, alone or attached to a running swarm.

``buzzpy repl`` and ``buzzpy repl SCRIPT.bzz`` evaluate in one VM (the script's top-level
code run first). ``buzzpy repl --robots N [--topology T] SCRIPT.bzz`` attaches to a swarm
of N robots without physics (the harness), stopped before its first step; ``buzzpy run
SCRIPT.bzz ... --debug`` does the same in the simulator. ``:help`` lists the commands.
"""
from __future__ import annotations

import sys

from buzzpy.cli.common import report
from buzzpy.errors import BuzzError


def add_arguments(p) -> None:
    p.add_argument("script", nargs="?", help="a .bzz script to load first")
    p.add_argument("--robots", type=int, help="attach to a swarm of N robots (no physics)")
    p.add_argument("--topology", choices=["line", "ring", "grid", "full", "random"], default="line",
                   help="who hears whom in the swarm (default line)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--loss", type=float, default=0.0, help="probability that a packet is lost")


def run(args) -> int:
    from buzzpy.repl.console import Console
    from buzzpy.repl.terminal import run as run_terminal
    try:
        if args.robots is not None:
            if not args.script:
                print("buzzpy repl: --robots needs a script", file=sys.stderr)
                return 2
            from buzzpy.repl.swarm import harness_debugger
            console = harness_debugger(args.script, args.robots, args.topology, args.seed, args.loss)
            banner = (f"buzzpy swarm debugger: {args.robots} robots ({args.topology}), before step 1. "
                      ":help for commands")
        else:
            from buzzpy.repl.targets import SingleVM
            console = Console(SingleVM(args.script))
            banner = "buzzpy REPL: Buzz statements and expressions, :help for commands, Ctrl-D to leave"
    except BuzzError as err:
        return report(err)
    except OSError as err:
        print(f"buzzpy repl: {err}", file=sys.stderr)
        return 2
    return run_terminal(console, banner=banner)
