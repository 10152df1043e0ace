"""The ``buzzpy`` command, run as a user runs it."""
from __future__ import annotations

import subprocess
import sys

import pytest

HELLO = 'function sq(x) { return x * x }\nlog("hello ", sq(7))\n'


def buzzpy(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "buzzpy", *args], capture_output=True, text=True,
                          cwd=cwd, timeout=120, stdin=subprocess.DEVNULL)


def test_version_and_help():
    assert buzzpy("--version").stdout.startswith("buzzpy ")
    for command in ("compile", "asm", "disasm", "exec", "run"):
        p = buzzpy(command, "--help")
        assert p.returncode == 0 and "usage:" in p.stdout


def test_exec_source_prints_log_lines_and_the_bzzrun_success_line(tmp_path):
    (tmp_path / "hello.bzz").write_text(HELLO)
    p = buzzpy("exec", "hello.bzz", cwd=tmp_path)
    assert (p.returncode, p.stdout, p.stderr) == (0, "hello 49\nhello.bo: execution terminated correctly\n\n", "")


def test_compile_then_exec_bytecode_and_disasm_round_trip(tmp_path):
    (tmp_path / "hello.bzz").write_text(HELLO)
    assert buzzpy("compile", "hello.bzz", "-a", "hello.basm", cwd=tmp_path).returncode == 0
    assert (tmp_path / "hello.bo").exists() and (tmp_path / "hello.bdb").exists()
    p = buzzpy("exec", "hello.bo", cwd=tmp_path)
    assert p.stdout.startswith("hello 49\n")
    dis = buzzpy("disasm", "hello.bo", "-o", "again.basm", cwd=tmp_path)
    assert dis.returncode == 0
    assert buzzpy("asm", "again.basm", "-o", "again.bo", cwd=tmp_path).returncode == 0
    assert (tmp_path / "again.bo").read_bytes() == (tmp_path / "hello.bo").read_bytes()
    assert buzzpy("asm", "hello.basm", "-o", "third.bo", cwd=tmp_path).returncode == 0
    assert (tmp_path / "third.bo").read_bytes() == (tmp_path / "hello.bo").read_bytes()


def test_runtime_error_line_names_source_line_and_column(tmp_path):
    (tmp_path / "bad.bzz").write_text('log("a")\nx = {}\ny = x.a.b\n')
    p = buzzpy("exec", "bad.bzz", cwd=tmp_path)
    assert p.returncode == 1 and p.stdout == "a\n"
    assert p.stderr.startswith("bad.bo: execution terminated abnormally at bad.bzz:3:")
    assert "expected table, got nil" in p.stderr and "Traceback" not in p.stderr


def test_compile_error_has_caret_and_no_traceback(tmp_path):
    (tmp_path / "bad.bzz").write_text("x = (1 +\n")
    for command in ("exec", "compile"):
        p = buzzpy(command, "bad.bzz", cwd=tmp_path)
        assert p.returncode == 1
        assert p.stderr.startswith("bad.bzz:1:") and "^" in p.stderr and "Traceback" not in p.stderr


@pytest.mark.parametrize("content", [b"", b"\x01\x00abc", b"\xff" * 40])
def test_malformed_bytecode_is_a_clean_error(tmp_path, content):
    (tmp_path / "junk.bo").write_bytes(content)
    for command in ("exec", "disasm"):
        p = buzzpy(command, "junk.bo", cwd=tmp_path)
        assert "Traceback" not in p.stderr
        assert p.returncode in (0, 1)


def test_missing_file(tmp_path):
    p = buzzpy("exec", "nope.bzz", cwd=tmp_path)
    assert p.returncode == 1 and "nope.bzz" in p.stderr


GOSSIP = """
v = stigmergy.create(1)
function init() { if(id == 0) v.put("goal", 7) }
function step() {
  var g = v.get("goal")
  if(g != nil) { if(not told) { told = 1  log("knows ", g) } }
}
"""


