"""Keeping what solvers produce: verified, distinct solutions.

Every configuration a method produces passes through a
:class:`SolutionCollector`: rewritten in the output representation,
re-checked by the numpy kinematics (:func:`models.check_configuration`,
independent of the solver), and kept unless it repeats a shape already kept.
Failures are dropped, counted and logged on the ``octgrasp_nlp`` logger.
"""

from __future__ import annotations

import logging
import math

import numpy as np

from ..core.models import Check, check_configuration
from ..core.problem import Problem
from ..core.representation import canonical
from ..core.stats import Stats
from ..exact.families import SAME_SHAPE_CM, nearest_shape, shape_points
from .results import Result, Solution

_log = logging.getLogger("octgrasp_nlp")


class SolutionCollector:
    """Verified, distinct solutions of one problem and a count of rejections.

    Parameters
    ----------
    problem : Problem
    """

    def __init__(self, problem: Problem) -> None:
        self.problem = problem
        # A tie's junction point only splits one arc into two lengths: not part of the shape.
        self.skip = tuple(a + 1 for a, _b in problem.model.tied)
        self.configs: list[np.ndarray] = []
        self.checks: list[Check] = []
        self.families: list[int] = []
        self.objectives: list[float] = []
        self.rejected = 0

    def add(self, config: np.ndarray, family: int, objective: float = math.nan) -> int | None:
        """Verify and keep a configuration ((n, 3) float).

        Returns
        -------
        int or None
            Its index among the kept solutions (an earlier one when it repeats
            a kept shape: the copy with the smaller residual is kept), or
            None when it failed the re-check.
        """
        canon = canonical(config, self.problem.robot)[0]
        if not np.all(np.isfinite(canon)):
            self.rejected += 1
            _log.info("dropped a configuration with no representation inside the bounds")
            return None
        check = check_configuration(canon, self.problem.robot, self.problem.model, self.problem.circle)
        if not check.accepted:
            self.rejected += 1
            _log.info(
                "dropped a configuration that failed the re-check (residual %.3g cm, deviation %.3g cm, in bounds %s)",
                check.residual,
                check.deviation,
                check.in_bounds,
            )
            return None
        same = self._same_shape(canon)
        if same is not None:
            if check.residual < self.checks[same].residual:  # keep the better copy
                self.configs[same], self.checks[same], self.objectives[same] = canon, check, objective
            return same
        self.configs.append(canon)
        self.checks.append(check)
        self.families.append(family)
        self.objectives.append(objective)
        return len(self.configs) - 1

    def _same_shape(self, config: np.ndarray) -> int | None:
        if not self.configs:
            return None
        kept = shape_points(np.array(self.configs), self.skip)
        return nearest_shape(kept, shape_points(config[None], self.skip)[0], SAME_SHAPE_CM)

    def keep_only(self, indices: list[int]) -> None:
        """Drop every kept solution but those at ``indices`` (in that order)."""
        for attr in ("configs", "checks", "families", "objectives"):
            values = getattr(self, attr)
            setattr(self, attr, [values[i] for i in indices])

    def result(self, method: str, objective: str, stats: Stats) -> Result:
        """The kept solutions as a :class:`Result` (status ``ok`` or
        ``infeasible``; ``seconds`` is set by the caller): families renumbered
        0.. in order of their labels, solutions sorted by family, then by
        objective value."""
        on = list(self.problem.model.on_circle)
        solutions = [
            Solution(c, f, ch, o, float(sum(c[i, 1] for i in on)))
            for c, f, ch, o in zip(self.configs, self.families, self.checks, self.objectives)
        ]
        order = {f: i for i, f in enumerate(sorted({s.family for s in solutions}))}
        for s in solutions:
            s.family = order[s.family]
        solutions.sort(key=lambda s: (s.family, s.objective if math.isfinite(s.objective) else 0.0))
        status = "ok" if solutions else "infeasible"
        return Result(status, self.problem, method, objective, 0.0, solutions, self.rejected, stats)
