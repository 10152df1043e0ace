"""Running a scenario to its end: ``run_scenario`` returns the run record.

The loop steps the world until the time limit, until every robot has stopped,
or until a mission's criteria decide the outcome (a plug-in: any object with
``check(world) -> Outcome | None`` and ``metrics(world) -> dict``). The record
is plain data (JSON-ready), so sweeps can run scenarios in other processes.
"""
from __future__ import annotations

import gc
import math
import sys
import threading
import time
from contextlib import contextmanager
from dataclasses import dataclass
from typing import Callable, Protocol

import numpy as np

from buzzpy.sim.scenario import Scenario
from buzzpy.sim.world import Trajectories, World


@dataclass(frozen=True)
class Outcome:
    status: str          # "success", "failure", "completed"
    reason: str          # why the run ended: "time limit", "all robots stopped", "robot errors", ...


class Criteria(Protocol):
    def check(self, world: World) -> Outcome | None: ...

    def metrics(self, world: World) -> dict: ...


def _trajectory_every(scenario: Scenario, max_points: int = 4000) -> int:
    return max(1, int(math.ceil(scenario.time_limit_s * scenario.step_hz / max_points)))


def _progress_printer(stream=sys.stderr, every_s: float = 2.0) -> Callable[[World, float], None]:
    last = [time.perf_counter()]

    def show(world: World, started: float) -> None:
        now = time.perf_counter()
        if now - last[0] < every_s:
            return
        last[0] = now
        limit = world.scenario.time_limit_s
        speed = world.time_s / max(now - started, 1e-9)
        stream.write(f"\r  t = {world.time_s:8.1f} s of {limit:.0f} s ({100 * world.time_s / limit:5.1f} %), "
                     f"{speed:6.1f}x real time ")
        stream.flush()

    return show


def run_world(world: World, criteria: Criteria | None = None, progress: bool = False,
              wall_limit_s: float | None = None) -> tuple[Outcome, float]:
    """Step until the run ends; returns the outcome and the wall time it took.
    ``wall_limit_s`` bounds the wall time, so one pathological run cannot hold a sweep's
    worker forever: checked after every step, and a watchdog interrupts the robots' VMs
    if a single step runs past it (an endless loop in a script, say)."""
    scenario = world.scenario
    started = time.perf_counter()
    show = _progress_printer() if progress else None
    max_steps = int(round(scenario.time_limit_s * scenario.step_hz))
    outcome = None
    watchdog = None
    if wall_limit_s is not None:
        watchdog = threading.Timer(wall_limit_s, _interrupt_all, (world, f"wall time limit ({wall_limit_s:g} s)"))
        watchdog.daemon = True
        watchdog.start()
    try:
        outcome = _run_steps(world, criteria, show, started, max_steps, wall_limit_s)
    finally:
        if watchdog is not None:
            watchdog.cancel()
    if show is not None:
        sys.stderr.write("\n")
    world.stop()
    return outcome, time.perf_counter() - started


# Young objects Python's collector lets build up before it looks for cycles (its default is 700).
# A packed swarm of 128 makes some 50,000 containers a step (16,256 deliveries, the neighbour
# tables), kept until the next step: with the default, the collector ran 20 times a step and
# traversed the whole heap every six steps, a third of the b128p world's time. Nothing in a
# run relies on when cycles are collected (no finalizers); the extra memory is bounded by
# this count. Used by ``buzzpy run``, which owns its process; a library caller (a REPL, a host
# program) or a sweep's worker (whose other threads are Dask's) keeps the process's settings.
RUN_GC_THRESHOLD = 100_000


