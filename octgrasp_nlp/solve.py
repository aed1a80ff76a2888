"""Solving a problem: seeds, IPOPT polishing, verification, families.

:func:`solve` is what the CLI's ``solve`` calls.  For Model 1 (general
situation) of a 3-section arm, the co-spherical reduction (:mod:`exact`)
maps every solution over a (k1, phi1) grid; the map gives the families and
the NLP's seeds, and a few Sobol starts in the box check that the NLP does
not depend on it blindly (a converged random start that matches no family
of the map opens a family of its own).  For the over-determined models and
for other arms, Sobol starts in the box are the seeds.

Every configuration is re-checked by :func:`models.check_configuration`
(numpy kinematics, independent of the solver) before it is returned; one
that fails is dropped and counted in ``rejected``.
"""

from __future__ import annotations

import json
import logging
import math
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from scipy.stats import qmc

from . import exact, familymap, sweep
from .errors import InputError
from .families import components, interior_member, link_families, shape_features
from .kinematics import flip_section, wrap_angle
from .models import Check, check_configuration
from .nlp import OBJECTIVES, cached_nlp
from .problem import Problem

METHODS = ("nlp", "exact", "sweep")

_log = logging.getLogger("octgrasp_nlp")

#: Largest end-point distance (cm) at which two solutions count as one shape.
SAME_SHAPE_CM = 1e-3
#: Largest end-point distance (cm) between linked neighbours on the family map.
LINK_CM = 5.0
#: The same on the sweep's coarse 3 % grid, whose phi1 step (0.19 rad) moves
#: section ends by several cm.
SWEEP_LINK_CM = 15.0


@dataclass
class Solution:
    """A verified grasping configuration.

    Attributes
    ----------
    config : (n, 3) float
        Rows ``(kappa [1/cm], s [cm], phi [rad])``, each section written with
        kappa >= 0 where its range allows.
    family : int
        Family label (0 = largest family).
    check : Check
        The independent re-check (residual and deviation in cm, tangency in rad).
    objective : float
        The NLP's objective value (NaN for methods without one).
    wrap_cm : float
        Arm length on the object circle (the on-circle sections' lengths), cm.
    """

    config: np.ndarray
    family: int
    check: Check
    objective: float = math.nan
    wrap_cm: float = math.nan

    def to_dict(self) -> dict[str, Any]:
        return {
            "config": [[float(v) for v in row] for row in self.config],
            "family": int(self.family),
            "residual": self.check.residual,
            "tangency_rad": self.check.tangency,
            "deviation_cm": self.check.deviation,
            "wrap_cm": self.wrap_cm,
        }