def test_run_prints_log_lines_per_step_and_robot_then_traffic(tmp_path):
    (tmp_path / "gossip.bzz").write_text(GOSSIP)
    p = buzzpy("run", "gossip.bzz", "--robots", "4", "--topology", "line", "--steps", "6", "--seed", "1",
               "--json", "traffic.json", cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    lines = p.stdout.splitlines()
    assert lines[:4] == [f"[step {i + 1}] robot {i}: knows 7" for i in range(4)]
    assert any(line.startswith("vstig_put") for line in lines)
    import json
    traffic = json.loads((tmp_path / "traffic.json").read_text())
    assert set(traffic["robots"]) == {"0", "1", "2", "3"}


def test_run_reports_a_robot_error_with_its_location(tmp_path):
    (tmp_path / "bad.bzz").write_text("function step() {\n  if(id == 2) x = nil + 1\n}\n")
    p = buzzpy("run", "bad.bzz", "--robots", "3", "--steps", "2", cwd=tmp_path)
    assert p.returncode == 1
    assert "[step 1] robot 2: error: bad.bzz:2:" in p.stdout and "Traceback" not in p.stderr


WANDER = """
function step() {
  if(proximity[0].value > 0.2) set_wheels(-10.0, 10.0) else set_wheels(30.0, 28.0)
  if(robot_type == "guide") { if(not said) { said = 1  log("guide at ", pose.position.x) } }
}
"""


def test_run_in_the_simulator_writes_a_record_and_a_picture(tmp_path):
    (tmp_path / "wander.bzz").write_text(WANDER)
    p = buzzpy("run", "wander.bzz", "--arena", "urban", "--size", "15", "--guides", "1", "--workers", "3",
               "--time-limit", "5", "--seed", "2", "--json", "run.json", "--render", "run.png", cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    assert "[0.1 s] robot 0: guide at " in p.stdout
    assert "outcome: completed (time limit) after 5.0 s simulated" in p.stdout
    import json
    record = json.loads((tmp_path / "run.json").read_text())
    assert record["steps"] == 50 and len(record["robots"]) == 4
    assert [r["kind"] for r in record["robots"]] == ["guide", "worker", "worker", "worker"]
    assert (tmp_path / "run.png").read_bytes()[:4] == b"\x89PNG"


def test_run_reads_a_scenario_file_and_flags_override_it(tmp_path):
    (tmp_path / "wander.bzz").write_text(WANDER)
    (tmp_path / "s.toml").write_text(
        'script = "wander.bzz"\ntime_limit_s = 3\n[arena]\nkind = "forest"\nsize_m = 15\n'
        '[robots]\nguides = 0\nworkers = 2\n[params]\ngreeting = "hi"\n')
    p = buzzpy("run", "--scenario", "s.toml", "--workers", "3", "--json", "r.json", cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    import json
    record = json.loads((tmp_path / "r.json").read_text())
    assert len(record["robots"]) == 3 and record["arena"]["name"] == "forest-15m"
    assert record["scenario"]["params"] == {"greeting": "hi"}
    assert all(r["error"] is None for r in record["robots"])


def test_a_robot_error_in_the_simulator_fails_the_run(tmp_path):
    (tmp_path / "bad.bzz").write_text("function step() {\n  x = pose.position.x\n}\n")  # workers have no position
    p = buzzpy("run", "bad.bzz", "--guides", "0", "--workers", "2", "--time-limit", "1", "--size", "15", cwd=tmp_path)
    assert p.returncode == 1
    assert "robot 0: error: bad.bzz:2:" in p.stdout and "expected table, got nil" in p.stdout


def test_bad_scenario_is_a_clear_error(tmp_path):
    (tmp_path / "s.toml").write_text('script = "x.bzz"\nspeed = 3\n')
    p = buzzpy("run", "--scenario", "s.toml", cwd=tmp_path)
    assert p.returncode == 2 and "unknown scenario settings: speed" in p.stderr


def test_a_param_nobody_reads_is_refused_and_the_hosts_own_are_not(tmp_path):
    (tmp_path / "wander.bzz").write_text(WANDER)
    run = ("run", "wander.bzz", "--guides", "0", "--workers", "2", "--time-limit", "1", "--size", "15", "--no-render")
    p = buzzpy(*run, "--param", "greting=hi", cwd=tmp_path)
    assert p.returncode == 2 and "the script never reads 'greting'" in p.stderr
    p = buzzpy(*run, "--param", "workers_needed=2", "--param", "ends_when=found", cwd=tmp_path)
    assert p.returncode == 0, p.stderr
