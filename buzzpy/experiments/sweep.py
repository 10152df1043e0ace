"""Sweep files: a base scenario, series of parameter grids, and seeds, expanded to runs.

```toml
name = "example"
seeds = 3                 # 3 seeds: 0, 1, 2; or a list [4, 7]; or {start = 10, count = 5}
wall_limit_s = 1800       # a run still going after this much wall time is recorded as failed

[base]                    # a scenario, exactly as `buzzpy run --scenario` reads one
script = "../scripts/mission.bzz"
time_limit_s = 12000

[[series]]
name = "egalitarian"
set = { "params.strategy" = "egalitarian", "robots.guides" = 0 }
grid = { "robots.workers" = [10, 16], "arena.size_m" = [15, 30], "arena.kind" = ["urban", "maze"] }
```

A series without ``grid`` is a single point; a series may have its own ``seeds``. Keys are paths into the scenario
(``arena.kind``, ``robots.workers``, ``params.strategy``, ``time_limit_s``);
nested TOML tables mean the same as dotted keys. Each run has an id computed
from its scenario as written (paths relative to the sweep file) and its seed,
so re-running a sweep, here or on another machine, finds the runs it has
already done, and editing the base scenario makes new ones.
"""
from __future__ import annotations

import copy
import hashlib
import itertools
import json
import os
from dataclasses import dataclass, field, replace

from buzzpy.sim.scenario import Scenario, ScenarioError, read_toml

DEFAULT_WALL_LIMIT_S = 3600.0


class SweepError(ValueError):
    """A sweep file that does not make sense; the message says where."""


@dataclass(frozen=True)
class Run:
    """One mission to run: which series and grid point it belongs to, and its scenario."""

    run_id: str
    series: str
    seed: int
    point: dict                 # the grid coordinates and fixed settings of the series, flat
    scenario: dict              # a full scenario (Scenario.from_dict input), seed applied

    def build(self) -> Scenario:
        return Scenario.from_dict(self.scenario)


@dataclass(frozen=True)
class Sweep:
    name: str
    runs: list[Run]
    wall_limit_s: float = DEFAULT_WALL_LIMIT_S
    source: str = ""
    series: list[str] = field(default_factory=list)


def flatten(table: dict, prefix: str = "") -> dict:
    """{"arena": {"size_m": 30}} -> {"arena.size_m": 30}."""
    flat = {}
    for key, value in table.items():
        path = f"{prefix}{key}"
        if isinstance(value, dict):
            flat.update(flatten(value, path + "."))
        else:
            flat[path] = value
    return flat


def assign(scenario: dict, path: str, value) -> None:
    """Set a dotted path in a nested scenario dict, making tables on the way."""
    *parents, last = path.split(".")
    node = scenario
    for name in parents:
        node = node.setdefault(name, {})
        if not isinstance(node, dict):
            raise SweepError(f"'{path}': '{name}' is not a table in the scenario")
    node[last] = value


def seeds_from(value) -> list[int]:
    if isinstance(value, bool):
        raise SweepError("seeds must be a count, a list or {start, count}")
    if isinstance(value, int):
        if value < 1:
            raise SweepError("seeds must be at least 1")
        return list(range(value))
    if isinstance(value, list) and all(isinstance(s, int) and not isinstance(s, bool) for s in value) and value:
        return list(value)
    if isinstance(value, dict) and set(value) == {"start", "count"}:
        return list(range(int(value["start"]), int(value["start"]) + int(value["count"])))
    raise SweepError("seeds must be a count, a non-empty list of integers, or {start = A, count = N}")


def run_id(scenario: dict) -> str:
    canonical = json.dumps(scenario, sort_keys=True, separators=(",", ":"), default=list)
    return hashlib.sha1(canonical.encode()).hexdigest()[:16]


def _series_points(series: dict, index: int) -> tuple[str, list[dict]]:
    unknown = set(series) - {"name", "set", "grid", "seeds"}
    if unknown:
        raise SweepError(f"series {index + 1}: unknown keys {', '.join(sorted(unknown))}")
    name = series.get("name", f"series{index + 1}")
    fixed = flatten(series.get("set", {}))
    grid = flatten(series.get("grid", {}))
    for key, values in grid.items():
        if not isinstance(values, list) or not values:
            raise SweepError(f"series '{name}': grid '{key}' must be a non-empty list")
    keys = sorted(grid)
    points = [{**fixed, **dict(zip(keys, combo))} for combo in itertools.product(*(grid[k] for k in keys))]
    return name, points


