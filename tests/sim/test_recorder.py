"""Run recordings: what is recorded reads back as it happened, and recording changes nothing."""
from __future__ import annotations

import gzip
import os
import subprocess
import sys

import numpy as np
import pytest

from buzzpy.compiler.driver import compile_file
from buzzpy.replay.format import RecordingError, read_recording
from buzzpy.replay.page import build_page, frame_steps, page_data
from buzzpy.sim.arenas import ArenaSpec
from buzzpy.sim.runner import run_scenario
from buzzpy.sim.scenario import Scenario
from buzzpy.sim.world import Trajectories

MISSION = os.path.join(os.path.dirname(__file__), "..", "..", "scripts", "mission.bzz")

CHATTY = """
s = stigmergy.create(1)
count = 0
state = "start"
function step() {
  count = count + 1
  set_wheels(8.0 + id, 5.0)
  if(count % 10 == 0) {
    set_leds(count % 256, 10 * id, 255)
    log("tick ", count)
    s.put(id, count)
    state = string.concat("at ", string.tostring(count))
  }
  neighbors.broadcast("count", count)
}
"""


def chatty_scenario(tmp_path, **changes) -> Scenario:
    script = tmp_path / "chatty.bzz"
    script.write_text(CHATTY)
    settings = dict(script=str(script), arena=ArenaSpec("empty", 15), workers=4, time_limit_s=12.0, mission=False)
    return Scenario(**{**settings, **changes})


def test_a_recording_reads_back_the_poses_values_leds_logs_links_and_messages(tmp_path):
    scenario = chatty_scenario(tmp_path)
    path = tmp_path / "run.bzr"
    logs = []
    result = run_scenario(scenario, log=lambda t, rid, text: logs.append((rid, text)), recording=str(path),
                          watch=("count",))
    rec = read_recording(str(path))
    assert rec.complete and rec.outcome == result["outcome"] and rec.record["traffic"] == result["traffic"]
    assert rec.steps == 120 and rec.poses.shape == (120, 4, 3)
    assert [r["id"] for r in rec.header["robots"]] == [0, 1, 2, 3]
    # the last pose is the run record's final pose, to the recorded centimetre
    final = np.array([r["final"] for r in result["robots"]])
    assert np.abs(rec.poses[-1, :, :2] - final[:, :2]).max() <= 0.006
    assert rec.header["watched"] == ["state", "mission", "count"]
    assert rec.value(2, "count", 37) == 37 and rec.value(2, "state", 37) == "at 30"
    assert rec.value(0, "mission", 50) is None           # never set: nil throughout
    assert [e[2:] for e in rec.events["leds"] if e[1] == 1][:2] == [[10, 10, 255], [20, 10, 255]]
    assert sorted((r, t) for _, r, t in rec.events["logs"]) == sorted(logs)
    assert len(rec.events["logs"]) == 4 * 12
    assert rec.events["links"], "four robots 15 m apart at most hear each other"
    counts = [m for step, robot, msgs in rec.events["sent"] if robot == 3 for m in msgs if m[1] == "count"]
    assert counts[:3] == [["broadcast", "count", 1], ["broadcast", "count", 2], ["broadcast", "count", 3]]
    entries = [e for e in rec.events["stig"] if e[1] == 0 and e[3] == "2"]
    assert entries and entries[-1][4] == 110 and entries[-1][6] == 2    # robot 0 heard robot 2's put of step 110


def test_poses_are_recorded_every_step(tmp_path):
    from buzzpy.sim.runner import build_world, run_world
    from buzzpy.sim.recorder import RunRecorder
    scenario = chatty_scenario(tmp_path, time_limit_s=5.0)
    program = compile_file(scenario.script)
    world, _ = build_world(scenario, program)
    traj = next(r for r in world.reporters if isinstance(r, Trajectories))
    recorder = RunRecorder(world, str(tmp_path / "run.bzr"))
    world.reporters.append(recorder)
    run_world(world)
    recorder.finish({"status": "completed", "reason": "test"}, {})
    rec = read_recording(str(tmp_path / "run.bzr"))
    assert np.abs(rec.poses[:, :, :2] - np.stack(traj.positions)).max() <= 0.006


def test_recording_does_not_change_the_run(tmp_path):
    scenario = Scenario(script=MISSION, arena=ArenaSpec("urban", 15, seed=2), guides=1, workers=3, seed=2,
                        time_limit_s=60.0, params={"workers_needed": 3})
    plain = run_scenario(scenario)
    recorded = run_scenario(scenario, recording=str(tmp_path / "m.bzr"))
    for key in ("outcome", "sim_time_s", "traffic", "robots", "metrics"):
        assert plain[key] == recorded[key], key
    rec = read_recording(str(tmp_path / "m.bzr"))
    assert rec.header["maps"]["shape"] == [75, 75]        # the guide's 0.2 m map of the 15 m arena
    guide_changes = [e for e in rec.events["maps"] if e[1] == 0]
    assert guide_changes and all(len(cells) == 4 * len(values) for _, _, cells, values in guide_changes)
    assert set(e[3] for e in rec.events["values"] if e[2] == 1) >= {"search"}


