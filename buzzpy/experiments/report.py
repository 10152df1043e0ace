"""``buzzpy report``: the paper's figures and tables from a results file, ours beside the paper's.

Each plot is drawn only when the results hold the runs it needs (an egalitarian
series over worker counts, a hierarchical series over guide counts, more than
one strategy, ...); the report says which ones it left out and why, so a
partial sweep still gives a useful report.
"""
from __future__ import annotations

import math
import os

import pandas as pd

from buzzpy.experiments import analysis, paper


def _pyplot():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def _panels(plt, kinds: list[str], ylabel: str):
    # wide enough for the figure title even with a single panel
    fig, axes = plt.subplots(1, len(kinds), figsize=(max(4.2 * len(kinds), 7.0), 3.6), squeeze=False, sharey=True)
    for ax, kind in zip(axes[0], kinds):
        ax.set_title(kind)
        ax.grid(alpha=0.3)
    axes[0][0].set_ylabel(ylabel)
    return fig, axes[0]


def plot_success_vs_robots(table: pd.DataFrame, path: str) -> bool:
    """Fig. 3 A-C: egalitarian success rate against the number of workers, a line per arena size."""
    egal = table[table["strategy"] == "egalitarian"]
    if egal["workers"].nunique() < 2:
        return False
    plt = _pyplot()
    kinds = sorted(egal["arena_kind"].unique())
    fig, axes = _panels(plt, kinds, "success rate")
    for ax, kind in zip(axes, kinds):
        for size, group in egal[egal["arena_kind"] == kind].groupby("size_m"):
            group = group.sort_values("workers")
            ax.plot(group["workers"], group["success_rate"], marker="o", label=f"{size:g} m")
        ax.set_xlabel("workers")
        ax.set_ylim(-0.05, 1.05)
        ax.legend(fontsize=8)
    fig.suptitle("Egalitarian control: success against swarm size")
    _save(fig, path)
    return True


def plot_time_vs_guides(table: pd.DataFrame, path: str) -> bool:
    """Fig. 6 A-C: hierarchical normalised time against guides; the paper's means dashed."""
    hier = table[(table["strategy"] == "hierarchical") & table["mean_time_s"].notna()]
    if hier["guides"].nunique() < 2:
        return False
    plt = _pyplot()
    kinds = sorted(hier["arena_kind"].unique())
    fig, axes = _panels(plt, kinds, "normalised time (of 3.33 h)")
    for ax, kind in zip(axes, kinds):
        for i, (size, group) in enumerate(hier[hier["arena_kind"] == kind].groupby("size_m")):
            group = group.sort_values("guides")
            line, = ax.plot(group["guides"], group["mean_normalised_time"], marker="o", label=f"{size:g} m")
            ref = paper.HIERARCHICAL_TIME_S.get((paper.paper_kind(kind), int(size)))
            if ref:
                ax.plot(paper.GUIDE_COUNTS, [t / 12000 for t in ref], linestyle="--", color=line.get_color(),
                        alpha=0.6, label=f"{size:g} m (paper)")
        ax.set_xlabel("guides")
        ax.legend(fontsize=7)
    fig.suptitle("Hierarchical control: time against guides (dashed: the paper)")
    _save(fig, path)
    return True


def fig5_configurations(table: pd.DataFrame) -> pd.DataFrame:
    """One configuration per arena and strategy for Fig. 5: at the paper's cost of 16 where
    there is one (else the one with the most runs), so that 64 egalitarian workers are not set
    beside 2 guides and 10 workers."""
    table = table.copy()
    table["arena"] = table["arena_kind"] + " " + table["size_m"].map(lambda s: f"{s:g} m")
    table["at_cost"] = table["robot_cost"] == paper.UNIFORM_COST
    return table.sort_values(["at_cost", "runs"], kind="stable").groupby(["arena", "strategy"]).tail(1)


def plot_strategies(table: pd.DataFrame, path: str) -> bool:
    """Fig. 5: the strategies side by side, success rate and time, per arena."""
    if table["strategy"].nunique() < 2:
        return False
    plt = _pyplot()
    best = fig5_configurations(table)
    arenas = sorted(best["arena"].unique())
    strategies = sorted(best["strategy"].unique())
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 3.8))
    width = 0.8 / len(strategies)
    for i, strategy in enumerate(strategies):
        rows = best[best["strategy"] == strategy].set_index("arena").reindex(arenas)
        xs = [k + i * width for k in range(len(arenas))]
        ax1.bar(xs, rows["success_rate"].fillna(0), width, label=strategy)
        ax2.bar(xs, rows["mean_normalised_time"].fillna(0), width, label=strategy)
    for ax, label in ((ax1, "success rate"), (ax2, "normalised time (successes)")):
        ax.set_xticks([k + 0.4 - width / 2 for k in range(len(arenas))], arenas, rotation=30, fontsize=8)
        ax.set_ylabel(label)
        ax.grid(alpha=0.3, axis="y")
    ax1.legend(fontsize=8)
    fig.suptitle(f"The three strategies (at a cost of {paper.UNIFORM_COST} where measured)")
    _save(fig, path)
    return True


