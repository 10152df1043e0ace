"""buzzpy robot processes on loopback: a swarm over real Zenoh peers that the test starts."""
from __future__ import annotations

import os
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest

zenoh = pytest.importorskip("zenoh", reason="eclipse-zenoh (the [hal] extra) is not installed")

from buzzpy.compiler.driver import compile_source  # noqa: E402
from buzzpy.hal.zenoh_medium import seal  # noqa: E402
from buzzpy.swarm.packet import header  # noqa: E402

pytestmark = pytest.mark.timeout(120)

SCRIPT = """
leader = id
told = 0
function init() {
  s = stigmergy.create(1)
  if (id == 2) { s.put("answer", 42) }
  neighbors.listen("lead", function(vid, value, rid) { if (value < leader) { leader = value } })
}
function step() {
  neighbors.broadcast("lead", leader)
  var v = s.get("answer")
  if (v != nil) { if (told == 0) { told = 1
    log("answer ", v) } }
  if (steps_left == 1) { log("leader ", leader) }
  steps_left = steps_left - 1
}
"""


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture
def swarm(tmp_path):
    """Start robots as `buzzpy robot` processes; every one is stopped at the end."""
    program = compile_source(SCRIPT, "gossip.bzz")
    bo = tmp_path / "gossip.bo"
    bo.write_bytes(program.to_bo())
    (tmp_path / "gossip.bdb").write_bytes(program.to_bdb())
    seed = f"tcp/127.0.0.1:{free_port()}"
    swarm_name = f"test{os.getpid()}"
    procs: list[subprocess.Popen] = []

    def start(rid: int, steps: int, key: str | None = None) -> subprocess.Popen:
        config = tmp_path / f"robot{rid}.toml"
        lines = [f'swarm = "{swarm_name}"', "[zenoh]", f'seed = "{seed}"']
        if key:
            lines += ["[security]", f'key = "{key}"']
        config.write_text("\n".join(lines) + "\n")
        proc = subprocess.Popen([sys.executable, "-m", "buzzpy.cli.main", "robot", str(bo), "--id", str(rid),
                                 "--config", str(config), "--pose", f"{rid},0,0", "--base", "none",
                                 "--steps", str(steps), "--param", f"steps_left={steps}"],
                                stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        procs.append(proc)
        return proc

    start.swarm_name, start.seed = swarm_name, seed
    yield start
    for proc in procs:
        if proc.poll() is None:
            proc.kill()
        proc.wait(timeout=10)


def output(proc: subprocess.Popen, timeout: float = 60) -> str:
    out, _ = proc.communicate(timeout=timeout)
    return out


def test_three_robots_converge_on_a_stigmergy_value_and_elect_a_leader(swarm):
    procs = [swarm(rid, 50) for rid in (0, 1, 2)]
    outs = [output(p) for p in procs]
    for rid, (proc, out) in enumerate(zip(procs, outs)):
        assert proc.returncode == 0, out
        assert f"robot {rid}: answer 42" in out
        assert f"robot {rid}: leader 0" in out
        assert "dropped on arrival: none" in out


def test_a_robot_that_dies_and_comes_back_catches_up_and_the_others_go_on(swarm):
    a, b = swarm(1, 80), swarm(2, 80)
    victim = swarm(0, 1000)
    time.sleep(3.0)
    victim.send_signal(signal.SIGKILL)          # powered off: no destroy, no goodbye
    victim.wait(timeout=10)
    time.sleep(0.5)
    back = swarm(0, 30)
    out_back, out_a, out_b = output(back), output(a), output(b)
    assert back.returncode == 0 and a.returncode == 0 and b.returncode == 0, (out_back, out_a, out_b)
    assert "robot 0: answer 42" in out_back            # the stigmergy reached it again
    assert "robot 1: leader 0" in out_a and "robot 2: leader 0" in out_b


def test_forged_and_malformed_payloads_are_counted_and_the_robots_go_on(swarm):
    key = "s3cret"
    procs = [swarm(rid, 60, key=key) for rid in (1, 2)]
    session = zenoh.open(zenoh.Config.from_json5(
        '{mode: "peer", connect: {endpoints: ["%s"]}, listen: {endpoints: ["tcp/127.0.0.1:0"]},'
        ' scouting: {multicast: {enabled: false}, gossip: {enabled: true}}}' % swarm.seed))
    try:
        forged = seal(swarm.swarm_name, 0, header(0) + b"\x90", b"not the key")
        for _ in range(30):
            for payload in (b"", b"\x42\x00", os.urandom(40), forged, b"x" * 5000):
                session.put(f"buzz/{swarm.swarm_name}/packet/0", payload)
            session.put(f"buzz/{swarm.swarm_name}/pose/0", b"\xc1 not msgpack")
            time.sleep(0.1)
    finally:
        session.close()
    outs = [output(p) for p in procs]
    for rid, (proc, out) in zip((1, 2), zip(procs, outs)):
        assert proc.returncode == 0, out
        assert "answer 42" in out and "leader 1" in out            # robot 0 never counted: it was forged
        dropped = out.split("dropped on arrival: ")[1].splitlines()[0]
        assert "forged" in dropped and "malformed" in dropped and "oversized" in dropped, dropped


def test_a_robot_runs_a_precompiled_script_without_lark_numpy_or_pymunk(tmp_path):
    program = compile_source("function step() { set_wheels(1.0, 1.0) }\n", "plain.bzz")
    bo = tmp_path / "plain.bo"
    bo.write_bytes(program.to_bo())
    blocker = (
        "import sys\n"
        "class Block:\n"
        "    def find_spec(self, name, path=None, target=None):\n"
        "        if name.split('.')[0] in ('lark', 'numpy', 'pymunk'):\n"
        "            raise ImportError('not installed on the robot: ' + name)\n"
        "sys.meta_path.insert(0, Block())\n"
        "from buzzpy.cli.main import main\n"
        f"code = main(['robot', {str(bo)!r}, '--id', '5', '--pose', '0,0,0', '--base', 'none', '--steps', '5',\n"
        f"             '--swarm', 'alone{os.getpid()}'])\n"
        "print('imported:', sorted(m for m in ('lark', 'numpy', 'pymunk') if m in sys.modules))\n"
        "sys.exit(code)\n")
    seed = f"tcp/127.0.0.1:{free_port()}"
    config = tmp_path / "r.toml"
    config.write_text(f'[zenoh]\nseed = "{seed}"\n')
    blocker = blocker.replace("'--steps', '5',", f"'--steps', '5', '--config', {str(config)!r},")
    done = subprocess.run([sys.executable, "-c", blocker], capture_output=True, text=True, timeout=60)
    assert done.returncode == 0, done.stdout + done.stderr
    assert "robot 5: 5 steps" in done.stdout and "imported: []" in done.stdout


def test_sigterm_runs_destroy_stops_the_wheels_and_closes(tmp_path):
    from buzzpy.hal.fake_base import FakeBase
    script = tmp_path / "drive.bzz"
    script.write_text("function step() { set_wheels(30.0, 30.0) }\nfunction destroy() { log('bye') }\n")
    config = tmp_path / "r.toml"
    config.write_text(f'swarm = "term{os.getpid()}"\n[zenoh]\nseed = "tcp/127.0.0.1:{free_port()}"\n')
    base = FakeBase(timeout_s=5.0)
    proc = subprocess.Popen([sys.executable, "-m", "buzzpy.cli.main", "robot", str(script), "--id", "4",
                             "--config", str(config), "--pose", "0,0,0", "--base", base.port],
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    try:
        deadline = time.monotonic() + 30
        while base.wheels != (30.0, 30.0) and time.monotonic() < deadline:
            base.service()
            time.sleep(0.02)
        assert base.wheels == (30.0, 30.0), "the robot never drove"
        proc.send_signal(signal.SIGTERM)
        while proc.poll() is None and time.monotonic() < deadline:
            base.service()
            time.sleep(0.02)
        base.service()
        out = output(proc)
    finally:
        if proc.poll() is None:
            proc.kill()
        base.close()
    assert proc.returncode == 0, out
    assert "robot 4: bye" in out
    assert base.stopped and base.wheels == (0.0, 0.0)       # a STOP, not the watchdog (5 s)
