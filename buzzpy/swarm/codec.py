"""msgpack encoding of Buzz values and messages (DECISIONS §3).

A message is a msgpack array whose first item is its type (REFERENCE §13.1):

    [0, topic, value]                      broadcast
    [1, [swarm ids]]                       swarm list
    [2 | 3, vstig id, key, data, ts, rid]  stigmergy put | query
    [4 | 5, swarm id]                      swarm join | leave

Values: nil, int, float (always float32), string, table (a map in the sender's
iteration order), and closures without captured variables (ext type 1 holding
``[is_buzz_function, address or native id]``, meaningful because every robot
runs the same bytecode). Decoding validates everything and raises PacketError.
"""
from __future__ import annotations

from typing import Any

import msgpack

from buzzpy.errors import PacketError
from buzzpy.swarm.messages import (BROADCAST, SWARM_JOIN, SWARM_LEAVE, SWARM_LIST, VSTIG_PUT, VSTIG_QUERY,
                                   Broadcast, Message, SwarmJoin, SwarmLeave, SwarmList, VstigEntryMessage)
from buzzpy.vm.values import Closure, NativeClosure, Table

CLOSURE_EXT = 1
MAX_DEPTH = 16
INT32 = (-2**31, 2**31 - 1)
U16 = (0, 0xFFFF)
UNPACK_LIMITS = dict(max_str_len=4096, max_bin_len=4096, max_array_len=1024, max_map_len=1024,
                     max_ext_len=64)


class Unserializable(PacketError):
    """A value that cannot travel (a closure with captured variables, userdata, a cycle)."""


# ---------------------------------------------------------------- encoding
def to_wire(vm, value: Any, depth: int = 0) -> Any:
    """A Buzz value as a msgpack-ready Python object."""
    t = type(value)
    if value is None or t is int or t is float or t is str:
        return value
    if depth > MAX_DEPTH:
        raise Unserializable("table nested too deeply (or containing itself)")
    if t is Table:
        return _table_to_wire(vm, value, depth)
    if t is Closure and len(value.actrec) == 1:
        return msgpack.ExtType(CLOSURE_EXT, msgpack.packb([1, value.addr]))
    if t is NativeClosure and len(value.actrec) == 1:
        return msgpack.ExtType(CLOSURE_EXT, msgpack.packb([0, value.fid]))
    raise Unserializable(f"a {'closure with captured variables' if t is Closure else t.__name__} cannot be sent")


def _table_to_wire(vm, table: Table, depth: int) -> dict:
    d = table.d
    ids = vm.strings.ids
    try:  # all keys known strings (records such as {.id = id, .t = t}): their bucket is id % 10
        keys = sorted(d, key=lambda k: ids[k] % 10)
    except KeyError:  # numbers, or a string without an id yet (which gets one here)
        keys = table.keys_in_order(vm.strings.id_of)
    out = {}
    for k in keys:
        v = d[k]
        tv = type(v)
        out[k] = v if (tv is int or tv is float or tv is str) else to_wire(vm, v, depth + 1)
    return out


def message_to_wire(vm, msg: Message) -> list:
    kind = msg.kind
    if kind == BROADCAST:
        return [kind, msg.topic, to_wire(vm, msg.value)]
    if kind == SWARM_LIST:
        return [kind, list(msg.swarm_ids)]
    if kind in (VSTIG_PUT, VSTIG_QUERY):
        return [kind, msg.vstig_id, to_wire(vm, msg.key), to_wire(vm, msg.data), msg.timestamp, msg.robot]
    return [kind, msg.swarm_id]


def encode_message(vm, msg: Message) -> bytes:
    packer = vm.extensions.get("msgpack_packer")
    if packer is None:  # one per VM: building a Packer costs more than packing a small message
        packer = vm.extensions["msgpack_packer"] = msgpack.Packer(use_single_float=True)
    return packer.pack(message_to_wire(vm, msg))


# ---------------------------------------------------------------- decoding
def _ext_hook(code: int, data: bytes):
    if code != CLOSURE_EXT:
        raise PacketError(f"unknown ext type {code}")
    return ("closure", data)