def plot_model(table: pd.DataFrame, path: str) -> bool:
    """Fig. 4 A-F: the Poisson/Erlang model's time against the empirical mean time."""
    data = table[table["mean_time_s"].notna() & table["model_time_s"].map(math.isfinite)]
    if data.empty:
        return False
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(5, 4.5))
    for strategy, group in data.groupby("strategy"):
        ax.scatter(group["model_time_s"], group["mean_time_s"], label=strategy or "(no strategy)")
    top = max(data["model_time_s"].max(), data["mean_time_s"].max()) * 1.1
    ax.plot([0, top], [0, top], color="grey", linestyle=":", label="model = empirical")
    _label(ax, "model E[T_n] (s)", "empirical mean time (s)", "Model against simulation")
    _save(fig, path)
    return True


def plot_find_times(found: pd.DataFrame, path: str) -> bool:
    """Fig. 6 G: the mean time to find the targets against their number, a line per guide
    count (the paper's is about flat)."""
    if found.empty or found["targets"].nunique() < 2:
        return False
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(5.5, 4))
    for (kind, size, guides), group in found.groupby(["arena_kind", "size_m", "guides"]):
        group = group.sort_values("targets")
        ax.plot(group["targets"], group["mean_find_time_s"], marker="o", label=f"{guides} guides, {kind} {size:g} m")
    ax.set_xscale("log", base=2)
    ax.set_xticks(sorted(found["targets"].unique()), [str(int(t)) for t in sorted(found["targets"].unique())])
    ax.legend(fontsize=7)
    _label(ax, "targets", "mean time to find a target (s)", "Time to find the targets against their number")
    _save(fig, path)
    return True


def plot_coverage(curves: pd.DataFrame, path: str) -> bool:
    """Fig. 4 G-I: incremental coverage per time window, a line per strategy."""
    if curves.empty:
        return False
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(6, 4))
    for strategy, group in curves.groupby("strategy"):
        ax.plot(group["window_start_s"], group["coverage"], label=strategy or "(no strategy)")
    _label(ax, "time (s)", "new area per window (fraction of free area)", "Incremental coverage")
    _save(fig, path)
    return True


def _label(ax, xlabel: str, ylabel: str, title: str) -> None:
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    ax.set_title(title)


def _save(fig, path: str) -> None:
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    import matplotlib.pyplot as plt
    plt.close(fig)


def _markdown_table(df: pd.DataFrame, digits: int = 3) -> str:
    if df is None or df.empty:
        return "(no rows)\n"
    def cell(v):
        if v is None or (isinstance(v, float) and math.isnan(v)):
            return "–"
        if isinstance(v, float):
            return f"{v:.{digits}g}" if abs(v) < 1000 else f"{v:.0f}"
        return str(v)
    head = "| " + " | ".join(str(c) for c in df.columns) + " |"
    rule = "|" + "|".join("---" for _ in df.columns) + "|"
    body = ["| " + " | ".join(cell(v) for v in row) + " |" for row in df.itertuples(index=False)]
    return "\n".join([head, rule, *body]) + "\n"


def write_report(results_path: str, out_dir: str) -> str:
    """Write the plots and report.md into ``out_dir``; returns the report's path."""
    df = analysis.load(results_path)
    os.makedirs(out_dir, exist_ok=True)
    table = analysis.with_model(analysis.with_paper(analysis.summary(df))) if len(analysis.valid(df)) else pd.DataFrame()
    lines = [f"# Reproduction report: {os.path.basename(results_path)}", "",
             f"{len(df)} runs: {int(df['success'].sum())} successes, "
             f"{int((df['status'] == 'failure').sum())} failures, {int((df['status'] == 'error').sum())} errors "
             "(crashed or over the wall-time limit; left out of every table below).", ""]
    lines += _provenance_lines(df)
    main_rows, found = analysis.main_runs(df), analysis.find_times(df)
    figures = []
    if not table.empty:
        main = analysis.main_setting(table)
        figures = [("success_vs_robots.png", "Egalitarian success against workers (paper Fig. 3 A-C)",
                    plot_success_vs_robots, main),
                   ("time_vs_guides.png", "Hierarchical time against guides (paper Fig. 6 A-C)", plot_time_vs_guides, main),
                   ("strategies.png", "The strategies side by side (paper Fig. 5)", plot_strategies, main),
                   ("model_vs_empirical.png", "Model against empirical time (paper Fig. 4 A-F)", plot_model, main),
                   ("coverage.png", "Incremental coverage (paper Fig. 4 G-I)", plot_coverage,
                    analysis.coverage_curve(main_rows)),
                   ("find_times.png", "Time to find the targets against their number (paper Fig. 6 G)",
                    plot_find_times, found)]
    lines += ["## Figures", ""]
    for name, caption, draw, data in figures:
        if draw(data, os.path.join(out_dir, name)):
            lines += [f"![{caption}]({name})", "", f"*{caption}.*", ""]
        else:
            lines += [f"- {caption}: not drawn, the results lack the runs it needs.", ""]
    lines += _tables_section(df, table, main_rows, found)
    path = os.path.join(out_dir, "report.md")
    with open(path, "w") as f:
        f.write("\n".join(lines))
    return path