def test_a_run_cut_short_leaves_a_readable_recording(tmp_path):
    from buzzpy.sim.runner import build_world
    from buzzpy.sim.recorder import RunRecorder
    scenario = chatty_scenario(tmp_path)
    world, _ = build_world(scenario, compile_file(scenario.script))
    recorder = RunRecorder(world, str(tmp_path / "cut.bzr"))
    world.reporters.append(recorder)
    for _ in range(250):
        world.step()
    recorder.close()
    rec = read_recording(str(tmp_path / "cut.bzr"))
    assert rec.steps == 250 and not rec.complete
    data = (tmp_path / "cut.bzr").read_bytes()
    raw = gzip.decompress(data)
    (tmp_path / "torn.bzr").write_bytes(gzip.compress(raw[: len(raw) * 2 // 3]))
    torn = read_recording(str(tmp_path / "torn.bzr"))
    assert 0 < torn.steps < 250 and torn.steps % 100 == 0   # whole chunks only


@pytest.mark.parametrize("content", [b"", b"not a recording at all", gzip.compress(b"\x93\x01\x02\x03")])
def test_a_foreign_file_is_a_clear_error(tmp_path, content):
    path = tmp_path / "x.bzr"
    path.write_bytes(content)
    with pytest.raises(RecordingError, match="x.bzr"):
        read_recording(str(path))


def test_long_runs_are_thinned_for_the_page_only():
    assert frame_steps(4250, 12)[0] == 1
    every, shown = frame_steps(108_000, 128)
    assert every == 4 and shown[-1] == 108_000 and len(shown) * 128 <= 4_000_000 + 128


def test_the_page_is_self_contained(tmp_path):
    scenario = chatty_scenario(tmp_path)
    run_scenario(scenario, recording=str(tmp_path / "run.bzr"))
    rec = read_recording(str(tmp_path / "run.bzr"))
    html = build_page(rec, "a <test>")
    assert "<title>a &lt;test&gt;</title>" in html
    assert "{{" not in html and "src=" not in html and "http" not in html.split("run-data")[0]
    block = page_data(rec)
    assert len(block) % 8 == 0


def test_buzzpy_run_record_then_view(tmp_path):
    script = tmp_path / "chatty.bzz"
    script.write_text(CHATTY)
    run = subprocess.run([sys.executable, "-m", "buzzpy", "run", str(script), "--arena", "empty", "--size", "15",
                          "--workers", "3", "--time-limit", "5", "--record", "r.bzr", "--watch", "count", "--quiet"],
                         cwd=tmp_path, capture_output=True, text=True, timeout=120)
    assert run.returncode == 0, run.stderr
    assert "buzzpy view r.bzr" in run.stdout
    view = subprocess.run([sys.executable, "-m", "buzzpy", "view", "r.bzr", "--no-open"], cwd=tmp_path,
                          capture_output=True, text=True, timeout=120)
    assert view.returncode == 0 and "r.html" in view.stdout and (tmp_path / "r.html").stat().st_size > 10_000
    bad = subprocess.run([sys.executable, "-m", "buzzpy", "run", str(script), "--arena", "empty", "--size", "15",
                          "--time-limit", "1", "--record", "r.bzr", "--watch", "nosuchglobal"],
                         cwd=tmp_path, capture_output=True, text=True, timeout=120)
    assert bad.returncode == 2 and "never names 'nosuchglobal'" in bad.stderr
    (tmp_path / "junk.bzr").write_text("junk")
    junk = subprocess.run([sys.executable, "-m", "buzzpy", "view", "junk.bzr", "--no-open"], cwd=tmp_path,
                          capture_output=True, text=True, timeout=120)
    assert junk.returncode == 2 and "not a readable buzzpy recording" in junk.stderr and "Traceback" not in junk.stderr


def test_a_long_runs_message_lists_are_sampled_for_the_page():
    from buzzpy.replay.page import sampled_sent
    events = [[step, robot, [["broadcast", "t", step]]] for step in range(1, 1001) for robot in range(3)]
    shown = np.arange(1, 1001)
    assert sampled_sent(events, 3, shown, limit=10_000) == (events, 0)
    kept, stride = sampled_sent(events, 3, shown, limit=300)
    assert stride == 10 and len(kept) == 300
    assert [e[0] for e in kept if e[1] == 2][:3] == [1, 11, 21]     # each robot's list at every 10th frame
