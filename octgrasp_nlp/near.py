"""The grasp nearest a reference configuration: the objective ``near``.

Distances are :func:`metric.config_distance` (both configurations in the
canonical representation, each variable over its range, phi differences
wrapped and over a full turn).  The answer is the nearest verified grasp
over *every* family, not the nearest to one start:

- **Model 1 of a 3-section arm** (the family map, :mod:`familymap`): the
  distance from the reference to every map member (thousands of exact
  solutions) is computed; the members that are no farther than any member
  linked to them on the map are the discrete local minima; the nearest
  :data:`PER_FAMILY` of each family, and of all families together, the
  nearest local minima over a closed-form (k1, s1) grid (:mod:`sentinel`:
  it holds solutions the map misses on some circles), and the reference
  itself are polished by IPOPT with the ``near`` objective (the metric to
  the reference, exactly: :mod:`metric`), each inside the canonical side of
  the bounds of its start.  The answer is the nearest of
  the polished and the unpolished (exact) candidates after the independent
  re-check, so it is never farther than the nearest map member.
- **Other arms and models** (n-section arms, Model 2, the special
  situation: no map): the exact seeds (behind sampled prefixes,
  :mod:`prefix`; the Model-2 constructions), the :data:`SEED_LIMIT` nearest
  of them, the Sobol starts and the reference itself, each polished the same
  way; the nearest verified answer.  That is a multistart, not a
  certificate.  For an over-determined model the NLP still minimises the
  tangency mismatch first (:mod:`nlp`): ``near`` picks among its
  least-violation configurations the one nearest the reference.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .collector import SolutionCollector
from .families import LINK_CM, neighbour_pairs, shape_points
from .familymap import FamilyMap, family_map
from .kinematics import wrap_angle
from .metric import config_distance, representations, squared_distance
from .model2 import model2_candidates
from .models import COSPHERICAL, MODEL2, PREFIX, Check, structure
from .nlp import GraspNLP, Outcome, cached_nlp
from .options import SolveOptions
from .prefix import prefix_seeds
from .problem import Problem
from .reference import check_reference
from .representation import canonical, fit_to_bounds
from .results import Result
from .robot import Robot
from .seeding import sobol_starts
from .sentinel import Sentinel
from .sweep import solve_model2

#: Discrete local minima of the distance polished per family (and overall).
PER_FAMILY = 3
#: Exact seeds polished on arms without a family map (the nearest first).
SEED_LIMIT = 8


def side_bounds(
    bounds: tuple[np.ndarray, np.ndarray], start: np.ndarray, robot: Robot
) -> tuple[np.ndarray, np.ndarray]:
    """The NLP's bounds cut to the canonical side of ``start`` ((n, 3)).

    The NLP's metric compares the variables as written; restricting each
    free curvature of a full-turn section to the sign the canonical form
    gives it (kappa >= 0, or kappa <= -kappa_max where only a negative
    curvature fits) makes "as written" the canonical form, so the objective
    is the metric itself.  Free phis of full-turn sections get [-3 pi, 3 pi]:
    phi is periodic in the kinematics and the metric, so the seam at +-pi is
    no bound (answers are wrapped afterwards).

    Returns
    -------
    (lbx, ubx) : (3n,) float each
    """
    lbx, ubx = (np.array(b, dtype=float).reshape(-1, 3) for b in bounds)
    for i, section in enumerate(robot.sections):
        phi_free = lbx[i, 2] < ubx[i, 2]
        if not (section.full_turn and phi_free):
            continue
        if lbx[i, 0] < ubx[i, 0]:
            lo, hi = lbx[i, 0], ubx[i, 0]
            if start[i, 0] >= 0:
                lbx[i, 0] = max(lo, 0.0)
            else:
                ubx[i, 0] = min(hi, -section.kappa[1])
            if lbx[i, 0] > ubx[i, 0]:  # a start not written canonically: no side to keep
                lbx[i, 0], ubx[i, 0] = lo, hi
        lbx[i, 2], ubx[i, 2] = -3 * math.pi, 3 * math.pi
    return lbx.reshape(-1), ubx.reshape(-1)


def polish(
    nlp: GraspNLP, robot: Robot, circle: Any, start: np.ndarray, bounds: tuple[np.ndarray, np.ndarray], ref: np.ndarray
) -> Outcome:
    """One IPOPT call of a ``near`` NLP from ``start`` ((n, 3)), inside
    :func:`side_bounds`, to the reading of ``ref`` nearest the start
    (:func:`nearest_reading`); the answer held inside those bounds (IPOPT
    may leave them by rounding: kappa = -1e-17 would flip the canonical form)
    and its angles wrapped to [-pi, pi)."""
    canon = canonical(start, robot)[0]
    start = fit_to_bounds(canon if np.all(np.isfinite(canon)) else start, *bounds)
    side = side_bounds(bounds, start, robot)
    out = nlp.solve(circle, start, side, x_ref=nearest_reading(start, ref, robot))
    out.config = np.clip(out.config.reshape(-1), *side).reshape(-1, 3)
    out.config[:, 2] = wrap_angle(out.config[:, 2])
    return out


def nearest_reading(config: np.ndarray, ref: np.ndarray, robot: Robot) -> np.ndarray:
    """The reading of ``ref`` ((n, 3), canonical) nearest ``config`` as
    written: ``ref`` itself unless a section of it is straight
    (:func:`metric.representations`)."""
    readings = representations(ref, robot)
    if len(readings) == 1:
        return readings[0]
    dist = [squared_distance(np.ravel(config), r.reshape(-1), robot) for r in readings]
    return readings[int(np.argmin(dist))]


def map_candidates(fmap: FamilyMap, ref: np.ndarray, robot: Robot, per_family: int = PER_FAMILY) -> np.ndarray:
    """Map nodes to polish: discrete local minima of the distance to ``ref``
    over the map's links, the nearest ``per_family`` of each family and of
    all, nearest first.

    Returns
    -------
    (M,) int
        Indices into ``fmap.nodes.configs``.
    """
    sol = fmap.nodes
    if len(sol.configs) == 0:
        return np.zeros(0, dtype=int)
    dist = config_distance(sol.configs, ref, robot)
    pairs = sol.links
    if pairs is None:
        pairs = neighbour_pairs(shape_points(sol.configs), sol.cell, sol.grid_shape, sol.periodic, LINK_CM)
    lowest = np.full(len(dist), np.inf)
    if len(pairs):
        np.minimum.at(lowest, pairs[:, 0], dist[pairs[:, 1]])
        np.minimum.at(lowest, pairs[:, 1], dist[pairs[:, 0]])
    local = np.nonzero(dist <= lowest)[0]
    local = local[np.argsort(dist[local], kind="stable")]
    chosen = list(local[:per_family])
    for fam in range(fmap.n_families):
        chosen += list(local[fmap.labels[local] == fam][:per_family])
    chosen_arr = np.unique(np.array(chosen, dtype=int))
    return chosen_arr[np.argsort(dist[chosen_arr], kind="stable")]


def open_seeds(
    problem: Problem,
    bounds: tuple[np.ndarray, np.ndarray],
    pins: dict[int, float],
    options: SolveOptions,
    ref: np.ndarray,
) -> tuple[list[np.ndarray], list[np.ndarray]]:
    """Starts on arms without a family map: (exact seeds, the nearest
    :data:`SEED_LIMIT`; Sobol starts)."""
    robot, model, circle = problem.robot, problem.model, problem.circle
    kind = structure(robot, model)
    exact: list[np.ndarray] = []
    if kind == MODEL2:
        exact = list(model2_candidates(robot, circle)) + list(solve_model2(robot, circle))
    elif kind == PREFIX:
        exact = prefix_seeds(robot, model, circle, bounds, pins, options.seed)
    if exact:
        dist = np.nan_to_num(config_distance(np.array(exact), ref, robot), nan=np.inf)
        exact = [exact[i] for i in np.argsort(dist, kind="stable")[:SEED_LIMIT]]
    sobol = [x0.reshape(-1, 3) for x0 in sobol_starts(*bounds, options.starts, options.seed)]
    return exact, sobol


@dataclass(frozen=True)
class NearAnswer:
    """One verified candidate of a ``near`` search.

    Attributes
    ----------
    config : (n, 3) float
        Canonical representation.
    family : int
        Its family on the map (map-less: a label per distinct answer).
    distance : float
        :func:`metric.config_distance` to the reference (dimensionless).
    check : Check
    polished : bool
        An IPOPT answer (else an exact seed kept as it is).
    index : int
        Its index in the search's collector.
    """

    config: np.ndarray
    family: int
    distance: float
    check: Check
    polished: bool
    index: int


@dataclass
class NearSearch:
    """Every verified candidate of a ``near`` search, nearest first.

    Attributes
    ----------
    answers : list of NearAnswer
        Distinct shapes, sorted by distance.
    collector : SolutionCollector
    stats : dict
    stopped : bool
        The deadline stopped the polishing.
    map_kappa1 : (N,) float
        k1 of the family map's members (1/cm; empty without a map).
    """

    answers: list[NearAnswer]
    collector: SolutionCollector
    stats: dict[str, Any] = field(default_factory=dict)
    stopped: bool = False
    map_kappa1: np.ndarray = field(default_factory=lambda: np.zeros(0))


@dataclass
class _Start:
    config: np.ndarray
    family: int | None
    exact: bool


def _starts(
    problem: Problem,
    bounds: tuple[np.ndarray, np.ndarray],
    pins: dict[int, float],
    options: SolveOptions,
    ref: np.ndarray,
) -> tuple[list[_Start], FamilyMap | None, dict[str, Any]]:
    """The starts of a search (the reference first), the map and its stats."""
    robot, circle = problem.robot, problem.circle
    starts = [_Start(ref, None, False)]
    if structure(robot, problem.model) == COSPHERICAL:
        fmap = family_map(robot, circle, pins, options.grid)
        nodes = map_candidates(fmap, ref, robot)
        starts += [_Start(fmap.nodes.configs[i], int(fmap.labels[i]), True) for i in nodes]
        if not pins:  # closed-form minima over (k1, s1) too: where the map misses solutions
            grid = Sentinel(robot, problem.model)
            grid.reset(circle, np.zeros(0))
            for config in grid.minima(representations(ref, robot))[0][: 2 * PER_FAMILY]:
                starts.append(_Start(config, fmap.family_of(config), True))
        return starts, fmap, dict(fmap.stats(), family_method=fmap.family_method)
    exact, sobol = open_seeds(problem, bounds, pins, options, ref)
    starts += [_Start(c, None, True) for c in exact] + [_Start(c, None, False) for c in sobol]
    return starts, None, {"family_method": "distinct", "exact_seeds": len(exact)}


def _polish_all(
    nlp: GraspNLP,
    problem: Problem,
    starts: list[_Start],
    bounds: tuple[np.ndarray, np.ndarray],
    reference: np.ndarray,
    fmap: FamilyMap | None,
    collector: SolutionCollector,
    deadline: float | None,
) -> tuple[set[int], list[float], int, bool]:
    """Polish every start into the collector: (indices of the kept IPOPT
    answers, seconds per call, successes, stopped by the deadline)."""
    polished: set[int] = set()
    seconds: list[float] = []
    successes = 0
    for start in starts:
        if deadline is not None and time.perf_counter() > deadline:
            return polished, seconds, successes, True
        out = polish(nlp, problem.robot, problem.circle, start.config, bounds, reference)
        seconds.append(out.seconds)
        if not out.success:
            continue
        successes += 1
        fam = fmap.family_of(out.config) if fmap is not None else None
        fam = fam if fam is not None else start.family if start.family is not None else len(collector.configs)
        kept = collector.add(out.config, fam, out.objective)
        if kept is not None:
            polished.add(kept)
    return polished, seconds, successes, False


def near_search(
    problem: Problem,
    reference: np.ndarray,
    pins: dict[int, float] | None = None,
    options: SolveOptions | None = None,
    deadline: float | None = None,
) -> NearSearch:
    """Every verified candidate of the ``near`` search (the module docstring).

    Parameters
    ----------
    reference : (n, 3) float
        Canonical (:func:`check_reference`).
    pins : dict, optional
        Validated pins, flat index to value (they bound the NLP; the map
        takes those on k1 and phi1).
    options : SolveOptions, optional
        ``starts``, ``seed`` and ``grid`` are used.
    deadline : float, optional
        ``time.perf_counter()`` value after which no IPOPT call starts.
    """
    pins = pins or {}
    options = options or SolveOptions(objective="near")
    robot, circle = problem.robot, problem.circle
    nlp = cached_nlp(robot, problem.model, "near")
    collector = SolutionCollector(problem)
    bounds = nlp.bounds(circle, pins)
    if bounds is None:
        stats = {"reason": "no curvature of the on-circle sections fits the circle", "ipopt_calls": 0}
        return NearSearch([], collector, stats)
    starts, fmap, stats = _starts(problem, bounds, pins, options, reference)
    exact_ok = set(pins) <= {0, 2}  # exact seeds meet such pins; others bound only the NLP
    for start in starts:
        if start.exact and exact_ok:
            collector.add(start.config, start.family if start.family is not None else len(collector.configs))
    raw = len(collector.configs)
    polished, seconds, successes, stopped = _polish_all(
        nlp, problem, starts, bounds, reference, fmap, collector, deadline
    )
    dist = config_distance(np.array(collector.configs), reference, robot) if collector.configs else np.zeros(0)
    answers = [
        NearAnswer(collector.configs[i], collector.families[i], float(dist[i]), collector.checks[i], i in polished, i)
        for i in np.argsort(dist, kind="stable")
    ]
    stats.update(
        candidates=raw,
        ipopt_calls=len(seconds),
        ipopt_successes=successes,
        ipopt_median_ms=round(1000 * float(np.median(seconds)), 3) if seconds else None,
    )
    kappa1 = fmap.nodes.configs[:, 0, 0] if fmap is not None else np.zeros(0)
    return NearSearch(answers, collector, stats, stopped, kappa1)


def solve_near(
    problem: Problem, pins: dict[int, float], options: SolveOptions, deadline: float | None, reference: Any
) -> Result:
    """The ``near`` objective: one solution, the nearest verified grasp.

    ``stats`` carries ``distance`` (the metric, dimensionless), the canonical
    ``reference``, ``nearest_per_family`` ([{family, distance}]) and the
    search's counts.
    """
    ref = check_reference(reference, problem.robot)
    search = near_search(problem, ref, pins, options, deadline)
    stats = dict(search.stats)
    stats["reference"] = [[float(v) for v in row] for row in ref]
    per_family: dict[int, float] = {}
    for answer in search.answers:
        per_family.setdefault(answer.family, answer.distance)
    stats["nearest_per_family"] = [{"family": f, "distance": d} for f, d in sorted(per_family.items())]
    collector = search.collector
    if search.answers:
        best = search.answers[0]
        stats["distance"] = best.distance
        stats["polished"] = best.polished
        collector.keep_only([best.index])
    else:
        stats["distance"] = None
    result = collector.result("nlp", "near", stats)
    if search.answers:
        result.solutions[0].family = search.answers[0].family  # the map's label, not a renumbering
    if search.stopped:
        result.status = "partial" if result.solutions else result.status
        result.stats["stopped_by_time_limit"] = True
    return result
