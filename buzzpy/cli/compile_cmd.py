"""``buzzpy compile X.bzz [-o X.bo] [-d X.bdb] [-a X.basm]``"""
from __future__ import annotations

from buzzpy.cli.common import report, strip_ext, write_program
from buzzpy.errors import BuzzError


def add_arguments(p) -> None:
    p.add_argument("script", help="the .bzz source file")
    p.add_argument("-o", "--output", help="bytecode file (default: X.bo beside the script)")
    p.add_argument("-d", "--debug-info", help="debug info file (default: X.bdb beside the bytecode)")
    p.add_argument("-a", "--assembly", help="also write the textual assembly here")


def run(args) -> int:
    from buzzpy.bytecode.assembly import assemble
    from buzzpy.bytecode.basm import write_basm
    from buzzpy.compiler.driver import compile_to_assembly, read_source
    try:
        asm = compile_to_assembly(read_source(args.script), args.script)
        program = assemble(asm)
    except BuzzError as err:
        return report(err)
    out = args.output or strip_ext(args.script, ".bzz") + ".bo"
    write_program(program, out, args.debug_info)
    if args.assembly:
        with open(args.assembly, "w", encoding="latin-1") as f:
            f.write(write_basm(asm))
    return 0
