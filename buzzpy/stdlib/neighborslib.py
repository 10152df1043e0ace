"""The ``neighbors`` table (REFERENCE §10).

The host sets ``neighbors.poses`` = {robot id: {distance, azimuth, elevation}}
every step (``set_neighbors``). Every method reads ``self.poses``, so the tables
returned by ``map``, ``filter``, ``kin`` and ``nonkin`` work the same way.
"""
from __future__ import annotations

from buzzpy.numeric import f32_many
from buzzpy.swarm.state import swarm_state
from buzzpy.vm.native import expect_argc, expect_closure, expect_string, expect_table
from buzzpy.vm.values import Table, is_true

POSES = "poses"


def _poses(args) -> Table | None:
    poses = expect_table(args[0]).d.get(POSES)
    return poses if type(poses) is Table else None


def _entries(vm, args) -> list[tuple]:
    poses = _poses(args)
    return vm.table_items(poses) if poses is not None else []


def _result(vm, entries: dict | None) -> Table:
    """A neighbours-like table: the query methods plus ``poses`` when there is data."""
    t = vm.table_of_natives(QUERY_METHODS)
    if entries is not None:
        vm.strings.register(POSES)
        t.d[POSES] = Table(entries)
    return t


def neighbors_get(vm, args):
    expect_argc(args, 1)
    poses = _poses(args)
    return poses.d.get(args[1]) if poses is not None else None


def neighbors_count(vm, args):
    expect_argc(args, 0)
    poses = _poses(args)
    return len(poses.d) if poses is not None else 0


def neighbors_foreach(vm, args):
    expect_argc(args, 1)
    f = expect_closure(args[1])
    call = vm.caller(f)
    for rid, data in _entries(vm, args):
        call([rid, data])
    return None


def neighbors_map(vm, args):
    expect_argc(args, 1)
    f = expect_closure(args[1])
    if _poses(args) is None:
        return _result(vm, None)
    call = vm.caller(f)
    return _result(vm, {rid: call([rid, data]) for rid, data in _entries(vm, args)})


def neighbors_filter(vm, args):
    expect_argc(args, 1)
    f = expect_closure(args[1])
    if _poses(args) is None:
        return _result(vm, None)
    call = vm.caller(f)
    return _result(vm, {rid: data for rid, data in _entries(vm, args) if is_true(call([rid, data]))})


def neighbors_reduce(vm, args):
    expect_argc(args, 2)
    f = expect_closure(args[1])
    acc = args[2]
    call = vm.caller(f)
    for rid, data in _entries(vm, args):
        acc = call([rid, data, acc])
    return acc


def neighbors_kin(vm, args):
    """Neighbours in the innermost executing swarm; all of them outside ``swarm.exec``."""
    expect_argc(args, 0)
    if _poses(args) is None:
        return _result(vm, None)
    if not vm.swarmstack:
        return _result(vm, dict(_entries(vm, args)))
    sid, state = vm.swarmstack[-1], swarm_state(vm)
    return _result(vm, {rid: d for rid, d in _entries(vm, args) if state.robot_in(rid, sid)})


def neighbors_nonkin(vm, args):
    """Neighbours not in the innermost executing swarm; none outside ``swarm.exec``."""
    expect_argc(args, 0)
    if not vm.swarmstack or _poses(args) is None:
        return _result(vm, None)
    sid, state = vm.swarmstack[-1], swarm_state(vm)
    return _result(vm, {rid: d for rid, d in _entries(vm, args) if not state.robot_in(rid, sid)})


def neighbors_broadcast(vm, args):
    expect_argc(args, 2)
    topic = expect_string(args[1])
    swarm_state(vm).out.broadcast(topic, args[2])
    return None


def neighbors_listen(vm, args):
    expect_argc(args, 2)
    topic = expect_string(args[1])
    swarm_state(vm).listeners[topic] = expect_closure(args[2])
    return None


def neighbors_ignore(vm, args):
    expect_argc(args, 1)
    swarm_state(vm).listeners.pop(expect_string(args[1]), None)
    return None


QUERY_METHODS = [("get", neighbors_get), ("filter", neighbors_filter), ("kin", neighbors_kin),
                 ("nonkin", neighbors_nonkin), ("foreach", neighbors_foreach), ("map", neighbors_map),
                 ("reduce", neighbors_reduce), ("count", neighbors_count)]
BROADCAST_METHODS = [("broadcast", neighbors_broadcast), ("listen", neighbors_listen),
                     ("ignore", neighbors_ignore)]


def install(vm) -> None:
    table = vm.table_of_natives(QUERY_METHODS + BROADCAST_METHODS)
    vm.strings.register("neighbors")
    vm.globals["neighbors"] = table


def set_neighbors(vm, neighbours: dict[int, tuple[float, float, float]]) -> None:
    """Host side: replace ``neighbors.poses`` with this step's neighbours
    (robot id -> (distance, azimuth, elevation))."""
    table = vm.globals.get("neighbors")
    if type(table) is not Table:
        return
    if "neighbour_keys" not in vm.extensions:  # registered on first use, as the reference does
        vm.extensions["neighbour_keys"] = True
        for name in (POSES, "distance", "azimuth", "elevation"):
            vm.strings.register(name)
    flat = iter(f32_many([v for triple in neighbours.values() for v in triple]))
    table.d[POSES] = Table({rid: Table({"distance": distance, "azimuth": azimuth, "elevation": elevation})
                            for rid, distance, azimuth, elevation in zip(neighbours, flat, flat, flat)})
