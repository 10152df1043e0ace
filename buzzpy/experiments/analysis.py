"""From results rows to the paper's tables: group summaries, the model next to them, ANOVA.

Every function takes the results as a pandas DataFrame (``load``) and returns a
DataFrame, so the report and a researcher's notebook use the same numbers.
Runs with status "error" (crashed, or over the wall-time limit) say nothing about
the strategy, so the summaries leave them out and count them apart.
"""
from __future__ import annotations

import json

import pandas as pd

from buzzpy.experiments import model, paper
from buzzpy.sim.scenario import Scenario

CONFIG = ["strategy", "arena_kind", "size_m", "guides", "workers"]
# Settings that tell configurations apart too, where a results file holds more than one value
# of them (the paper's multi-target, doubled-sensing and 10x time-limit series): a table then
# has a column for each, and the paper's figures take the runs at the paper's main setting.
# The value is what rows made before the column was recorded held (None: always recorded).
VARIANTS = {"targets": 1, "worker_sensing_m": Scenario.worker_sensing_m, "time_limit_s": None}


def load(path: str) -> pd.DataFrame:
    return with_defaults(pd.read_parquet(path))


def with_defaults(df: pd.DataFrame) -> pd.DataFrame:
    """The variant columns filled in for rows older than them."""
    df = df.copy()
    for column, default in VARIANTS.items():
        if default is not None:
            df[column] = df[column].fillna(default) if column in df else default
    return df


def config(df: pd.DataFrame) -> list[str]:
    """The columns that identify a configuration in these results: ``CONFIG`` and the
    variants that take more than one value."""
    return CONFIG + [c for c in VARIANTS if c in df and df[c].nunique() > 1]


def main_setting(table: pd.DataFrame) -> pd.DataFrame:
    """The configurations at the paper's main setting (one target, 5 m worker sensing, the
    time limit most runs had): those the paper's figures are drawn from."""
    return table[_at_main_setting(table, table["runs"])]


def main_runs(df: pd.DataFrame) -> pd.DataFrame:
    """The runs at the paper's main setting, as ``main_setting`` picks configurations: what
    the statistics over runs (ANOVA, Tukey HSD, where the time goes, coverage) are about. A
    run with several targets ends at its last find or cleanup, a doubled sensing range
    changes the search: mixed in, they would stand for neither."""
    return df[_at_main_setting(df, pd.Series(1, index=df.index))]


def _at_main_setting(frame: pd.DataFrame, runs: pd.Series) -> pd.Series:
    keep = pd.Series(True, index=frame.index)
    for column, default in VARIANTS.items():
        if column not in frame or frame[column].nunique() < 2:
            continue
        if default is None:
            default = runs.groupby(frame[column]).sum().idxmax()
        keep &= frame[column] == default
    return keep


def valid(df: pd.DataFrame) -> pd.DataFrame:
    return df[df["status"] != "error"]


def summary(df: pd.DataFrame, by: list[str] | None = None) -> pd.DataFrame:
    """Per configuration (``config(df)`` unless ``by``): runs, success rate, mean time
    (successful runs), explored area, first detection, neighbour distance, cost."""
    by = config(df) if by is None else by
    ok = valid(df)
    rows = []
    for key, group in ok.groupby(by, sort=True):
        done = group[group["success"]]
        rows.append({**dict(zip(by, key if isinstance(key, tuple) else (key,))),
                     "runs": len(group), "successes": int(group["success"].sum()),
                     "success_rate": float(group["success"].mean()),
                     "mean_time_s": float(done["mission_time_s"].mean()) if len(done) else None,
                     "std_time_s": float(done["mission_time_s"].std()) if len(done) > 1 else None,
                     "mean_normalised_time": float(done["normalised_time"].mean()) if len(done) else None,
                     "explored_area": float(group["explored_area"].mean()),
                     "first_detection_s": _mean_or_none(group["first_detection_s"]),
                     "neighbour_distance_m": _mean_or_none(group["mean_neighbour_distance_m"]),
                     "robot_cost": float(group["robot_cost"].mean()),
                     **_columns_of_newer_rows(group, done)})
    return pd.DataFrame(rows)


