"""The dispatch loop: the only hot code in buzzpy.

The program is decoded once (``Decoded``) into a list of ``(op, arg)`` pairs
indexed by instruction number, with jump targets already turned into instruction
numbers and the commonest pairs fused (``fuse_pairs``). ``execute`` runs from an
instruction until the frame it started in returns (or ``done``), keeping pc, the
operand stack and the locals in Python locals. int arithmetic and same-type
number and string comparisons are inlined; everything else goes to ``ops``. An
error records the failing instruction and unwinds the frames this call pushed,
so the VM stays usable.
"""
from __future__ import annotations

from typing import Any, Callable

from buzzpy.errors import BuzzRuntimeError
from buzzpy.bytecode.disasm import decode
from buzzpy.bytecode.opcodes import Op
from buzzpy.bytecode.program import Program
from buzzpy.vm import ops
from buzzpy.vm.codes import *  # noqa: F401,F403 (the instruction numbers)
from buzzpy.vm.translate import MAX_TRANSLATED_DEPTH, Untranslatable, budget_error, run_callee, translate
from buzzpy.vm.values import Closure, NativeClosure, Table, type_name


INT_MIN, INT_MAX = -2147483648, 2147483647
ARITH_NAMES = {ADD: "add", SUB: "sub", MUL: "mul", DIV: "div", MOD: "mod", POW: "pow"}
BIT_NAMES = {BAND: "band", BOR: "bor", LSHIFT: "lshift", RSHIFT: "rshift"}

_UNSEEN = object()



class Decoded:
    """A program ready to run: instructions, their byte offsets and the reverse map, and the
    functions translated so far (``translate``). VMs running the same program share one."""

    __slots__ = ("code", "raw", "offsets", "index_of", "program", "_translated", "untranslated", "callees")

    @staticmethod
    def of(program: Program) -> "Decoded":
        decoded = getattr(program, "_decoded", None)
        if decoded is None or decoded.program is not program:
            decoded = Decoded(program)
            program._decoded = decoded
        return decoded

    def __init__(self, program, parts: list[tuple[Program, int]] | None = None):
        """Decode ``program``; or, for a session that grows (the REPL), the ``parts``: programs
        each placed at a base offset of its own, so that the closures of earlier parts keep
        their addresses when a part is added."""
        self.program = program
        instrs = []
        for part, base in parts or [(program, 0)]:
            nstrings = len(part.strings)
            for off, op, arg in decode(part):
                if op in (Op.JUMP, Op.JUMPZ, Op.JUMPNZ, Op.PUSHCN, Op.PUSHL):
                    arg += base
                elif op == Op.PUSHS:
                    if 0 <= arg < nstrings:
                        arg = part.strings[arg]
                    else:
                        op = PUSHS_RUNTIME
                instrs.append((off + base, op, arg))
        self.offsets = [off for off, _, _ in instrs]
        self.index_of = {off: i for i, off in enumerate(self.offsets)}
        end = len(instrs)
        code = []
        for _, op, arg in instrs:
            if op in (Op.JUMP, Op.JUMPZ, Op.JUMPNZ):
                arg = self.index_of.get(arg, end)  # a bad target fails when taken: pc out of range
            code.append((int(op), arg))
        self.raw = code
        self.code = fuse_pairs(code)
        self._translated: dict[int, Callable | None] = {}
        self.untranslated: dict[int, str] = {}  # entry -> why the interpreter runs it
        self.callees: dict[int, tuple[int, Callable | None]] = {}   # closure address -> (entry, translation)

    def callee(self, addr: int) -> tuple[int, Callable | None]:
        """(entry instruction, translation or None) of the closure at byte offset ``addr``;
        KeyError when no instruction starts there. Cached: every call looks it up."""
        found = self.callees.get(addr)
        if found is None:
            entry = self.index_of[addr]
            found = self.callees[addr] = (entry, self.translated(entry))
        return found

    def translated(self, entry: int) -> Callable | None:
        """The translated function starting at instruction ``entry`` (None: interpret it)."""
        fn = self._translated.get(entry, _UNSEEN)
        if fn is _UNSEEN:
            try:
                fn = translate(self.raw, self.offsets, entry)
            except Untranslatable as why:
                fn = None
                self.untranslated[entry] = str(why)
            self._translated[entry] = fn
        return fn


