"""The names and options a caller chooses: methods, objectives, solve settings.

Plain Python (no numpy), so that the command line can show its help and
check its arguments before any numerical package is imported.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields
from typing import Any, Mapping

from .errors import InputError
from .limits import MAX_PLANES, MAX_REFINE, MAX_SOLVES, MAX_STARTS, MAX_TOP, MAX_WORKERS, check_limit

#: Solving methods: IPOPT seeded by the exact map; the co-spherical reduction
#: alone; the paper's Algorithm 1.
METHODS = ("nlp", "exact", "sweep")
#: Objectives of the NLP (the other methods report ``feasible``); ``near``
#: (the grasp nearest a reference configuration) needs the reference.
OBJECTIVES = ("feasible", "max-wrap", "min-s1", "near")
#: The objectives a search over an object takes (no reference there).
GRASP_OBJECTIVES = tuple(o for o in OBJECTIVES if o != "near")


def plain(value: Any) -> Any:
    """A numpy scalar (``np.int64(4)``, ``np.float32(0.7)``, as arrays give them) as the Python
    number it holds, so that the checks take it as they take ``4`` and ``0.7`` and the answers'
    JSON can write it; anything else as it is.  Told apart without importing numpy (this module
    is plain Python)."""
    # a scalar or a 0-d array (ndim 0); an array of numbers (a gravity) is left to its own check
    return value.item() if type(value).__module__ == "numpy" and getattr(value, "ndim", None) == 0 else value


def plain_fields(options: Any) -> None:
    """:func:`plain` of every field of a frozen dataclass, in place (its ``__post_init__`` first)."""
    for f in fields(options):
        value = getattr(options, f.name)
        if plain(value) is not value:
            object.__setattr__(options, f.name, plain(value))


def check_choice(value: object, known: tuple[str, ...], what: str) -> str:
    """``value`` if it is one of ``known``, else an InputError naming them."""
    if not isinstance(value, str) or value not in known:
        raise InputError(f"unknown {what} {value!r} (known: {', '.join(known)})")
    return value


def check_count(value: object, what: str, low: int = 0, high: int | None = None) -> int:
    """A whole number >= ``low`` (not a bool) and at most ``high`` when given
    (the caps of :mod:`limits`), else an InputError."""
    if isinstance(value, bool) or not isinstance(value, int) or value < low:
        raise InputError(f"{what} must be an integer >= {low}, got {value!r}")
    return value if high is None else check_limit(value, high, what)


#: Largest mass (kg) or density (kg/m^3) accepted (:mod:`objects.mass`), and largest safety factor.
MAX_MASS = 1e9
MAX_SAFETY = 1e6


def check_amount(value: object, what: str, high: float, zero: bool = True) -> float:
    """A finite number in [0, ``high``] (not a bool) as a float, else an InputError; with ``zero``
    False the range said is (0, ``high``] (the caller refuses 0 with its own reason)."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise InputError(f"{what} must be a number, got {value!r}")
    if not (math.isfinite(value) and 0 <= value <= high):
        raise InputError(f"{what} must be in {'[' if zero else '('}0, {high:g}], got {value!r}")
    return float(value)


def check_density(value: object, what: str = "density") -> float:
    """A density (kg/m^3) in (0, :data:`MAX_MASS`], else an InputError: a density of 0 would
    be a weightless object in disguise; a mass of 0 says that."""
    density = check_amount(value, what, MAX_MASS, zero=False)
    if density == 0:
        raise InputError(f"{what} must be > 0 kg/m^3 (for a weightless object give mass 0), got {value!r}")
    return density


def check_seconds(value: object, what: str = "time limit") -> float | None:
    """None, or a positive finite number of seconds, else an InputError."""
    if value is None:
        return None
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not (math.isfinite(value) and value > 0):
        raise InputError(f"{what} must be a positive, finite number of seconds (None: no limit), got {value!r}")
    return float(value)


def check_address(value: object, what: str) -> str:
    """A ``HOST:PORT`` to listen on (``127.0.0.1:8787``, ``[::1]:8787``; port 0: any free one),
    else an InputError; the host is taken as given (the system resolves it when listening)."""
    host, sep, port = value.rpartition(":") if isinstance(value, str) else ("", "", "")
    valid_port = port.isascii() and port.isdigit() and int(port) <= 65535
    if not (sep and host and valid_port) or any(c.isspace() for c in host):
        raise InputError(f"{what} must be HOST:PORT (as 127.0.0.1:8787; port 0: any free one), got {value!r}")
    return value