@dataclass
class Result:
    """The answer to a problem.

    Attributes
    ----------
    status : str
        ``"ok"``, ``"infeasible"``, or ``"partial"`` when ``time_limit``
        stopped the search (the solutions found so far are returned).
    problem : Problem
    method, objective : str
    seconds : float
        Wall time of :func:`solve`.
    solutions : list of Solution
    rejected : int
        Configurations a solver produced that failed the re-check.
    stats : dict
        Method-specific counts (IPOPT calls, successes, median ms ...) and
        ``family_method``: ``"map"`` (families are connected pieces of the
        exact (k1, phi1) map: Model 1 of a 3-section arm), ``"pin"`` (every
        root at a pin is its own family) or ``"distinct"`` (no map: each
        distinct shape is reported on its own; for an over-determined model
        these are the separate least-violation configurations).
    """

    status: str
    problem: Problem
    method: str
    objective: str
    seconds: float
    solutions: list[Solution] = field(default_factory=list)
    rejected: int = 0
    stats: dict[str, Any] = field(default_factory=dict)

    @property
    def families(self) -> int:
        return len({s.family for s in self.solutions})

    def to_dict(self, timing: bool = True) -> dict[str, Any]:
        """JSON-ready fields; ``timing=False`` leaves out wall times (``seconds``
        and every ``*_ms`` count), so that equal seeds give equal bytes."""
        solutions = [s.to_dict() for s in self.solutions]
        out = {
            "status": self.status,
            "model": self.problem.model.number,
            "situation": "special" if self.problem.model.special else "general",
            "method": self.method,
            "objective": self.objective,
            "seconds": round(self.seconds, 6),
            "families": self.families,
            "rejected": self.rejected,
            "circle": self.problem.circle.to_dict(),
            "solutions": solutions,
            "stats": self.stats,
        }
        return out if timing else without_timing(out)

    def to_json(self, timing: bool = True) -> str:
        return json.dumps(self.to_dict(timing), indent=2)

    def __str__(self) -> str:
        return self.table()

    def plot(self, path: str | Path) -> Path:
        """Write a 3-D PNG of the solutions and the object circle."""
        from .plot import plot_solutions

        return plot_solutions(self, path)

    def table(self) -> str:
        """A readable table, one row per solution."""
        p = self.problem
        head = (
            f"{p.name}: {p.model.label}, {self.method}, objective {self.objective}: {self.status}, "
            f"{len(self.solutions)} solution(s) in {self.families} family(ies), {self.seconds:.3f} s"
        )
        if not self.solutions:
            return head
        n = p.robot.n_sections
        cols = ["fam"] + [f"{v}{i + 1}" for i in range(n) for v in ("k", "s", "phi")] + ["residual_cm"]
        lines = [head, "  ".join(f"{c:>8}" for c in cols)]
        for s in self.solutions:
            vals = [f"{s.family:>8d}"]
            for row in s.config:
                vals += [f"{row[0]:>8.4f}", f"{row[1]:>8.2f}", f"{row[2]:>8.3f}"]
            vals.append(f"{s.check.residual:>11.2e}")
            lines.append("  ".join(vals))
        return "\n".join(lines)


def without_timing(data: Any) -> Any:
    """A copy of JSON-ready data without wall times: keys ``seconds`` and
    ``*_ms`` at any depth."""
    if isinstance(data, dict):
        return {k: without_timing(v) for k, v in data.items() if k != "seconds" and not k.endswith("_ms")}
    if isinstance(data, list):
        return [without_timing(v) for v in data]
    return data


def _pins(
    problem: Problem, pin_k1: float | None, pin_phi1: float | None, more: dict[int, float] | None = None
) -> dict[int, float]:
    """Validated pins: flat variable index to value, each inside its range
    and on a section before the object circle."""
    requested: dict[int, float | None] = {0: pin_k1, 2: pin_phi1}
    for index, value in (more or {}).items():
        if isinstance(index, bool) or not isinstance(index, int) or not 0 <= index < 3 * problem.robot.n_sections:
            raise InputError(f"pin index {index!r} is not a variable of a {problem.robot.n_sections}-section arm")
        requested[index] = value
    pins: dict[int, float] = {}
    lower, upper = problem.robot.lower.reshape(-1), problem.robot.upper.reshape(-1)
    for index, requested_value in sorted(requested.items()):
        if requested_value is None:
            continue
        value = requested_value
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


def _sweeps_model2(problem: Problem) -> bool:
    return problem.robot.n_sections == 3 and problem.model.number == 2


def _uses_map(problem: Problem) -> bool:
    return problem.robot.n_sections == 3 and problem.model.number == 1 and not problem.model.special


def _canonical(configs: np.ndarray, problem: Problem) -> np.ndarray:
    """Write configurations with kappa >= 0 where the ranges allow it."""
    out = exact.in_bounds_representation(np.asarray(configs).reshape(-1, problem.robot.n_sections, 3), problem.robot)
    out[..., 2] = np.where(np.isfinite(out[..., 2]), wrap_angle(out[..., 2]), out[..., 2])
    return out


def _prefix_reducible(problem: Problem) -> bool:
    """Whether :func:`exact.solve_after_prefix` applies: a well-determined
    model with at least two free sections before the circle."""
    model = problem.model
    return not model.over_determined and not model.special and model.first_on_circle >= 2