def _columns_of_newer_rows(group: pd.DataFrame, done: pd.DataFrame) -> dict:
    """What runs record since the way to the target and the estimate's error were added
    (older rows have neither): the mean way, the successful runs' mean time per metre of it
    (a maze's way is three to eight times a street map's, so the times of different maps and
    seeds compare only per metre) and how far from the source the chain was sent."""
    if "target_way_m" not in group:
        return {}
    per_metre = (done["mission_time_s"] / done["target_way_m"]).dropna() if len(done) else pd.Series(dtype=float)
    out = {"target_way_m": _mean_or_none(group["target_way_m"]),
           "time_per_way_s_per_m": _mean_or_none(per_metre)}
    if "estimate_error_m" in group:
        out["estimate_error_m"] = _mean_or_none(group["estimate_error_m"])
    return out


# The mission's phases, each from the first robot's entering one of the script's states to
# the next: the search (to the first detection), the finder's locating the source, way home
# and quorum wait (to its recruiting, a state only a finder enters), the bidding for the
# chain's slots (to the chain's leaving) and the chain's walk (to the end).
PHASES = (("search_s", None, "locate"), ("home_s", "locate", "recruit"),
          ("recruit_s", "recruit", "lead"), ("walk_s", "lead", None))


def time_split(df: pd.DataFrame) -> pd.DataFrame:
    """Per configuration, the successful runs' mean time in each of ``PHASES``: where time
    against guides (C5) is won and lost. Only runs that recorded the script's states (and
    went through all of them: control with guides) count."""
    ok = valid(df)
    if "first_in_state_s" not in ok:
        return pd.DataFrame()
    by = config(df)
    rows = []
    for r in ok[ok["success"]].itertuples():
        states = _as_dict(r.first_in_state_s)
        split = {}
        for name, start, end in PHASES:
            t0 = 0.0 if start is None else states.get(start)
            t1 = float(r.mission_time_s) if end is None else states.get(end)
            split[name] = None if t0 is None or t1 is None else t1 - t0
        if all(v is not None for v in split.values()):
            rows.append({c: getattr(r, c) for c in by} | split)
    if not rows:
        return pd.DataFrame()
    table = pd.DataFrame(rows)
    out = table.groupby(by).mean().reset_index()
    out.insert(len(by), "runs", table.groupby(by).size().to_numpy())
    return out


def find_times(df: pd.DataFrame) -> pd.DataFrame:
    """Per configuration with several targets, the time to find them (the paper's C18, Fig.
    6 G): each run's mean over the targets some robot detected, then the mean over runs,
    beside the share of targets found at all (a target never found has no time; a mean over
    the found ones alone would flatter the configurations that find few). Only runs that
    recorded the targets' find times count."""
    ok = valid(df)
    if "target_found_s" not in ok:
        return pd.DataFrame()
    recorded = ok["target_found_s"].map(lambda v: isinstance(v, (str, dict)))   # null: made before the column
    ok = ok[(ok["targets"] > 1) & recorded]
    by = config(df) + ([] if "targets" in config(df) else ["targets"])
    rows = []
    for key, group in ok.groupby(by, sort=True):
        found = [_as_dict(v) for v in group["target_found_s"]]
        if not any(found):
            continue
        per_run = [sum(f.values()) / len(f) for f in found if f]
        rows.append({**dict(zip(by, key)), "runs": len(group),
                     "targets_found": sum(len(f) for f in found) / float(group["targets"].sum()),
                     "mean_find_time_s": sum(per_run) / len(per_run),
                     "successes": int(group["success"].sum())})
    return pd.DataFrame(rows)


def _as_dict(value) -> dict:
    """A dict column as the store keeps it (JSON text) or as a run made it; empty for a row
    made before the column was (read back as NaN)."""
    if isinstance(value, str):
        return json.loads(value)
    return dict(value) if isinstance(value, dict) else {}


def errors(df: pd.DataFrame) -> pd.DataFrame:
    return df[df["status"] == "error"][["run_id", "series", "arena_kind", "size_m", "guides", "workers", "seed", "error"]]