#: Sobol starts of the nlp method besides its closed-form seeds, by default:
#: where a family map enumerates the solutions (Model 1 of a 3-section arm)
#: they only check that the answer does not depend on the map; elsewhere
#: (n-section arms, other models) they are one of the sources of seeds.
STARTS_WITH_MAP = 4
STARTS_WITHOUT_MAP = 16
#: Sobol starts used by default when no closed-form seed exists or none was found for the
#: circle (they are the only starts then); an explicit ``starts`` is used as given.
STARTS_WITHOUT_SEEDS = 64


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
        objective's best configuration found in each family (method nlp
        only: exact and sweep do not optimise, and refuse them).
    starts : int or None
        Sobol starts in the box besides the closed-form seeds (nlp), at most
        :data:`limits.MAX_STARTS`, used as given; None: :data:`STARTS_WITH_MAP`
        where a family map covers the problem, :data:`STARTS_WITHOUT_MAP`
        elsewhere (:meth:`sobol_starts`), and :data:`STARTS_WITHOUT_SEEDS`
        where no closed-form seed exists or none was found for the circle.
        0 is refused where the problem has no closed-form seeds at all
        (:func:`solver.check_starts`): nothing could start.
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
    starts: int | None = None
    seed: int = 0
    grid: tuple[int, int] | None = None
    sweep_step: float = 0.03
    time_limit: float | None = None

    def __post_init__(self) -> None:
        plain_fields(self)
        check_choice(self.method, METHODS, "method")
        check_choice(self.objective, OBJECTIVES, "objective")
        if self.method != "nlp" and self.objective in ("max-wrap", "min-s1"):
            # exact and sweep enumerate (one representative per family): nothing would optimise
            raise InputError(
                f"objective {self.objective} is optimised by method nlp only: {self.method} gives one "
                "representative per family (objective feasible)"
            )
        if self.starts is not None:
            if isinstance(self.starts, bool) or not isinstance(self.starts, int) or self.starts < 0:
                raise InputError(f"starts must be a non-negative integer, got {self.starts!r}")
            check_limit(self.starts, MAX_STARTS, "starts")
        check_count(self.seed, "seed")
        object.__setattr__(self, "time_limit", check_seconds(self.time_limit))
        if not (isinstance(self.sweep_step, (int, float)) and 0 < self.sweep_step <= 1):
            raise InputError(f"sweep step must be a fraction in (0, 1], got {self.sweep_step!r}")

    def sobol_starts(self, mapped: bool) -> int:
        """The Sobol starts to use: :attr:`starts`, or its default for a
        problem a family map covers (``mapped``) or not."""
        if self.starts is not None:
            return self.starts
        return STARTS_WITH_MAP if mapped else STARTS_WITHOUT_MAP


#: How the wrap coefficient a is read (:func:`circle.suitable_models`):
#: ``at-least`` (the on-circle sections can wrap at least a pi r, and at
#: their shortest at most one turn) or ``paper`` (the paper's eqs. 1-3:
#: sum(s_min) <= a pi r <= sum(s_max)).
WRAP_RULES = ("at-least", "paper")


