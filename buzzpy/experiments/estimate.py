"""How long a sweep's unfinished runs will take, judged from the runs already finished.

A mission at 30 m takes a minute of a core, one at 60 m ten or more, and a run that fails
goes on to the time limit; before resuming a sweep, a user wants to know whether what is
left fits a night on a laptop or needs a cluster. The best guide is the sweep's own
results: a run left is expected to take the mean wall time of the finished runs at its grid
point, or failing that of its series at the same arena size (the size sets most of the
cost). Runs with neither are counted, not guessed.
"""
from __future__ import annotations

import json
from collections import defaultdict
from dataclasses import dataclass
from statistics import fmean

from buzzpy.experiments.task import point_columns


@dataclass
class Estimate:
    """The runs left of one series (or of the whole sweep) and what they should cost."""

    left: int = 0
    judged: int = 0               # runs left with finished runs like them
    core_s: float = 0.0           # the judged runs' expected wall time, summed

    @property
    def unjudged(self) -> int:
        return self.left - self.judged

    def add(self, wall_s: float | None) -> None:
        self.left += 1
        if wall_s is not None:
            self.judged += 1
            self.core_s += wall_s

    def describe(self) -> str:
        """', about 3.2 core-hours (...)', or '' when nothing is left."""
        if not self.left:
            return ""
        if not self.judged:
            return ", no finished run like them to judge their time by"
        text = f", about {duration(self.core_s, 'core-')}"
        if self.unjudged:
            text += f" for {self.judged} of them ({self.unjudged} with no finished run like them)"
        return text


def duration(seconds: float, unit_prefix: str = "") -> str:
    """'40 minutes', '3.2 hours', '14 hours' (with a prefix: '40 core-minutes')."""
    if seconds < 3600:
        minutes = max(1, round(seconds / 60))
        return f"{minutes} {unit_prefix}minute{'s' if minutes > 1 else ''}"
    hours = seconds / 3600
    return f"{hours:.1f} {unit_prefix}hours" if hours < 10 else f"{hours:.0f} {unit_prefix}hours"


def _point_text(point) -> str:
    """A grid point as the results file keeps it (JSON text with sorted keys)."""
    return point if isinstance(point, str) else json.dumps(point, sort_keys=True)


def estimate(runs: list, rows: list[dict], done: set[str]) -> dict[str, Estimate]:
    """Per series, the runs of ``runs`` not in ``done`` and their expected cost, from the
    wall times of ``rows`` (a results file's rows)."""
    by_point: dict[tuple, list[float]] = defaultdict(list)
    by_size: dict[tuple, list[float]] = defaultdict(list)
    for row in rows:
        wall = row.get("wall_time_s")
        if wall is None:
            continue
        by_point[(row["series"], _point_text(row.get("point", "{}")))].append(float(wall))
        by_size[(row["series"], float(row.get("size_m") or 30))].append(float(wall))
    out: dict[str, Estimate] = {}
    for run in runs:
        est = out.setdefault(run.series, Estimate())
        if run.run_id in done:
            continue
        columns = point_columns(run)      # what the run's row will say: the same keys as ``rows``'
        like = (by_point.get((run.series, _point_text(columns["point"])))
                or by_size.get((run.series, columns["size_m"])))
        est.add(fmean(like) if like else None)
    return out


def total(estimates: dict[str, Estimate]) -> Estimate:
    whole = Estimate()
    for est in estimates.values():
        whole.left += est.left
        whole.judged += est.judged
        whole.core_s += est.core_s
    return whole
