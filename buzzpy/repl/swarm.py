"""The swarm debugger: the REPL attached to a running swarm (the harness or the simulator).

The swarm is stopped between control steps; ``:step [K]`` runs K steps. Entries evaluate in
the chosen robot's VM (``:robot ID``). ``:break FILE:LINE`` stops every robot that reaches
that line: the steps run in a worker thread, and a robot at a breakpoint waits there while
the prompt shows its Buzz call stack with locals and evaluates entries in it, until
``:continue``. ``:watch EXPR`` prints an expression for every robot after each step,
``:trace ID`` prints every line a robot runs, ``:msgs ID`` its last packets in and out.
With breakpoints or traces the robots run in the interpreter (the translated tier has no
breakpoints).
"""
from __future__ import annotations

import threading
from typing import Callable

from buzzpy.compiler.driver import compile_source
from buzzpy.errors import BuzzError, BuzzRuntimeError
from buzzpy.repl.console import Console
from buzzpy.repl.targets import _builtins
from buzzpy.swarm.messages import TYPE_NAMES
from buzzpy.vm.debug import BREAKABLE, Frame, frames_of
from buzzpy.vm.codes import BREAK
from buzzpy.vm.values import NativeClosure, describe

SWARM_HELP = """
Swarm commands:
  :step [K]             run K control steps (default 1)
  :robot ID             evaluate in robot ID from now on
  :break FILE:LINE      stop every robot that reaches that line (:break alone lists them)
  :clear                remove every breakpoint
  :continue             let a robot stopped at a breakpoint go on
  :stack                the stopped robot's call stack, with locals
  :watch EXPR           print EXPR for every robot after each step (:watch alone lists, :unwatch clears)
  :trace ID             print every line robot ID runs (:trace off stops)
  :msgs ID              robot ID's packets of the last step, in and out"""


class SwarmTarget:
    """A swarm to debug: ``robots()`` by id, ``advance()`` one control step, ``step_count()``."""

    def __init__(self, robots: Callable[[], dict], advance: Callable[[], None], step_count: Callable[[], int]):
        self.robots, self.advance, self.step_count = robots, advance, step_count
        self.current = min(robots()) if robots() else 0
        self.debugger: "Debugger | None" = None   # set by attach()

    def vm(self):
        robot = self.robots().get(self.current)
        return robot.vm if robot is not None else None

    def builtin_names(self) -> frozenset[str]:
        vm = self.vm()
        natives = {n for n, v in vm.globals.items() if isinstance(v, NativeClosure)} if vm else set()
        return _builtins() | natives | {"id", "robot_type", "debug"}

    def prompt_label(self) -> str:
        return f"robot {self.current} @ step {self.step_count()}"

    def after_entry(self) -> None:
        """An entry extends a robot's VM with code of its own: breakpoints go into that copy too."""
        if self.debugger is not None:
            self.debugger.rearm()

    def paused_frame(self) -> tuple[list[str], list] | None:
        """(local names, local values) of the frame the current robot is stopped in, if it is."""
        return self.debugger.paused_locals(self.current) if self.debugger is not None else None

    def reset(self) -> None:
        raise ValueError("a swarm cannot be reset from here: leave and start it again")


