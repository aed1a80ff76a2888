"""Re-planning the nearest grasp as the object moves: :class:`Planner`.

A planner keeps a ``near`` NLP (built once, IPOPT capped at
:data:`WARM_IPOPT_ITERATIONS`) and *tracks*: the polished local minima of
the distance to the reference found by the last full ``near`` search
(:func:`near.near_search`), one per basin, the nearest :data:`MAX_TRACKS`.
Each update re-solves every track from its previous grasp with the new
circle (Newton steps, IPOPT when they fail) and answers with the nearest
track; that is what a cold search gives as long as no basin appears or
vanishes.  New basins are watched for by the background grid (:mod:`background_grid`).

When the answer's own track is lost -- its re-solve fails (no convergence,
or no representation inside the ranges), or it *leaves its family* (its
section end points move by more than :data:`JUMP_CM`, twice the family
map's link distance, in one update) -- the planner *recovers*:
the background grid is evaluated whole at the new circle and its
:data:`RECOVERY_MINIMA` nearest local minima are polished beside the
surviving tracks: the full search's grid candidates, without its family
map (most of the full search's time).  It runs the full search (*cold*)
when

- there are no tracks (the first update, or the last found no grasp);
- the circle jumped: some point of it moved by more than
  :data:`CIRCLE_JUMP_CM` (centre shift + radius x normal turn + radius
  change), or the reference moved by more than :data:`REFERENCE_JUMP` in
  the metric;
- the answer's track is lost and there is no grid (arms and models without
  a family map) or the recovery found nothing;
- the nearest answer fails the independent re-check
  (:func:`models.check_configuration`).

Every answer returned has passed :func:`models.check_configuration`.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Any

import casadi as ca
import numpy as np

from ..core.circle import ObjectCircle
from ..core.errors import InputError
from ..core.kinematics import casadi_chain, wrap_to_pi
from ..core.metric import ZERO_CURVATURE, canonical_distance, canonical_form, representations, squared_distance
from ..core.models import COSPHERICAL, GraspModel, check_configuration, structure
from ..core.options import SolveOptions, plain
from ..core.problem import Problem
from ..core.reference import check_reference
from ..core.representation import flip
from ..core.robot import Robot
from ..exact.background_grid import BackgroundGrid
from ..exact.families import LINK_CM
from ..optim.newton import near_newton
from ..optim.nlp import cached_nlp
from ..runtime.serial import serialised
from ..solving.near import PER_FAMILY, near_search
from ..solving.solver import solve
from ..solving.warm_start import polish, side_bounds
from . import polish_choice as watch
from .plananswer import PlanAnswer

#: Largest move (cm) of a track's section end points in one update: twice
#: the family map's link distance (neighbouring map nodes of one family are
#: within LINK_CM; a steep family moves further in one update, seen: 6.9 cm).
JUMP_CM = 2 * LINK_CM
#: Largest move (cm) of any point of the circle in one update.
CIRCLE_JUMP_CM = LINK_CM
#: Largest move of the reference in one update (metric, dimensionless).
REFERENCE_JUMP = 0.2
#: A track farther than LAZY_MARGIN (metric) beyond the answer is re-solved
#: only every LAZY_EVERY updates (a distance moves by about 0.01 an update).
LAZY_EVERY = 4
LAZY_MARGIN = 0.1
#: Tracks kept from a cold search (the nearest polished answers).
MAX_TRACKS = 4
#: Updates before the watch polishes again a cell whose polish failed.
RETRY_AFTER = 24
#: A polished background-grid minimum this close to a track (metric, as written)
#: has led to that track (IPOPT's tolerance, with margin).
SAME_MINIMUM = 1e-5
#: Two tracks this close in the metric (as written) are one.
MERGED = 1e-7
#: IPOPT iterations of a warm re-solve (the full search's: 200).  Of 78
#: converged re-solves on bench_planner's runs the 99th percentile took 45
#: (the most 74); the failed ones ran to 200, 36 ms.  A re-solve stopped
#: here counts as failed (its basin is gone, or the recovery finds it again):
#: with 50 instead of 80 every answer of six fixed-reference runs was the
#: same, and their p99 fell from 11.8-52.1 ms to 10.6-33.6 ms.
WARM_IPOPT_ITERATIONS = 50
#: Grid minima polished when the answer's family ends (the full search's
#: count, :data:`near.PER_FAMILY` x 2).
RECOVERY_MINIMA = 2 * PER_FAMILY


@dataclass
class _Track:
    config: np.ndarray
    ends: np.ndarray
    distance: float
    family: int
    lam: np.ndarray | None = None  # the constraints' multipliers, for the next Newton re-solve
    ident: int = 0
    age: int = 0  # updates since it was last re-solved


def circle_step_cm(a: ObjectCircle, b: ObjectCircle) -> float:
    """A bound on how far any point of circle ``a`` moves to reach ``b``, cm:
    centre shift + radius x the normal's turn + the radius change."""
    turn = math.acos(float(np.clip(a.normal @ b.normal, -1.0, 1.0)))
    return float(np.linalg.norm(a.center - b.center) + max(a.radius, b.radius) * turn + abs(a.radius - b.radius))


