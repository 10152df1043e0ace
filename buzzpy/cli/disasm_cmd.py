"""``buzzpy disasm X.bo [-o X.basm]``: text that ``buzzpy asm`` turns back into the same bytes."""
from __future__ import annotations

import os
import sys

from buzzpy.cli.common import report, strip_ext
from buzzpy.errors import BuzzError


def add_arguments(p) -> None:
    p.add_argument("bytecode", help="the .bo file (its .bdb, if beside it, adds source positions)")
    p.add_argument("-o", "--output", help="write here instead of standard output")


def run(args) -> int:
    from buzzpy.bytecode.basm import write_basm
    from buzzpy.bytecode.disasm import disassemble
    from buzzpy.bytecode.program import Program
    try:
        with open(args.bytecode, "rb") as f:
            data = f.read()
        bdb_path = strip_ext(args.bytecode, ".bo") + ".bdb"
        debug = Program.read_bdb(open(bdb_path, "rb").read()) if os.path.exists(bdb_path) else {}
        text = write_basm(disassemble(Program.from_bo(data, debug)))
    except OSError as err:
        print(f"buzzpy disasm: cannot read '{args.bytecode}': {err.strerror}", file=sys.stderr)
        return 1
    except BuzzError as err:
        return report(err)
    if args.output:
        with open(args.output, "w", encoding="latin-1") as f:
            f.write(text)
    else:
        sys.stdout.buffer.write(text.encode("latin-1"))
    return 0