class Debugger:
    """Breakpoints, pauses, watches and traces over a SwarmTarget; adds its commands to a Console."""

    def __init__(self, target: SwarmTarget, output: Callable[[str], None]):
        self.target = target
        self.output = output
        self.breakpoints: list[tuple[str, int]] = []
        self.watches: list[str] = []
        self._watch_fns: dict[tuple[int, int], str] = {}
        self.traced: int | None = None
        self._paused = threading.Event()       # a robot stopped at a breakpoint
        self._resume = threading.Event()
        self._done = threading.Event()         # the worker finished its steps
        self._worker: threading.Thread | None = None
        self.paused_at: tuple | None = None    # (vm, frames)
        self._patched: dict[int, object] = {}  # id(decoded) -> decoded with our BREAKs
        self._translate = {rid: r.vm.translate for rid, r in target.robots().items()}   # as they were

    def commands(self) -> dict:
        return {"step": self.step, "robot": self.robot, "break": self.set_break, "clear": self.clear,
                "continue": self.resume, "c": self.resume, "stack": self.stack, "watch": self.watch,
                "unwatch": self.unwatch, "trace": self.trace, "msgs": self.messages}

    # ------------------------------------------------------------ stepping
    def step(self, arg: str) -> list[str]:
        if self.paused_at is not None:
            return ["a robot is stopped at a breakpoint: :continue first"]
        count = int(arg) if arg else 1
        if count < 1:
            raise ValueError("the number of steps must be at least 1")
        self._arm()
        self._done.clear()
        self._worker = threading.Thread(target=self._run_steps, args=(count,), daemon=True)
        self._worker.start()
        return self._wait()

    def _run_steps(self, count: int) -> None:
        try:
            for _ in range(count):
                self.target.advance()
                self._print_watches()
        finally:
            self._done.set()

    def _wait(self) -> list[str]:
        """Until the worker pauses at a breakpoint or finishes."""
        while not (self._done.is_set() or self._paused.is_set()):
            self._done.wait(0.05)
        if self._paused.is_set():
            vm, frames = self.paused_at
            self.target.current = vm.robot_id
            here = frames[-1].where if frames else None
            return [f"robot {vm.robot_id} stopped at {here} (breakpoint), in step {self.target.step_count()}"]
        self._worker = None
        return []

    def resume(self, arg: str) -> list[str]:
        if self.paused_at is None:
            return ["no robot is stopped"]
        self.paused_at = None
        self._paused.clear()
        self._resume.set()
        return self._wait()

    # BREAK calls this, in the worker thread
    def hit(self, vm, pc: int, stack: list, lsyms: list) -> None:
        frames = frames_of(vm, pc, lsyms)
        if not self._is_breakpoint(frames):      # a line of the trace (which may share the code)
            if self.traced == vm.robot_id:
                self.output(f"[trace] robot {vm.robot_id} at {frames[-1].where if frames else None}")
            return
        self.paused_at = (vm, frames)
        self._resume.clear()
        self._paused.set()
        self._resume.wait()

    def _is_breakpoint(self, frames: list[Frame]) -> bool:
        where = frames[-1].where if frames else None
        return where is not None and any(where.line == line and _same(where.file, f) for f, line in self.breakpoints)

    # ------------------------------------------------------------ breakpoints and traces
    def set_break(self, arg: str) -> list[str]:
        if not arg:
            return [f"{f}:{line}" for f, line in self.breakpoints] or ["(no breakpoints)"]
        file, _, line = arg.rpartition(":")
        if not file or not line.isdigit():
            raise ValueError("FILE:LINE")
        self.breakpoints.append((file, int(line)))
        try:
            self._arm()
        except ValueError:
            self.breakpoints.pop()
            raise
        return [f"breakpoint at {file}:{line}"]

    def clear(self, arg: str) -> list[str]:
        self.breakpoints.clear()
        self._arm()
        return ["no breakpoints"]

    def trace(self, arg: str) -> list[str]:
        self.traced = None if arg in ("", "off") else int(arg)
        self._arm()
        return ["trace off"] if self.traced is None else [f"tracing robot {self.traced}"]

    def _arm(self) -> None:
        """Put BREAKs where they belong in every robot's decoded code (each VM's own copy when
        an entry has extended it), and run those robots in the interpreter."""
        for decoded in self._patched.values():
            _unpatch(decoded)
        self._patched.clear()
        active = bool(self.breakpoints) or self.traced is not None
        for rid, robot in self.target.robots().items():
            vm = robot.vm
            vm.debugger = self if active else None
            vm.translate = not active and self._translate[rid]
            if not active:
                continue
            decoded = vm.decoded
            if id(decoded) not in self._patched:
                self._patched[id(decoded)] = decoded
                found = _patch_lines(decoded, vm.program.debug, self.breakpoints)
                missing = [f"{f}:{line}" for f, line in self.breakpoints if (f, line) not in found]
                if missing:
                    raise ValueError(f"no code at {', '.join(missing)}")
            if self.traced == rid:
                self._patched[id(decoded)] = decoded
                _patch_lines(decoded, vm.program.debug, None)

    # ------------------------------------------------------------ inspecting
    def robot(self, arg: str) -> list[str]:
        rid = int(arg)
        if rid not in self.target.robots():
            raise ValueError(f"no robot {rid} (robots: {', '.join(map(str, sorted(self.target.robots())))})")
        self.target.current = rid
        return []

    def paused_locals(self, rid: int) -> tuple[list[str], list] | None:
        """(slot names, values) of the frame robot ``rid`` is stopped in, None if it is not."""
        if self.paused_at is None or self.paused_at[0].robot_id != rid:
            return None
        vm, frames = self.paused_at
        return _slot_names(vm, frames[-1]), frames[-1].locals

    def rearm(self) -> None:
        """After a VM's code changed (an entry, a watch): its breakpoints and trace again."""
        if self.breakpoints or self.traced is not None:
            self._arm()

    def stack(self, arg: str) -> list[str]:
        if self.paused_at is None:
            return ["no robot is stopped"]
        vm, frames = self.paused_at
        lines = [f"robot {vm.robot_id}, outermost first:"]
        for frame in frames:
            names = ["self"] + _slot_names(vm, frame)[1:]
            shown = ", ".join(f"{n} = {describe(v)}" for n, v in zip(names, frame.locals))
            lines.append(f"  {frame.where}: {shown}")
        return lines

    def watch(self, arg: str) -> list[str]:
        if not arg:
            return self.watches or ["(no watches)"]
        compile_source(f"function __watch__() {{ return ({arg}) }}\n", "<watch>")   # fail now, not later
        self.watches.append(arg)
        return [f"watching {arg}"]

    def unwatch(self, arg: str) -> list[str]:
        self.watches.clear()
        self._watch_fns.clear()
        return ["no watches"]

    def _print_watches(self) -> None:
        for k, expr in enumerate(self.watches):
            for rid, robot in sorted(self.target.robots().items()):
                self.output(f"[step {self.target.step_count()}] robot {rid}: {expr} = {self._watch_value(robot, k, expr)}")

    def _watch_value(self, robot, k: int, expr: str) -> str:
        vm = robot.vm
        name = f"__watch{k}__"
        if (robot.rid, k) not in self._watch_fns:
            vm.extend(compile_source(f"function {name}() {{ return ({expr}) }}\n", "<watch>"))
            self._watch_fns[(robot.rid, k)] = name
            self.rearm()
        try:
            return describe(vm.call(name))
        except BuzzRuntimeError as err:
            return f"error: {err.message}"

    def messages(self, arg: str) -> list[str]:
        rid = int(arg) if arg else self.target.current
        robot = self.target.robots().get(rid)
        if robot is None:
            raise ValueError(f"no robot {rid}")
        from buzzpy.swarm.packet import PacketDecoder
        decoder = PacketDecoder()
        lines = [f"robot {rid}, step {robot.steps}: heard {len(robot.last_heard)} packets"]
        for packet, distance, azimuth, _ in robot.last_heard:
            lines += _describe(decoder, robot.vm, packet, "from ", f" at {distance:.0f} cm, {azimuth:+.2f} rad")
        if robot.last_sent is not None:
            lines.append(f"sent {len(robot.last_sent)} bytes:")
            lines += _describe(decoder, robot.vm, robot.last_sent, "", "")
        else:
            lines.append("sent nothing")
        return lines


