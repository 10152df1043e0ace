"""``buzzpy run X.bzz``: run one script on a swarm of robots.

In the simulator (the default): ``[--scenario S.toml] [--arena urban|maze|forest|empty|FILE.map]
[--size 15|30|60|120] [--guides N] [--workers N] [--seed K] [--time-limit SEC] [--param K=V]
[--json run.json] [--render run.png] [--video run.gif]``; every ``log`` line is printed as
``[T s] robot ID: TEXT``, then the outcome and the traffic.

Without physics (the swarm harness), when ``--topology`` or ``--robots`` is given:
``--robots N --topology line|ring|grid|full|random --steps S [--seed K] [--loss P]
[--latency L] [--budget BYTES]``; log lines read ``[step S] robot ID: TEXT``.
"""
from __future__ import annotations

import json
import os
import sys

from buzzpy.cli.common import ByteWriter, report
from buzzpy.errors import BuzzError


def add_arguments(p) -> None:
    p.add_argument("script", nargs="?", help="the .bzz script every robot runs (or the scenario's script)")
    sim = p.add_argument_group("simulator")
    sim.add_argument("--scenario", metavar="S.toml", help="a scenario file; the flags below override it")
    sim.add_argument("--arena", help="urban, maze, forest, empty (generated), street, mazes (MovingAI maps shipped with buzzpy, picked by the seed), or a MovingAI .map file (default urban)")
    sim.add_argument("--size", type=float, help="arena side in metres: 15, 30, 60 or 120 (default 30)")
    sim.add_argument("--guides", type=int, help="number of guide robots")
    sim.add_argument("--workers", type=int, help="number of worker robots")
    sim.add_argument("--targets", type=int, help="number of targets on the border (default 1, in a corner)")
    sim.add_argument("--time-limit", type=float, metavar="SEC", help="simulated seconds (default 3.33 h)")
    sim.add_argument("--placement", choices=["home", "random"], help="start packed at home or spread out")
    sim.add_argument("--param", action="append", default=[], metavar="KEY=VALUE",
                     help="a scenario parameter, given to the script as a global (repeatable)")
    sim.add_argument("--render", metavar="PNG", help="draw the arena, trajectories and final positions "
                     "(for the mission, by default SCRIPT-run.png)")
    sim.add_argument("--no-render", action="store_true", help="do not draw the mission's picture")
    sim.add_argument("--video", metavar="GIF", help="write an animation of the run")
    sim.add_argument("--record", metavar="BZR", help="record the run for replay in the browser (buzzpy view BZR)")
    sim.add_argument("--watch", action="append", default=[], metavar="NAME,...",
                     help="globals to record besides the mission's state and mission (repeatable)")
    sim.add_argument("--no-progress", action="store_true", help="do not show progress on long runs")
    sim.add_argument("--debug", dest="debugger", action="store_true",
                     help="open the swarm debugger on the simulated swarm, before its first step")
    sim.add_argument("--hil", action="store_true", help="hardware in the loop: every robot as its own "
                     "'buzzpy robot' process over Zenoh and a fake serial base, the simulator behind them "
                     "(in real time)")
    harness = p.add_argument_group("swarm harness (no physics)")
    harness.add_argument("--robots", type=int, help="number of robots, ids 0..N-1")
    harness.add_argument("--topology", choices=["line", "ring", "grid", "full", "random"],
                         help="who hears whom (default line; random = random geometric graph)")
    harness.add_argument("--steps", type=int, default=100, help="control steps to run (default 100)")
    common = p.add_argument_group("both")
    common.add_argument("--loss", type=float, help="probability that a packet is lost, per receiver (default 0)")
    common.add_argument("--latency", type=int, help="steps before a packet is heard (default 1)")
    common.add_argument("--fault", action="append", default=[], metavar="ID:KIND@SECONDS",
                        help="a fault: kill, mute, deaf, stuck or vm_error robot ID at SECONDS (the harness runs "
                             "10 steps a second); repeatable")
    common.add_argument("--seed", type=int, help="seed of the run (default 0)")
    common.add_argument("--budget", type=int, help="bytes per robot per step (default 500)")
    common.add_argument("--quiet", action="store_true", help="do not print log lines")
    common.add_argument("--json", metavar="FILE", help="write the run record (or the traffic counters) here")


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
    if args.topology is not None or args.robots is not None:
        return run_harness(args)
    return run_simulation(args)


