"""``buzzpy``: compile, assemble, disassemble, execute and run Buzz scripts."""
from __future__ import annotations

import argparse
import importlib
import sys

import buzzpy

COMMANDS = {
    "compile": ("buzzpy.cli.compile_cmd", "compile a .bzz script to .bo bytecode (and .bdb debug info)"),
    "asm": ("buzzpy.cli.asm_cmd", "assemble a .basm file to .bo bytecode"),
    "disasm": ("buzzpy.cli.disasm_cmd", "disassemble .bo bytecode to .basm text"),
    "exec": ("buzzpy.cli.exec_cmd", "run a script's top-level code on one robot, like the reference bzzrun"),
    "run": ("buzzpy.cli.run_cmd", "run a script on a swarm of robots"),
    "sweep": ("buzzpy.cli.sweep_cmd", "run a grid of missions x seeds in parallel (Dask), saving Parquet rows"),
    "view": ("buzzpy.cli.view_cmd", "a recorded run (buzzpy run ... --record) as a replay page for the browser"),
    "report": ("buzzpy.cli.report_cmd", "plots and a Markdown report from a sweep's results"),
    "repl": ("buzzpy.cli.repl_cmd", "a Buzz prompt, alone or attached to a running swarm (debugger)"),
    "robot": ("buzzpy.cli.robot_cmd", "run a script on a real robot over Zenoh and a serial base"),
    "fake-base": ("buzzpy.cli.fake_base_cmd", "emulate a robot's serial base on a pseudo-terminal"),
}


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="buzzpy", description="Buzz, the swarm programming language, in Python.")
    parser.add_argument("--version", action="version", version=f"buzzpy {buzzpy.__version__}")
    parser.add_argument("--debug", action="store_true", help="show Python tracebacks of internal errors")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name, (module, help_text) in COMMANDS.items():
        p = sub.add_parser(name, help=help_text, description=help_text)
        importlib.import_module(module).add_arguments(p)
        p.set_defaults(module=module)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if not args.command:
        parser.print_help()
        return 0
    module = importlib.import_module(args.module)
    try:
        return module.run(args) or 0
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        return 1
    except Exception as err:  # noqa: BLE001 - a bug in buzzpy: report it without a traceback
        if args.debug:
            raise
        print(f"buzzpy: internal error: {type(err).__name__}: {err} (run with --debug for details)",
              file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