@contextmanager
def fewer_collections(threshold: int = RUN_GC_THRESHOLD):
    """Within: the cyclic collector runs after ``threshold`` new objects, and leaves out what
    existed before (the program, the arena, the modules), which a run never frees. The
    process's own settings come back afterwards. Only on the main thread: a run on another
    thread shares the process with threads whose objects are not the run's."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    old = gc.get_threshold()
    freezing = gc.get_freeze_count() == 0     # a host that froze objects itself keeps them frozen
    if freezing:
        gc.freeze()
    gc.set_threshold(max(threshold, old[0]), *old[1:])
    try:
        yield
    finally:
        gc.set_threshold(*old)
        if freezing:
            gc.unfreeze()


def _interrupt_all(world: World, reason: str) -> None:
    for r in world.robots:
        r.robot.vm.interrupt(reason)


def _run_steps(world: World, criteria, show, started: float, max_steps: int, wall_limit_s: float | None) -> Outcome:
    outcome = None
    while outcome is None:
        world.step()
        if wall_limit_s is not None and time.perf_counter() - started > wall_limit_s:
            return Outcome("failure", f"wall time limit ({wall_limit_s:g} s)")
        if criteria is not None:
            outcome = criteria.check(world)
        if outcome is None and world.robots and all(not r.robot.alive for r in world.robots):
            outcome = Outcome("failure", "robot errors")
        if outcome is None and world.all_stopped():
            outcome = Outcome("completed", "all robots stopped")
        if outcome is None and world.steps >= max_steps:
            outcome = Outcome("completed" if criteria is None else "failure", "time limit")
        if show is not None:
            show(world, started)
    return outcome


def record(world: World, outcome: Outcome, wall_s: float, criteria: Criteria | None = None) -> dict:
    traj = next((r for r in world.reporters if isinstance(r, Trajectories)), None)
    travelled = np.zeros(len(world.robots))
    if traj is not None and len(traj.positions) > 1:
        path = np.stack(traj.positions)                     # [T, N, 2]
        travelled = np.hypot(*np.diff(path, axis=0).transpose(2, 0, 1)).sum(axis=0)
    traffic = world.traffic()
    return {
        "scenario": world.scenario.to_dict(),
        "arena": {"name": world.arena.name, "size_m": world.arena.size_m, "home": list(world.arena.home),
                  "targets": [list(t) for t in world.arena.targets]},
        "outcome": {"status": outcome.status, "reason": outcome.reason},
        "sim_time_s": round(world.time_s, 6),
        "steps": world.steps,
        "wall_time_s": round(wall_s, 3),
        "speedup": round(world.time_s / wall_s, 1) if wall_s > 0 else None,
        "robots": [{"id": r.rid, "kind": r.kind.name, "cost": r.kind.cost,
                    "final": [round(v, 3) for v in world.poses[r.index].tolist()],
                    "distance_m": round(float(travelled[r.index]), 2),
                    "error": r.robot.error.message if r.robot.error else None} for r in world.robots],
        "faults": list(world.faults.applied),
        "traffic": traffic.as_dict(),
        "metrics": {**run_metrics(world), **(criteria.metrics(world) if criteria is not None else {})},
    }


def run_metrics(world: World, window_s: float = 60.0) -> dict:
    """The metrics every run has, mission or not: coverage, neighbours, cost."""
    return {**world.coverage.metrics(world.time_s, window_s),
            "explored_area_fine": round(world.fine_coverage.explored(), 4), **world.neighbours.metrics(),
            "robot_cost": sum(r.kind.cost for r in world.robots)}


# The scenario params the mission's host reads itself (``mission_host_for``), besides the
# globals the script reads: ``buzzpy run --param`` and the sweep files may name them too.
HOST_PARAMS = frozenset({"workers_needed", "ends_when"})


def mission_host_for(scenario: Scenario, program):
    """The cleanup mission's host when the scenario asks for it (or the script names its natives)."""
    wanted = scenario.mission
    if wanted is None:
        from buzzpy.behaviours.agent import uses_mission
        wanted = uses_mission(program)
    if not wanted:
        return None
    from buzzpy.sim.mission import STRATEGIES, MissionHost, MissionParams
    from buzzpy.sim.scenario import ScenarioError
    params = scenario.params
    strategy = params.get("strategy", "hierarchical")
    if strategy not in STRATEGIES:
        raise ScenarioError(f"unknown strategy {strategy!r}; the mission has {', '.join(STRATEGIES)}")
    try:
        return MissionHost(MissionParams(workers_needed=int(params.get("workers_needed", 10)),
                                         ends_when=params.get("ends_when", "cleaned")))
    except ValueError as err:            # a setting the mission does not have: the scenario's fault
        raise ScenarioError(str(err)) from None


def build_world(scenario: Scenario, program, log=None) -> tuple[World, "Criteria | None"]:
    """The world of a scenario, with the mission attached when it is one (its host is
    then also the criteria)."""
    host = mission_host_for(scenario, program)
    world = World(scenario, program, log=log, natives=host.natives if host else None)
    if host is not None:
        host.attach(world)
    world.reporters[0].every = _trajectory_every(scenario)
    return world, host


def run_scenario(scenario: Scenario, program=None, log=None, criteria: Criteria | None = None,
                 progress: bool = False, render: str | None = None, video: str | None = None,
                 wall_limit_s: float | None = None, recording: str | None = None,
                 watch: tuple[str, ...] = ()) -> dict:
    """Run one scenario and return its record; optionally draw it, animate it, and record
    it for replay (``recording``: a .bzr path; ``watch``: globals kept besides the mission's)."""
    from buzzpy.compiler.driver import compile_file
    program = program or compile_file(scenario.script)
    world, host = build_world(scenario, program, log)
    criteria = criteria or host
    frames = None
    if video:
        from buzzpy.sim.view import FrameRecorder
        frames = FrameRecorder(every=max(1, int(scenario.step_hz)))
        world.reporters.append(frames)
    recorder = None
    if recording:
        from buzzpy.sim.recorder import DEFAULT_WATCH, RunRecorder
        recorder = RunRecorder(world, recording, DEFAULT_WATCH + tuple(watch),
                               maps=host.guide_maps if host is not None else None,
                               zone_m=host.params.zone_m if host is not None else None)
        world.reporters.append(recorder)
    try:
        outcome, wall = run_world(world, criteria, progress, wall_limit_s)
    except BaseException:
        if recorder is not None:
            recorder.close()
        raise
    result = record(world, outcome, wall, criteria)
    if recorder is not None:
        recorder.finish({"status": outcome.status, "reason": outcome.reason}, result)
    if render:
        from buzzpy.sim.view import render_png
        render_png(world, render, title=f"{world.arena.name}: {outcome.status} ({outcome.reason}), "
                                        f"t = {world.time_s:.0f} s")
    if video and frames is not None:
        from buzzpy.sim.view import render_gif
        render_gif(world, frames, video)
    return result
