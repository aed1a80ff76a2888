"""The grasp nearest a reference configuration: the objective ``near``.

Distances are :func:`metric.config_distance` (both configurations in the
canonical representation, each variable over its range, phi differences
wrapped and over a full turn).  The answer is the nearest verified grasp
over *every* family, not the nearest to one start:

- **Model 1 of a 3-section arm** (the family map, :mod:`familymap`): the
  distance from the reference to every map member (thousands of exact
  solutions) is computed; the members no farther than any member linked to
  them on the map are the discrete local minima.  The nearest
  :data:`PER_FAMILY` of them in each family and overall, and the nearest
  local minima over a closed-form (k1, s1) grid (:mod:`background_grid`: it holds
  solutions the map misses on some circles), are polished with the ``near``
  objective (the metric to the reference, exactly: :mod:`metric`), each
  inside the canonical side of the bounds of its start (:func:`polish`:
  Newton steps, IPOPT when they fail).  The answer is the nearest of the
  polished and the unpolished (exact) candidates that passes the
  independent re-check, so it is never farther than the nearest map member.
- **Other arms and models** (n-section arms, Model 2, the special
  situation: no map): the reference itself, the exact seeds (behind sampled
  prefixes, :mod:`prefix`; the Model-2 constructions), the :data:`SEED_LIMIT`
  nearest of them, and the Sobol starts, each polished the same way; the
  nearest verified answer.  That is a multistart, not a
  certificate.  For an over-determined model the NLP still minimises the
  tangency mismatch first (:mod:`nlp`): ``near`` picks among its
  least-violation configurations the one nearest the reference.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..core.metric import canonical_distance, canonical_form, config_distance, representations, squared_distance
from ..core.models import COSPHERICAL, MODEL2, PREFIX, Check, structure
from ..core.options import SolveOptions
from ..core.problem import Problem
from ..core.reference import check_reference
from ..core.robot import Robot
from ..core.sobol import sobol_starts
from ..exact.background_grid import BackgroundGrid
from ..exact.families import LINK_CM, neighbour_pairs, shape_points
from ..exact.familymap import FamilyMap, family_map
from ..exact.model2 import model2_candidates
from ..exact.prefix_reduction import prefix_seeds
from ..exact.sweep import solve_model2
from ..optim.nlp import GraspNLP, cached_nlp
from ..runtime.deadline import NEVER, Deadline
from .results import Result
from .solution_set import SolutionCollector
from .stats import NearFitStats, NearSearchStats, NearStats
from .warm_start import polish

#: Discrete local minima of the distance polished per family (and overall).
PER_FAMILY = 3
#: Exact seeds polished on arms without a family map (the nearest first).
SEED_LIMIT = 8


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
    sobol = [x0.reshape(-1, 3) for x0 in sobol_starts(*bounds, options.sobol_starts(False), options.seed)]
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
    check : Check or None
        The independent re-check, for the nearest answer only (the others are
        checked when they are used).
    polished : bool
        A polished answer (else an exact seed kept as it is).
    index : int
        Its index in the search's collector (-1 unless verified).
    """

    config: np.ndarray
    family: int
    distance: float
    check: Check | None
    polished: bool
    index: int


@dataclass
class NearSearch:
    """The candidates of a ``near`` search, nearest first.

    Attributes
    ----------
    answers : list of NearAnswer
        Distinct configurations by distance: the first is the nearest that
        passed the re-check (nearer ones that failed are dropped), the others
        unverified; empty when none passed.
    collector : SolutionCollector
        Holds the verified first answer (and counts the rejected).
    stats : NearSearchStats or NearFitStats
    stopped : bool
        The deadline stopped the polishing.
    map_kappa1 : (N,) float
        k1 of the family map's members (1/cm; empty without a map).
    grid : BackgroundGrid or None
        The closed-form (k1, s1) grid evaluated at the circle (with a map).
    """

    answers: list[NearAnswer]
    collector: SolutionCollector
    stats: NearSearchStats | NearFitStats = field(default_factory=NearSearchStats)
    stopped: bool = False
    map_kappa1: np.ndarray = field(default_factory=lambda: np.zeros(0))
    grid: BackgroundGrid | None = None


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
) -> tuple[list[_Start], FamilyMap | None, BackgroundGrid | None, NearSearchStats]:
    """The starts of a search, the map, the closed-form (k1, s1) grid at the circle (with a map and
    no pins) and the map's stats.  Without a map the
    reference itself is the first start; with one it is not needed (the map
    and the grid cover the solution set), and IPOPT from a reference far
    from it can spend its 200 iterations failing (40 ms, seen)."""
    robot, circle = problem.robot, problem.circle
    starts: list[_Start] = []
    if structure(robot, problem.model) == COSPHERICAL:
        fmap = family_map(robot, circle, pins, options.grid)
        nodes = map_candidates(fmap, ref, robot)
        starts += [_Start(fmap.nodes.configs[i], int(fmap.labels[i]), True) for i in nodes]
        stats = NearSearchStats(fmap.stats(), fmap.family_method)
        grid = None
        if not pins:  # closed-form minima over (k1, s1) too: where the map misses solutions
            grid = BackgroundGrid(robot, problem.model)
            grid.reset(circle, np.zeros(0))
            for config in grid.minima(representations(ref, robot))[0][: 2 * PER_FAMILY]:
                starts.append(_Start(config, fmap.family_of(config), True))
        return starts, fmap, grid, stats
    exact, sobol = open_seeds(problem, bounds, pins, options, ref)
    starts += (
        [_Start(ref, None, False)] + [_Start(c, None, True) for c in exact] + [_Start(c, None, False) for c in sobol]
    )
    return starts, None, None, NearSearchStats(family_method="distinct", exact_seeds=len(exact))