def _prefix_indices(problem: Problem) -> list[int]:
    """Flat indices of a full prefix: every variable of the sections before
    the last two free ones, and the curvature and phi of the first of those."""
    j = problem.model.first_on_circle
    return list(range(3 * (j - 2))) + [3 * (j - 2), 3 * (j - 2) + 2]


#: Prefixes sampled for exact seeds on arms without a family map.
PREFIX_SAMPLES = 64


def _prefix_seeds(
    problem: Problem, bounds: tuple[np.ndarray, np.ndarray], pins: dict[int, float], seed: int
) -> list[np.ndarray]:
    """Exact configurations behind sampled prefixes.

    The variables of the sections before the last two free ones, and the
    curvature and phi of the first of those, are drawn from a Sobol sequence
    inside their bounds (pinned ones kept); at each draw every root of the
    reduced problem is solved exactly.  When the pins fix all of them, that
    single draw is solved.
    """
    j = problem.model.first_on_circle
    free_idx = _prefix_indices(problem)
    lbx, ubx = bounds
    if all(i in pins for i in free_idx):
        draws = np.array([[pins[i] for i in free_idx]])
    else:
        m = int(math.ceil(math.log2(PREFIX_SAMPLES)))
        unit = qmc.Sobol(d=len(free_idx), scramble=True, seed=seed + 1).random_base2(m)[:PREFIX_SAMPLES]
        lo, hi = lbx[free_idx], ubx[free_idx]
        draws = lo + unit * (hi - lo)
    out: list[np.ndarray] = []
    for draw in draws:
        prefix = draw[:-2].reshape(j - 2, 3)
        out += list(exact.solve_after_prefix(problem.robot, problem.model, problem.circle, prefix, draw[-2], draw[-1]))
    return out


def _sobol_starts(problem: Problem, bounds: tuple[np.ndarray, np.ndarray], count: int, seed: int) -> np.ndarray:
    lbx, ubx = bounds
    if count <= 0:
        return np.zeros((0, lbx.size))
    m = int(math.ceil(math.log2(max(count, 1))))
    unit = qmc.Sobol(d=lbx.size, scramble=True, seed=seed).random_base2(m)[:count]
    return lbx + unit * (ubx - lbx)


class _Collector:
    """Keeps verified, distinct solutions and counts what was rejected."""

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
        """Verify and keep a configuration; returns its index, or None."""
        canon = _canonical(config, self.problem)[0]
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
        if self.configs:
            feats = shape_features(np.array(self.configs), self.skip)
            dist = np.max(np.abs(feats - shape_features(canon[None], self.skip)[0]), axis=-1)
            same = int(np.argmin(dist))
            if dist[same] <= SAME_SHAPE_CM:
                if check.residual < self.checks[same].residual:  # keep the better copy
                    self.configs[same], self.checks[same], self.objectives[same] = canon, check, objective
                return same
        self.configs.append(canon)
        self.checks.append(check)
        self.families.append(family)
        self.objectives.append(objective)
        return len(self.configs) - 1


