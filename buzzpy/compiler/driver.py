"""The compiler's entry points: source text or a file in, Assembly or Program out."""
from __future__ import annotations

from buzzpy.errors import CompileError
from buzzpy.bytecode.assembly import Assembly, assemble
from buzzpy.bytecode.program import Program
from buzzpy.compiler import ast
from buzzpy.compiler.codegen import CodeGen
from buzzpy.compiler.include import resolve_includes
from buzzpy.compiler.parse import parse


def read_source(path: str) -> str:
    """Buzz strings are bytes: read the file as latin-1 so each byte is one character."""
    try:
        with open(path, "rb") as f:
            return f.read().decode("latin-1")
    except OSError as err:
        raise CompileError(f"cannot read '{path}': {err.strerror}") from None


def compile_to_assembly(text: str, file: str = "<script>") -> Assembly:
    """Compile Buzz source text to an Assembly (the .basm model)."""
    sources: dict[str, list[str]] = {file: text.splitlines()}

    def parse_file(path: str) -> ast.Script:
        source = read_source(path)
        sources[path] = source.splitlines()
        return parse(source, path)

    gen = CodeGen(sources)
    script = parse(text, file)
    resolve_includes(script, parse_file, lambda msg, span: gen.error(msg, span))
    asm = gen.generate(script)
    asm.name = file
    return asm


def compile_source(text: str, file: str = "<script>") -> Program:
    """Compile Buzz source text to a Program (bytecode, strings and debug info)."""
    return assemble(compile_to_assembly(text, file))


def compile_file(path: str) -> Program:
    return compile_source(read_source(path), path)
