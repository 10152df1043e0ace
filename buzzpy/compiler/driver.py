"""The compiler's entry points: source text or a file in, Assembly or Program out."""
from __future__ import annotations

import sys
import threading
from typing import Callable

from buzzpy.errors import CompileError, Span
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


MAX_DEPTH_FRAMES = 200_000      # Python frames the compiler may use: about 10,000 levels of nesting
COMPILER_STACK_BYTES = 512 * 1024 * 1024


def compile_to_assembly(text: str, file: str = "<script>") -> Assembly:
    """Compile Buzz source text to an Assembly (the .basm model).

    Parsing, building the tree and generating code recurse once per level of nesting, so the
    work runs in a thread with a deep stack: a thousand nested calls or a thousand-term sum
    compile, and nesting beyond what even that stack holds is a compile error."""
    return _with_deep_stack(_compile_to_assembly, text, file)


def _with_deep_stack(fn, *args):
    result: list = []

    def work() -> None:
        limit = sys.getrecursionlimit()
        sys.setrecursionlimit(MAX_DEPTH_FRAMES)
        try:
            result.append(fn(*args))
        except RecursionError:
            result.append(CompileError(f"{args[1]}: the script nests too deeply to compile "
                                       "(expressions or blocks inside one another, thousands deep)"))
        except BaseException as err:   # noqa: BLE001 - handed to the calling thread as it is
            result.append(err)
        finally:
            sys.setrecursionlimit(limit)

    previous = threading.stack_size(COMPILER_STACK_BYTES)
    try:
        worker = threading.Thread(target=work, name="buzzpy-compile")
        worker.start()
    finally:
        threading.stack_size(previous)
    worker.join()
    if isinstance(result[0], BaseException):
        raise result[0]
    return result[0]


MAX_NESTING = 2000     # brackets inside one another; far beyond any real script, and it compiles fast


def scan_brackets(text: str, on_open: Callable[[int, int, int, str], None] | None = None) -> tuple[int, str | None]:
    """(brackets left open, the quote of a string left open) at the end of ``text``, skipping
    strings and comments; ``on_open(depth, line, col, line_text)`` is told of every opening."""
    depth, quote = 0, None
    for lineno, line in enumerate(text.splitlines(), 1):
        escaped = False
        for col, ch in enumerate(line, 1):
            if quote:
                if escaped:
                    escaped = False
                elif ch == "\\":
                    escaped = True
                elif ch == quote:
                    quote = None
            elif ch in "\"'":
                quote = ch
            elif ch == "#":
                break
            elif ch in "({[":
                depth += 1
                if on_open is not None:
                    on_open(depth, lineno, col, line)
            elif ch in ")}]":
                depth -= 1
    return depth, quote


def check_nesting(text: str, file: str) -> None:
    """A clear error, with its position, for brackets nested deeper than MAX_NESTING."""
    def opened(depth: int, lineno: int, col: int, line: str) -> None:
        if depth > MAX_NESTING:
            raise CompileError(f"Syntax error: more than {MAX_NESTING} brackets inside one another",
                               Span(file, lineno, col), line)
    scan_brackets(text, opened)


def _compile_to_assembly(text: str, file: str) -> Assembly:
    sources: dict[str, list[str]] = {file: text.splitlines()}

    def parse_file(path: str) -> ast.Script:
        source = read_source(path)
        sources[path] = source.splitlines()
        return parse(source, path)

    check_nesting(text, file)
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