def failure_reasons(df: pd.DataFrame) -> pd.DataFrame:
    failed = valid(df)
    failed = failed[~failed["success"]]
    return failed.groupby(["strategy", "reason"]).size().reset_index(name="runs")


def with_paper(table: pd.DataFrame) -> pd.DataFrame:
    """The summary with the paper's mean time and explored area where it reports them."""
    out = table.copy()
    out["paper_time_s"] = [paper.hierarchical_time(r.arena_kind, r.size_m, int(r.guides))
                           if r.strategy == "hierarchical" and int(r.workers) == 10 else None
                           for r in table.itertuples()]
    out["paper_explored"] = [_paper_explored(r) for r in table.itertuples()]
    return out


def _paper_explored(r) -> float | None:
    if r.strategy == "hierarchical" and int(r.workers) == 10:
        return paper.HIERARCHICAL_EXPLORED.get((paper.paper_kind(r.arena_kind), int(r.size_m), int(r.guides)))
    if r.strategy == "egalitarian" and int(r.workers) == 16:
        return paper.EGALITARIAN_EXPLORED_16.get((paper.paper_kind(r.arena_kind), int(r.size_m)))
    return None


def with_model(table: pd.DataFrame, worker_sv: float = model.WORKER_SENSING_M2_PER_S,
               guide_sv: float = model.GUIDE_SENSING_M2_PER_S) -> pd.DataFrame:
    """The summary with the model's predicted time and the empirical minus predicted gap."""
    out = table.copy()
    out["model_time_s"] = [model.predicted_time(r.strategy, int(r.guides), int(r.workers), float(r.size_m),
                                                worker_sv, guide_sv) for r in table.itertuples()]
    out["model_gap_s"] = out["mean_time_s"] - out["model_time_s"]
    return out


def anova(df: pd.DataFrame, formula: str = "normalised_time ~ C(size_m) + C(arena_kind) + C(guides)"):
    """Type-II ANOVA of the successful runs (statsmodels OLS), or None when a factor has one level."""
    import statsmodels.api as sm
    from statsmodels.formula.api import ols
    data = valid(df)
    data = data[data["success"]]
    factors = [t.strip()[2:-1] for t in formula.split("~")[1].split("+")]
    if len(data) < 3 or any(data[f].nunique() < 2 for f in factors):
        return None
    fitted = ols(formula, data=data).fit()
    return sm.stats.anova_lm(fitted, typ=2)


def tukey(df: pd.DataFrame, factor: str = "guides", value: str = "normalised_time") -> pd.DataFrame | None:
    """Tukey HSD between the levels of ``factor`` (successful runs), or None with fewer than 2 levels."""
    from statsmodels.stats.multicomp import pairwise_tukeyhsd
    data = valid(df)
    data = data[data["success"]]
    if data[factor].nunique() < 2 or data.groupby(factor).size().min() < 2:
        return None
    result = pairwise_tukeyhsd(data[value].astype(float), data[factor].astype(str))
    table = result.summary().data
    return pd.DataFrame(table[1:], columns=table[0])


def coverage_curve(df: pd.DataFrame, by: list[str] = ["strategy"]) -> pd.DataFrame:
    """Mean incremental coverage per time window, per group (long format: group, window start, value).
    A run that ended before a window counts as covering nothing new in it."""
    rows = []
    for key, group in valid(df).groupby(by):
        series = [list(v) for v in group["coverage_increments"] if v is not None and len(v)]
        if not series:
            continue
        window = float(group["coverage_window_s"].dropna().iloc[0])
        length = max(len(s) for s in series)
        for k in range(length):
            value = sum(s[k] if k < len(s) else 0.0 for s in series) / len(series)
            rows.append({**dict(zip(by, key if isinstance(key, tuple) else (key,))),
                         "window_start_s": k * window, "coverage": value})
    return pd.DataFrame(rows)


def _mean_or_none(column: pd.Series) -> float | None:
    column = column.dropna()
    return float(column.mean()) if len(column) else None
