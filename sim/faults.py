"""Faults injected into a simulated run: robots that die, go mute or deaf, get stuck, or whose
script stops, at a chosen time.

```toml
[[faults]]
robot = 3          # robot id
at_s = 200.0       # simulated seconds
kind = "kill"      # kill: powered off (no VM, no radio, the body stays where it is)
                   # mute: its radio sends nothing;  deaf: it hears nothing
                   # stuck: its wheels stop (the script runs on);  vm_error: its script stops
```

or ``--fault ID:KIND@SECONDS`` (repeatable). The world applies each fault at the first step
at or after its time (``FaultInjector``, a world hook) and the run record lists them with the
time they took effect.
"""
from __future__ import annotations

from buzzpy.errors import BuzzRuntimeError
from buzzpy.faults import KINDS, Fault  # noqa: F401 (the scenario's faults, defined beside the harness)


class FaultInjector:
    """Applies a scenario's faults as their time comes (a hook run before the robots' steps)."""

    def __init__(self, faults: list[Fault], robot_ids: set[int]):
        missing = sorted({f.robot for f in faults} - robot_ids)
        if missing:
            raise ValueError(f"faults name robots that do not exist: {', '.join(map(str, missing))}")
        self.pending = sorted(faults, key=lambda f: f.at_s)
        self.applied: list[dict] = []

    def before_control(self, world) -> None:
        while self.pending and self.pending[0].at_s <= world.time_s + 1e-9:
            fault = self.pending.pop(0)
            r = next(r for r in world.robots if r.rid == fault.robot)
            apply(r, fault.kind)
            self.applied.append({"robot": fault.robot, "kind": fault.kind, "at_s": fault.at_s,
                                 "applied_s": round(world.time_s, 3)})
            world.log(world.time_s, r.rid, f"fault: {fault.kind}")


def apply(r, kind: str) -> None:
    """Put one fault on a simulated robot (``sim.world.SimRobot``)."""
    if kind == "kill":
        r.powered = False
        r.wheels.halt()
    elif kind == "mute":
        r.mute = True
    elif kind == "deaf":
        r.deaf = True
    elif kind == "stuck":
        r.wheels.halt()
    elif kind == "vm_error":
        r.robot.error = BuzzRuntimeError("fault", "the script was stopped (injected fault)")
        r.wheels.halt()
