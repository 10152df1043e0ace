"""A fault: robot ``robot`` loses something at ``at_s`` seconds. Every host with a notion of
time takes them (the simulator: ``sim/faults.py``; the harness, at 10 steps a second).

kill: powered off (no script, no radio, the body stays); mute: its radio sends nothing;
deaf: it hears nothing; stuck: its wheels stop (the script runs on); vm_error: its script stops.
"""
from __future__ import annotations

import re
from dataclasses import dataclass

KINDS = ("kill", "mute", "deaf", "stuck", "vm_error")


@dataclass(frozen=True)
class Fault:
    robot: int
    at_s: float
    kind: str

    def checked(self) -> "Fault":
        if self.kind not in KINDS:
            raise ValueError(f"unknown fault kind {self.kind!r}; choose one of {', '.join(KINDS)}")
        if self.at_s < 0:
            raise ValueError("a fault's at_s must not be negative")
        return self

    @classmethod
    def parse(cls, text: str) -> "Fault":
        """``ID:KIND@SECONDS``, as ``--fault`` takes it."""
        m = re.fullmatch(r"\s*(\d+)\s*:\s*([a-z_]+)\s*@\s*([0-9.]+)\s*", text)
        if not m:
            raise ValueError(f"--fault wants ID:KIND@SECONDS (e.g. 3:kill@200), not {text!r}")
        return cls(int(m.group(1)), float(m.group(3)), m.group(2)).checked()

    @classmethod
    def from_dict(cls, data: dict) -> "Fault":
        unknown = set(data) - {"robot", "at_s", "kind"}
        if unknown:
            raise ValueError(f"unknown fault settings: {', '.join(sorted(unknown))}")
        try:
            return cls(int(data["robot"]), float(data["at_s"]), str(data["kind"])).checked()
        except KeyError as missing:
            raise ValueError(f"a fault needs robot, at_s and kind (missing {missing})") from None