def run_harness(args) -> int:
    from buzzpy.compiler.driver import compile_file
    from buzzpy.harness import graph_harness
    if args.script is None:
        print("buzzpy run: which script? (buzzpy run X.bzz --robots N ...)", file=sys.stderr)
        return 2
    args.robots = 10 if args.robots is None else args.robots
    args.topology = args.topology or "line"
    args.seed = args.seed or 0
    args.budget = 500 if args.budget is None else args.budget
    args.loss = 0.0 if args.loss is None else args.loss
    args.latency = 1 if args.latency is None else args.latency
    try:
        from buzzpy.faults import Fault
        faults = [Fault.parse(f) for f in args.fault]
    except ValueError as err:
        print(f"buzzpy run: {err}", file=sys.stderr)
        return 2
    if any(f.robot >= args.robots for f in faults):
        print(f"buzzpy run: a fault names a robot that does not exist (ids 0..{args.robots - 1})", file=sys.stderr)
        return 2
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

    params = dict(parse_param(p) for p in args.param)
    unread = sorted(k for k in params if k not in set(program.strings))
    if unread:
        print(f"buzzpy run: the script never reads {', '.join(map(repr, unread))}", file=sys.stderr)
        return 2

    def set_params(robot) -> None:
        for key, value in params.items():
            robot.vm.set_global(key, value)

    harness = graph_harness(program, args.robots, args.topology, loss=args.loss, latency=args.latency,
                            seed=args.seed, budget=args.budget, log=log, faults=faults, setup=set_params)
    harness.run(args.steps)
    harness.stop()
    for line in summary_lines(harness):
        out.line(line)
    out.flush()
    if args.json:
        with open(args.json, "w") as f:
            json.dump({"steps": harness.step_count, "errors": harness.errors, "faults": harness.faults_applied,
                       "robots": {rid: r.counters.as_dict() for rid, r in harness.robots.items()}}, f, indent=1)
    return 1 if harness.errors else 0


def watched_names(values: list[str], program) -> tuple[str, ...]:
    """--watch a,b --watch c: the names, each one the script names (else it would record nil)."""
    names = tuple(n.strip() for v in values for n in v.split(",") if n.strip())
    bad = [n for n in names if not n.isidentifier()]
    if bad:
        raise ValueError(f"--watch wants global names, not {', '.join(map(repr, bad))}")
    unknown = [n for n in names if n not in set(program.strings)]
    if unknown:
        raise ValueError(f"--watch: the script never names {', '.join(map(repr, unknown))}")
    return names


def parse_param(text: str):
    key, sep, raw = text.partition("=")
    if not sep or not key.isidentifier():
        raise ValueError(f"--param wants KEY=VALUE, not {text!r}")
    for convert in (int, float):
        try:
            return key, convert(raw)
        except ValueError:
            pass
    return key, raw


def build_scenario(args):
    """The scenario from --scenario and the flags (flags win)."""
    from buzzpy.sim.scenario import Scenario
    scenario = Scenario.from_toml(args.scenario) if args.scenario else Scenario(guides=2, workers=10)
    if not args.scenario and args.guides is None and _strategy(args) == "egalitarian":
        scenario = scenario.with_changes(guides=0)     # egalitarian control has no guides
    if args.size is not None and args.size not in (15, 30, 60, 120):
        raise ValueError(f"--size must be 15, 30, 60 or 120 (metres), not {args.size:g}")
    changes = {}
    if args.script:
        changes["script"] = args.script
    for flag, field in (("arena", "arena_kind"), ("size", "arena_size_m"), ("targets", "arena_targets"),
                        ("guides", "guides"), ("workers", "workers"), ("time_limit", "time_limit_s"),
                        ("placement", "placement"), ("budget", "budget_bytes")):
        value = getattr(args, flag)
        if value is not None:
            changes[field] = value
    if args.seed is not None:
        changes["seed"] = args.seed
        changes["arena_seed"] = args.seed
    if args.param:
        changes["params"] = {**scenario.params, **dict(parse_param(p) for p in args.param)}
    if args.loss is not None:
        changes["comm_loss"] = args.loss
    if args.latency is not None:
        changes["latency_steps"] = args.latency
    if args.fault:
        from buzzpy.faults import Fault
        changes["faults"] = tuple(scenario.faults) + tuple(Fault.parse(f) for f in args.fault)
    scenario = scenario.with_changes(**changes)
    if not scenario.script:
        raise ValueError("which script? give it as 'buzzpy run X.bzz' or as script = ... in the scenario")
    return scenario


def _strategy(args) -> str | None:
    for p in args.param:
        key, _, value = p.partition("=")
        if key == "strategy":
            return value
    return None


