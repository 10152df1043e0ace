"""The embedding API: the one way hosts (CLI, REPL, simulator, robots) drive a VM.

A host makes a ``VM`` for a robot id, loads bytecode (or source, which imports
the compiler), registers its own natives, runs the top-level code and then
calls ``init``/``step``/``destroy``::

    vm = VM(robot_id=3, output=print)
    vm.load_source(open("hello.bzz").read(), "hello.bzz")
    vm.register("set_wheels", lambda left, right: robot.drive(left, right))
    vm.run_script()
    vm.call("init")
    for _ in range(100):
        vm.set_global("light", sensor.read())
        vm.call("step")
    vm.call("destroy")

Runtime errors raise ``BuzzRuntimeError`` with the Buzz file, line and column
filled in (``err.span``) and leave the VM usable.
"""
from __future__ import annotations

import os
import sys
from typing import Any, Callable, Iterable

from buzzpy.errors import BuzzRuntimeError, Span
from buzzpy.bytecode.program import Program
from buzzpy.numeric import f32, i32
from buzzpy.vm.interp import Decoded, execute
from buzzpy.vm.codes import CALLC, CALLS
from buzzpy.vm.ops import python_error
from buzzpy.vm.translate import MAX_TRANSLATED_DEPTH
from buzzpy.vm.strings import StringTable
from buzzpy.vm.values import Closure, NativeClosure, Table, UserData, to_text

NativeFn = Callable[["VM", list], Any]
DEFAULT_BUDGET = 100_000_000
GC_MIN_STRINGS = 4096     # run-time strings before the first collection (then twice the survivors)
MEASURE_EVERY = 50        # with a memory limit, host calls between two measurements of the heap


class Session:
    """Programs loaded one after another into one VM (``VM.extend``), each at a base offset
    past the end of the ones before: what the VM needs of a program, for all of them."""

    def __init__(self, first: Program):
        self.parts: list[tuple[Program, int]] = [(first, 0)]
        self.strings: list[str] = list(first.strings)
        self.debug: dict = dict(first.debug)
        self._end = first.code_base + len(first.code)

    def add(self, program: Program) -> int:
        base = self._end
        self.parts.append((program, base))
        self.strings += [s for s in program.strings if s not in self.strings]
        self.debug.update({off + base: span for off, span in program.debug.items()})
        self._end = base + program.code_base + len(program.code)
        return base


def _print_line(text: str) -> None:
    sys.stdout.write(text + "\n")


def _print_warning(text: str) -> None:
    sys.stderr.write(text + "\n")