def unpacker() -> msgpack.Unpacker:
    return msgpack.Unpacker(raw=False, strict_map_key=False, use_list=True, ext_hook=_ext_hook,
                            **UNPACK_LIMITS)


def _int_in(v: Any, bounds: tuple[int, int], what: str) -> int:
    if type(v) is not int or not bounds[0] <= v <= bounds[1]:
        raise PacketError(f"bad {what}: {v!r}")
    return v


class Decoding:
    """Decoding context: the receiving VM (closures refer to its program) and whether
    anything specific to that VM was decoded, which makes the result unshareable."""

    __slots__ = ("vm", "vm_specific")

    def __init__(self, vm):
        self.vm = vm
        self.vm_specific = False


def from_wire(ctx: Decoding, obj: Any, depth: int = 0) -> Any:
    """A decoded msgpack object as a Buzz value, checking every part."""
    t = type(obj)
    if obj is None or t is str or t is float:
        return obj
    if t is int:
        return _int_in(obj, INT32, "integer")
    if depth > MAX_DEPTH:
        raise PacketError("value nested too deeply")
    if t is dict:
        table = Table()
        for k, v in obj.items():
            key = from_wire(ctx, k, depth + 1)
            if type(key) not in (int, float, str):
                raise PacketError(f"bad table key {k!r}")
            value = from_wire(ctx, v, depth + 1)
            if value is not None:
                table.d[key] = value
        return table
    if t is tuple and len(obj) == 2 and obj[0] == "closure":
        ctx.vm_specific = True
        return _closure(ctx.vm, obj[1])
    if t is msgpack.ExtType and obj.code == CLOSURE_EXT:
        ctx.vm_specific = True
        return _closure(ctx.vm, obj.data)
    raise PacketError(f"a {t.__name__} is not a Buzz value")


def _closure(vm, data: bytes):
    try:
        is_buzz, ref = msgpack.unpackb(data, raw=False)
    except (ValueError, TypeError, msgpack.UnpackException) as err:
        raise PacketError(f"bad closure: {err}") from None
    ref = _int_in(ref, (0, 2**32 - 1), "closure reference")
    if is_buzz == 1:
        if vm.decoded is None or ref not in vm.decoded.index_of:
            raise PacketError(f"closure address {ref} is not in this robot's program")
        return Closure(ref, [None])
    if is_buzz == 0 and ref < len(vm.natives):
        return vm.native_closure(ref)
    raise PacketError("bad closure")


_SCALARS = (type(None), str, float)


def _value(ctx: Decoding, obj: Any) -> Any:
    t = type(obj)
    if t in _SCALARS or (t is int and -2147483648 <= obj <= 2147483647):
        return obj  # the common case, without a call
    return from_wire(ctx, obj)


def _u16(v: Any, what: str) -> int:
    if type(v) is int and 0 <= v <= 0xFFFF:
        return v
    raise PacketError(f"bad {what}: {v!r}")


def message_from_wire(ctx: Decoding, obj: Any) -> Message:
    if type(obj) is not list or not obj:
        raise PacketError("a message must be a non-empty array")
    kind = obj[0]
    n = len(obj)
    if (kind == VSTIG_PUT or kind == VSTIG_QUERY) and n == 6:
        key = _value(ctx, obj[2])
        if type(key) not in (int, float, str):
            raise PacketError("bad stigmergy key")
        return VstigEntryMessage(kind, _u16(obj[1], "stigmergy id"), key, _value(ctx, obj[3]),
                                 _u16(obj[4], "timestamp"), _u16(obj[5], "robot id"))
    if kind == BROADCAST and n == 3:
        if type(obj[1]) is not str:
            raise PacketError("broadcast topic must be a string")
        return Broadcast(obj[1], _value(ctx, obj[2]))
    if kind == SWARM_LIST and n == 2 and type(obj[1]) is list:
        return SwarmList([_u16(s, "swarm id") for s in obj[1]])
    if (kind == SWARM_JOIN or kind == SWARM_LEAVE) and n == 2:
        sid = _u16(obj[1], "swarm id")
        return SwarmJoin(sid) if kind == SWARM_JOIN else SwarmLeave(sid)
    raise PacketError(f"unknown or malformed message of type {kind!r}")