def solve(
    problem: Problem,
    method: str = "nlp",
    objective: str = "feasible",
    pin_k1: float | None = None,
    pin_phi1: float | None = None,
    starts: int = 16,
    seed: int = 0,
    grid: tuple[int, int] | None = None,
    sweep_step: float = 0.03,
    time_limit: float | None = None,
    pins: dict[int, float] | None = None,
) -> Result:
    """Find the grasping configurations of a problem.

    Parameters
    ----------
    problem : Problem
    method : {"nlp", "exact", "sweep"}
        ``nlp``: IPOPT seeded by the exact map; ``exact``: the co-spherical
        reduction alone; ``sweep``: the paper's Algorithm 1 (:mod:`sweep`).
    objective : {"feasible", "max-wrap", "min-s1"}
        ``feasible`` reports one representative per family (its most interior
        member on the (k1, phi1) map); the others report the objective's
        best configuration found in each family.
    pin_k1, pin_phi1 : float, optional
        Fix section 1's curvature (1/cm) and orientation (rad), as the paper's
        Algorithm 1 takes them as inputs; every solution at the pin is then
        returned, each as a family of its own.
    starts : int
        Sobol starts in the box, in addition to the map's seeds.
    seed : int
        Seed of the Sobol sequence.
    sweep_step : float
        The sweep's (k1, phi1) step as a fraction of each range (the paper: 3 %).
    time_limit : float, optional
        Seconds after which the NLP stops starting IPOPT calls and returns
        what it has, with status ``"partial"`` (the exact map and the sweep
        run to completion).
    pins : dict, optional
        More pinned variables, by flat index into ``[k1, s1, phi1, k2, ...]``
        (for n-section arms: every variable before the last two free
        sections, and the curvature and phi of the first of them, make the
        problem square).
    grid : (int, int), optional
        (k1, phi1) points of a full product grid for the family map; by
        default an adaptive map of 481 x 720 nodes' resolution, evaluated
        only near solutions (:func:`familymap.adaptive_map`).

    Returns
    -------
    Result
    """
    if method not in METHODS:
        raise InputError(f"unknown method {method!r} (known: {', '.join(METHODS)})")
    if objective not in OBJECTIVES:
        raise InputError(f"unknown objective {objective!r} (known: {', '.join(OBJECTIVES)})")
    if isinstance(starts, bool) or not isinstance(starts, int) or starts < 0:
        raise InputError(f"starts must be a non-negative integer, got {starts!r}")
    if time_limit is not None and not (math.isfinite(time_limit) and time_limit > 0):
        raise InputError(f"time limit must be a positive number of seconds, got {time_limit!r}")
    pins = _pins(problem, pin_k1, pin_phi1, pins)
    prefix_pinned = _prefix_reducible(problem) and not _uses_map(problem) and set(_prefix_indices(problem)) <= set(pins)
    if method == "sweep" and set(pins) - {0, 2}:
        raise InputError("method sweep takes pins on k1 and phi1 only; use --method nlp")
    if method == "exact" and set(pins) - {0, 2} and not prefix_pinned:
        raise InputError("method exact takes pins on k1 and phi1, or every prefix variable of an n-section arm")
    if method == "exact" and not (_uses_map(problem) or _sweeps_model2(problem) or prefix_pinned):
        raise InputError(
            "method exact handles Models 1 (general situation) and 2 of a 3-section arm, and other arms pinned "
            "at a full prefix; use --method nlp"
        )
    if method == "sweep" and not (_uses_map(problem) or _sweeps_model2(problem)):
        raise InputError(
            "method sweep (the paper's Algorithm 1) handles Models 1 (general situation) and 2 "
            "of a 3-section arm; use --method nlp"
        )
    started = time.perf_counter()
    if method == "exact":
        result = _solve_exact(problem, pins, grid)
    elif method == "sweep":
        result = _solve_sweep(problem, pins, sweep_step)
    else:
        deadline = None if time_limit is None else started + time_limit
        result = _solve_nlp(problem, objective, pins, starts, seed, grid, deadline)
    result.seconds = time.perf_counter() - started
    return result


def _map(
    problem: Problem, pins: dict[int, float], grid: tuple[int, int] | None
) -> tuple[exact.ExactSolutions, np.ndarray]:
    """Exact solutions on the family map (or at the pin) and their labels.

    Without pins the map is :func:`familymap.adaptive_map` (a fine grid where
    solutions are near); with ``grid`` given, the full product grid of that
    size.  At a single pin every root is its own family; with one of k1 and
    phi1 pinned, the other runs over a fine 1-D grid.
    """
    robot = problem.robot
    periodic = robot.sections[0].full_turn
    if pins:
        kg, pg = familymap.default_grid(robot, *(grid or (481, 720)), shapes_once=2 not in pins)
        kappa1 = np.array([pins[0]]) if 0 in pins else kg
        phi1 = np.array([pins[2]]) if 2 in pins else pg
        single = len(kappa1) * len(phi1) == 1
        sol = exact.solve_grid(
            robot, problem.circle, kappa1, phi1, s1_samples=256 if single else 64, periodic=periodic and 2 not in pins
        )
        if single:
            return sol, np.arange(len(sol.configs))
    elif grid is not None:
        sol = exact.solve_grid(robot, problem.circle, *familymap.default_grid(robot, *grid), periodic=periodic)
    else:
        sol = familymap.adaptive_map(robot, problem.circle)
    if sol.links is not None:
        labels = familymap.merge_through_s1(robot, problem.circle, sol, components(len(sol.configs), sol.links))
    else:
        labels = link_families(sol.configs, sol.cell, sol.grid_shape, sol.periodic, LINK_CM)
    return sol, labels


