"""Solving a problem: :func:`solve`, the one entry point of every method.

It validates the options and the pins, asks :func:`models.require_method`
whether the method handles the problem, and hands over to the method's
driver (:data:`DRIVERS`): the NLP's multistart (:mod:`multistart`), the exact
co-spherical reduction, or the paper's sweep.  Every configuration any driver
returns has been re-checked by :func:`models.check_configuration` (numpy
kinematics, independent of the solver) on its way into the result; one that
fails is dropped and counted in ``rejected``.
"""

from __future__ import annotations

import math
import time
from typing import Any, Callable

import numpy as np

from ..core.errors import InputError
from ..core.models import GENERAL, MODEL2, PREFIX, require_method, structure
from ..core.options import SolveOptions, plain
from ..core.problem import Problem
from ..exact.families import COARSE_LINK_CM, link_families
from ..exact.familymap import family_map
from ..exact.model2 import model2_candidates, model2_measure
from ..exact.prefix_reduction import solve_after_prefix
from ..exact.sweep import solve_model1, solve_model2, sweep_grid
from ..runtime.deadline import Deadline
from ..runtime.serial import serialised
from .multistart import solve_nlp
from .near import solve_near
from .results import Result
from .solution_set import SolutionCollector
from .stats import ExactStats, SweepStats

Driver = Callable[[Problem, dict[int, float], SolveOptions, Deadline], Result]


def validate_pins(
    problem: Problem, pin_k1: float | None, pin_phi1: float | None, more: dict[int, float] | None = None
) -> dict[int, float]:
    """Pins as flat variable index to value, each a finite number inside its
    range on a section before the object circle; otherwise an InputError."""
    requested: dict[int, float | None] = {0: plain(pin_k1), 2: plain(pin_phi1)}
    n = problem.robot.n_sections
    for index, extra in ((plain(i), plain(v)) for i, v in (more or {}).items()):
        if isinstance(index, bool) or not isinstance(index, int) or not 0 <= index < 3 * n:
            raise InputError(f"pin index {index!r} is not a variable of a {n}-section arm")
        requested[index] = extra
    pins: dict[int, float] = {}
    lower, upper = problem.robot.lower.reshape(-1), problem.robot.upper.reshape(-1)
    for index, value in sorted(requested.items()):
        if value is None:
            continue
        name = f"{('k', 's', 'phi')[index % 3]}{index // 3 + 1}"
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
            raise InputError(f"pin {name} must be a finite number, got {value!r}")
        if not lower[index] - 1e-12 <= value <= upper[index] + 1e-12:
            raise InputError(f"pin {name} = {value} is outside its range [{lower[index]}, {upper[index]}]")
        if index // 3 >= problem.model.first_on_circle:
            raise InputError(
                f"{problem.model.label} puts section {index // 3 + 1} on the circle: {name} cannot be pinned"
            )
        pins[index] = float(value)
    return pins


def check_starts(problem: Problem, options: SolveOptions) -> None:
    """Refuse ``starts = 0`` where the nlp method would have nothing to start from: a problem
    without closed-form seeds (:data:`models.GENERAL`: Model 3, the special situation, and
    the n-section models without exact prefixes), whose only starts are Sobol starts.
    (``near``, which starts from its reference too, does not ask.)"""
    if options.method != "nlp" or options.starts != 0:
        return
    if structure(problem.robot, problem.model) == GENERAL:
        raise InputError(
            f"starts = 0 leaves the nlp method no start: {problem.model.label} of a {problem.robot.n_sections}-section "
            "arm has no closed-form seed, so Sobol starts are its only starts (give starts >= 1; default 64)"
        )


def drive(
    problem: Problem, pins: dict[int, float], options: SolveOptions, deadline: Deadline, reference: Any
) -> Result:
    """The method's driver (:data:`DRIVERS`), or :func:`near.solve_near` for
    the objective ``near``, which needs a reference and the nlp method (a
    reference is for ``near`` only); :func:`check_starts` first."""
    if options.objective != "near":
        if reference is not None:
            raise InputError(f"a reference is used by objective near only, not {options.objective}")
        check_starts(problem, options)
        return DRIVERS[options.method](problem, pins, options, deadline)
    if reference is None:
        raise InputError("objective near needs a reference configuration (--reference)")
    if options.method != "nlp":
        raise InputError(f"objective near is solved by method nlp, not {options.method}")
    return solve_near(problem, pins, options, deadline, reference)