@dataclass
class _Candidate:
    config: np.ndarray
    family: int | None
    polished: bool


def _polish_all(
    nlp: GraspNLP,
    problem: Problem,
    starts: list[_Start],
    bounds: tuple[np.ndarray, np.ndarray],
    reference: np.ndarray,
    fmap: FamilyMap | None,
    deadline: Deadline,
) -> tuple[list[_Candidate], list[float], bool]:
    """Polish every start: (the converged answers, seconds per call,
    stopped by the deadline).  An answer keeps its start's family (a polish
    is local); one from a start without a family gets the map's."""
    found: list[_Candidate] = []
    seconds: list[float] = []
    for start in starts:
        if deadline.expired():
            return found, seconds, True
        out = polish(nlp, problem.robot, problem.circle, start.config, bounds, reference)
        seconds.append(out.seconds)
        if out.success:
            fam = start.family if start.family is not None or fmap is None else fmap.family_of(out.config)
            found.append(_Candidate(out.config, fam, True))
    return found, seconds, False


def _rank(
    problem: Problem, candidates: list[_Candidate], reference: np.ndarray
) -> tuple[list[NearAnswer], SolutionCollector]:
    """Distinct candidates, nearest first, the nearest that passes the
    re-check verified and first (the nearer ones that fail are dropped);
    the others are left unverified (``check`` None).  Returns the answers
    and the collector holding the verified one."""
    robot = problem.robot
    collector = SolutionCollector(problem)
    if not candidates:
        return [], collector
    configs = canonical_form(np.array([c.config for c in candidates]), robot)
    ok = np.nonzero(np.all(np.isfinite(configs), axis=(1, 2)))[0]
    dist = canonical_distance(configs[ok], representations(reference, robot), robot)
    answers: list[NearAnswer] = []
    for k in ok[np.argsort(dist, kind="stable")]:
        flat = configs[k].reshape(-1)
        if any(squared_distance(flat, a.config.reshape(-1), robot) <= 1e-14 for a in answers):
            continue  # the same configuration again
        c = candidates[k]
        fam = c.family if c.family is not None else 1000 + len(answers)  # map-less: one label each
        d = float(dist[np.searchsorted(ok, k)])
        if answers:  # the nearest verified one is first: the others wait until they are used
            answers.append(NearAnswer(configs[k], fam, d, None, c.polished, -1))
            continue
        kept = collector.add(configs[k], fam)
        if kept is not None:
            answers.append(NearAnswer(configs[k], fam, d, collector.checks[kept], c.polished, kept))
    return answers, collector


def near_search(
    problem: Problem,
    reference: np.ndarray,
    pins: dict[int, float] | None = None,
    options: SolveOptions | None = None,
    deadline: Deadline = NEVER,
) -> NearSearch:
    """The candidates of the ``near`` search (the module docstring), the
    nearest verified one first.

    Parameters
    ----------
    reference : (n, 3) float
        Canonical (:func:`check_reference`).
    pins : dict, optional
        Validated pins, flat index to value (they bound the NLP; the map
        takes those on k1 and phi1).
    options : SolveOptions, optional
        ``starts``, ``seed`` and ``grid`` are used.
    deadline : Deadline, optional
        After it no IPOPT call starts; none by default.
    """
    pins = pins or {}
    options = options or SolveOptions(objective="near")
    nlp = cached_nlp(problem.robot, problem.model, "near")
    bounds = nlp.bounds(problem.circle, pins)
    if bounds is None:
        return NearSearch([], SolutionCollector(problem), NearFitStats())
    starts, fmap, grid, stats = _starts(problem, bounds, pins, options, reference)
    exact_ok = set(pins) <= {0, 2}  # exact seeds meet such pins; others bound only the NLP
    candidates = [_Candidate(s.config, s.family, False) for s in starts if s.exact and exact_ok]
    found, seconds, stopped = _polish_all(nlp, problem, starts, bounds, reference, fmap, deadline)
    answers, collector = _rank(problem, candidates + found, reference)
    stats.candidates, stats.ipopt_calls, stats.ipopt_successes = len(candidates), len(seconds), len(found)
    stats.ipopt_median_ms = round(1000 * float(np.median(seconds)), 3) if seconds else None
    kappa1 = fmap.nodes.configs[:, 0, 0] if fmap is not None else np.zeros(0)
    return NearSearch(answers, collector, stats, stopped, kappa1, grid)


def solve_near(
    problem: Problem, pins: dict[int, float], options: SolveOptions, deadline: Deadline, reference: Any
) -> Result:
    """The ``near`` objective: one solution, the nearest verified grasp.

    ``stats`` carries ``distance`` (the metric, dimensionless), the canonical
    ``reference``, ``nearest_per_family`` ([{family, distance}]) and the
    search's counts.
    """
    ref = check_reference(reference, problem.robot)
    search = near_search(problem, ref, pins, options, deadline)
    per_family: dict[int, float] = {}
    for answer in search.answers:
        per_family.setdefault(answer.family, answer.distance)
    stats = NearStats(
        search.stats,
        reference=[[float(v) for v in row] for row in ref],
        nearest_per_family=[{"family": f, "distance": d} for f, d in sorted(per_family.items())],
    )
    collector = search.collector
    if search.answers:
        best = search.answers[0]
        stats.distance, stats.polished = best.distance, best.polished
        collector.keep_only([best.index])
    result = collector.result("nlp", "near", stats)
    if search.answers:
        result.solutions[0].family = search.answers[0].family  # the map's label, not a renumbering
    if search.stopped:
        result.status = "partial" if result.solutions else result.status
        result.stats["stopped_by_time_limit"] = True
    return result