def check_params(args, program) -> None:
    """Every --param must be a global the script reads (or one the host reads): a misspelt
    one would be ignored without a word."""
    from buzzpy.sim.runner import HOST_PARAMS
    strings = set(program.strings) | HOST_PARAMS
    unread = sorted(k for k in dict(parse_param(p) for p in args.param) if k not in strings)
    if unread:
        raise ValueError(f"the script never reads {', '.join(repr(k) for k in unread)} "
                         f"(a parameter is a global the script names)")


def run_debugger(scenario, program) -> int:
    from buzzpy.repl.swarm import world_debugger
    from buzzpy.repl.terminal import run as run_terminal
    from buzzpy.sim.runner import build_world
    world, _ = build_world(scenario, program, log=lambda t, rid, text: print(f"[{t:.1f} s] robot {rid}: {text}"))
    console = world_debugger(world)
    return run_terminal(console, banner=f"buzzpy swarm debugger: {len(world.robots)} simulated robots, "
                                        "before step 1. :help for commands")


def run_hil(args, scenario) -> int:
    from buzzpy.hal.hil import HardwareInTheLoop
    out = ByteWriter(sys.stdout)
    hil = HardwareInTheLoop(scenario, swarm=f"hil{os.getpid()}")
    out.line(f"hardware in the loop: {len(hil.world.robots)} robot processes, logs in {hil.workdir}")
    out.flush()
    result = hil.run()
    out.line(f"outcome: {result.outcome.status} ({result.outcome.reason}) after {result.sim_time_s:.1f} s "
             f"simulated, {result.wall_time_s:.1f} s wall")
    for key, value in result.metrics.items():
        out.line(f"{key}: {value}")
    out.flush()
    return 1 if result.outcome.status == "failure" else 0


def run_simulation(args) -> int:
    from buzzpy.compiler.driver import compile_file
    from buzzpy.sim.runner import run_scenario
    from buzzpy.sim.scenario import ScenarioError
    try:
        scenario = build_scenario(args)
        program = compile_file(scenario.script)
        check_params(args, program)
        watch = watched_names(args.watch, program)
    except (ScenarioError, ValueError) as err:
        print(f"buzzpy run: {err}", file=sys.stderr)
        return 2
    except BuzzError as err:
        return report(err)
    if args.hil:
        return run_hil(args, scenario)
    if args.debugger:
        return run_debugger(scenario, program)
    out = ByteWriter(sys.stdout)

    def log(t: float, rid: int, text: str) -> None:
        if not args.quiet:
            out.line(f"[{t:.1f} s] robot {rid}: {text}")

    from buzzpy.sim.runner import fewer_collections, mission_host_for
    render = args.render
    if render is None and not args.no_render and mission_host_for(scenario, program) is not None:
        render = os.path.splitext(os.path.basename(scenario.script))[0] + "-run.png"
    try:
        with fewer_collections():       # this process is the run's
            result = run_scenario(scenario, program, log=log, progress=not args.no_progress and sys.stderr.isatty(),
                                  render=render, video=args.video, recording=args.record,
                                  watch=watch)
    except ValueError as err:  # e.g. no room for the robots in this arena
        print(f"buzzpy run: {err}", file=sys.stderr)
        return 2
    out.flush()
    for line in sim_summary_lines(result):
        out.line(line)
    if render:
        out.line(f"picture of the run: {render}")
    if args.record:
        out.line(f"recording of the run: {args.record} (watch it with: buzzpy view {args.record})")
    out.flush()
    if args.json:
        with open(args.json, "w") as f:
            json.dump(result, f, indent=1)
    failed = result["outcome"]["status"] == "failure" or any(r["error"] for r in result["robots"])
    return 1 if failed else 0


def sim_summary_lines(result: dict) -> list[str]:
    o, t = result["outcome"], result["traffic"]
    robots = result["robots"]
    lines = [f"outcome: {o['status']} ({o['reason']}) after {result['sim_time_s']:.1f} s simulated, "
             f"{result['wall_time_s']:.1f} s wall ({result['speedup']}x real time)",
             f"arena {result['arena']['name']}: {len(robots)} robots ({_kinds(robots)}), "
             f"cost {sum(r['cost'] for r in robots)}; "
             f"{t['bytes_sent']} bytes sent, {t['malformed_packets']} malformed packets"]
    for key, value in result.get("metrics", {}).items():
        lines.append(f"{key}: {value}")
    errors = [r for r in robots if r["error"]]
    if errors:
        lines.append(f"robots stopped by an error: {', '.join(str(r['id']) for r in errors)}")
    return lines


def _kinds(robots: list[dict]) -> str:
    guides = sum(1 for r in robots if r["kind"] == "guide")
    return f"{guides} guides, {len(robots) - guides} workers"
