"""Reading entries: a prompt with history and completion on a terminal, plain lines on a pipe.

On a terminal, prompt_toolkit gives history (kept in ``~/.buzzpy_history``) and completion
of globals, table fields (``t.`` then Tab) and commands; without it (or with TERM=dumb) the
standard library's ``input`` with readline does. On a pipe or a file there is no prompt:
each entry's output follows on its own lines, so a session can be scripted and tested.
"""
from __future__ import annotations

import os
import re
import sys

from buzzpy.repl.console import Console, needs_more
from buzzpy.vm.values import Table

PROMPT, MORE = "buzz> ", "...   "


def run(console: Console, stdin=None, stdout=None, banner: str | None = None) -> int:
    stdin = stdin or sys.stdin
    stdout = stdout or sys.stdout
    interactive = stdin.isatty() and stdout.isatty()
    if interactive and banner:
        stdout.write(banner + "\n")
    read = _prompter(console) if interactive else None
    while not console.finished:
        entry = _read_entry(read, stdin, console)
        if entry is None:
            break
        for line in console.handle(entry):
            stdout.write(line + "\n")
        stdout.flush()
    return 0


def _read_entry(read, stdin, console) -> str | None:
    lines: list[str] = []
    while True:
        prompt = console_prompt(console) if not lines else MORE
        if read is not None:
            try:
                line = read(prompt)
            except EOFError:
                return None if not lines else "\n".join(lines)
            except KeyboardInterrupt:
                lines = []
                continue
        else:
            line = stdin.readline()
            if not line:
                return None if not lines else "\n".join(lines)
            line = line.rstrip("\n")
        lines.append(line)
        text = "\n".join(lines)
        if not needs_more(text) or line.strip().startswith(":"):
            return text


def console_prompt(console) -> str:
    label = getattr(console.target, "prompt_label", None)
    return f"{label()}> " if label else PROMPT


def _prompter(console):
    """A function prompt -> line, raising EOFError at the end."""
    if os.environ.get("TERM") != "dumb":
        try:
            return _prompt_toolkit(console)
        except ImportError:
            pass
    try:
        import readline  # noqa: F401 - line editing and history for input()
    except ImportError:
        pass
    return input


def _prompt_toolkit(console):
    from prompt_toolkit import PromptSession
    from prompt_toolkit.completion import Completer, Completion
    from prompt_toolkit.history import FileHistory, InMemoryHistory

    class BuzzCompleter(Completer):
        def get_completions(self, document, complete_event):
            match = re.search(r":?[A-Za-z_][A-Za-z0-9_.]*$", document.text_before_cursor)
            word = match.group(0) if match else ""
            if word.startswith(":"):
                for name in console.commands:
                    if (":" + name).startswith(word):
                        yield Completion(":" + name, start_position=-len(word))
                return
            for name in completions(console, word):
                yield Completion(name, start_position=-len(word.rsplit(".", 1)[-1]))

    try:
        history = FileHistory(os.path.expanduser("~/.buzzpy_history"))
    except OSError:
        history = InMemoryHistory()
    session = PromptSession(history=history, completer=BuzzCompleter(), complete_while_typing=False)
    return lambda prompt: session.prompt(prompt)


def completions(console, word: str) -> list[str]:
    """Globals starting with ``word``, or the fields of a table for ``t.fi``."""
    vm = console.target.vm()
    if vm is None:
        return []
    path, _, last = word.rpartition(".")
    if not path:
        return sorted(n for n in vm.globals if n.startswith(word))
    value = vm.globals.get(path.split(".")[0])
    for part in path.split(".")[1:]:
        value = value.d.get(part) if isinstance(value, Table) else None
    if not isinstance(value, Table):
        return []
    return sorted(k for k in value.d if isinstance(k, str) and k.startswith(last))