def _slot_names(vm, frame: Frame) -> list[str]:
    """A frame's local slot names where the compiler kept them, ``localN`` for the rest."""
    names = vm.local_names(frame)
    return names + [f"local{i}" for i in range(len(names), len(frame.locals))]


def _describe(decoder, vm, packet: bytes, lead: str, where: str) -> list[str]:
    try:
        sender, msgs, bad = decoder.decode(vm, packet)
    except BuzzError as err:
        return [f"{lead}a malformed packet ({err})"]
    lines = [f"  {lead}robot {sender}{where}: {len(msgs)} messages" + (f", {bad} malformed" if bad else "")]
    for m in msgs:
        fields = {k: getattr(m, k) for k in m.__slots__ if k != "kind"}
        lines.append(f"    {TYPE_NAMES[m.kind]} " + ", ".join(f"{k}={describe(v)}" for k, v in fields.items()))
    return lines


def _same(a: str, b: str) -> bool:
    import os
    return a == b or os.path.basename(a) == os.path.basename(b)


def _patch_lines(decoded, debug: dict, lines) -> set:
    """BREAK on the first breakable instruction of each wanted line (every line if None)."""
    first: dict[tuple[str, int], int] = {}
    for off, span in debug.items():
        index = decoded.index_of.get(off)
        if span is None or index is None or decoded.code[index][0] not in BREAKABLE:
            continue
        key = (span.file, span.line)
        if key not in first or index < first[key]:
            first[key] = index
    found = set()
    for (file, line), index in first.items():
        wanted = [w for w in (lines or [(file, line)]) if w[1] == line and _same(w[0], file)]
        if not wanted:
            continue
        found.update(wanted)
        op, arg = decoded.code[index]
        if op != BREAK:
            decoded.code[index] = (BREAK, (op, arg))
    return found


def _unpatch(decoded) -> None:
    code = decoded.code
    for i, (op, arg) in enumerate(code):
        if op == BREAK:
            code[i] = arg


def attach(target: SwarmTarget, output: Callable[[str], None] = print) -> Console:
    debugger = target.debugger = Debugger(target, output)
    console = Console(target, debugger.commands(), SWARM_HELP)
    console.debugger = debugger
    return console


def harness_debugger(script: str, n: int, topology: str = "line", seed: int = 0, loss: float = 0.0,
                     output: Callable[[str], None] = print) -> Console:
    """A console on a no-physics swarm of ``n`` robots running ``script``, before its first step."""
    from buzzpy.compiler.driver import compile_file
    from buzzpy.harness import graph_harness
    harness = graph_harness(compile_file(script), n, topology, loss=loss, seed=seed,
                            log=lambda step, rid, text: output(f"[step {step}] robot {rid}: {text}"))
    target = SwarmTarget(lambda: harness.robots, harness.step, lambda: harness.step_count)
    console = attach(target, output)
    console.harness = harness
    return console


def world_debugger(world, output: Callable[[str], None] = print) -> Console:
    """A console on a simulated world, before its first step."""
    from buzzpy.publish import SENSOR_GLOBALS
    world.require(SENSOR_GLOBALS, publish=True)    # every sensor global the robot has, for the prompt to read
    robots = {r.rid: r.robot for r in world.robots}
    target = SwarmTarget(lambda: robots, world.step, lambda: world.steps)
    world.start()
    console = attach(target, output)
    console.world = world
    return console
