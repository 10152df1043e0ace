"""The paper's own numbers, for reports to set beside ours (MISSION.md §5, from its tables).

Times are seconds (the paper's normalised means times 12 000 s); arena sizes in metres.
"""
from __future__ import annotations

GUIDE_COUNTS = (2, 4, 6, 8, 10)

# C5 / Table 3: hierarchical mean mission time with 10 workers, by guides 2/4/6/8/10
HIERARCHICAL_TIME_S = {
    ("urban", 30): (526, 284, 213, 198, 192), ("urban", 60): (1323, 748, 602, 450, 464),
    ("urban", 120): (3537, 2180, 1637, 1244, 1154),
    ("maze", 30): (636, 381, 342, 318, 303), ("maze", 60): (1400, 928, 660, 551, 530),
    ("maze", 120): (4113, 2955, 2451, 1988, 1339),
    ("forest", 30): (406, 221, 198, 174, 164), ("forest", 60): (1606, 1042, 549, 604, 512),
    ("forest", 120): (6409, 3725, 3050, 1916, 1377),
}

# C9 / Table 4: hierarchical explored area, 2 guides (and 10 guides in urban)
HIERARCHICAL_EXPLORED = {
    ("urban", 30, 2): 0.735, ("urban", 60, 2): 0.626, ("urban", 120, 2): 0.513,
    ("urban", 30, 10): 0.899, ("urban", 60, 10): 0.850, ("urban", 120, 10): 0.743,
    ("maze", 30, 2): 0.749, ("maze", 60, 2): 0.619, ("maze", 120, 2): 0.534,
    ("forest", 30, 2): 0.772, ("forest", 60, 2): 0.723, ("forest", 120, 2): 0.665,
}

# The cost at which the paper compares its strategies (Fig. 5): 16 egalitarian workers, or
# 2 guides (3 each) + 10 workers
UNIFORM_COST = 16

# C10 / Table 5: egalitarian explored area with 16 workers
EGALITARIAN_EXPLORED_16 = {
    ("urban", 15): 0.999, ("urban", 30): 0.991, ("urban", 60): 0.928, ("urban", 120): 0.804,
    ("maze", 15): 0.999, ("maze", 30): 0.995, ("maze", 60): 0.897, ("maze", 120): 0.660,
    ("forest", 15): 0.984, ("forest", 30): 0.969, ("forest", 60): 0.965, ("forest", 120): 0.668,
}

# C2 / C3: what the paper reports about success
SUCCESS_CLAIMS = (
    "Hierarchical control with 2 guides and 10 workers succeeds in every run, in every arena (C3).",
    "Egalitarian control needs about 64 workers for 100 % success in the 120 m arenas, "
    "against 2 guides + 10 workers (cost 16) for hierarchical control (C2).",
    "Egalitarian success rises with the number of workers and falls with arena size (C1, Fig. 3).",
)

# C6 / Table 6: guide-count pairs whose times do NOT differ significantly (Tukey HSD)
NOT_SIGNIFICANT_GUIDE_PAIRS = ((6, 8), (8, 10))


# Our arena kinds that stand for the paper's: the MovingAI maps it used, and our generators
PAPER_KIND = {"street": "urban", "mazes": "maze"}


def paper_kind(kind: str) -> str:
    """The paper's arena type ("urban", "maze", "forest") for one of our arena kinds."""
    return PAPER_KIND.get(kind, kind)


def hierarchical_time(kind: str, size_m: float, guides: int) -> float | None:
    times = HIERARCHICAL_TIME_S.get((paper_kind(kind), int(size_m)))
    if times is None or guides not in GUIDE_COUNTS:
        return None
    return float(times[GUIDE_COUNTS.index(guides)])
