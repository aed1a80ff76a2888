"""What a solve counted, per method: the typed ``stats`` of a :class:`results.Result`.

Each is a :class:`core.stats.Stats`: its fields, in order, are the JSON's keys (those marked
optional only where that path counts them), and it reads like that dict (``result.stats["guesses"]``).
``family_method`` is ``"map"`` (families are connected pieces of the exact (k1, phi1) map),
``"pin"`` (every root at a pin is its own family) or ``"distinct"`` (no map).
``stopped_by_time_limit`` is there (True) only when the time limit stopped the search.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from ..core.stats import Stats, optional, spread
from ..exact.familymap import MapStats

__all__ = [
    "NO_FIT",
    "ExactStats",
    "MapStats",
    "NearFitStats",
    "NearSearchStats",
    "NearStats",
    "NlpStats",
    "NoFitStats",
    "PolishStats",
    "SolveStats",
    "SweepStats",
]

#: Why no IPOPT call is made when the bounds are empty.
NO_FIT = "no curvature of the on-circle sections fits the circle"


@dataclass(eq=False)
class NoFitStats(Stats):
    """The ``nlp`` method when no curvature fits the circle: no IPOPT call was made."""

    ipopt_calls: int = 0
    ipopt_successes: int = 0
    reason: str = NO_FIT


@dataclass(eq=False)
class PolishStats(Stats):
    """The IPOPT calls of the ``nlp`` method, all of them, from closed-form seeds and from random
    (Sobol) starts: counts, successes and median wall times (ms; None without a call)."""

    ipopt_calls: int
    ipopt_successes: int
    ipopt_success_rate: float | None
    ipopt_median_ms: float | None
    seeded_calls: int
    seeded_successes: int
    seeded_median_ms: float | None
    random_calls: int
    random_successes: int
    random_median_ms: float | None


@dataclass(eq=False)
class NlpStats(Stats):
    """The ``nlp`` method: the family map's counts (with a map), the seeds' source, why no start was
    made (``reason``, when none was) and the IPOPT calls."""

    map: MapStats | None = spread()
    family_method: str = "distinct"
    model2_measure: float | None = optional()
    prefix_seeds: int | None = optional()
    reason: str | None = optional()
    polish: PolishStats | None = spread()
    stopped_by_time_limit: bool | None = optional()


@dataclass(eq=False)
class ExactStats(Stats):
    """The ``exact`` method: the family map's counts and its grid's (k1, phi1) size, or the Model-2
    construction's measure (:func:`exact.model2.model2_measure`)."""

    map: MapStats | None = spread()
    model2_measure: float | None = optional()
    grid: list[int] | None = optional()
    family_method: str = "map"
    stopped_by_time_limit: bool | None = optional()


@dataclass(eq=False)
class SweepStats(Stats):
    """The ``sweep`` method: Model 2's candidates, or the sweep's (k1, phi1) grid size, its
    initial guesses and the Newton runs that converged."""

    candidates: int | None = optional()
    grid: list[int] | None = optional()
    guesses: int | None = optional()
    newton_converged: int | None = optional()
    family_method: str = "map"
    stopped_by_time_limit: bool | None = optional()


@dataclass(eq=False)
class NearFitStats(Stats):
    """The ``near`` search when no curvature fits the circle: no IPOPT call was made."""

    reason: str = NO_FIT
    ipopt_calls: int = 0


@dataclass(eq=False)
class NearSearchStats(Stats):
    """The ``near`` search's counts: the map's (with one), the closed-form seeds (without), the
    exact candidates and the IPOPT polishes (median wall time, ms; None without a call)."""

    map: MapStats | None = spread()
    family_method: str = "distinct"
    exact_seeds: int | None = optional()
    candidates: int = 0
    ipopt_calls: int = 0
    ipopt_successes: int = 0
    ipopt_median_ms: float | None = None


@dataclass(eq=False)
class NearStats(Stats):
    """The ``near`` objective: the search's counts, the canonical ``reference`` ((n, 3) rows),
    the nearest distance per family, the nearest one (dimensionless; None when none passed) and
    whether it was polished."""

    search: NearSearchStats | NearFitStats | None = spread()
    reference: list[list[float]] = field(default_factory=list)
    nearest_per_family: list[dict[str, Any]] = field(default_factory=list)
    distance: float | None = None
    polished: bool | None = optional()
    stopped_by_time_limit: bool | None = optional()


#: The stats of a solve, by method (and objective ``near``).
SolveStats = NoFitStats | NlpStats | ExactStats | SweepStats | NearStats
