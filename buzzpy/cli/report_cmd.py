"""``buzzpy report RESULTS.parquet -o report/``: plots in the paper's form and a Markdown report."""
from __future__ import annotations

import os
import sys


def add_arguments(p) -> None:
    p.add_argument("results", help="a results file written by 'buzzpy sweep'")
    p.add_argument("-o", "--output", metavar="DIR", default="report", help="folder for report.md and the PNGs "
                   "(default report/)")


def run(args) -> int:
    if not os.path.exists(args.results):
        print(f"buzzpy report: no results file '{args.results}'", file=sys.stderr)
        return 2
    try:
        from buzzpy.experiments.report import write_report
    except ImportError as err:
        print(f"buzzpy report: needs pandas, statsmodels and matplotlib: pip install 'buzzpy[cluster]' ({err})",
              file=sys.stderr)
        return 2
    try:
        path = write_report(args.results, args.output)
    except (OSError, ValueError) as err:
        print(f"buzzpy report: cannot read '{args.results}': {err}", file=sys.stderr)
        return 2
    print(f"report: {path}")
    return 0
