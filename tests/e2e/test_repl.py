"""The REPL and the swarm debugger as a user drives them: through a pipe, and through a
pseudo-terminal (pexpect), where the prompt has history and completion."""
from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

pytestmark = pytest.mark.timeout(120)

SWARM = """
function init() {
  s = stigmergy.create(1)
  count = 0
  if (id == 0) { s.put("k", 7) }
}
function bump(n) {
  var doubled = n * 2
  return doubled
}
function step() {
  count = bump(count + 1) / 2
  neighbors.broadcast("c", count)
}
"""


def repl(args: list[str], entries: str, cwd: Path) -> str:
    done = subprocess.run([sys.executable, "-m", "buzzpy.cli.main", "repl", *args], input=entries, text=True,
                          capture_output=True, timeout=90, cwd=cwd, env={**os.environ, "HOME": str(cwd)})
    assert done.returncode == 0, done.stderr
    assert "Traceback" not in done.stdout + done.stderr
    return done.stdout


def test_a_piped_session_prints_one_result_per_entry_and_survives_errors(tmp_path):
    (tmp_path / "lib.bzz").write_text("function triple(v) { return 3 * v }\nloaded = 1\n")
    out = repl([], "x = 20 + 22\nx\nfunction sq(a) {\n  return a * a\n}\nsq(x)\nlog('hi')\n"
                   "print(3)\nsq(4)\n1 +\n:load lib.bzz\ntriple(sq(2))\n:globals\n:dis sq\nnope\n:quit\nsq(1)\n",
               tmp_path)
    lines = out.splitlines()
    assert lines[:3] == ["42", "1764", "hi"]
    assert lines[3] == "<repl 6>:1:6: name error: 'print' is not defined"
    assert lines[4:6] == ["  print(3)", "       ^"]
    assert lines[6] == "16"                                          # the session went on
    assert "the entry ends too soon" in out
    assert "loaded lib.bzz" in out and "\n12\n" in out
    assert "loaded = 1" in out and "x = 42" in out and "sq = [n-closure" in out
    assert "mul" in out and "<repl 3>:2:" in out                       # :dis with positions
    assert lines[-1] == "[nil]"                                       # nope; nothing after :quit
    assert "1\n" not in out.split("[nil]")[-1]


def test_a_script_given_to_the_repl_runs_first(tmp_path):
    script = tmp_path / "robot.bzz"
    script.write_text("speed = 5\nfunction double_speed() { speed = speed * 2 }\n")
    assert repl([str(script)], "double_speed()\nspeed\n:reset\nspeed\n", tmp_path).splitlines() == [
        "10", "fresh VM", "5"]


def test_a_swarm_session_steps_switches_robot_breaks_and_inspects(tmp_path):
    script = tmp_path / "swarm.bzz"
    script.write_text(SWARM)
    out = repl(["--robots", "3", str(script)],
               ":step 2\ncount\n:robot 2\n:step 2\n:stig\ns.get('k')\n:watch count * 10\n:step\n:unwatch\n"
               ":msgs 1\n:break swarm.bzz:9\n:step\n:stack\nn + doubled\n:continue\n:clear\n:continue\n:robot 9\n:quit\n",
               tmp_path)
    assert out.startswith("2\n")
    assert "'k' = 7  (timestamp 1, robot 0)" in out and "\n7\n" in out   # the stigmergy reached robot 2
    assert "[step 5] robot 1: count * 10 = 50" in out
    assert "robot 1, step 5: heard 2 packets" in out and "broadcast topic='c', value=5" in out
    assert "robot 0 stopped at " in out and "swarm.bzz:9:10 (breakpoint), in step 6" in out
    assert "swarm.bzz:9:10: self = [nil], n = 6, doubled = 12\n18\n" in out      # locals by name
    assert "robot 1 stopped at " in out                                # every robot stops there
    assert "no robot 9" in out


def test_the_simulator_swarm_can_be_debugged(tmp_path):
    script = tmp_path / "walk.bzz"
    script.write_text("function step() { set_wheels(10.0, 10.0)\n  seen = size(neighbors.poses) }\n")
    done = subprocess.run([sys.executable, "-m", "buzzpy.cli.main", "run", str(script), "--arena", "empty",
                           "--size", "15", "--workers", "3", "--guides", "0", "--debug"],
                          input=":step 3\nseen\n:robot 1\n:neighbors\npose.orientation.yaw != nil\n:quit\n",
                          text=True, capture_output=True, timeout=90, cwd=tmp_path, env={**os.environ, "HOME": str(tmp_path)})
    assert done.returncode == 0, done.stderr
    lines = done.stdout.splitlines()
    assert lines[0] == "2"
    assert any(line.startswith("robot 0: distance") for line in lines)
    assert lines[-1] == "1"


pexpect = pytest.importorskip("pexpect", reason="pexpect is not installed")


def spawn(args: list[str], cwd: Path):
    return pexpect.spawn(sys.executable, ["-m", "buzzpy.cli.main", "repl", *args], cwd=str(cwd),
                         env={**os.environ, "HOME": str(cwd)}, encoding="utf-8", timeout=20, dimensions=(40, 120))


def test_a_terminal_session_with_a_prompt_history_and_completion(tmp_path):
    child = spawn([], tmp_path)
    try:
        child.expect("buzz>")
        child.sendline("velocity = 20 + 22")
        child.expect("buzz>")
        child.sendline("function f(a) {")
        child.expect(r"\.\.\.")                      # the entry goes on
        child.sendline("  return a + 1 }")
        child.expect("buzz>")
        child.send("f(veloc\t")                      # Tab completes the global's name
        child.sendline(")")
        child.expect("43")
        child.sendline("print(1)")
        child.expect("'print' is not defined")
        child.sendline(":quit")
        child.expect(pexpect.EOF)
    finally:
        child.close(force=True)
    assert "velocity = 20 + 22" in (tmp_path / ".buzzpy_history").read_text()


def test_a_terminal_swarm_session_stops_at_a_breakpoint(tmp_path):
    (tmp_path / "swarm.bzz").write_text(SWARM)
    child = spawn(["--robots", "2", "swarm.bzz"], tmp_path)
    try:
        child.expect("robot 0 @ step 0>")
        child.sendline(":break swarm.bzz:9")
        child.expect("breakpoint at swarm.bzz:9")
        child.sendline(":step")
        child.expect(r"robot 0 stopped at \S*swarm.bzz:9:10 \(breakpoint\)")
        child.sendline(":stack")
        child.expect("n = 1, doubled = 2")
        child.sendline(":clear")
        child.sendline(":continue")
        child.expect("robot 0 @ step 1>")          # cleared before robot 1 got there: the step ends
        child.sendline(":quit")
        child.expect(pexpect.EOF)
    finally:
        child.close(force=True)


def test_exec_reads_a_script_from_standard_input(tmp_path):
    done = subprocess.run([sys.executable, "-m", "buzzpy.cli.main", "exec", "-"], input="log(6 * 7)\nprint(1)\n",
                          text=True, capture_output=True, timeout=60, cwd=tmp_path)
    assert done.stdout.splitlines()[0] == "42" and done.returncode == 1
    assert "<stdin>:2:6 : name error: 'print' is not defined" in done.stderr
