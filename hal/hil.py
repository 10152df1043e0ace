"""Hardware in the loop: every robot of a scenario as its own ``buzzpy robot`` process, over
real Zenoh and real serial frames, with the simulator's physics standing behind the bases.

The orchestrator (this module) keeps the world: for each robot it opens a fake base on a
pseudo-terminal (``hal.fake_base``) whose wheels drive that robot's body in the physics and
whose SENSORS frames carry its simulated rangers and odometry. It stands in for the rest of
the robots' hardware over Zenoh: a positioning system publishing every robot's pose
(``buzz/SWARM/pose/RID``: neighbours' range and bearing, and the guides' positioning) and
the sensor drivers (``buzz/SWARM/sensors/RID``: radiation, home beacon, heading, lidar).
The robot processes run the unchanged script at their own 10 Hz, unsynchronised with the
world, as on real robots; the world runs in real time and judges the mission as the
simulator does.
"""
from __future__ import annotations

import os
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass

import msgpack

from buzzpy.compiler.driver import compile_file
from buzzpy.hal import frames
from buzzpy.hal.fake_base import FakeBase
from buzzpy.hal.zenoh_medium import DEFAULT_SEED, open_session
from buzzpy.sim.mission import MissionHost, MissionParams
from buzzpy.sim.runner import Outcome
from buzzpy.sim.scenario import Scenario
from buzzpy.sim.world import World


@dataclass
class HilResult:
    outcome: Outcome
    sim_time_s: float
    wall_time_s: float
    robot_outputs: dict[int, str]
    metrics: dict


def _toml_value(value) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (int, float)):
        return repr(value)
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_toml_value(v) for v in value) + "]"
    return '"' + str(value).replace("\\", "\\\\").replace('"', '\\"') + '"'


def _table(name: str, values: dict) -> list[str]:
    return [f"[{name}]"] + [f"{k} = {_toml_value(v)}" for k, v in values.items()]


