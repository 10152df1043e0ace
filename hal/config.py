"""A robot's configuration: ``robot.toml``, overridden by ``buzzpy robot`` flags.

```toml
id = 3
swarm = "buzz"            # Zenoh key space: robots of one swarm hear each other
kind = "worker"           # worker or guide: the devices it carries, as in the simulator
rate_hz = 10              # control steps per second
budget_bytes = 500        # bytes per packet
range_m = 10.0            # neighbours farther than this are not heard
max_speed_mps = 0.75

[zenoh]                   # leave out for one machine over loopback
seed = "tcp/127.0.0.1:17447"   # with no listen/connect: every robot connects here, the first listens
listen = ["tcp/0.0.0.0:7447"]
connect = ["tcp/192.168.1.10:7447"]
multicast = false
gossip = true
extra = { "transport/link/tls/root_ca_certificate" = "ca.pem" }   # any other Zenoh setting

[security]
key = "a shared secret"   # or key_file = "swarm.key": packets are signed and checked
accepted_ids = [0, 1, 2, 3]

[base]
port = "/dev/ttyUSB0"     # the serial base, or "none" (no wheels, no rangers: a bench test)
baudrate = 115200
timeout_s = 0.5

[neighbours]
source = "poses"          # poses (published on buzz/SWARM/pose/RID) or detections (a tag detector)
pose = "odometry"         # how this robot's own pose is known: odometry, fixed, or positioning
start = [0.0, 0.0, 0.0]   # x m, y m, yaw rad: the fixed pose, or where odometry starts

[mission]                 # what scripts/mission.bzz's natives are told
n_guides = 1
n_workers = 3
home = [7.5, 7.5]
arena_size_m = 15.0

[params]                  # globals for the script
strategy = "hierarchical"
```
"""
from __future__ import annotations

import tomllib
from dataclasses import dataclass, field, fields, replace


TABLE_KEYS = {"zenoh": {"listen", "connect", "multicast", "gossip", "seed", "extra"},
              "security": {"key", "key_file", "accepted_ids"},
              "base": {"port", "baudrate", "timeout_s"},
              "neighbours": {"source", "pose", "start"},
              "mission": {"n_guides", "n_workers", "n_targets", "home", "arena_size_m", "seed"}}


class ConfigError(ValueError):
    """A configuration that does not make sense; the message says which setting."""


@dataclass(frozen=True)
class RobotConfig:
    id: int = 0
    swarm: str = "buzz"
    kind: str = "worker"
    rate_hz: float = 10.0
    budget_bytes: int = 500
    range_m: float = 10.0
    max_speed_mps: float = 0.75
    zenoh: dict = field(default_factory=dict)
    security: dict = field(default_factory=dict)
    base: dict = field(default_factory=dict)
    neighbours: dict = field(default_factory=dict)
    mission: dict = field(default_factory=dict)
    params: dict = field(default_factory=dict)

    @classmethod
    def load(cls, path: str | None, **overrides) -> "RobotConfig":
        data: dict = {}
        if path:
            try:
                with open(path, "rb") as f:
                    data = tomllib.load(f)
            except OSError as err:
                raise ConfigError(f"cannot read '{path}': {err.strerror}") from None
            except tomllib.TOMLDecodeError as err:
                raise ConfigError(f"{path}: {err}") from None
        known = {f.name for f in fields(cls)}
        unknown = set(data) - known
        if unknown:
            raise ConfigError(f"unknown settings: {', '.join(sorted(unknown))}")
        config = cls(**data)
        return replace(config, **{k: v for k, v in overrides.items() if v is not None}).checked()

    def checked(self) -> "RobotConfig":
        problems = []
        for table, allowed in TABLE_KEYS.items():
            unknown = set(getattr(self, table)) - allowed
            if unknown:
                problems.append(f"unknown [{table}] settings: {', '.join(sorted(unknown))}")
        if self.kind not in ("worker", "guide"):
            problems.append(f"kind must be worker or guide, not {self.kind!r}")
        if self.rate_hz <= 0:
            problems.append("rate_hz must be positive")
        if self.budget_bytes < 8:
            problems.append("budget_bytes must be at least 8")
        if self.neighbours.get("source", "poses") not in ("poses", "detections"):
            problems.append("neighbours.source must be poses or detections")
        if self.neighbours.get("pose", "odometry") not in ("odometry", "fixed", "positioning"):
            problems.append("neighbours.pose must be odometry, fixed or positioning")
        start = self.neighbours.get("start", [0.0, 0.0, 0.0])
        if not (isinstance(start, (list, tuple)) and len(start) == 3):
            problems.append("neighbours.start must be [x, y, yaw]")
        if not self.swarm or "/" in self.swarm or "*" in self.swarm:
            problems.append("swarm must be a name without '/' or '*'")
        if problems:
            raise ConfigError("; ".join(problems))
        return self

    def key(self) -> bytes | None:
        """The swarm key, from ``security.key`` or ``security.key_file``; None: unsigned."""
        if "key_file" in self.security:
            try:
                with open(self.security["key_file"], "rb") as f:
                    return f.read().strip()
            except OSError as err:
                raise ConfigError(f"cannot read the key file: {err.strerror}") from None
        key = self.security.get("key")
        return key.encode() if isinstance(key, str) else None

    def accepted_ids(self) -> set[int] | None:
        ids = self.security.get("accepted_ids")
        return set(int(i) for i in ids) if ids is not None else None
