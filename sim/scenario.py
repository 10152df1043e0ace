"""Scenario: everything that defines one simulation run, from a TOML file or flags.

```toml
script = "scripts/mission.bzz"
seed = 3
time_limit_s = 600
step_hz = 10

[arena]
kind = "urban"        # urban, maze, forest, empty, street, mazes, or a MovingAI .map file
size_m = 30           # 15, 30, 60 or 120
targets = 1

[robots]
guides = 2
workers = 10

[params]              # passed to the script as globals
strategy = "hierarchical"
```
"""
from __future__ import annotations

import os
import tomllib
from dataclasses import asdict, dataclass, field, replace

from buzzpy.sim.arenas import ArenaSpec

DEFAULT_TIME_LIMIT_S = 3.33 * 3600


class ScenarioError(ValueError):
    """A scenario file or flag that does not make sense; the message says which."""


@dataclass(frozen=True)
class Scenario:
    script: str = ""
    arena: ArenaSpec = field(default_factory=ArenaSpec)
    guides: int = 0
    workers: int = 10
    params: dict = field(default_factory=dict)
    seed: int = 0
    step_hz: float = 10.0
    time_limit_s: float = DEFAULT_TIME_LIMIT_S
    comm_range_m: float = 10.0
    comm_loss: float = 0.0
    latency_steps: int = 1                      # steps from sending a packet to hearing it
    line_of_sight: bool = False
    budget_bytes: int = 500
    max_speed_mps: float = 0.75
    # how far a robot detects the radiation source; the paper's Fig. A4 doubles the workers'
    guide_sensing_m: float = 5.0
    worker_sensing_m: float = 5.0
    substeps: int = 5
    mission: bool | None = None                 # the cleanup mission's natives and criteria; None: if the script uses them
    placement: str = "home"                     # "home": packed around home; "random": anywhere reachable
    lidar_hz: float = 5.0                       # guides' scan rate (the last scan is kept between scans)
    noise: dict = field(default_factory=dict)   # proximity_m, ultrasound_m, beacon_db, lidar_m, pose_m
    faults: tuple = ()                          # sim/faults.py: Fault(robot, at_s, kind), [[faults]] in TOML

    def __post_init__(self) -> None:
        # faults arrive as TOML tables or Fault objects: always Fault objects from here on
        from buzzpy.faults import Fault
        try:
            faults = tuple(Fault.from_dict(f) if isinstance(f, dict) else f.checked() for f in self.faults)
        except ValueError as err:
            raise ScenarioError(str(err)) from None
        object.__setattr__(self, "faults", faults)

    @property
    def dt_s(self) -> float:
        return 1.0 / self.step_hz

    def validated(self) -> "Scenario":
        problems = []
        if self.guides < 0 or self.workers < 0 or self.guides + self.workers == 0:
            problems.append("there must be at least one robot (guides + workers)")
        if self.step_hz <= 0:
            problems.append("step_hz must be positive")
        if self.time_limit_s <= 0:
            problems.append("time_limit_s must be positive")
        if not 0 <= self.comm_loss <= 1:
            problems.append("comm_loss must be between 0 and 1")
        if self.budget_bytes < 8:
            problems.append("budget_bytes must be at least 8")
        if self.max_speed_mps <= 0:
            problems.append("max_speed_mps must be positive")
        if self.guide_sensing_m <= 0 or self.worker_sensing_m <= 0:
            problems.append("guide_sensing_m and worker_sensing_m must be positive")
        if self.placement not in ("home", "random"):
            problems.append("placement must be 'home' or 'random'")
        if self.latency_steps < 1:
            problems.append("latency_steps must be at least 1")
        robots = self.guides + self.workers
        problems += [f"fault on robot {f.robot}, but the robots are 0..{robots - 1}" for f in self.faults
                     if not 0 <= f.robot < robots]
        if problems:
            raise ScenarioError("; ".join(problems))
        return self

    def to_dict(self) -> dict:
        d = asdict(self)
        d["arena"] = asdict(self.arena)
        d["faults"] = [asdict(f) for f in self.faults]
        return d

    @classmethod
    def from_dict(cls, data: dict, base_dir: str = ".") -> "Scenario":
        data = dict(data)
        known = set(cls.__dataclass_fields__)
        arena = data.pop("arena", {}) or {}
        robots = data.pop("robots", {}) or {}
        unknown = (set(data) - known) | (set(robots) - {"guides", "workers"})
        if unknown:
            raise ScenarioError(f"unknown scenario settings: {', '.join(sorted(unknown))}")
        if not isinstance(arena, dict):
            raise ScenarioError("[arena] must be a table")
        arena_fields = set(ArenaSpec.__dataclass_fields__)
        options = {k: v for k, v in arena.items() if k not in arena_fields}
        spec_args = {k: v for k, v in arena.items() if k in arena_fields}
        if "target_angles_deg" in spec_args and spec_args["target_angles_deg"] is not None:
            spec_args["target_angles_deg"] = tuple(spec_args["target_angles_deg"])
        if "home" in spec_args and spec_args["home"] is not None:
            spec_args["home"] = tuple(spec_args["home"])
        kind = spec_args.get("kind", "urban")
        if kind.endswith((".map", ".map.gz")) and not os.path.isabs(kind):
            spec_args["kind"] = os.path.normpath(os.path.join(base_dir, kind))
        spec = ArenaSpec(**spec_args, options={**spec_args.get("options", {}), **options})
        if "script" in data and data["script"] and not os.path.isabs(data["script"]):
            data["script"] = os.path.normpath(os.path.join(base_dir, data["script"]))
        try:
            return cls(arena=spec, **robots, **data).validated()
        except TypeError as err:
            raise ScenarioError(str(err)) from None

    @classmethod
    def from_toml(cls, path: str) -> "Scenario":
        return cls.from_dict(read_toml(path, "scenario", ScenarioError), os.path.dirname(path) or ".")

    def with_changes(self, **changes) -> "Scenario":
        arena_changes = {k[6:]: changes.pop(k) for k in list(changes) if k.startswith("arena_")}
        arena = replace(self.arena, **arena_changes) if arena_changes else self.arena
        return replace(self, arena=arena, **changes).validated()


def read_toml(path: str, what: str, error: type[Exception]) -> dict:
    """A TOML file's tables, or ``error`` saying which file and why it could not be read."""
    try:
        with open(path, "rb") as f:
            return tomllib.load(f)
    except OSError as err:
        raise error(f"cannot read {what} '{path}': {err.strerror}") from None
    except tomllib.TOMLDecodeError as err:
        raise error(f"{path}: {err}") from None