def _single_pin(sol: exact.ExactSolutions) -> bool:
    return len(sol.kappa1_grid) * len(sol.phi1_grid) == 1


def _representatives(sol: exact.ExactSolutions, labels: np.ndarray, per_family: int) -> list[tuple[int, int]]:
    """(node index, family) seeds: each family's most interior member first,
    then up to ``per_family - 1`` more members spread over the family."""
    seeds = []
    for fam in range(int(labels.max()) + 1 if len(labels) else 0):
        members = np.nonzero(labels == fam)[0]
        first = members[interior_member(sol.cell[members], sol.grid_shape, sol.periodic)]
        seeds.append((int(first), fam))
        if per_family > 1 and len(members) > 1:
            for extra in np.linspace(0, len(members) - 1, min(per_family - 1, len(members))).astype(int):
                if members[extra] != first:
                    seeds.append((int(members[extra]), fam))
    return seeds


def _solve_exact(problem: Problem, pins: dict[int, float], grid: tuple[int, int] | None) -> Result:
    collector = _Collector(problem)
    if not _uses_map(problem) and _prefix_reducible(problem):
        # n-section arm pinned at a full prefix: every root, by the reduction behind it
        j = problem.model.first_on_circle
        prefix = np.array([pins[i] for i in range(3 * (j - 2))]).reshape(j - 2, 3)
        for config in exact.solve_after_prefix(
            problem.robot, problem.model, problem.circle, prefix, pins[3 * (j - 2)], pins[3 * (j - 2) + 2]
        ):
            collector.add(config, len(collector.configs))
        return _result(problem, "exact", "feasible", collector, {"family_method": "pin"})
    if _sweeps_model2(problem):
        for config in exact.model2_candidates(problem.robot, problem.circle):
            collector.add(config, len(collector.configs))
        return _result(
            problem,
            "exact",
            "feasible",
            collector,
            {"model2_measure": exact.model2_measure(problem.circle), "family_method": "distinct"},
        )
    sol, labels = _map(problem, pins, grid)
    if _single_pin(sol):
        picks = [(i, int(labels[i])) for i in range(len(sol.configs))]
    else:
        picks = _representatives(sol, labels, 1)
    for node, fam in picks:
        collector.add(sol.configs[node], fam)
    stats = {
        "map_solutions": int(len(sol.configs)),
        "map_families": int(labels.max() + 1) if len(labels) else 0,
        "grid": [int(len(sol.kappa1_grid)), int(len(sol.phi1_grid))],
        "family_method": "pin" if _single_pin(sol) else "map",
    }
    return _result(problem, "exact", "feasible", collector, stats)


def _solve_sweep(problem: Problem, pins: dict[int, float], step: float) -> Result:
    collector = _Collector(problem)
    if _sweeps_model2(problem):
        candidates = sweep.solve_model2(problem.robot, problem.circle)
        for config in candidates:
            collector.add(config, len(collector.configs))
        return _result(
            problem, "sweep", "feasible", collector, {"candidates": int(len(candidates)), "family_method": "distinct"}
        )
    kg, pg = sweep.sweep_grid(problem.robot, step)
    found = sweep.solve_model1(
        problem.robot,
        problem.circle,
        np.array([pins[0]]) if 0 in pins else kg,
        np.array([pins[2]]) if 2 in pins else pg,
    )
    single = found.grid_shape == (1, 1)
    labels = (
        np.arange(len(found.configs))
        if single
        else link_families(found.configs, found.cell, found.grid_shape, found.periodic and 2 not in pins, SWEEP_LINK_CM)
    )
    for config, fam in zip(found.configs, labels):
        collector.add(config, int(fam))
    stats = {
        "grid": list(found.grid_shape),
        "guesses": found.guesses,
        "newton_converged": found.converged,
        "family_method": "pin" if single else "map",
    }
    return _result(problem, "sweep", "feasible", collector, stats)