#: Why an update is infeasible, after why it was not warm (:attr:`PlanAnswer.reason`).
NO_CONFIGURATION = "the solver's starts found no configuration on this circle"
NO_GRASP = "the full search found no configuration on this circle"


@dataclass
class Planner:
    """The nearest grasp, re-planned as the object circle moves.

    Parameters
    ----------
    robot : Robot
    model : int or GraspModel
        The grasping model (an int: its general situation).
    reference : (n, 3) or (3n,) array-like, optional
        A standing reference.  An update without one uses it; without a
        standing reference either, the last grasp found (the arm stays near
        its grasp), and before any the ``feasible`` objective's first grasp
        (the most interior member of the largest family).
    starts, seed : int
        Sobol starts of the full search where there is no family map.
    """

    robot: Robot
    model: int | GraspModel = 1
    reference: Any = None
    starts: int = 16
    seed: int = 0
    tracks: list[_Track] = field(default_factory=list, init=False, repr=False)
    last: PlanAnswer | None = field(default=None, init=False, repr=False)

    def __post_init__(self) -> None:
        if not isinstance(self.robot, Robot):
            raise InputError(f"robot must be a Robot (load_robot reads a robot file), not {type(self.robot).__name__}")
        self.model, self.starts, self.seed = plain(self.model), plain(self.starts), plain(self.seed)
        model = self.model
        self.grasp_model = model if isinstance(model, GraspModel) else GraspModel(model, self.robot.n_sections)
        if self.reference is not None:
            self.reference = check_reference(self.reference, self.robot)
        self.options = SolveOptions(objective="near", starts=self.starts, seed=self.seed)
        # IPOPT capped: a re-solve that needs more is a basin that has gone
        self.nlp = cached_nlp(self.robot, self.grasp_model, "near", WARM_IPOPT_ITERATIONS)
        self.newton = near_newton(self.robot, self.grasp_model)  # the near search's: the same KKT system
        x = ca.SX.sym("x", 3 * self.robot.n_sections)
        points = casadi_chain(x, self.robot.n_sections)[0]
        self._ends = ca.Function("ends", [x], [ca.horzcat(*points[1:])])
        mapped = structure(self.robot, self.grasp_model) == COSPHERICAL
        self.background_grid = BackgroundGrid(self.robot, self.grasp_model) if mapped else None
        self._circle: ObjectCircle | None = None
        self._ref: np.ndarray | None = None
        self._idents, self._placed = 0, 0
        self._held: np.ndarray | None = None
        self._explained: dict[int, int] = {}  # background-grid cell -> the track its minimum led to
        self._failed: dict[int, int] = {}  # background-grid cell -> the watch's update count when its polish failed
        self._updates = 0  # the watch's updates

    def end_points(self, config: np.ndarray) -> np.ndarray:
        """(n, 3) float: the section end points p_1 .. p_n of a configuration, cm."""
        return np.array(self._ends(np.ravel(config))).T

    @serialised
    def update(self, circle: ObjectCircle, reference: Any = None) -> PlanAnswer:
        """The nearest verified grasp for the circle's new pose (the module
        docstring says when it is served warm).

        Parameters
        ----------
        circle : ObjectCircle
        reference : (n, 3) or (3n,) array-like, optional
            This update's reference (see the class docstring for the default).
        """
        started = time.perf_counter()
        if not isinstance(circle, ObjectCircle):
            raise InputError(f"circle must be an ObjectCircle(center, normal, radius), not {type(circle).__name__}")
        problem = Problem(self.robot, self.grasp_model, circle, "track")
        ref, follows = self._reference(problem, reference)
        answer = None
        reason = self._cold_reason(circle, ref, follows)
        if not reason and ref is not None:
            answer, reason = self._warm(circle, ref, follows)
        if answer is None:
            answer = self._cold(problem, ref, reason)
        answer.reference = None if ref is None else ref.copy()  # the caller's copies: editing them moves nothing here
        answer.seconds = time.perf_counter() - started
        self._circle, self._ref, self.last = circle, ref, answer
        if answer.config is not None:
            self._held = answer.config.copy()  # the last grasp found: the default reference
        return answer

    def _reference(self, problem: Problem, reference: Any) -> tuple[np.ndarray | None, bool]:
        """This update's reference, and whether it is the previous answer."""
        if reference is not None:
            return check_reference(reference, self.robot), False
        if self.reference is not None:
            return self.reference, False
        if self._held is not None:
            return self._held, True
        first = solve(problem, starts=self.starts, seed=self.seed).solutions
        return (first[0].config if first else None), False

    def _cold_reason(self, circle: ObjectCircle, ref: np.ndarray | None, follows: bool) -> str:
        if not self.tracks or self._circle is None or self._ref is None or ref is None:
            return "first update" if self.last is None else "no tracks: the last update found no grasp"
        step = circle_step_cm(self._circle, circle)
        if step > CIRCLE_JUMP_CM:
            return f"the circle jumped {step:.2f} cm"
        moved = float(np.sqrt(squared_distance(ref.reshape(-1), self._ref.reshape(-1), self.robot)))
        if moved > REFERENCE_JUMP and not follows:  # following, the reference is the answer's own track
            return f"the reference moved {moved:.3f}"
        return ""

    def _warm(self, circle: ObjectCircle, ref: np.ndarray, follows: bool) -> tuple[PlanAnswer | None, str]:
        bounds = self.nlp.bounds(circle)
        if bounds is None:
            return None, "no curvature of the on-circle sections fits the circle"
        readings = representations(ref, self.robot)
        params = self.nlp.parameters(circle, ref)  # x_ref (the tail) set per track below
        moved: list[_Track] = []
        lost = ""
        for k, track in enumerate(self.tracks):
            if k and not lost and track.age + 1 < LAZY_EVERY and track.distance > moved[0].distance + LAZY_MARGIN:
                track.age += 1  # far from the answer: re-solved every LAZY_EVERY updates only
                moved.append(track)
                continue
            config, lam = self._resolve(circle, track, bounds, ref, (params, readings))
            ends = None if config is None else self.end_points(config)
            jump = math.inf if ends is None else float(np.max(np.linalg.norm(ends - track.ends, axis=-1)))
            if config is None or ends is None or jump > JUMP_CM * (track.age + 1):
                if k == 0:  # the answer's own track: its family is lost
                    lost = "the warm start failed" if config is None else f"it moved {jump:.1f} cm"
                continue  # a basin is gone: drop its track
            for twin in self._twins(config):
                kept = self._keep(moved, twin, ends, readings, track.family, lam if twin is config else None)
                if twin is config:
                    kept.ident = track.ident
        if lost:
            if not self._recover(circle, bounds, ref, (params, readings), moved):
                return None, lost
        elif not follows:
            self._watch(circle, bounds, ref, (params, readings), moved)
        moved.sort(key=lambda t: t.distance)
        best = moved[0]
        check = check_configuration(best.config, self.robot, self.grasp_model, circle)
        if not check.accepted:
            return None, f"the warm answer failed the re-check (residual {check.residual:.2g} cm)"
        self.tracks = moved[:MAX_TRACKS]
        kind, why = ("recovered", f"{lost}: recovered from the grid") if lost else ("warm", "")
        return PlanAnswer("ok", best.config, best.distance, check, kind, why, best.family), ""

    def _recover(
        self, circle: ObjectCircle, bounds: tuple, ref: np.ndarray, given: tuple, tracks: list[_Track]
    ) -> bool:
        """The answer's family has ended: the background grid evaluated whole
        at this circle, its nearest :data:`RECOVERY_MINIMA` local minima
        polished beside the surviving tracks (what the full search does,
        without the family map).  False (a full search) without a grid, or
        when nothing is left."""
        if self.background_grid is None:
            return False
        self.background_grid.reset(circle, np.array([t.config[0, 0] for t in tracks]))
        self._placed, self._explained, self._failed = self.background_grid.placed, {}, {}
        samples, _, cells = self.background_grid.minima(given[1])
        for sample, cell in zip(samples[:RECOVERY_MINIMA], cells):
            self._polish_sample(circle, sample, int(cell), bounds, ref, given, tracks)
        return bool(tracks)

    def _polish_sample(
        self,
        circle: ObjectCircle,
        sample: np.ndarray,
        cell: int,
        bounds: tuple,
        ref: np.ndarray,
        given: tuple,
        tracks: list[_Track],
    ) -> None:
        """Polish a background-grid sample ((3, 3), grid cell ``cell``); the minimum
        it reaches joins the tracks unless one is there already, and the cell
        is remembered as leading to it."""
        start = _Track(sample, self.end_points(sample), math.inf, -1)
        config, lam = self._resolve(circle, start, bounds, ref, given)
        if config is not None:
            found = self._keep(tracks, config, self.end_points(config), given[1], -1, lam, same=SAME_MINIMUM)
            self._explained[cell] = found.ident
        else:
            self._failed[cell] = self._updates

    def _twins(self, config: np.ndarray) -> list[np.ndarray]:
        """The configuration, and for each straight section before the circle
        (held at kappa = 0 by the canonical side's bound) its other reading:
        the family continues there with phi + pi (:func:`metric.representations`)."""
        out = [config]
        for i in range(self.grasp_model.first_on_circle):
            if abs(config[i, 0]) <= ZERO_CURVATURE:
                twin = flip(config, i)
                twin[i, 0] = 0.0
                out.append(twin)
        return out

    def _keep(
        self,
        tracks: list[_Track],
        config: np.ndarray,
        ends: np.ndarray,
        readings: np.ndarray,
        fam: int,
        lam: np.ndarray | None = None,
        same: float = MERGED,
    ) -> _Track:
        """Add a track unless one already there is the same configuration
        (within ``same``, metric as written); returns the track kept."""
        flat = config.reshape(-1)
        for t in tracks:
            if squared_distance(flat, t.config.reshape(-1), self.robot) <= same**2:
                return t
        self._idents += 1
        dist = float(canonical_distance(config[None], readings, self.robot)[0])
        tracks.append(_Track(config, ends, dist, fam, lam, self._idents))
        return tracks[-1]

    def _watch(self, circle: ObjectCircle, bounds: tuple, ref: np.ndarray, given: tuple, tracks: list[_Track]) -> None:
        """The background grid (:mod:`background_grid`) refreshed, and one of its samples
        polished (:mod:`watch` says which); a new minimum becomes a
        track.  Which track each polished cell led to is remembered until the
        grid moves, so that a cell is polished once; a cell whose polish
        failed is left for :data:`RETRY_AFTER` updates."""
        if self.background_grid is None or not tracks:
            return
        answer = min(tracks, key=lambda t: t.distance)
        self.background_grid.update(circle, np.array([t.config[0, 0] for t in tracks]), answer.config[0, 0])
        if self._placed != self.background_grid.placed:
            self._placed, self._explained, self._failed = self.background_grid.placed, {}, {}
        self._updates += 1
        readings = given[1]
        grid = self._candidates([self.background_grid.minima(readings), self.background_grid.births(readings)])
        grid_worth = watch.worth(grid, tracks, self._explained, self.background_grid.neighbours)
        # the grid's samples below the answer, then the sliver starts (rarely a new grasp), then the grid's others
        found, pick = grid, watch.choose(grid, grid_worth, tracks, self.robot, below_only=True)
        if pick is None:
            found = self._candidates(
                [watch.novel(self.background_grid.slivers(readings), tracks, answer.distance, self.robot)]
            )
            fresh = watch.worth(found, tracks, self._explained, self.background_grid.neighbours)
            pick = watch.choose(found, fresh, tracks, self.robot, below_only=True)
        if pick is None:
            found, pick = grid, watch.choose(grid, grid_worth, tracks, self.robot)
        if pick is not None:
            self._polish_sample(circle, found[0][pick], int(found[2][pick]), bounds, ref, given, tracks)

    def _candidates(self, parts: list) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Background-grid samples (configs, distances, cells) from several sources,
        nearest first, without the cells whose polish failed in the last
        :data:`RETRY_AFTER` updates."""
        samples, dist, cells = (np.concatenate(group) for group in zip(*parts))
        order = np.argsort(dist, kind="stable")
        order = order[[self._updates - self._failed.get(int(c), -RETRY_AFTER) >= RETRY_AFTER for c in cells[order]]]
        return samples[order], dist[order], cells[order]

    def _resolve(
        self, circle: ObjectCircle, track: _Track, bounds: tuple, ref: np.ndarray, given: tuple[np.ndarray, np.ndarray]
    ) -> tuple[np.ndarray | None, np.ndarray | None]:
        """A track's grasp for the new circle and its multipliers: Newton
        steps from its old one (:mod:`newton`), IPOPT when they do not
        converge; canonical, or None.  ``given``: the NLP's parameters for
        the circle and the reference's readings."""
        start = track.config
        params, readings = given
        if len(readings) > 1:  # the reading of a straight section nearest the track
            gap = [squared_distance(start.reshape(-1), r.reshape(-1), self.robot) for r in readings]
            params = params.copy()
            params[-readings[0].size :] = readings[int(np.argmin(gap))].reshape(-1)
        # from a grid sample (no multipliers yet) the rootfinder fails 9 times in 10: straight to the iteration
        side = side_bounds(bounds, start, self.robot)
        found = self.newton.solve(start.reshape(-1), params, *side, track.lam, fast=track.lam is not None)
        lam = None
        if found is not None:
            config, lam = found.x.reshape(-1, 3), found.lam
            config[:, 2] = wrap_to_pi(config[:, 2])
        else:
            out = polish(self.nlp, self.robot, circle, start, bounds, ref, newton=False)  # Newton failed just now
            if not out.success:
                return None, None
            config = out.config
        config = canonical_form(config, self.robot)[0]
        return (config, lam) if np.all(np.isfinite(config)) else (None, None)

    def _cold(self, problem: Problem, ref: np.ndarray | None, reason: str) -> PlanAnswer:
        self.tracks = []
        if ref is None:  # no reference given, and the first solve found no configuration to start from
            return PlanAnswer("infeasible", None, math.nan, None, "full", f"{reason}; {NO_CONFIGURATION}")
        search = near_search(problem, ref, options=self.options)
        if self.background_grid is not None:  # the search's grid is the background grid, evaluated at this circle
            if search.grid is not None:
                self.background_grid = search.grid
            else:
                self.background_grid.reset(problem.circle, search.map_kappa1)
            self._placed, self._explained, self._failed = self.background_grid.placed, {}, {}
        if not search.answers:
            return PlanAnswer("infeasible", None, math.nan, None, "full", f"{reason}; {NO_GRASP}")
        best = search.answers[0]
        kept = [best] + [a for a in search.answers[1:] if a.polished][: MAX_TRACKS - 1]
        self.tracks = []
        readings = representations(ref, self.robot)
        for a in kept:
            self._keep(self.tracks, a.config, self.end_points(a.config), readings, a.family)
        return PlanAnswer("ok", best.config, best.distance, best.check, "full", reason, best.family)
