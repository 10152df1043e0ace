"""``buzzpy robot SCRIPT --id N``: run a script on a real robot (or a bench) over Zenoh and serial.

``SCRIPT`` is a ``.bo`` (precompiled, with its ``.bdb`` beside it if present: no compiler
needed on the robot) or a ``.bzz`` (compiled here, which needs lark). Log lines print as
``[step S] robot ID: TEXT``; at the end, a summary of the steps, overruns and traffic.
"""
from __future__ import annotations

import os
import sys

from buzzpy.cli.common import ByteWriter, report
from buzzpy.errors import BuzzError


def add_arguments(p) -> None:
    p.add_argument("script", help="a .bo (precompiled) or .bzz script")
    p.add_argument("--id", type=int, help="this robot's id (default: the config's, else 0)")
    p.add_argument("--config", metavar="robot.toml", help="the robot's configuration (see hal/config.py)")
    p.add_argument("--swarm", help="the swarm's name: robots of one swarm hear each other (default buzz)")
    p.add_argument("--kind", choices=["worker", "guide"], help="which devices the robot carries")
    p.add_argument("--steps", type=int, help="stop after this many control steps")
    p.add_argument("--rate", type=float, help="control steps per second (default 10)")
    p.add_argument("--pose", metavar="X,Y,YAW", help="a fixed pose (m, m, rad) for bench tests")
    p.add_argument("--base", metavar="PORT|none", help="the serial port of the robot's base, or none")
    p.add_argument("--param", action="append", default=[], metavar="KEY=VALUE",
                   help="a global for the script (repeatable)")
    p.add_argument("--quiet", action="store_true", help="do not print log lines")


def load_program(path: str):
    """A .bo with its .bdb (no compiler), or a .bzz compiled here."""
    from buzzpy.bytecode.program import Program
    if path.endswith(".bo"):
        with open(path, "rb") as f:
            bo = f.read()
        bdb_path = path[:-3] + ".bdb"
        debug = {}
        if os.path.exists(bdb_path):
            with open(bdb_path, "rb") as f:
                debug = Program.read_bdb(f.read())
        return Program.from_bo(bo, debug)
    from buzzpy.compiler.driver import compile_file
    return compile_file(path)


def _config(args):
    from buzzpy.cli.run_cmd import parse_param
    from buzzpy.hal.config import RobotConfig
    config = RobotConfig.load(args.config, id=args.id, swarm=args.swarm, kind=args.kind, rate_hz=args.rate)
    changes = {}
    if args.pose:
        try:
            x, y, yaw = (float(v) for v in args.pose.split(","))
        except ValueError:
            raise ValueError(f"--pose wants X,Y,YAW, not {args.pose!r}") from None
        changes["neighbours"] = {**config.neighbours, "pose": "fixed", "start": [x, y, yaw]}
    if args.base:
        changes["base"] = {**config.base, "port": args.base}
    if args.param:
        changes["params"] = {**config.params, **dict(parse_param(p) for p in args.param)}
    from dataclasses import replace
    return replace(config, **changes).checked()


def run(args) -> int:
    from buzzpy.hal.config import ConfigError
    if not os.path.isfile(args.script):
        print(f"buzzpy robot: cannot open '{args.script}': no such file", file=sys.stderr)
        return 2
    try:
        config = _config(args)
        program = load_program(args.script)
    except (ConfigError, ValueError) as err:
        print(f"buzzpy robot: {err}", file=sys.stderr)
        return 2
    except BuzzError as err:
        return report(err)
    from buzzpy.hal.host import RobotHost
    out = ByteWriter(sys.stdout)

    def line(text: str) -> None:
        if not args.quiet:
            out.line(text)
            out.flush()

    try:
        host = RobotHost(config, program, output=line)
    except OSError as err:
        print(f"buzzpy robot: {err}", file=sys.stderr)
        return 2
    host.run(args.steps)
    for text in host.summary():
        out.line(text)
    out.flush()
    return 1 if host.robot.error is not None else 0
