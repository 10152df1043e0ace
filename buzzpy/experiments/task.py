"""One sweep run as a task: scenario in, one flat results row out, never an exception.

This is the function the sweep ships to worker processes (local or on a
cluster), so it imports only buzzpy and takes only plain data plus the
compiled program: workers need buzzpy installed, not the sweep's files.
"""
from __future__ import annotations

import socket
import traceback

from buzzpy import provenance
from buzzpy.bytecode.program import Program
from buzzpy.sim.metrics import normalised_time
from buzzpy.sim.scenario import Scenario

ROW_STATUSES = ("success", "failure", "completed", "error")


def point_columns(run) -> dict:
    """What identifies a run in an analysis: series, strategy, arena, robots, seed."""
    s = run.scenario
    robots = s.get("robots", {})
    arena = s.get("arena", {})
    return {"run_id": run.run_id, "series": run.series, "seed": int(run.seed),
            "strategy": str(s.get("params", {}).get("strategy", "")),
            "arena_kind": str(arena.get("kind", "urban")), "size_m": float(arena.get("size_m", 30)),
            "targets": int(arena.get("targets", 1)),
            "guides": int(robots.get("guides", 0)), "workers": int(robots.get("workers", 0)),
            "time_limit_s": float(s.get("time_limit_s", 0.0)),
            "worker_sensing_m": float(s.get("worker_sensing_m", Scenario.worker_sensing_m)),
            "point": dict(run.point)}


def row_from_record(run, record: dict, program: Program | None = None) -> dict:
    """A run record (``run_scenario``'s JSON) flattened to one results row."""
    m = record.get("metrics", {})
    outcome = record["outcome"]
    timed_out = outcome["reason"].startswith("wall time limit")
    status = "error" if timed_out else outcome["status"]
    time_s = float(record["sim_time_s"])
    return {**point_columns(run),
            "status": status, "reason": outcome["reason"], "success": status == "success",
            "error": outcome["reason"] if timed_out else None,
            "mission_time_s": time_s, "normalised_time": normalised_time(time_s),
            "first_detection_s": _float_or_none(m.get("first_detection_s")),
            "explored_area": _float_or_none(m.get("explored_area")),
            "explored_area_fine": _float_or_none(m.get("explored_area_fine")),
            "coverage_window_s": _float_or_none(m.get("coverage_window_s")),
            "coverage_increments": [float(v) for v in m.get("coverage_increments", [])],
            "mean_neighbour_distance_m": _float_or_none(m.get("mean_neighbour_distance_m")),
            "mean_neighbour_count": _float_or_none(m.get("mean_neighbour_count")),
            "robot_cost": int(m.get("robot_cost", sum(r["cost"] for r in record["robots"]))),
            "target_done_s": {str(k): float(v) for k, v in (m.get("target_done_s") or {}).items()},
            "target_found_s": {str(k): float(v) for k, v in (m.get("target_found_s") or {}).items()},
            "workers_at_targets": [int(v) for v in m.get("workers_at_targets", [])],
            "target_way_m": _mean_way(m.get("target_way_m")),
            "estimate_error_m": _float_or_none(m.get("estimate_error_m")),
            "first_in_state_s": {str(k): float(v) for k, v in (m.get("first_in_state_s") or {}).items()},
            "bytes_sent": int(record["traffic"]["bytes_sent"]),
            "robot_errors": sum(1 for r in record["robots"] if r["error"]),
            "wall_time_s": float(record["wall_time_s"]), "host": socket.gethostname(),
            **provenance.describe(program)}


def _mean_way(ways: list | None) -> float | None:
    """One number per run for the shortest ways from home to the targets: their mean (a
    single target's way, in the paper's main series); None when no target can be reached."""
    found = [float(w) for w in ways or () if w is not None]
    return sum(found) / len(found) if found else None


def error_row(run, message: str, program: Program | None = None) -> dict:
    """The row of a run that could not finish: kept, so the sweep knows it was tried."""
    return {**point_columns(run), "status": "error", "reason": "error", "success": False, "error": message,
            "mission_time_s": None, "normalised_time": None, "first_detection_s": None, "explored_area": None,
            "explored_area_fine": None, "coverage_window_s": None, "coverage_increments": [], "mean_neighbour_distance_m": None,
            "mean_neighbour_count": None, "robot_cost": None, "target_done_s": {}, "target_found_s": {}, "workers_at_targets": [],
            "target_way_m": None, "estimate_error_m": None, "first_in_state_s": {},
            "bytes_sent": None, "robot_errors": None, "wall_time_s": None, "host": socket.gethostname(),
            **provenance.describe(program)}


def run_task(run, program: Program, wall_limit_s: float | None = None) -> dict:
    """Run one mission; whatever goes wrong becomes an error row with the reason."""
    from buzzpy.sim.runner import run_scenario
    try:
        record = run_scenario(run.build(), program, log=lambda *_: None, wall_limit_s=wall_limit_s)
        return row_from_record(run, record, program)
    except Exception as err:  # noqa: BLE001 - a sweep records a broken run and goes on
        last = traceback.extract_tb(err.__traceback__)[-1] if err.__traceback__ else None
        where = f" (at {last.filename.rsplit('/', 1)[-1]}:{last.lineno})" if last else ""
        return error_row(run, f"{type(err).__name__}: {err}{where}", program)


def _float_or_none(value) -> float | None:
    return None if value is None else float(value)


def describe(row: dict) -> str:
    """One line for the progress log."""
    what = f"{row['series']} {row['arena_kind']}-{row['size_m']:g}m G{row['guides']} W{row['workers']} seed {row['seed']}"
    if row["status"] == "error":
        return f"{what}: error: {row['error']}"
    return f"{what}: {row['status']} ({row['reason']}) at {row['mission_time_s']:.0f} s"