def _result(problem: Problem, method: str, objective: str, collector: _Collector, stats: dict) -> Result:
    on = list(problem.model.on_circle)
    solutions = [
        Solution(c, f, ch, o, float(sum(c[i, 1] for i in on)))
        for c, f, ch, o in zip(collector.configs, collector.families, collector.checks, collector.objectives)
    ]
    # Renumber families 0.. in order of first appearance, solutions by family.
    order = {f: i for i, f in enumerate(dict.fromkeys(s.family for s in sorted(solutions, key=lambda s: s.family)))}
    for s in solutions:
        s.family = order[s.family]
    solutions.sort(key=lambda s: (s.family, s.objective if math.isfinite(s.objective) else 0.0))
    status = "ok" if solutions else "infeasible"
    return Result(status, problem, method, objective, 0.0, solutions, collector.rejected, stats)


def _solve_nlp(
    problem: Problem,
    objective: str,
    pins: dict[int, float],
    starts: int,
    seed: int,
    grid: tuple[int, int] | None,
    deadline: float | None = None,
) -> Result:
    robot, model, circle = problem.robot, problem.model, problem.circle
    nlp = cached_nlp(robot, model, objective)
    bounds = nlp.bounds(circle, pins)
    collector = _Collector(problem)
    calls: dict[bool, list[float]] = {True: [], False: []}  # seeded (not random)? -> seconds per call
    successes = {True: 0, False: 0}
    stats: dict[str, Any] = {}
    if bounds is None:
        stats.update(ipopt_calls=0, ipopt_successes=0, reason="no curvature of the on-circle sections fits the circle")
        return _result(problem, "nlp", objective, collector, stats)

    # (start, family on the map or None, seeded by a closed-form method?)
    seeds: list[tuple[np.ndarray, int | None, bool]] = []
    map_feats = None
    map_labels = None
    if _uses_map(problem):
        # The map takes pins on k1 and phi1; other pins only bound the NLP.
        sol, labels = _map(problem, {i: v for i, v in pins.items() if i in (0, 2)}, grid)
        map_feats, map_labels = shape_features(sol.configs), labels
        if _single_pin(sol):
            picks = [(i, int(labels[i])) for i in range(len(sol.configs))]
        else:
            picks = _representatives(sol, labels, 1 if objective == "feasible" else 5)
        seeds += [(sol.configs[i], fam, True) for i, fam in picks]
        stats.update(
            map_solutions=int(len(sol.configs)),
            map_families=int(labels.max() + 1) if len(labels) else 0,
            family_method="pin" if _single_pin(sol) else "map",
        )
    else:
        stats["family_method"] = "distinct"
        if _sweeps_model2(problem):
            # The co-spherical construction and the paper's theta2 solution
            # are both close to the least-violation configurations.
            closed = list(exact.model2_candidates(robot, circle)) + list(sweep.solve_model2(robot, circle))
            seeds += [(c, None, True) for c in closed]
            stats["model2_measure"] = exact.model2_measure(circle)
        elif _prefix_reducible(problem):
            exact_seeds = _prefix_seeds(problem, bounds, pins, seed)
            seeds += [(c, None, True) for c in exact_seeds]
            stats["prefix_seeds"] = len(exact_seeds)
    n_random = starts if seeds else max(starts, 64)
    seeds += [(x0.reshape(-1, 3), None, False) for x0 in _sobol_starts(problem, bounds, n_random, seed)]

    next_family = (int(map_labels.max()) + 1) if map_labels is not None and len(map_labels) else 0
    best: dict[int, int] = {}
    stopped = False
    for number, (start, fam, seeded) in enumerate(seeds):
        if deadline is not None and time.perf_counter() > deadline:
            stopped = True
            # Out of time: the closed-form seeds not yet polished are exact
            # already (and re-checked on the way in): keep them.
            for rest, rest_fam, rest_seeded in seeds[number:]:
                if rest_seeded and rest_fam is not None and rest_fam not in best:
                    kept = collector.add(rest, rest_fam)
                    if kept is not None:
                        best[rest_fam] = kept
            break
        out = nlp.solve(circle, _fit_representation(start, bounds), bounds)
        calls[seeded].append(out.seconds)
        if not out.success:
            continue
        successes[seeded] += 1
        if fam is None:
            fam = _match_family(out.config, problem, map_feats, map_labels)
            if fam is None:
                fam = next_family
                next_family += 1
        kept = collector.add(out.config, fam, out.objective)
        if kept is None:
            continue
        # feasible: the first solution of a family is its interior member's
        # (seeds come first); other objectives: the lowest value.
        better = (
            objective != "feasible" and collector.objectives[kept] < collector.objectives[best.get(fam, kept)] - 1e-12
        )
        if fam not in best or better:
            best[fam] = kept
    if not (len(pins) == 2 or model.over_determined):
        # One representative per family.  Families found only by random
        # starts (none of the map's) keep their first solution too.
        keep = sorted(set(best.values()))
        for attr in ("configs", "checks", "families", "objectives"):
            values = getattr(collector, attr)
            setattr(collector, attr, [values[i] for i in keep])
    every = calls[True] + calls[False]
    stats.update(
        ipopt_calls=len(every),
        ipopt_successes=successes[True] + successes[False],
        ipopt_success_rate=round((successes[True] + successes[False]) / len(every), 4) if every else None,
        ipopt_median_ms=round(1000 * float(np.median(every)), 3) if every else None,
        seeded_calls=len(calls[True]),
        seeded_successes=successes[True],
        seeded_median_ms=round(1000 * float(np.median(calls[True])), 3) if calls[True] else None,
        random_calls=len(calls[False]),
        random_successes=successes[False],
        random_median_ms=round(1000 * float(np.median(calls[False])), 3) if calls[False] else None,
    )
    result = _result(problem, "nlp", objective, collector, stats)
    if stopped:
        result.status = "partial"
        result.stats["stopped_by_time_limit"] = True
    return result