def expand(data: dict, base_dir: str = ".") -> Sweep:
    """Every (series, grid point, seed) as a Run; each scenario is checked now, not mid-sweep."""
    unknown = set(data) - {"name", "seeds", "wall_limit_s", "base", "series"}
    if unknown:
        raise SweepError(f"unknown sweep settings: {', '.join(sorted(unknown))}")
    base = data.get("base", {})
    if not isinstance(base, dict):
        raise SweepError("[base] must be a table (a scenario)")
    series_list = data.get("series") or [{"name": "base"}]
    seeds = seeds_from(data.get("seeds", 1))
    runs: list[Run] = []
    seen: set[str] = set()
    names = []
    for index, series in enumerate(series_list):
        name, points = _series_points(series, index)
        names.append(name)
        for point in points:
            for seed in seeds_from(series["seeds"]) if "seeds" in series else seeds:
                scenario = copy.deepcopy(base)
                for key, value in point.items():
                    assign(scenario, key, value)
                scenario["seed"] = seed
                scenario.setdefault("arena", {})["seed"] = seed
                try:
                    checked = Scenario.from_dict(scenario, base_dir)
                except (ScenarioError, TypeError, ValueError) as err:
                    raise SweepError(f"series '{name}', {point}: {err}") from None
                rid = run_id(scenario)
                if rid in seen:      # the same run reached twice (overlapping series): do it once
                    continue
                seen.add(rid)
                runs.append(Run(rid, name, seed, point, _as_input(checked.to_dict())))
    return Sweep(data.get("name", "sweep"), runs, float(data.get("wall_limit_s", DEFAULT_WALL_LIMIT_S)),
                 series=names)


def select(sweep: Sweep, only: list[str]) -> Sweep:
    """The runs whose series, seed and grid point match every ``KEY=VALUE`` of ``only``
    (``series=hierarchical-30``, ``arena.kind=street``, ``robots.guides=2``). Run ids do not
    change, so part of a sweep can be run into its results file and the rest later."""
    runs = sweep.runs
    keys = {"series", "seed"}.union(*(r.point for r in sweep.runs))
    for item in only:
        key, sep, wanted = item.partition("=")
        key, wanted = key.strip(), wanted.strip()
        if not sep or not key:
            raise SweepError(f"--only '{item}': expected KEY=VALUE, e.g. arena.kind=street")
        if key not in keys:
            raise SweepError(f"--only '{item}': no series sets '{key}' (known: {', '.join(sorted(keys))})")
        runs = [r for r in runs if _matches(_field(r, key), wanted)]
    if not runs:
        raise SweepError(f"no run of sweep '{sweep.name}' matches {' '.join(only)}")
    return replace(sweep, runs=runs, series=[n for n in sweep.series if any(r.series == n for r in runs)])


def _field(run: Run, key: str):
    if key == "series":
        return run.series
    if key == "seed":
        return run.seed
    return run.point.get(key)


def _matches(value, wanted: str) -> bool:
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        try:
            return float(wanted) == float(value)
        except ValueError:
            return False
    return str(value) == wanted


def _as_input(resolved: dict) -> dict:
    """Scenario.to_dict() output turned back into from_dict() input."""
    d = dict(resolved)
    d["robots"] = {"guides": d.pop("guides"), "workers": d.pop("workers")}
    arena = dict(d["arena"])
    arena = {**{k: v for k, v in arena.items() if k != "options"}, **arena.get("options", {})}
    d["arena"] = {k: v for k, v in arena.items() if v is not None}
    return d


def load(path: str) -> Sweep:
    sweep = expand(read_toml(path, "sweep", SweepError), os.path.dirname(os.path.abspath(path)))
    return Sweep(sweep.name, sweep.runs, sweep.wall_limit_s, source=path, series=sweep.series)
