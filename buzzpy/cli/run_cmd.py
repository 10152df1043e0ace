"""``buzzpy run X.bzz``: run one script on a swarm of robots.

Without physics (the swarm harness): ``--robots N --topology line|ring|grid|full|random
--steps S [--seed K] [--loss P] [--latency L] [--budget BYTES]``. Every ``log`` line is
printed as ``[step S] robot ID: TEXT``, then a summary of the traffic counters.
"""
from __future__ import annotations

import json
import sys

from buzzpy.cli.common import ByteWriter, report
from buzzpy.errors import BuzzError


def add_arguments(p) -> None:
    p.add_argument("script", help="the .bzz script every robot runs")
    p.add_argument("--robots", type=int, default=10, help="number of robots, ids 0..N-1 (default 10)")
    p.add_argument("--topology", default="line", choices=["line", "ring", "grid", "full", "random"],
                   help="who hears whom (default line; random = random geometric graph)")
    p.add_argument("--steps", type=int, default=100, help="control steps to run (default 100)")
    p.add_argument("--seed", type=int, default=0, help="seed of losses, positions and math.rng (default 0)")
    p.add_argument("--loss", type=float, default=0.0, help="probability that a packet is lost (default 0)")
    p.add_argument("--latency", type=int, default=1, help="steps before a packet is heard (default 1)")
    p.add_argument("--budget", type=int, default=500, help="bytes per robot per step (default 500)")
    p.add_argument("--quiet", action="store_true", help="do not print log lines")
    p.add_argument("--json", metavar="FILE", help="write the traffic counters of every robot here")


def summary_lines(harness) -> list[str]:
    total = harness.totals()
    n = len(harness.robots)
    lines = [f"{n} robots, {harness.step_count} steps: {total.packets_sent} packets, "
             f"{total.bytes_sent} bytes sent, {total.bytes_received} bytes received"
             f" ({total.bytes_sent / max(n * harness.step_count, 1):.1f} bytes per robot per step)",
             f"{'message':12} {'queued':>8} {'sent':>8} {'received':>9} {'deferred':>9} {'dropped':>8}"]
    for name, c in total.by_type().items():
        lines.append(f"{name:12} {c['queued']:8} {c['sent']:8} {c['received']:9} {c['deferred']:9} {c['dropped']:8}")
    lines.append(f"malformed packets: {total.malformed_packets}, malformed messages: {total.malformed_messages}")
    if harness.errors:
        lines.append(f"robots stopped by an error: {len(harness.errors)}")
    return lines


def run(args) -> int:
    from buzzpy.compiler.driver import compile_file
    from buzzpy.harness import graph_harness
    if args.robots < 1 or args.steps < 0 or args.budget < 8 or not 0 <= args.loss <= 1 or args.latency < 1:
        print("buzzpy run: need --robots >= 1, --steps >= 0, --budget >= 8, 0 <= --loss <= 1, --latency >= 1",
              file=sys.stderr)
        return 2
    try:
        program = compile_file(args.script)
    except BuzzError as err:
        return report(err)
    out = ByteWriter(sys.stdout)

    def log(step: int, rid: int, text: str) -> None:
        if not args.quiet:
            out.line(f"[step {step}] robot {rid}: {text}")

    harness = graph_harness(program, args.robots, args.topology, loss=args.loss, latency=args.latency,
                            seed=args.seed, budget=args.budget, log=log)
    harness.run(args.steps)
    harness.stop()
    for line in summary_lines(harness):
        out.line(line)
    out.flush()
    if args.json:
        with open(args.json, "w") as f:
            json.dump({"steps": harness.step_count, "errors": harness.errors,
                       "robots": {rid: r.counters.as_dict() for rid, r in harness.robots.items()}}, f, indent=1)
    return 1 if harness.errors else 0