class HardwareInTheLoop:
    def __init__(self, scenario: Scenario, swarm: str = "hil", seed_endpoint: str = DEFAULT_SEED):
        self.scenario = scenario
        self.swarm = swarm
        self.seed_endpoint = seed_endpoint
        self.program = compile_file(scenario.script)
        self.world = World(scenario, self.program)       # its VMs never run: the robots run elsewhere
        self.mission = MissionHost(MissionParams(workers_needed=int(scenario.params.get("workers_needed", 10))))
        self.mission.attach(self.world)                  # senses what the criteria need, no agents
        self.bases = [FakeBase(timeout_s=0.5) for _ in self.world.robots]
        self.session = open_session({"seed": seed_endpoint})
        self._pubs: dict[str, object] = {}
        self.procs: dict[int, subprocess.Popen] = {}
        self.workdir = tempfile.mkdtemp(prefix="buzzpy-hil-")
        self._lidar_seq = 0

    # ------------------------------------------------------------ robots
    def _robot_config(self, r) -> str:
        s, w = self.scenario, self.world
        lines = [f"id = {r.rid}", f'swarm = "{self.swarm}"', f'kind = "{r.kind.name}"', f"rate_hz = {s.step_hz!r}",
                 f"budget_bytes = {s.budget_bytes}", f"range_m = {s.comm_range_m!r}",
                 f"max_speed_mps = {s.max_speed_mps!r}"]
        lines += _table("zenoh", {"seed": self.seed_endpoint})
        lines += _table("base", {"port": self.bases[r.index].port})
        lines += _table("neighbours", {"source": "poses", "pose": "positioning"})
        lines += _table("mission", {"n_guides": s.guides, "n_workers": s.workers, "n_targets": len(w.arena.targets),
                                    "home": list(w.arena.home), "arena_size_m": w.arena.size_m, "seed": s.seed})
        lines += _table("params", s.params)
        path = os.path.join(self.workdir, f"robot{r.rid}.toml")
        with open(path, "w") as f:
            f.write("\n".join(lines) + "\n")
        return path

    def start_robots(self) -> None:
        bo = os.path.join(self.workdir, "mission.bo")
        with open(bo, "wb") as f:
            f.write(self.program.to_bo())
        with open(bo[:-3] + ".bdb", "wb") as f:
            f.write(self.program.to_bdb())
        for r in self.world.robots:
            config = self._robot_config(r)
            out = open(os.path.join(self.workdir, f"robot{r.rid}.log"), "w")
            self.procs[r.rid] = subprocess.Popen([sys.executable, "-m", "buzzpy.cli.main", "robot", bo,
                                                  "--config", config], stdout=out, stderr=subprocess.STDOUT)

    # ------------------------------------------------------------ every step
    def _publish(self, key: str, value) -> None:
        pub = self._pubs.get(key)
        if pub is None:
            pub = self._pubs[key] = self.session.declare_publisher(key)
        pub.put(msgpack.packb(value, use_single_float=False))

    def _stand_in_for_hardware(self) -> None:
        """Every robot's pose (the positioning system) and its Zenoh-side sensors."""
        w = self.world
        fresh_lidar = w.steps % w.lidar_every == 0 or w.steps == 1
        if fresh_lidar:
            self._lidar_seq += 1
        for r, reading in zip(w.robots, w.readings):
            x, y, yaw = (float(v) for v in w.poses[r.index])
            self._publish(f"buzz/{self.swarm}/pose/{r.rid}", [x, y, yaw])
            d = r.devices
            feed = {"radiation": list(d.radiation.read()), "beacon": d.beacon.strength(),
                    "yaw": d.compass.heading()}
            if d.lidar is not None:
                feed["lidar"] = [float(v) for v in d.lidar.scan()]
                feed["lidar_seq"] = self._lidar_seq
            self._publish(f"buzz/{self.swarm}/sensors/{r.rid}", feed)

    def _report_to_bases(self, now: float) -> None:
        w = self.world
        for r, base in zip(w.robots, self.bases):
            d = r.devices
            moved = d.odometry.motion() or (0.0, 0.0, 0.0)
            base.send(frames.SensorFrame(tuple(d.proximity.distances()), tuple(d.ultrasound.distances()),
                                         moved, base.status), now)

    def step(self) -> None:
        now = time.monotonic()
        for r, base in zip(self.world.robots, self.bases):
            r.wheels.set_wheels(*base.receive(now))
        self.world.advance()
        self.world.perceive()
        self._report_to_bases(now)
        self._stand_in_for_hardware()
        self.world.report()

    def run(self, wall_limit_s: float | None = None) -> HilResult:
        s = self.scenario
        self.start_robots()
        period = s.dt_s
        started = time.monotonic()
        max_steps = int(round(s.time_limit_s * s.step_hz))
        outcome = None
        try:
            deadline = time.monotonic()
            while outcome is None:
                self.step()
                outcome = self.mission.check(self.world)
                if outcome is None and self.world.steps >= max_steps:
                    outcome = Outcome("failure", "time limit")
                dead = [rid for rid, p in self.procs.items() if p.poll() is not None]
                if outcome is None and dead:
                    outcome = Outcome("failure", f"robot processes ended: {dead}")
                if outcome is None and wall_limit_s is not None and time.monotonic() - started > wall_limit_s:
                    outcome = Outcome("failure", f"wall time limit ({wall_limit_s:g} s)")
                deadline += period
                pause = deadline - time.monotonic()
                if pause > 0:
                    time.sleep(pause)
                else:
                    deadline = time.monotonic()
        finally:
            outputs = self.stop()
        return HilResult(outcome, self.world.time_s, time.monotonic() - started, outputs,
                         self.mission.metrics(self.world))

    def stop(self) -> dict[int, str]:
        for proc in self.procs.values():
            if proc.poll() is None:
                proc.terminate()
        for proc in self.procs.values():
            try:
                proc.wait(timeout=10)
            except subprocess.TimeoutExpired:
                proc.kill()
                proc.wait(timeout=10)
        outputs = {}
        for rid in self.procs:
            with open(os.path.join(self.workdir, f"robot{rid}.log")) as f:
                outputs[rid] = f.read()
        for base in self.bases:
            base.close()
        for pub in self._pubs.values():
            pub.undeclare()
        self.session.close()
        return outputs