def _provenance_lines(df: pd.DataFrame) -> list[str]:
    """Which code made the runs: one line when it is one version, a warning when it is more
    (a resumed file may mix them, and their averages then mix two behaviours)."""
    made = pd.DataFrame({c: df[c].to_numpy() if c in df else [None] * len(df)
                         for c in ("code", "program")}).fillna("unrecorded").value_counts()
    if len(made) == 1:
        (code, program), = made.index
        return [f"All runs made by buzzpy sources {code}, mission program {program}.", ""]
    lines = [f"**The runs were made by {len(made)} versions of the code or the mission**; tables below "
             "average over them (\"unrecorded\": rows older than these fingerprints):", ""]
    lines += [f"- sources {code}, mission {program}: {n} run{'s' * (n != 1)}" for (code, program), n in made.items()]
    return lines + [""]


def _optional_table(title: str, table: pd.DataFrame, note: str) -> list[str]:
    """A section with a heading, the table and what its columns mean; nothing at all when
    the results hold none of the runs it needs."""
    if table.empty:
        return []
    return [f"## {title}", "", _markdown_table(table), "", note, ""]


def _tables_section(df: pd.DataFrame, table: pd.DataFrame, main: pd.DataFrame, found: pd.DataFrame) -> list[str]:
    """The tables; ``main`` holds the runs at the paper's main setting (one target, 5 m
    sensing), which the statistics over runs are about, ``found`` the time to find the targets."""
    lines = ["## Per configuration, with the paper's values", ""]
    if table.empty:
        return lines + ["No finished runs.", ""]
    shown = table[analysis.config(df) + ["runs", "success_rate", "mean_time_s", "paper_time_s", "model_time_s",
                                         "explored_area", "paper_explored", "first_detection_s",
                                         "neighbour_distance_m", "robot_cost"]
                  + [c for c in ("target_way_m", "time_per_way_s_per_m", "estimate_error_m") if c in table]]
    lines += [_markdown_table(shown), "",
              "paper_time_s: Table 3 (hierarchical, 10 workers). paper_explored: Tables 4 and 5. "
              "model_time_s: E[T_n] = n / (2 rho s_r v_r), n = 10 egalitarian, 1 with guides."
              + (" target_way_m: the shortest way a robot can drive from home to the target on the true "
                 "map; time_per_way_s_per_m: the successful runs' time over it; estimate_error_m: how far from the "
                 "source the first guide to find it placed it (where the chain is led)." if "target_way_m" in table else ""),
              ""]
    lines += ["## What the paper claims about success", ""] + [f"- {c}" for c in paper.SUCCESS_CLAIMS] + [""]
    lines += _optional_table(
        "Where the time goes (successful runs with guides)", analysis.time_split(main),
        "search_s: to the first detection; home_s: the finder locating the source, going home "
        "and waiting for the quorum; recruit_s: the bidding for the chain's slots; walk_s: the "
        "chain's walk to the target, until the required workers are in its zone.")
    lines += _optional_table(
        "Time to find the targets, with several (paper Fig. 6 G)", found,
        "targets_found: the share of the targets some robot detected before the run ended; "
        "mean_find_time_s: each run's mean time to the first detection of each target found, "
        "averaged over the runs (the paper finds it about constant across targets and guides).")
    reasons = analysis.failure_reasons(df)
    lines += ["## Why runs failed", "", _markdown_table(reasons), ""]
    hier = main[main["strategy"] == "hierarchical"]
    result = analysis.anova(hier) if len(hier) else None
    lines += ["## ANOVA of hierarchical normalised time (paper Table 6)", ""]
    if result is None:
        lines += ["Not computed: it needs successful hierarchical runs at two or more sizes, arena types "
                  "and guide counts.", ""]
    else:
        lines += [_markdown_table(result.reset_index().rename(columns={"index": "factor"}), 4), ""]
    pairs = analysis.tukey(hier) if len(hier) else None
    lines += ["## Tukey HSD between guide counts", ""]
    if pairs is None:
        lines += ["Not computed: it needs two or more guide counts with two or more successful runs each.", ""]
    else:
        lines += [_markdown_table(pairs, 4), "",
                  "The paper finds 6 vs 8 and 8 vs 10 guides not significantly different, all other pairs significant.", ""]
    errs = analysis.errors(df)
    if not errs.empty:
        lines += ["## Runs that ended in an error", "", _markdown_table(errs), ""]
    return lines
