"""``buzzpy asm X.basm [-o X.bo]``"""
from __future__ import annotations

from buzzpy.cli.common import report, strip_ext, write_program
from buzzpy.errors import BuzzError


def add_arguments(p) -> None:
    p.add_argument("assembly", help="the .basm file")
    p.add_argument("-o", "--output", help="bytecode file (default: X.bo)")
    p.add_argument("-d", "--debug-info", help="debug info file (default: X.bdb)")


def run(args) -> int:
    from buzzpy.bytecode.assembly import assemble
    from buzzpy.bytecode.basm import read_basm
    try:
        with open(args.assembly, encoding="latin-1") as f:
            program = assemble(read_basm(f.read(), args.assembly))
    except OSError as err:
        print(f"buzzpy asm: cannot read '{args.assembly}': {err.strerror}")
        return 1
    except BuzzError as err:
        return report(err)
    out = args.output or strip_ext(args.assembly, ".basm") + ".bo"
    write_program(program, out, args.debug_info)
    return 0