@dataclass(frozen=True)
class GraspOptions:
    """How :func:`grasping.grasp_object` searches an object for grasps.

    The counts are capped (:mod:`limits`: planes and starts 100000, top
    10000, workers 256, max_solves 100000).

    Attributes
    ----------
    planes : int
        Spiral cutting planes through the grasp point (>= 1), besides the
        planes normal to the object's principal axes.
    wrap : float
        The wrap coefficient a in (0, 2]: the on-circle sections must be able
        to wrap at least ``a pi r`` (0.7 by default: Table I's circles and the
        example objects suit Model 1 or 2; the paper's a = 1 asks section 3
        alone to cover half of a 22.5 cm circle, which its 53.5 cm cannot).
    wrap_rule : str
        ``at-least`` or the paper's two-sided ``paper`` reading.
    method, objective : str
        Where each circle's configurations come from and what the NLP
        optimises (:mod:`search`): Model 1 of a 3-section arm from the exact
        (k1, s1) grid with ``exact`` and ``nlp`` (nlp then polishes each
        family's grasp under ``min-s1``), from the paper's sweep with
        ``sweep``; the other models from :func:`solver.solve` with the method
        (nlp where it does not handle the model) and the objective.
        ``max-wrap`` and ``feasible`` choose alike: every configuration
        already wraps the most.  ``min-s1`` needs ``nlp`` (the exact and
        sweep methods do not optimise): refused with the others.
    top : int
        Grasps to return (>= 1): the first ``top`` of the ranking.
    max_solves : int or None
        Largest number of (circle, model) pairs searched; None: every
        screened pair (the complete search).
    workers : int
        Processes for the search (>= 1); only the wall time depends on it.
    starts, seed : int
        The NLP's Sobol starts per circle and their seed.
    refine : int
        Circles whose plane is refined (tilted) per model: Model 1 towards
        the best fit of the cut, Model 2 towards an exact solution.
    friction : float
        Coulomb friction coefficient mu of the contacts (>= 0).
    gravity : (3,) float
        Direction of gravity (the load of the load margin), base frame.
    time_limit : float or None
        Seconds after which the search stops (status ``partial``).
    mass, density : float or None
        The object's mass (kg) or its density (kg/m^3, times its volume), not
        both; None: the object file's, else 1000 kg/m^3 (:mod:`objects.mass`).
        A mass of 0 is weightless: every penetration-free wrap holds.
    safety : float
        The safety factor a grasp must reach to hold: its payload (the largest
        weight it holds within its friction cones and the arm's limits) over
        the object's weight (:mod:`holding`).
    """

    planes: int = 256
    wrap: float = 0.7
    wrap_rule: str = "at-least"
    method: str = "nlp"
    objective: str = "max-wrap"
    top: int = 5
    max_solves: int | None = None
    workers: int = 1
    starts: int = 4
    seed: int = 0
    refine: int = 4
    friction: float = 0.5
    gravity: tuple[float, float, float] = (0.0, 0.0, -1.0)
    time_limit: float | None = None
    mass: float | None = None
    density: float | None = None
    safety: float = 2.0

    def __post_init__(self) -> None:
        plain_fields(self)
        check_choice(self.method, METHODS, "method")
        check_choice(self.objective, GRASP_OBJECTIVES, "objective")
        if self.mass is not None:
            object.__setattr__(self, "mass", check_amount(self.mass, "mass", MAX_MASS))
        if self.density is not None:
            object.__setattr__(self, "density", check_density(self.density))
        if self.mass is not None and self.density is not None:
            raise InputError("give the object's mass or its density, not both")
        object.__setattr__(self, "safety", check_amount(self.safety, "safety factor", MAX_SAFETY, zero=False))
        if self.safety == 0:
            raise InputError("safety factor must be > 0 (1: the payload equals the weight)")
        if self.objective == "min-s1" and self.method != "nlp":
            raise InputError(
                f"objective min-s1 needs method nlp: {self.method} does not optimise "
                "(with it, use feasible or max-wrap, which choose alike)"
            )
        check_choice(self.wrap_rule, WRAP_RULES, "wrap rule")
        check_count(self.planes, "planes", 1, MAX_PLANES)
        if isinstance(self.wrap, bool) or not isinstance(self.wrap, (int, float)) or not 0 < self.wrap <= 2:
            raise InputError(f"wrap must be in (0, 2], got {self.wrap!r}")
        check_count(self.top, "top", 1, MAX_TOP)
        if self.max_solves is not None:
            check_count(self.max_solves, "max solves", 0, MAX_SOLVES)
        check_count(self.workers, "workers", 1, MAX_WORKERS)
        check_count(self.starts, "starts", 0, MAX_STARTS)
        check_count(self.seed, "seed")
        check_count(self.refine, "refine", 0, MAX_REFINE)
        if isinstance(self.friction, bool) or not isinstance(self.friction, (int, float)):
            raise InputError(f"friction must be a number, got {self.friction!r}")
        if not (math.isfinite(self.friction) and 0 <= self.friction <= 10):
            raise InputError(f"friction must be in [0, 10], got {self.friction!r}")
        try:
            gravity = tuple(float(g) for g in self.gravity)
        except (TypeError, ValueError):
            raise InputError(f"gravity must be three numbers, got {self.gravity!r}") from None
        norm = math.sqrt(sum(g * g for g in gravity))
        largest = max((abs(g) for g in gravity), default=0.0)
        if len(gravity) == 3 and math.isfinite(largest) and largest > 0 and not 0 < norm < math.inf:
            # its squares overflow (1e300) or underflow (1e-200): only the direction counts, so scale it first
            gravity = tuple(g / largest for g in gravity)
            norm = math.sqrt(sum(g * g for g in gravity))
        if len(gravity) != 3 or not all(math.isfinite(g) for g in gravity) or norm == 0:
            raise InputError(f"gravity must be a non-zero finite 3-vector, got {self.gravity!r}")
        object.__setattr__(self, "gravity", tuple(g / norm for g in gravity))
        object.__setattr__(self, "time_limit", check_seconds(self.time_limit))


def check_settings(settings: Mapping[str, Any], besides: tuple[str, ...] = ()) -> None:
    """An InputError naming every keyword of ``settings`` that is no field of :class:`GraspOptions`,
    and the fields (and ``besides``, the caller's own keywords), so that a misspelt setting is
    refused before any work and says what was meant."""
    known = tuple(f.name for f in fields(GraspOptions))
    unknown = [repr(k) for k in settings if k not in known]
    if unknown:
        own = f"; besides them: {', '.join(besides)}" if besides else ""
        raise InputError(f"unknown grasp keyword {', '.join(unknown)} (the settings: {', '.join(known)}{own})")


def grasp_options(options: GraspOptions | None, settings: Mapping[str, Any]) -> GraspOptions:
    """The search settings given as one value or as keywords (:func:`check_settings`), not both."""
    if options is not None and settings:
        raise InputError("give the grasp settings as options=GraspOptions(...) or as keywords, not both")
    if options is not None and not isinstance(options, GraspOptions):
        raise InputError(
            f"options must be a GraspOptions (or give its fields as keywords), not {type(options).__name__}"
        )
    check_settings(settings, ("robot", "progress", "options"))
    return GraspOptions(**settings) if options is None else options
