"""The paper's mission model (Materials and Methods): target detection as a Poisson process.

Robots of sensing radius s_r moving at v_r with density rho (robots per m²)
detect a stationary target as a Poisson process of intensity
``lambda = 2 rho s_r v_r``. The first detection time X is exponential:
``P(X > t) = exp(-lambda t)``, ``E[X] = 1 / lambda``; the time T_n for n robots
to arrive is Erlang(n, lambda) with ``E[T_n] = n / lambda``. The paper uses
n = 10 for egalitarian control (all ten workers must find the target
themselves) and n = 1 for hierarchical control (one guide finding it is enough),
with rho counting the robots that search (workers, respectively guides).

The sensing products s_r v_r below are the ones the paper's own worked example
implies (Fig. 4 caption, 120 m arena: 64 egalitarian workers take about 6000 s,
18 guides about 533 s): 0.1875 m²/s for a worker and 0.75 m²/s for a guide.
"""
from __future__ import annotations

import math

WORKER_SENSING_M2_PER_S = 0.1875
GUIDE_SENSING_M2_PER_S = 0.75


def intensity(robots: int, area_m2: float, sensing_speed_m2_per_s: float) -> float:
    """lambda = 2 rho s_r v_r, with rho = robots / area."""
    if area_m2 <= 0:
        raise ValueError("the area must be positive")
    return 2.0 * (robots / area_m2) * sensing_speed_m2_per_s


def survival(t: float, lam: float) -> float:
    """P(X > t): the chance that no robot has detected the target by time t."""
    return math.exp(-lam * t)


def expected_arrival_time(n: int, lam: float) -> float:
    """E[T_n] = n / lambda, the mean time for n arrivals (math.inf when lambda is 0)."""
    return math.inf if lam <= 0 else n / lam


def erlang_pdf(t: float, n: int, lam: float) -> float:
    """f(t) = lambda^n t^(n-1) e^(-lambda t) / (n-1)!"""
    if t <= 0:
        return 0.0
    return math.exp(n * math.log(lam) + (n - 1) * math.log(t) - lam * t - math.lgamma(n))


def predicted_time(strategy: str, guides: int, workers: int, size_m: float,
                   worker_sv: float = WORKER_SENSING_M2_PER_S, guide_sv: float = GUIDE_SENSING_M2_PER_S,
                   workers_needed: int = 10) -> float:
    """The model's expected mission time for one configuration, as the paper applies it:
    egalitarian waits for ``workers_needed`` worker arrivals, the strategies with guides
    for the first guide's detection."""
    area = size_m * size_m
    if strategy == "egalitarian" or guides == 0:
        return expected_arrival_time(workers_needed, intensity(workers, area, worker_sv))
    return expected_arrival_time(1, intensity(guides, area, guide_sv))