def _match_family(
    config: np.ndarray, problem: Problem, map_feats: np.ndarray | None, map_labels: np.ndarray | None
) -> int | None:
    """Family of the nearest map solution, if it is within one link."""
    if map_feats is None or map_labels is None or len(map_feats) == 0:
        return None
    canon = _canonical(config, problem)
    if not np.all(np.isfinite(canon)):
        return None
    feats = shape_features(canon)[0]
    dist = np.max(np.linalg.norm((map_feats - feats).reshape(len(map_feats), -1, 3), axis=-1), axis=-1)
    nearest = int(np.argmin(dist))
    return int(map_labels[nearest]) if dist[nearest] <= LINK_CM else None


def _fit_representation(config: np.ndarray, bounds: tuple[np.ndarray, np.ndarray], tol: float = 1e-9) -> np.ndarray:
    """Rewrite sections of a seed as (-kappa, phi + pi) where only that form
    meets the NLP's bounds (a pin k1 < 0, say), so that clipping the seed to
    the bounds does not move it off its shape."""
    lbx, ubx = (b.reshape(-1, 3) for b in bounds)
    out = np.array(config, dtype=float).reshape(-1, 3)
    for i in range(out.shape[0]):
        flipped = flip_section(out, i)

        def inside(c: np.ndarray, i: int = i) -> bool:
            return bool(np.all(c[i, [0, 2]] >= lbx[i, [0, 2]] - tol) and np.all(c[i, [0, 2]] <= ubx[i, [0, 2]] + tol))

        if not inside(out) and inside(flipped):
            out = flipped
    return out
