"""The ``stigmergy`` table and virtual stigmergy objects (REFERENCE §12, DECISIONS §3).

The local rules live here; what happens when PUT and QUERY messages arrive is
in ``buzzpy.swarm.vstig``.
"""
from __future__ import annotations

from buzzpy.swarm.messages import VSTIG_PUT, VSTIG_QUERY, VstigEntryMessage
from buzzpy.swarm.state import Entry, Stigmergy, swarm_state
from buzzpy.vm import ops
from buzzpy.vm.native import expect_argc, expect_closure, expect_int, expect_table
from buzzpy.vm.values import Table

TIMESTAMP_MAX = 0xFFFF


def _store(vm, table) -> Stigmergy:
    vid = expect_int(expect_table(table).d.get("id"))
    state = swarm_state(vm)
    store = state.stigmergies.get(vid)
    if store is None:  # a handle whose stigmergy was never created here
        store = state.stigmergies[vid] = Stigmergy(vid)
    return store


def _queue(vm, kind: int, store: Stigmergy, key, entry: Entry) -> None:
    swarm_state(vm).out.vstig(VstigEntryMessage(kind, store.id, key, entry.data, entry.timestamp, entry.robot))


class _WithHiddenMethods(dict):
    """A stigmergy table's entries, plus methods found by look-up but not stored.

    ``v.getrid`` is buzzpy's addition (DECISIONS §3); hiding it keeps ``size(v)``
    and iteration over ``v`` exactly as in the reference.
    """

    __slots__ = ("hidden",)

    def get(self, key, default=None):
        value = dict.get(self, key, default)
        if value is None and key in self.hidden:
            return self.hidden[key]
        return value


def stigmergy_create(vm, args):
    expect_argc(args, 1)
    vid = expect_int(args[1])
    swarm_state(vm).stigmergies[vid] = Stigmergy(vid)  # replaces any store with this id
    entries = _WithHiddenMethods()
    t = Table(entries)
    vm.strings.register("id")
    t.d["id"] = vid
    vm.table_of_natives(METHODS, t)
    entries.hidden = {name: vm.native(fn).with_self(t) for name, fn in HIDDEN_METHODS}
    return t


def vstig_put(vm, args):
    expect_argc(args, 2)
    store = _store(vm, args[0])
    key, value = args[1], args[2]
    ops.check_key(key)
    entry = store.entries.get(key)
    rid = vm.robot_id
    if entry is not None:
        new = Entry(value, (entry.timestamp + 1) & TIMESTAMP_MAX, rid)
        if value is None:
            del store.entries[key]
        else:
            store.entries[key] = new
        _queue(vm, VSTIG_PUT, store, key, new)
    elif value is not None:
        new = store.entries[key] = Entry(value, 1, rid)
        _queue(vm, VSTIG_PUT, store, key, new)
    return None


def vstig_get(vm, args):
    expect_argc(args, 1)
    store = _store(vm, args[0])
    key = args[1]
    ops.check_key(key)
    entry = store.entries.get(key)
    _queue(vm, VSTIG_QUERY, store, key, entry if entry is not None else Entry(None, 0, vm.robot_id))
    return entry.data if entry is not None else None


def vstig_getrid(vm, args):
    """``v.getrid(key)``: the robot id of the entry's last writer, or nil (buzzpy's addition)."""
    expect_argc(args, 1)
    entry = _store(vm, args[0]).entries.get(args[1])
    return entry.robot if entry is not None else None


def vstig_size(vm, args):
    expect_argc(args, 0)
    return len(_store(vm, args[0]).entries)


def vstig_foreach(vm, args):
    expect_argc(args, 1)
    store = _store(vm, args[0])
    f = expect_closure(args[1])
    call = vm.caller(f)
    for key, entry in store.ordered():
        call([key, entry.data, entry.robot])
    return None


def vstig_onconflict(vm, args):
    expect_argc(args, 1)
    _store(vm, args[0]).onconflict = expect_closure(args[1])
    return None


def vstig_onconflictlost(vm, args):
    expect_argc(args, 1)
    _store(vm, args[0]).onconflictlost = expect_closure(args[1])
    return None


METHODS = [("foreach", vstig_foreach), ("size", vstig_size), ("put", vstig_put), ("get", vstig_get),
           ("onconflict", vstig_onconflict), ("onconflictlost", vstig_onconflictlost)]
HIDDEN_METHODS = [("getrid", vstig_getrid)]


def install(vm) -> None:
    vm.strings.register("stigmergy")
    vm.globals["stigmergy"] = vm.table_of_natives([("create", stigmergy_create)])