def fuse_pairs(code: list[tuple[int, object]]) -> list[tuple[int, object]]:
    """Replace ``pushs NAME`` by a fused instruction where a ``gload`` or ``tget`` follows."""
    fused = list(code)
    for i in range(len(code) - 1):
        op, arg = code[i]
        if op == PUSHS:
            following = code[i + 1][0]
            if following == GLOAD:
                fused[i] = (GLOAD_NAMED, arg)
            elif following == TGET:
                fused[i] = (TGET_NAMED, arg)
    return fused


def execute(vm, pc: int, lsyms: list) -> Any:
    """Run from instruction ``pc`` with locals ``lsyms`` until this frame returns.

    Returns the frame's return value (None for ``done`` at top level). The host call's
    instruction budget (``vm.budget_end``) is checked on backward jumps and calls, where
    every endless loop or recursion must pass, and bounds the loop itself.
    """
    dec = vm.decoded
    code = dec.code
    index_of = dec.index_of
    frames = vm.frames
    base = len(frames)
    gsyms = vm.globals
    stack: list = []
    executed = 0
    fused = 0  # fused instructions count twice
    budget = max(vm.budget_end - vm.instructions, 0) + 1   # at least one: an error then has a position
    try:
        # The loop counter is the instruction count, for free. The branches are ordered by
        # how often the mission script executes each instruction.
        for executed in range(budget):
            op, arg = code[pc]
            pc += 1
            if op == GLOAD_NAMED:
                stack.append(gsyms.get(arg))
                pc += 1
                fused += 1
            elif op == JUMPZ:
                v = stack.pop()
                if v is None or (v == 0 and type(v) is int):
                    pc = arg
            elif EQ <= op <= LTE:
                b = stack.pop()
                a = stack[-1]
                ta = type(a)
                if (ta is int or ta is float or ta is str) and type(b) is ta:
                    # written with < and > only, so that NaN compares as the reference's does
                    if op == EQ:
                        stack[-1] = 0 if a < b or a > b else 1
                    elif op == LT:
                        stack[-1] = 1 if a < b else 0
                    elif op == GT:
                        stack[-1] = 1 if a > b else 0
                    elif op == NEQ:
                        stack[-1] = 1 if a < b or a > b else 0
                    elif op == LTE:
                        stack[-1] = 0 if a > b else 1
                    else:
                        stack[-1] = 0 if a < b else 1
                else:
                    stack[-1] = ops.compare_op(op, a, b)
            elif op == LLOAD:
                if arg >= len(lsyms):
                    raise BuzzRuntimeError("wrong number of local variables", ops.MISSING_ARGS)
                stack.append(lsyms[arg])
            elif op == TGET_NAMED:
                t = stack[-1]
                pc += 1  # past the tget, which an error then points at
                if type(t) is not Table:
                    raise BuzzRuntimeError("type mismatch", f"expected table, got {type_name(t)}")
                stack[-1] = t.d.get(arg)
                fused += 1
            elif op == PUSHS:
                stack.append(arg)
            elif op == PUSHI:
                stack.append(arg)
            elif op == RET1 or op == RET0:
                result = stack[-1] if op == RET1 else None
                if op == RET1 and not stack:
                    raise BuzzRuntimeError("stack error", "empty stack")
                if len(frames) == base:
                    vm.instructions += executed + fused + 1
                    return result
                pc, stack, lsyms = frames.pop()
                stack.append(result)
            elif op == LSTORE:
                v = stack.pop()
                if arg < len(lsyms):
                    lsyms[arg] = v
                else:
                    lsyms.append(v)
            elif op == ADD:
                b = stack.pop()
                a = stack[-1]
                if type(a) is int and type(b) is int:
                    r = a + b
                    stack[-1] = r if INT_MIN <= r <= INT_MAX else ((r + 0x80000000) & 0xFFFFFFFF) - 0x80000000
                else:
                    stack[-1] = ops.arith("add", a, b)
            elif op == JUMP:
                if arg < pc and vm.instructions + executed + fused >= vm.budget_end:
                    raise budget_error(vm)     # a loop: callees' counts are in vm.instructions
                pc = arg
            elif op == CALLC or op == CALLS:
                # calls is the reference's swarm call; here it is callc, since swarm.exec
                # pushes and pops its swarm id itself (VM.call_closure)
                argc = stack.pop()
                n = len(stack)
                if type(argc) is not int or argc < 0 or argc + 1 > n:
                    raise BuzzRuntimeError("stack error", "bad argument count for call")
                closure = stack[n - argc - 1]
                args = stack[n - argc:]
                del stack[n - argc - 2 if n >= argc + 2 else n - argc - 1:]  # args, callee, self slot
                tc = type(closure)
                if tc is Closure:
                    target = index_of.get(closure.addr)
                    if target is None:
                        raise BuzzRuntimeError("pc out of range")
                    if vm.instructions + executed + fused >= vm.budget_end:
                        raise budget_error(vm)
                    fn = vm.translated(target) if vm.call_depth < MAX_TRANSLATED_DEPTH else None
                    if fn is not None:
                        stack.append(run_callee(vm, fn, target, closure.actrec + args, dec.offsets[pc - 1]))
                        continue
                    frames.append((pc, stack, lsyms))
                    lsyms = closure.actrec + args
                    stack = []
                    pc = target
                elif tc is NativeClosure:
                    stack.append(closure.fn(vm, closure.actrec + args))
                else:
                    raise BuzzRuntimeError("type mismatch", f"expected closure, got {type_name(closure)}")
            elif op == LNOT:
                a = stack[-1]
                stack[-1] = 1 if (a is None or (a == 0 and type(a) is int)) else 0
            elif op == PUSHNIL:
                stack.append(None)
            elif op == POP:
                stack.pop()
            elif op == SUB:
                b = stack.pop()
                a = stack[-1]
                if type(a) is int and type(b) is int:
                    r = a - b
                    stack[-1] = r if INT_MIN <= r <= INT_MAX else ((r + 0x80000000) & 0xFFFFFFFF) - 0x80000000
                else:
                    stack[-1] = ops.arith("sub", a, b)
            elif op == GSTORE:
                v = stack.pop()
                name = stack.pop()
                if type(name) is not str:
                    raise BuzzRuntimeError("type mismatch", f"expected string, got {type_name(name)}")
                gsyms[name] = v
            elif op == DUP:
                stack.append(stack[-1])
            elif op == PUSHF:
                stack.append(arg)
            elif op == TPUT:
                v = stack.pop()
                key = stack.pop()
                t = stack.pop()
                if type(t) is not Table:
                    raise BuzzRuntimeError("type mismatch", f"expected table, got {type_name(t)}")
                tk = type(key)
                if not (tk is str or tk is int or tk is float):
                    ops.check_key(key)
                d = t.d
                if v is None:
                    d.pop(key, None)
                else:
                    tv = type(v)
                    if tv is Closure or tv is NativeClosure:
                        v = v.with_self(t)
                    if key in d:
                        del d[key]  # a re-assigned key moves to the end of its bucket
                    d[key] = v
            elif op == TGET:
                key = stack.pop()
                t = stack[-1]
                if type(t) is not Table:
                    raise BuzzRuntimeError("type mismatch", f"expected table, got {type_name(t)}")
                tk = type(key)
                if not (tk is str or tk is int or tk is float):
                    ops.check_key(key)
                stack[-1] = t.d.get(key)
            elif op == GLOAD:
                name = stack[-1]
                if type(name) is not str:
                    raise BuzzRuntimeError("type mismatch", f"expected string, got {type_name(name)}")
                stack[-1] = gsyms.get(name)
            elif MUL <= op <= POW:
                b = stack.pop()
                a = stack[-1]
                if op == MUL and type(a) is int and type(b) is int:
                    r = a * b
                    stack[-1] = r if INT_MIN <= r <= INT_MAX else ((r + 0x80000000) & 0xFFFFFFFF) - 0x80000000
                else:
                    stack[-1] = ops.arith(ARITH_NAMES[op], a, b)
            elif op == PUSHT:
                stack.append(Table())
            elif op == LAND or op == LOR:
                b = stack.pop()
                a = stack[-1]
                ta = not (a is None or (a == 0 and type(a) is int))
                tb = not (b is None or (b == 0 and type(b) is int))
                stack[-1] = 1 if (ta and tb if op == LAND else ta or tb) else 0
            elif op == LREMOVE:
                if arg > len(lsyms):
                    raise BuzzRuntimeError("wrong number of local variables", "not enough local symbols in stack")
                if arg:
                    del lsyms[-arg:]
            elif op == JUMPNZ:
                v = stack.pop()
                if not (v is None or (v == 0 and type(v) is int)):
                    pc = arg
            elif op == PUSHL:
                stack.append(Closure(arg, lsyms[:]))  # capture by value
            elif op == PUSHCN:
                stack.append(Closure(arg, [None]))
            elif op == PUSHCC:
                stack.append(vm.native_closure(arg))
            elif op == UNM:
                stack[-1] = ops.unm(stack[-1])
            elif BAND <= op <= RSHIFT and op != BNOT:
                b = stack.pop()
                stack[-1] = ops.bitwise(BIT_NAMES[op], stack[-1], b)
            elif op == BNOT:
                stack[-1] = ~ops.expect_int(stack[-1])
            elif op == DONE:
                vm.done = True
                vm.instructions += executed + fused + 1
                return None
            elif op == NOP:
                if vm.in_prelude:
                    vm.instructions += executed + fused + 1
                    return None
            elif op == PUSHS_RUNTIME:
                stack.append(vm.strings.string_of(arg))
            elif op == BREAK:
                vm.debugger.hit(vm, pc - 1, stack, lsyms)   # may pause this thread
                op, arg = arg                              # then the instruction it stood in for
                if op == GLOAD_NAMED:
                    stack.append(gsyms.get(arg))
                    pc += 1
                    fused += 1
                elif op == LLOAD:
                    if arg >= len(lsyms):
                        raise BuzzRuntimeError("wrong number of local variables", ops.MISSING_ARGS)
                    stack.append(lsyms[arg])
                elif op == PUSHNIL:
                    stack.append(None)
                elif op == PUSHT:
                    stack.append(Table())
                elif op == PUSHL:
                    stack.append(Closure(arg, lsyms[:]))
                elif op == PUSHCN:
                    stack.append(Closure(arg, [None]))
                elif op == PUSHCC:
                    stack.append(vm.native_closure(arg))
                elif op == JUMP:
                    pc = arg
                else:   # pushs, pushi, pushf
                    stack.append(arg)
            else:
                raise BuzzRuntimeError("unknown instruction")
        else:
            raise budget_error(vm)
    except IndexError as exc:
        if not ops.raised_here(exc):
            error = ops.python_error(exc)       # from a native: the host's bug, not a Buzz stack error
        elif pc >= len(code):
            error = BuzzRuntimeError("pc out of range")
        else:
            error = BuzzRuntimeError("stack error", "empty stack")
        _fail(vm, error, pc, base, executed + fused)
        raise error from error.__cause__
    except RecursionError:
        error = BuzzRuntimeError("stack error", "call depth exceeded")
        _fail(vm, error, pc, base, executed + fused)
        raise error from None
    except BuzzRuntimeError as error:
        _fail(vm, error, pc, base, executed + fused)
        raise
    except Exception as exc:    # a native's bug, or the host out of memory
        error = ops.python_error(exc)
        _fail(vm, error, pc, base, executed + fused)
        raise error from exc


def _fail(vm, error: BuzzRuntimeError, pc: int, base: int, executed: int) -> None:
    vm.instructions += executed
    _locate(vm, error, pc, base)


def _locate(vm, error: BuzzRuntimeError, pc: int, base: int) -> None:
    """Record where the error happened (innermost first) and unwind this call's frames."""
    frames = vm.frames
    offsets = vm.decoded.offsets
    if error.offset is None:
        error.offset = offsets[pc - 1] if 0 < pc <= len(offsets) else None
        error.traceback.append(error.offset)
    for frame in reversed(frames[base:]):
        ret_pc = frame[0]
        error.traceback.append(offsets[ret_pc - 1] if 0 < ret_pc <= len(offsets) else None)
    del frames[base:]
