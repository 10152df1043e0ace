"""The ``swarm`` table and swarm objects (REFERENCE §11, DECISIONS §2 for ``swarm.id(n)``)."""
from __future__ import annotations

from buzzpy.errors import BuzzRuntimeError
from buzzpy.swarm.state import swarm_state
from buzzpy.vm.native import expect_argc, expect_closure, expect_int, expect_table
from buzzpy.vm.values import Table

METHOD_NAMES = ("others", "join", "leave", "in", "select", "exec")


def _swarm_id_of(table) -> int:
    sid = expect_table(table).d.get("id")
    return expect_int(sid)


def _known(vm, table) -> int:
    sid = _swarm_id_of(table)
    if sid not in swarm_state(vm).swarms:
        raise BuzzRuntimeError("unknown swarm id")
    return sid


def make_swarm_table(vm, sid: int) -> Table:
    t = Table()
    vm.strings.register("id")
    t.d["id"] = sid
    return vm.table_of_natives(METHODS, t)


def new_swarm(vm, sid: int, member: bool | None = None) -> Table:
    state = swarm_state(vm)
    if sid not in state.swarms:
        state.swarms[sid] = 0
    if member:
        state.set_member(sid, True)
    elif member is False:
        state.swarms[sid] = 0
    return make_swarm_table(vm, sid)


def swarm_create(vm, args):
    expect_argc(args, 1)
    return new_swarm(vm, expect_int(args[1]))


def _combine(test):
    def native(vm, args):
        expect_argc(args, 3)
        newid = expect_int(args[1])
        state = swarm_state(vm)
        a, b = _known(vm, args[2]), _known(vm, args[3])
        return new_swarm(vm, newid, bool(test(state.swarms[a], state.swarms[b])))
    return native


swarm_union = _combine(lambda a, b: a or b)
swarm_intersection = _combine(lambda a, b: a and b)
swarm_difference = _combine(lambda a, b: a and not b)


def swarm_id(vm, args):
    """``swarm.id(n)``: the id n places down the stack of executing swarms (1 = innermost)."""
    stack = vm.swarmstack
    if len(args) > 2:
        raise BuzzRuntimeError("wrong number of local variables", f"expected 0 or 1 parameters, got {len(args) - 1}")
    if not stack:
        return None
    depth = expect_int(args[1]) if len(args) == 2 else 1
    depth = min(max(depth, 1), len(stack))
    return stack[len(stack) - depth]


def swarm_others(vm, args):
    expect_argc(args, 1)
    sid = _known(vm, args[0])
    newid = expect_int(args[1])
    return new_swarm(vm, newid, not swarm_state(vm).swarms[sid])


def swarm_join(vm, args):
    expect_argc(args, 0)
    swarm_state(vm).set_member(_known(vm, args[0]), True)
    return None


def swarm_leave(vm, args):
    expect_argc(args, 0)
    swarm_state(vm).set_member(_known(vm, args[0]), False)
    return None


def swarm_in(vm, args):
    expect_argc(args, 0)
    return swarm_state(vm).swarms[_known(vm, args[0])]


def swarm_select(vm, args):
    expect_argc(args, 1)
    sid = _known(vm, args[0])
    swarm_state(vm).set_member(sid, expect_int(args[1]) != 0)
    return None


def swarm_exec(vm, args):
    expect_argc(args, 1)
    sid = _known(vm, args[0])
    f = expect_closure(args[1])
    if not swarm_state(vm).swarms[sid]:
        return None
    return vm.call_closure(f, [], swarm_id=sid)


METHODS = [("others", swarm_others), ("join", swarm_join), ("leave", swarm_leave),
           ("in", swarm_in), ("select", swarm_select), ("exec", swarm_exec)]
FUNCTIONS = [("create", swarm_create), ("union", swarm_union), ("intersection", swarm_intersection),
             ("difference", swarm_difference), ("id", swarm_id)]


def install(vm) -> None:
    vm.strings.register("swarm")
    vm.globals["swarm"] = vm.table_of_natives(FUNCTIONS)
