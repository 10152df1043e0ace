"""The unchanged mission script on four `buzzpy robot` processes, over real Zenoh and real
serial frames, with the simulator's physics behind the fake bases (real time: about a minute)."""
from __future__ import annotations

import os
import socket
from pathlib import Path

import pytest

pytest.importorskip("zenoh", reason="eclipse-zenoh (the [hal] extra) is not installed")

from buzzpy.hal.hil import HardwareInTheLoop  # noqa: E402
from buzzpy.sim.arenas import ArenaSpec  # noqa: E402
from buzzpy.sim.scenario import Scenario  # noqa: E402

MISSION = str(Path(__file__).resolve().parents[2] / "scripts" / "mission.bzz")


@pytest.mark.slow
@pytest.mark.timeout(420)
def test_a_small_mission_succeeds_with_every_robot_its_own_process():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    scenario = Scenario(script=MISSION, arena=ArenaSpec("urban", 15, seed=1), guides=1, workers=3, seed=1,
                        params={"workers_needed": 3}, time_limit_s=300)
    hil = HardwareInTheLoop(scenario, swarm=f"hiltest{os.getpid()}", seed_endpoint=f"tcp/127.0.0.1:{port}")
    result = hil.run(wall_limit_s=360)
    assert result.outcome.status == "success", (result.outcome, {k: v[-2000:] for k, v in result.robot_outputs.items()})
    assert result.metrics["workers_at_targets"] == [3]
    for rid, out in result.robot_outputs.items():
        assert "error" not in out.split("dropped on arrival")[0].lower(), out[-2000:]
        # packets from robots beyond radio range are dropped by design; nothing else may be
        dropped = out.split("dropped on arrival: ")[1].split("\n")[0]
        assert dropped == "none" or all(d.startswith("out_of_range ") for d in dropped.split(", ")), dropped
        assert "bad_frames 0" in out
