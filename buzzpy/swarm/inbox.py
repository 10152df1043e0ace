"""What a robot does with the messages it receives (REFERENCE §11-13, DECISIONS §3).

Messages are handled in arrival order (FIFO per sender). They may be shared
with other receivers, so a table inside one is copied before Buzz code gets it.
Broadcasts call the topic's listener; stigmergy PUTs and QUERYs follow the timestamp and conflict
rules; swarm lists, joins and leaves update what the robot knows of its
neighbours' memberships, which then age by one step.
"""
from __future__ import annotations

from typing import Any

from buzzpy.errors import BuzzRuntimeError
from buzzpy.swarm.messages import (BROADCAST, SWARM_JOIN, SWARM_LEAVE, SWARM_LIST, VSTIG_PUT, VSTIG_QUERY,
                                   Message, VstigEntryMessage, newer)
from buzzpy.stdlib.base import clone_value
from buzzpy.swarm.state import Entry, Membership, Stigmergy, SwarmState
from buzzpy.vm.values import Table


def process_messages(vm, state: SwarmState, messages: list[tuple[int, Message]]) -> None:
    for sender, msg in messages:
        state.counters.received[msg.kind] += 1
        kind = msg.kind
        if kind == BROADCAST:
            listener = state.listeners.get(msg.topic)
            if listener is not None:
                vm.call_closure(listener, [msg.topic, _own(msg.value), sender])
        elif kind == VSTIG_PUT:
            _on_put(vm, state, msg)
        elif kind == VSTIG_QUERY:
            _on_query(vm, state, msg)
        elif kind == SWARM_LIST:
            if msg.swarm_ids:
                state.members[sender] = Membership(set(msg.swarm_ids))
        elif kind == SWARM_JOIN:
            m = state.members.setdefault(sender, Membership(set()))
            m.swarm_ids.add(msg.swarm_id)
            m.age = 0
        elif kind == SWARM_LEAVE:
            m = state.members.get(sender)
            if m is not None:
                m.swarm_ids.discard(msg.swarm_id)
                m.age = 0
                if not m.swarm_ids:
                    del state.members[sender]
    state.age_members()


def _own(value: Any) -> Any:
    """A receiver's own copy of a (possibly shared) decoded value."""
    return clone_value(value) if type(value) is Table else value


def _requeue(state: SwarmState, kind: int, vstig_id: int, key: Any, entry: Entry) -> None:
    state.out.vstig(VstigEntryMessage(kind, vstig_id, key, entry.data, entry.timestamp, entry.robot))


def _on_put(vm, state: SwarmState, msg: VstigEntryMessage) -> None:
    store = state.stigmergies.get(msg.vstig_id)
    if store is None:
        return
    local = store.entries.get(msg.key)
    # most PUTs a robot hears are gossip of what it already holds: copy the value only when kept
    if local is None or newer(msg.timestamp, local.timestamp):
        remote = Entry(_own(msg.data), msg.timestamp, msg.robot)
        store.entries[msg.key] = remote
        _requeue(state, VSTIG_PUT, store.id, msg.key, remote)  # gossip the newer entry on
    elif local.timestamp == msg.timestamp and local.robot != msg.robot:
        _conflict(vm, state, store, msg.key, local, Entry(_own(msg.data), msg.timestamp, msg.robot))


def _on_query(vm, state: SwarmState, msg: VstigEntryMessage) -> None:
    remote = Entry(_own(msg.data), msg.timestamp, msg.robot)
    store = state.stigmergies.get(msg.vstig_id)
    if store is None:
        _requeue(state, VSTIG_QUERY, msg.vstig_id, msg.key, remote)
        return
    local = store.entries.get(msg.key)
    if local is None:
        if remote.data is None:
            _requeue(state, VSTIG_QUERY, store.id, msg.key, remote)
        else:
            store.entries[msg.key] = remote
            _requeue(state, VSTIG_PUT, store.id, msg.key, remote)
    elif newer(remote.timestamp, local.timestamp):
        store.entries[msg.key] = remote
        _requeue(state, VSTIG_PUT, store.id, msg.key, remote)
    elif newer(local.timestamp, remote.timestamp):
        _requeue(state, VSTIG_PUT, store.id, msg.key, local)
    elif local.robot != remote.robot:
        _conflict(vm, state, store, msg.key, local, remote)


def _entry_table(vm, entry: Entry) -> Table:
    for name in ("robot", "data", "timestamp"):
        vm.strings.register(name)
    t = Table({"robot": entry.robot, "timestamp": entry.timestamp})
    if entry.data is not None:
        t.d["data"] = entry.data
    return t


def _resolve(vm, store: Stigmergy, key: Any, local: Entry, remote: Entry) -> Entry | None:
    """The winning entry of a same-timestamp conflict, or None if the handler failed."""
    if store.onconflict is None:
        if (local.data is None) == (remote.data is None):
            winner = local if local.robot > remote.robot else remote
        else:
            winner = local if local.data is not None else remote
        return Entry(winner.data, local.timestamp, winner.robot)
    result = vm.call_closure(store.onconflict, [key, _entry_table(vm, local), _entry_table(vm, remote)])
    rid = vm.robot_id
    if type(result) is not Table or type(result.d.get("robot")) is not int:
        kind = "table without an integer robot" if type(result) is Table else type(result).__name__
        vm.warn(f"[WARNING] [ROBOT {rid}] virtual stigmergy onconflict(): Return value type is {kind}, "
                f"expected table")
        vm.warn(f"[WARNING] [ROBOT {rid}] Error resolving PUT conflict")
        return None
    return Entry(result.d.get("data"), local.timestamp, result.d["robot"])


def _conflict(vm, state: SwarmState, store: Stigmergy, key: Any, local: Entry, remote: Entry) -> None:
    winner = _resolve(vm, store, key, local, remote)
    if winner is None:
        return
    store.entries[key] = winner
    if winner.robot != vm.robot_id and local.robot == vm.robot_id and store.onconflictlost is not None:
        vm.call_closure(store.onconflictlost, [key, _entry_table(vm, local)])
    _requeue(state, VSTIG_PUT, store.id, key, winner)


__all__ = ["process_messages", "BuzzRuntimeError"]
