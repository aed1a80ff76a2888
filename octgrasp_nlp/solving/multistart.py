"""The NLP method: closed-form seeds and Sobol starts, polished by IPOPT.

For Model 1 of a 3-section arm the family map (:mod:`familymap`) gives one
seed per family (its most interior member; five spread members for the other
objectives); for Model 2 the exact and the paper's constructions; for other
well-determined arms the reduction behind sampled prefixes.  Sobol starts in
the box check that the NLP does not depend on those blindly: a converged
start that matches no family of the map opens a family of its own.  Every
IPOPT answer goes through the :class:`collector.SolutionCollector`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..core.models import COSPHERICAL, MODEL2, PREFIX, structure
from ..core.options import STARTS_WITHOUT_SEEDS, SolveOptions
from ..core.problem import Problem
from ..core.representation import fit_to_bounds
from ..core.sobol import sobol_starts
from ..exact.familymap import FamilyMap, family_map
from ..exact.model2 import model2_candidates, model2_measure
from ..exact.prefix_reduction import prefix_seeds
from ..exact.sweep import solve_model2
from ..optim.nlp import GraspNLP, cached_nlp
from ..runtime.deadline import Deadline
from .results import Result
from .solution_set import SolutionCollector
from .stats import NlpStats, NoFitStats, PolishStats


@dataclass(frozen=True)
class Seed:
    """One start of an IPOPT call.

    Attributes
    ----------
    config : (n, 3) float
    family : int or None
        Its family on the map, when it comes from the map.
    closed_form : bool
        From a closed-form method (exact already), not a random start.
    """

    config: np.ndarray
    family: int | None
    closed_form: bool


def _closed_form_seeds(
    problem: Problem, bounds: tuple[np.ndarray, np.ndarray], pins: dict[int, float], options: SolveOptions
) -> tuple[list[Seed], FamilyMap | None, NlpStats]:
    """The seeds from closed-form methods, the family map (Model 1 of a
    3-section arm) and the stats they add."""
    robot, model, circle = problem.robot, problem.model, problem.circle
    kind = structure(robot, model)
    if kind == COSPHERICAL:
        # The map takes pins on k1 and phi1; other pins only bound the NLP.
        fmap = family_map(robot, circle, pins, options.grid)
        picks = fmap.representatives(1 if options.objective == "feasible" else 5)
        seeds = [Seed(fmap.nodes.configs[i], fam, True) for i, fam in picks]
        return seeds, fmap, NlpStats(fmap.stats(), fmap.family_method)
    stats = NlpStats()
    if kind == MODEL2:
        # The co-spherical construction and the paper's theta2 solution are
        # both close to the least-violation configurations.
        closed = list(model2_candidates(robot, circle)) + list(solve_model2(robot, circle))
        stats.model2_measure = model2_measure(circle)
        return [Seed(c, None, True) for c in closed], None, stats
    if kind == PREFIX:
        exact = prefix_seeds(robot, model, circle, bounds, pins, options.seed)
        stats.prefix_seeds = len(exact)
        return [Seed(c, None, True) for c in exact], None, stats
    return [], None, stats


class _Polisher:
    """IPOPT calls from seeds, each answer verified and given a family."""

    def __init__(self, problem: Problem, nlp: GraspNLP, bounds: tuple[np.ndarray, np.ndarray], fmap: FamilyMap | None):
        self.problem, self.nlp, self.bounds, self.fmap = problem, nlp, bounds, fmap
        self.collector = SolutionCollector(problem)
        self.calls: dict[bool, list[float]] = {True: [], False: []}  # closed-form seed? -> seconds per call
        self.successes = {True: 0, False: 0}
        self.best: dict[int, int] = {}  # family -> index of its reported solution
        self.next_family = fmap.n_families if fmap is not None else 0

    def polish(self, seed: Seed, objective: str) -> None:
        out = self.nlp.solve(self.problem.circle, fit_to_bounds(seed.config, *self.bounds), self.bounds)
        self.calls[seed.closed_form].append(out.seconds)
        if not out.success:
            return
        self.successes[seed.closed_form] += 1
        fam = seed.family
        if fam is None:
            fam = self.fmap.family_of(out.config) if self.fmap is not None else None
            if fam is None:
                fam = self.next_family
                self.next_family += 1
        kept = self.collector.add(out.config, fam, out.objective)
        if kept is None:
            return
        # feasible: the first solution of a family is its interior member's
        # (seeds come first); other objectives: the lowest value.
        objectives = self.collector.objectives
        better = objective != "feasible" and objectives[kept] < objectives[self.best.get(fam, kept)] - 1e-12
        if fam not in self.best or better:
            self.best[fam] = kept

    def keep_unpolished(self, seeds: list[Seed]) -> None:
        """Out of time: the map's seeds not yet polished are exact already
        (and re-checked on the way in): keep them."""
        for seed in seeds:
            if seed.closed_form and seed.family is not None and seed.family not in self.best:
                kept = self.collector.add(seed.config, seed.family)
                if kept is not None:
                    self.best[seed.family] = kept

    def stats(self) -> PolishStats:
        every = self.calls[True] + self.calls[False]
        total = self.successes[True] + self.successes[False]

        def median_ms(values: list[float]) -> float | None:
            return round(1000 * float(np.median(values)), 3) if values else None

        return PolishStats(
            ipopt_calls=len(every),
            ipopt_successes=total,
            ipopt_success_rate=round(total / len(every), 4) if every else None,
            ipopt_median_ms=median_ms(every),
            seeded_calls=len(self.calls[True]),
            seeded_successes=self.successes[True],
            seeded_median_ms=median_ms(self.calls[True]),
            random_calls=len(self.calls[False]),
            random_successes=self.successes[False],
            random_median_ms=median_ms(self.calls[False]),
        )


def solve_nlp(problem: Problem, pins: dict[int, float], options: SolveOptions, deadline: Deadline) -> Result:
    """The ``nlp`` method (see the module docstring).

    Parameters
    ----------
    pins : dict
        Validated pins, flat index to value.
    deadline : Deadline
        After it no IPOPT call starts.
    """
    nlp = cached_nlp(problem.robot, problem.model, options.objective)
    bounds = nlp.bounds(problem.circle, pins)
    if bounds is None:
        return SolutionCollector(problem).result("nlp", options.objective, NoFitStats())
    seeds, fmap, stats = _closed_form_seeds(problem, bounds, pins, options)
    n_random = options.sobol_starts(fmap is not None)
    if not seeds and options.starts is None:
        n_random = STARTS_WITHOUT_SEEDS
    if not seeds and n_random == 0:
        stats.reason = "no closed-form seed for this circle and starts = 0: no IPOPT start was made"
    seeds += [Seed(x0.reshape(-1, 3), None, False) for x0 in sobol_starts(*bounds, n_random, options.seed)]
    polisher = _Polisher(problem, nlp, bounds, fmap)
    stopped = False
    for number, seed in enumerate(seeds):
        if deadline.expired():
            stopped = True
            polisher.keep_unpolished(seeds[number:])
            break
        polisher.polish(seed, options.objective)
    if not (len(pins) == 2 or problem.model.over_determined):
        # One representative per family.  Families found only by random
        # starts (none of the map's) keep their first solution too.
        polisher.collector.keep_only(sorted(set(polisher.best.values())))
    stats.polish = polisher.stats()
    result = polisher.collector.result("nlp", options.objective, stats)
    if stopped:
        result.status = "partial"
        result.stats["stopped_by_time_limit"] = True
    return result
