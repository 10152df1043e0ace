"""``buzzpy view run.bzr [-o run.html]``: a recorded run as a page that replays it in the browser."""
from __future__ import annotations

import os
import sys


def add_arguments(p) -> None:
    p.add_argument("recording", help="a recording written by 'buzzpy run ... --record run.bzr'")
    p.add_argument("-o", "--output", metavar="HTML", help="the page to write (default: beside the recording, .html)")
    p.add_argument("--no-open", action="store_true", help="write the page without opening it in a browser")


def run(args) -> int:
    from buzzpy.replay.format import RecordingError, read_recording
    from buzzpy.replay.page import build_page
    if not os.path.isfile(args.recording):
        print(f"buzzpy view: no recording '{args.recording}'", file=sys.stderr)
        return 2
    try:
        rec = read_recording(args.recording)
    except RecordingError as err:
        print(f"buzzpy view: {err}", file=sys.stderr)
        return 2
    output = args.output or os.path.splitext(args.recording)[0] + ".html"
    page = build_page(rec, title=f"buzzpy replay: {os.path.basename(args.recording)}")
    try:
        with open(output, "w", encoding="utf-8") as f:
            f.write(page)
    except OSError as err:
        print(f"buzzpy view: cannot write '{output}': {err}", file=sys.stderr)
        return 2
    note = "" if rec.complete else " (the recording has no end: the run stopped early)"
    print(f"replay page: {output}, {rec.steps} steps of {len(rec.header['robots'])} robots{note}")
    if not args.no_open:
        import webbrowser
        if not webbrowser.open("file://" + os.path.abspath(output)):
            print("no browser found here: open the page by hand", file=sys.stderr)
    return 0
