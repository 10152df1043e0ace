"""``buzzpy exec X.bzz|X.bo``: the reference bzzrun's protocol (DECISIONS §1).

Robot id 1, top-level code only; ``X.bo: execution terminated correctly`` and a
blank line on stdout (exit 0), or ``X.bo: execution terminated abnormally at
SRC:LINE:COL : MESSAGE`` and a blank line on stderr (exit 1).
"""
from __future__ import annotations

import os
import sys

from buzzpy.cli.common import ByteWriter, strip_ext
from buzzpy.errors import BuzzError, BuzzRuntimeError


def add_arguments(p) -> None:
    p.add_argument("file", help="a .bzz script (compiled in memory), .bo bytecode (with its .bdb), "
                   "or - for a script on standard input")
    p.add_argument("--robot-id", type=int, default=1, help="the robot id (default 1, as bzzrun)")
    p.add_argument("--max-instructions", type=int, default=None,
                   help="stop a call after this many instructions (default 100 million)")


def describe_error(vm, err: BuzzRuntimeError) -> str:
    span = err.span or vm.location(err.offset)
    where = f"{span.file}:{span.line}:{span.col}" if span else f"bytecode offset {err.offset}"
    return f"{where} : {err.message}"


def execute_file(path: str, stdout, stderr, robot_id: int = 1, max_instructions: int | None = None) -> int:
    """Run a script as bzzrun does, writing to the given binary ``stdout`` and text
    ``stderr``; return the exit status."""
    from buzzpy.vm.api import VM
    name = strip_ext(path, ".bzz") + ".bo" if not path.endswith(".bo") else path
    out = ByteWriter(stdout)
    vm_args = {"robot_id": robot_id, "output": out.line, "allow_io": True}
    if max_instructions:
        vm_args["max_instructions"] = max_instructions
    vm = VM(**vm_args)
    if path == "-":
        name = "<stdin>.bo"
    elif not os.path.exists(path):
        stderr.write(f"buzzpy exec: cannot open '{path}': no such file\n")
        return 1
    try:
        if path == "-":      # a script on standard input
            vm.load_source(sys.stdin.buffer.read().decode("latin-1"), "<stdin>")
        else:
            vm.load_file(path)
        vm.run_script()
    except BuzzRuntimeError as err:
        out.flush()
        stderr.write(f"{name}: execution terminated abnormally at {describe_error(vm, err)}\n")
        for line in err.called_from():
            stderr.write(f"  {line}\n")
        stderr.write("\n")
        return 1
    except BuzzError as err:
        out.flush()
        stderr.write((err.render() if hasattr(err, "render") else str(err)) + "\n")
        return 1
    out.write(f"{name}: execution terminated correctly\n\n")
    out.flush()
    return 0


def run(args) -> int:
    return execute_file(args.file, sys.stdout, sys.stderr, args.robot_id, args.max_instructions)
