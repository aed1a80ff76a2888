"""The names and options a caller chooses: methods, objectives, solve settings.

Plain Python (no numpy), so that the command line can show its help and
check its arguments before any numerical package is imported.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from .errors import InputError

#: Solving methods: IPOPT seeded by the exact map; the co-spherical reduction
#: alone; the paper's Algorithm 1.
METHODS = ("nlp", "exact", "sweep")
#: Objectives of the NLP (the other methods report ``feasible``); ``near``
#: (the grasp nearest a reference configuration) needs the reference.
OBJECTIVES = ("feasible", "max-wrap", "min-s1", "near")
#: The objectives a search over an object takes (no reference there).
GRASP_OBJECTIVES = tuple(o for o in OBJECTIVES if o != "near")


def check_choice(value: object, known: tuple[str, ...], what: str) -> str:
    """``value`` if it is one of ``known``, else an InputError naming them."""
    if not isinstance(value, str) or value not in known:
        raise InputError(f"unknown {what} {value!r} (known: {', '.join(known)})")
    return value


def check_count(value: object, what: str, low: int = 0) -> int:
    """A whole number >= ``low`` (not a bool), else an InputError."""
    if isinstance(value, bool) or not isinstance(value, int) or value < low:
        raise InputError(f"{what} must be an integer >= {low}, got {value!r}")
    return value


def check_seconds(value: object, what: str = "time limit") -> float | None:
    """None, or a positive finite number of seconds, else an InputError."""
    if value is None:
        return None
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not (math.isfinite(value) and value > 0):
        raise InputError(f"{what} must be a positive number of seconds, got {value!r}")
    return float(value)


@dataclass(frozen=True)
class SolveOptions:
    """How :func:`solver.solve` searches.

    Attributes
    ----------
    method : str
        One of :data:`METHODS`.
    objective : str
        One of :data:`OBJECTIVES`; ``feasible`` reports one representative per
        family (its most interior member on the (k1, phi1) map), ``near`` the
        one grasp nearest a reference (:mod:`near`), the others the
        objective's best configuration found in each family.
    starts : int
        Sobol starts in the box besides the closed-form seeds (nlp).
    seed : int
        Seed of the Sobol sequence.
    grid : (int, int) or None
        (k1, phi1) points of a full product grid for the family map instead
        of the adaptive map.
    sweep_step : float
        The sweep's (k1, phi1) step as a fraction of each range (the paper: 3 %).
    time_limit : float or None
        Seconds after which the NLP stops starting IPOPT calls and returns
        what it has, with status ``"partial"``.
    """

    method: str = "nlp"
    objective: str = "feasible"
    starts: int = 16
    seed: int = 0
    grid: tuple[int, int] | None = None
    sweep_step: float = 0.03
    time_limit: float | None = None

    def __post_init__(self) -> None:
        check_choice(self.method, METHODS, "method")
        check_choice(self.objective, OBJECTIVES, "objective")
        if isinstance(self.starts, bool) or not isinstance(self.starts, int) or self.starts < 0:
            raise InputError(f"starts must be a non-negative integer, got {self.starts!r}")
        check_count(self.seed, "seed")
        object.__setattr__(self, "time_limit", check_seconds(self.time_limit))
        if not (isinstance(self.sweep_step, (int, float)) and 0 < self.sweep_step <= 1):
            raise InputError(f"sweep step must be a fraction in (0, 1], got {self.sweep_step!r}")


@dataclass(frozen=True)
class GraspOptions:
    """How :func:`grasping.grasp_object` searches an object for grasps.

    Attributes
    ----------
    planes : int
        Cutting planes through the grasp point (>= 1).
    wrap : float
        The paper's wrap coefficient a in (0, 2].
    method, objective : str
        Passed to :func:`solver.solve` for each circle (a circle whose model
        the method does not handle is solved with nlp).
    top : int
        Grasps to return.
    max_solves : int or None
        Largest number of (circle, model) pairs solved (default ``4 * top``).
    workers : int
        Processes for the solves (>= 1).
    starts, seed : int
        The NLP's Sobol starts per circle and their seed.
    refine : int
        Model-2 circles whose plane is tilted towards an exact solution.
    time_limit : float or None
        Seconds after which no further circle is solved (status ``partial``).
    """

    planes: int = 256
    wrap: float = 1.0
    method: str = "nlp"
    objective: str = "max-wrap"
    top: int = 5
    max_solves: int | None = None
    workers: int = 1
    starts: int = 4
    seed: int = 0
    refine: int = 4
    time_limit: float | None = None

    def __post_init__(self) -> None:
        check_choice(self.method, METHODS, "method")
        check_choice(self.objective, GRASP_OBJECTIVES, "objective")
        check_count(self.planes, "planes", 1)
        if isinstance(self.wrap, bool) or not isinstance(self.wrap, (int, float)) or not 0 < self.wrap <= 2:
            raise InputError(f"wrap must be in (0, 2], got {self.wrap!r}")
        check_count(self.top, "top")
        if self.max_solves is not None:
            check_count(self.max_solves, "max solves")
        check_count(self.workers, "workers", 1)
        check_count(self.starts, "starts")
        check_count(self.seed, "seed")
        check_count(self.refine, "refine")
        object.__setattr__(self, "time_limit", check_seconds(self.time_limit))