def _solve_exact(problem: Problem, pins: dict[int, float], options: SolveOptions, deadline: Deadline) -> Result:
    """The ``exact`` method: every root at a pin, the family map's
    representatives, or the Model-2 construction."""
    collector = SolutionCollector(problem)
    kind = structure(problem.robot, problem.model)
    if kind == PREFIX:
        # n-section arm pinned at its full prefix: every root, by the reduction behind it
        model = problem.model
        j = model.first_on_circle
        prefix = np.array([pins[i] for i in range(3 * (j - 2))]).reshape(j - 2, 3)
        kappa, phi = pins[3 * (j - 2)], pins[3 * (j - 2) + 2]
        for config in solve_after_prefix(problem.robot, model, problem.circle, prefix, kappa, phi):
            collector.add(config, len(collector.configs))
        return collector.result("exact", "feasible", ExactStats(family_method="pin"))
    if kind == MODEL2:
        for config in model2_candidates(problem.robot, problem.circle):
            collector.add(config, len(collector.configs))
        stats = ExactStats(model2_measure=model2_measure(problem.circle), family_method="distinct")
        return collector.result("exact", "feasible", stats)
    fmap = family_map(problem.robot, problem.circle, pins, options.grid, deadline=deadline)
    for node, fam in fmap.representatives(1):
        collector.add(fmap.nodes.configs[node], fam)
    stats = ExactStats(fmap.stats(), grid=list(map(int, fmap.nodes.grid_shape)), family_method=fmap.family_method)
    return _partial_if(not fmap.finished, collector.result("exact", "feasible", stats))


def _solve_sweep(problem: Problem, pins: dict[int, float], options: SolveOptions, deadline: Deadline) -> Result:
    """The ``sweep`` method: the paper's Algorithm 1 (:mod:`sweep`)."""
    collector = SolutionCollector(problem)
    if structure(problem.robot, problem.model) == MODEL2:
        candidates = solve_model2(problem.robot, problem.circle)
        for config in candidates:
            collector.add(config, len(collector.configs))
        stats = SweepStats(candidates=int(len(candidates)), family_method="distinct")
        return collector.result("sweep", "feasible", stats)
    kg, pg = sweep_grid(problem.robot, options.sweep_step)
    kappa1 = np.array([pins[0]]) if 0 in pins else kg
    phi1 = np.array([pins[2]]) if 2 in pins else pg
    found = solve_model1(problem.robot, problem.circle, kappa1, phi1, deadline=deadline)
    single = found.grid_shape == (1, 1)
    periodic = found.periodic and 2 not in pins
    labels = (
        np.arange(len(found.configs))
        if single
        else link_families(found.configs, found.cell, found.grid_shape, periodic, COARSE_LINK_CM)
    )
    for config, fam in zip(found.configs, labels):
        collector.add(config, int(fam))
    stats = SweepStats(
        grid=list(found.grid_shape),
        guesses=found.guesses,
        newton_converged=found.converged,
        family_method="pin" if single else "map",
    )
    return _partial_if(found.stopped, collector.result("sweep", "feasible", stats))


def _partial_if(stopped: bool, result: Result) -> Result:
    """The result, marked ``partial`` when the time limit stopped its search."""
    if stopped:
        result.status = "partial"
        result.stats["stopped_by_time_limit"] = True
    return result


#: method -> driver(problem, pins, options, deadline) -> Result.
DRIVERS: dict[str, Driver] = {"nlp": solve_nlp, "exact": _solve_exact, "sweep": _solve_sweep}


@serialised
def solve(
    problem: Problem,
    method: str = "nlp",
    objective: str = "feasible",
    pin_k1: float | None = None,
    pin_phi1: float | None = None,
    starts: int | None = None,
    seed: int = 0,
    grid: tuple[int, int] | None = None,
    sweep_step: float = 0.03,
    time_limit: float | None = None,
    pins: dict[int, float] | None = None,
    reference: Any = None,
    options: SolveOptions | None = None,
) -> Result:
    """Find the grasping configurations of a problem.

    Parameters
    ----------
    problem : Problem
    method, objective, starts, seed, grid, sweep_step, time_limit
        The settings, as the fields of :class:`options.SolveOptions` (which says
        what each does); or all of them at once as ``options``, not both (an
        InputError).
    pin_k1, pin_phi1 : float, optional
        Fix section 1's curvature (1/cm) and orientation (rad), the inputs of
        the paper's Algorithm 1: every solution at the pin is returned.
    pins : dict, optional
        More pinned variables, by flat index into ``[k1, s1, phi1, k2, ...]``
        (for n-section arms, pinning :attr:`models.GraspModel.prefix_variables`
        makes the problem square).
    reference : (n, 3) or (3n,) array-like, optional
        ``near``'s reference configuration (1/cm, cm, rad; for it only).
    options : SolveOptions, optional
        The settings as one value.

    Returns
    -------
    Result

    Raises
    ------
    InputError
        An unknown method or objective, a bad count or pin, ``starts = 0`` without closed-form seeds.
    UnsupportedMethod
        The method does not handle this problem or these pins (the error
        names the methods that do: :data:`models.METHOD_SUPPORT`).
    """
    if not isinstance(problem, Problem):
        raise InputError(f"problem must be a Problem (load_problem(path) reads a file), not {type(problem).__name__}")
    keywords = SolveOptions(method, objective, starts, seed, grid, sweep_step, time_limit)
    if options is None:
        options = keywords
    elif keywords != SolveOptions():
        raise InputError("give the solve settings as options=SolveOptions(...) or as keywords, not both")
    pinned = validate_pins(problem, pin_k1, pin_phi1, pins)
    require_method(options.method, problem.robot, problem.model, set(pinned))
    started = time.perf_counter()
    result = drive(problem, pinned, options, Deadline.after(options.time_limit), reference)
    result.seconds = time.perf_counter() - started
    return result