class VM:
    """One robot's Buzz virtual machine."""

    def __init__(self, robot_id: int = 1, output: Callable[[str], None] | None = None,
                 max_instructions: int = DEFAULT_BUDGET, allow_io: bool = False,
                 libraries: Iterable[Callable[["VM"], None]] | None = None,
                 warning: Callable[[str], None] | None = None, rng_seed: int | None = None,
                 translate: bool | None = None, max_memory: int | None = None):
        self.robot_id = robot_id
        self.output = output or _print_line
        self.warn = warning or _print_warning
        self.rng_seed = rng_seed  # None: seeded from the clock, as the reference does
        self.max_instructions = max_instructions
        self.allow_io = allow_io
        self._libraries = libraries
        self.globals: dict[str, Any] = {}
        self.strings = StringTable()
        self.natives: list[NativeFn] = []
        self._native_ids: dict[Any, int] = {}
        self.frames: list = []
        self.swarmstack: list[int] = []
        self.top_locals: list = [None]
        self.decoded: Decoded | None = None
        self.program: Program | None = None
        self.in_prelude = False
        self.done = False
        self.error: BuzzRuntimeError | None = None
        self.instructions = 0  # instructions executed so far (all calls)
        # The budget is per host call (run_script, call, a step), shared by everything that
        # call runs: nested Buzz calls and natives calling back into Buzz draw on the same one.
        self.budget_end = 0    # the instruction count at which the current host call runs out
        self.interrupted: str | None = None   # set by interrupt(): every check then fails
        self._host_calls = 0   # host calls in progress (natives calling back nest them)
        # Memory: unreachable run-time strings are collected between host calls (maintain());
        # max_memory bounds the estimated heap in bytes (None: no limit).
        self.max_memory = max_memory
        self.heap_bytes = 0            # the estimate at the last collection
        self._collect_at = GC_MIN_STRINGS
        self._since_measured = 0
        self.extensions: dict[str, Any] = {}  # per-robot state of libraries (swarm, stigmergy, io)
        # Functions run translated to Python (buzzpy.vm.translate) unless turned off here or by
        # BUZZPY_INTERPRET=1 in the environment (to compare the two tiers, or to debug one).
        self.translate = (os.environ.get("BUZZPY_INTERPRET", "") in ("", "0")) if translate is None else translate
        self.call_depth = 0  # translated calls in progress (deeper ones are interpreted)
        self.debugger = None   # set by a debugger with breakpoints (the BREAK instruction calls it)

    # ------------------------------------------------------------ loading
    def load(self, program: Program) -> None:
        """Load a program: register its strings, run the function prelude, then
        register the standard library (which is why a user function named like a
        built-in is overwritten by it, as in the reference)."""
        self.program = program
        for s in program.strings:
            self.strings.register(s)
        self.decoded = Decoded.of(program)
        self.in_prelude = True
        try:
            self._execute(0, self.top_locals)
        finally:
            self.in_prelude = False
        self._prelude_end = self._after_nop()
        libraries = self._libraries
        if libraries is None:
            from buzzpy.stdlib.registry import DEFAULT_LIBRARIES
            libraries = DEFAULT_LIBRARIES
        for install in libraries:
            install(self)

    def _after_nop(self, start: int = 0) -> int:
        from buzzpy.bytecode.opcodes import Op
        code = self.decoded.code
        for i in range(start, len(code)):
            if code[i][0] == Op.NOP:
                return i + 1
        return len(code)

    def extend(self, program: Program) -> None:
        """Add a program to the loaded one and run it (its functions, then its top-level
        code), keeping every global and every closure made so far: what a REPL does with
        each entry. The parts keep their own address ranges, so closures stay valid."""
        if self.decoded is None:
            raise RuntimeError("extend() needs a loaded program")
        session = self.program
        if not isinstance(session, Session):
            session = Session(self.program)
        base = session.add(program)
        self.program = session
        for s in program.strings:
            self.strings.register(s)
        self.decoded = Decoded(session, session.parts)
        start = self.decoded.index_of[base + program.code_base]
        self.in_prelude = True
        try:
            self._execute(start, self.top_locals)
        finally:
            self.in_prelude = False
        self.done = False
        self._execute(self._after_nop(start), self.top_locals)

    def load_bytecode(self, bo: bytes, bdb: bytes | None = None) -> None:
        debug = Program.read_bdb(bdb) if bdb else {}
        self.load(Program.from_bo(bo, debug))

    def load_source(self, text: str, file: str = "<script>") -> None:
        from buzzpy.compiler.driver import compile_source
        self.load(compile_source(text, file))

    def load_file(self, path: str) -> None:
        """Load a ``.bzz`` (compiled in memory) or a ``.bo`` (with its ``.bdb`` if present)."""
        if path.endswith(".bo"):
            import os
            with open(path, "rb") as f:
                bo = f.read()
            bdb_path = path[:-3] + ".bdb"
            bdb = open(bdb_path, "rb").read() if os.path.exists(bdb_path) else None
            self.load_bytecode(bo, bdb)
        else:
            from buzzpy.compiler.driver import compile_file
            self.load(compile_file(path))

    # ------------------------------------------------------------ running
    def _execute(self, pc: int, lsyms: list) -> Any:
        return self._host_call(execute, self, pc, lsyms)

    def _host_call(self, fn: Callable, *args: Any) -> Any:
        """Run ``fn(*args)`` as (or inside) a host call: its budget, and errors located."""
        self._enter()
        try:
            return fn(*args)
        except BuzzRuntimeError as err:
            self._attach_location(err)
            self.error = err
            raise
        finally:
            self._host_calls -= 1

    def _enter(self) -> None:
        """Start a host call's budget, unless this call is nested in one (a native's callback)."""
        if self._host_calls == 0:
            self.budget_end = -1 if self.interrupted is not None else self.instructions + self.max_instructions
        self._host_calls += 1

    def interrupt(self, reason: str = "interrupted by the host") -> None:
        """Stop the running code at its next loop or call, with the error ``interrupted: REASON``;
        later calls fail the same way until ``resume()``. Safe from another thread (a watchdog
        timer, a signal handler): it only sets two attributes."""
        self.interrupted = reason
        self.budget_end = -1

    def resume(self) -> None:
        """Undo ``interrupt()``: the next host call gets a fresh budget."""
        self.interrupted = None

    def _attach_location(self, err: BuzzRuntimeError) -> None:
        if err.span is None and err.offset is not None and self.program is not None:
            err.span = self.program.debug.get(err.offset)
            self._name_the_callee(err)
        err.stack = [self.location(off) for off in reversed(err.traceback)]

    def _name_the_callee(self, err: BuzzRuntimeError) -> None:
        """'print' is not defined, rather than: expected closure, got nil."""
        if err.kind != "type mismatch" or not (err.detail or "").startswith("expected closure"):
            return
        from buzzpy.vm.debug import describe_failed_call
        index = self.decoded.index_of.get(err.offset)
        if index is None or self.decoded.raw[index][0] not in (CALLC, CALLS):
            return
        better = describe_failed_call(self.decoded.raw, index, err.detail.rsplit(" ", 1)[-1])
        if better is not None:
            err.kind, err.detail = better.kind, better.detail
            err.args = (better.message,)

    def run_script(self) -> None:
        """Run the top-level code to its end (``done``), translated like a function when it can be
        (robot scripts keep their state in globals set up here; loops at the top level are common)."""
        self.done = False
        self.top_locals[:] = [None]
        fn = self.translated(self._prelude_end)
        if fn is None:
            self._execute(self._prelude_end, self.top_locals)
        else:
            self._host_call(fn, self, self.top_locals)

    def call(self, function: str | Closure | NativeClosure, *args: Any) -> Any:
        """Call a Buzz function by global name (or a closure) with Python or Buzz values."""
        if isinstance(function, str):
            closure = self.globals.get(function)
            if not isinstance(closure, (Closure, NativeClosure)):
                raise BuzzRuntimeError("type mismatch", f"cannot find function '{function}()'")
        else:
            closure = function
        return self.call_closure(closure, [self.to_buzz(a) for a in args])

    def call_closure(self, closure: Closure | NativeClosure, args: list, swarm_id: int | None = None) -> Any:
        """Call a closure with Buzz values, as a host call of its own (message listeners, the
        host's calls); natives calling back from inside a call use ``callback``."""
        self._enter()
        if swarm_id is not None:
            self.swarmstack.append(swarm_id)
        try:
            return self._invoke(closure, args)
        finally:
            if swarm_id is not None:
                self.swarmstack.pop()
            self._host_calls -= 1

    def callback(self, closure: Closure | NativeClosure, args: list) -> Any:
        """A native calling back into Buzz (foreach, map, ...): it runs inside the call that
        called the native, so it shares that call's budget and needs none of its own set-up."""
        return self._invoke(closure, args)

    def caller(self, closure: Closure | NativeClosure) -> Callable[[list], Any]:
        """``callback`` for a native that calls one closure many times (foreach, map, reduce):
        the closure's translation is looked up once, not at every element. The calls behave
        as ``callback``'s: same results, errors, positions and depth limit."""
        fn = self._callee(closure)[1] if type(closure) is Closure else None
        if fn is None:
            return lambda args: self._invoke(closure, args)
        actrec, run = closure.actrec, self._run_translated
        return lambda args: run(fn, actrec + args)

    def _invoke(self, closure: Closure | NativeClosure, args: list) -> Any:
        if type(closure) is NativeClosure:
            try:
                return closure.fn(self, closure.actrec + list(args))
            except BuzzRuntimeError:
                raise
            except Exception as exc:     # a host bug in a native called directly by the host
                raise python_error(exc) from exc
        if type(closure) is not Closure:
            from buzzpy.vm.values import type_name
            raise BuzzRuntimeError("type mismatch", f"expected closure, got {type_name(closure)}")
        target, fn = self._callee(closure)
        if fn is None:
            return self._execute(target, closure.actrec + list(args))
        return self._run_translated(fn, closure.actrec + list(args))

    def _run_translated(self, fn: Callable, lsyms: list) -> Any:
        """A translated function called from the host or a native: a frame deeper, errors located."""
        self.call_depth += 1
        try:
            return fn(self, lsyms)
        except BuzzRuntimeError as err:
            self._attach_location(err)
            self.error = err
            raise
        finally:
            self.call_depth -= 1

    def _callee(self, closure: Closure) -> tuple[int, Callable | None]:
        """(entry instruction, its translation or None to interpret it) of a closure's function
        called from the host or a native; an interpreting VM translates nothing."""
        if not self.translate or self.call_depth >= MAX_TRANSLATED_DEPTH:
            entry = self.decoded.index_of.get(closure.addr)
            if entry is None:
                raise BuzzRuntimeError("pc out of range")
            return entry, None
        try:
            return self.decoded.callee(closure.addr)
        except KeyError:
            raise BuzzRuntimeError("pc out of range") from None

    def translated(self, entry: int) -> Callable | None:
        """The Python translation of the function at instruction ``entry``, None to interpret it."""
        return self.decoded.translated(entry) if self.translate else None

    def local_names(self, frame) -> list[str]:
        """The names of a paused frame's local slots, where the program was compiled here."""
        program = self.program
        parts = program.parts if isinstance(program, Session) else [(program, 0)]
        at = frame.offset
        best, names = -1, []
        for part, base in parts:
            for entry, slots in part.local_names.items():
                if best < entry + base <= at:
                    best, names = entry + base, slots
        return list(names)

    def has_function(self, name: str) -> bool:
        return isinstance(self.globals.get(name), (Closure, NativeClosure))

    # ------------------------------------------------------------ natives
    def function_id(self, fn: NativeFn) -> int:
        """The registry index of a native, registering it once (the reference dedups by pointer)."""
        fid = self._native_ids.get(fn)
        if fid is None:
            fid = self._native_ids[fn] = len(self.natives)
            self.natives.append(fn)
        return fid

    def native_closure(self, fid: int) -> NativeClosure:
        if not 0 <= fid < len(self.natives):
            raise BuzzRuntimeError("function id out of range")
        return NativeClosure(fid, self.natives[fid])

    def native(self, fn: NativeFn) -> NativeClosure:
        return self.native_closure(self.function_id(fn))

    def register(self, name: str, fn: Callable[..., Any], raw: bool = False) -> None:
        """Make a Python function callable from Buzz as the global ``name``.

        By default ``fn`` receives the call's arguments converted to Python values
        and its result is converted back; with ``raw=True`` it is a native
        ``fn(vm, args)`` working on Buzz values directly, and returning one: a float it
        returns must be a float32 value (``buzzpy.numeric.f32``), as every Buzz float is
        (the translated tier's float arithmetic relies on it).
        """
        if raw:
            native = fn
        else:
            def native(vm: "VM", args: list, _fn=fn) -> Any:
                return vm.to_buzz(_fn(*[vm.to_python(a) for a in args[1:]]))
            native.__name__ = getattr(fn, "__name__", name)
        self.strings.register(name)
        self.globals[name] = self.native(native)

    def table_of_natives(self, methods: Iterable[tuple[str, NativeFn]], table: Table | None = None) -> Table:
        """A table of native methods, registering names and functions in order."""
        table = table if table is not None else Table()
        for name, fn in methods:
            self.strings.register(name)
            table.d[name] = self.native(fn).with_self(table)
        return table

    # ------------------------------------------------------------ values
    def set_global(self, name: str, value: Any) -> None:
        self.strings.register(name)
        self.globals[name] = self.to_buzz(value)

    def get_global(self, name: str) -> Any:
        return self.globals.get(name)

    def new_string(self, s: str) -> str:
        """A string made at run time: registered so that it has an id, as in the reference."""
        strings = self.strings
        if s not in strings.ids:
            strings.register(s, protect=False)
            if self.max_memory is not None and self.heap_bytes + strings.new_bytes > self.max_memory:
                raise BuzzRuntimeError("out of memory", f"more than {self.max_memory} bytes of strings and tables")
        return s

    # ------------------------------------------------------------ memory
    def maintain(self) -> None:
        """What a host does between calls (a robot after each step): collect the run-time
        strings nothing reaches once there are many, and hold the memory limit. Raises
        ``BuzzRuntimeError("out of memory")`` if the VM holds more than ``max_memory``."""
        if self._host_calls:
            return      # Buzz code is running (a native's callback): its stacks are not roots
        due = self.strings.unprotected() >= self._collect_at
        if self.max_memory is not None:
            self._since_measured += 1     # tables grow without new strings: measure now and then
            due = (due or self._since_measured >= MEASURE_EVERY
                   or self.heap_bytes + self.strings.new_bytes > self.max_memory)
        if due:
            self.collect_garbage()

    def collect_garbage(self) -> int:
        """Collect now; returns the number of strings removed."""
        from buzzpy.vm.gc import trace
        reachable, self.heap_bytes = trace(self)
        self._since_measured = 0
        removed = self.strings.collect(reachable)
        self._collect_at = max(GC_MIN_STRINGS, 2 * self.strings.unprotected())
        if self.max_memory is not None and self.heap_bytes > self.max_memory:
            raise BuzzRuntimeError("out of memory", f"the VM holds about {self.heap_bytes} bytes, "
                                   f"more than its limit of {self.max_memory}")
        return removed

    def to_buzz(self, value: Any) -> Any:
        """Convert a Python value: bool/int -> int32, float -> float32, dict/list -> table."""
        if value is None or isinstance(value, (Table, Closure, NativeClosure, UserData)):
            return value
        if isinstance(value, bool):
            return int(value)
        if isinstance(value, int):
            return i32(value)
        if isinstance(value, float):
            return f32(value)
        if isinstance(value, str):
            return self.new_string(value)
        if isinstance(value, dict):
            t = Table()
            for k, v in value.items():
                bv = self.to_buzz(v)
                if bv is not None:
                    t.d[self.to_buzz(k)] = bv
            return t
        if isinstance(value, (list, tuple)):
            return self.to_buzz({i: v for i, v in enumerate(value)})
        if callable(value):
            def native(vm: "VM", args: list, _fn=value) -> Any:
                return vm.to_buzz(_fn(*[vm.to_python(a) for a in args[1:]]))
            return self.native(native)
        return UserData(value)

    def to_python(self, value: Any) -> Any:
        """Convert a Buzz value: tables become dicts in Buzz iteration order."""
        if isinstance(value, Table):
            return {self.to_python(k): self.to_python(v) for k, v in self.table_items(value)}
        if isinstance(value, UserData):
            return value.value
        return value

    def table_items(self, table: Table) -> list[tuple]:
        """A table's entries in the reference's iteration order."""
        return table.items_in_order(self.strings.id_of)

    def text(self, value: Any) -> str:
        return to_text(value)

    # ------------------------------------------------------------ errors
    def location(self, offset: int | None) -> Span | None:
        if offset is None or self.program is None:
            return None
        return self.program.debug.get(offset)

    def traceback(self, err: BuzzRuntimeError) -> list[Span | None]:
        return [self.location(off) for off in err.traceback]
