"""Cheap evidence that a (circle, model) pair admits a grasp, and planes refined.

The screen: first every model's geometric necessary conditions
(:func:`necessary.shortfall`: the tip of the sections before the circle must
be able to lie on it; the base itself for Model 3 of a 3-section arm), then
for Model 1 of a 3-section arm the closed-form
:func:`closedform.first_solution` (about 1 ms); for Model 2 the co-spherical
construction, accepted within the compliance delta; other pairs pass (the
search decides).  :func:`screen_failures` says in words why pairs failed.

Refinement tilts a cutting plane about the grasp point (Nelder-Mead on two
tilt angles): a Model-1 circle's towards the best fit of its cut
(:func:`planes.plane_fit`: a circle that hugs the cut, the natural cross
section of a disc or a bottle), a Model-2 circle's towards admitting an
exact solution (the smallest :func:`model2.model2_measure`: Model 2 is
over-determined, a generic circle has none).
"""

from __future__ import annotations

from dataclasses import replace
from typing import Callable, Iterable, Iterator

import numpy as np
from scipy.optimize import minimize

from ..core.circle import ObjectCircle, plane_basis, suitable_models
from ..core.kinematics import cross
from ..core.models import COSPHERICAL, MODEL2, GraspModel, check_configuration, structure
from ..core.options import GraspOptions
from ..core.robot import Robot
from ..exact.closedform import first_solution
from ..exact.model2 import model2_candidates, model2_measure
from ..exact.necessary import circles_text, describe, meets_conditions, shortfall, span_text
from ..objects.crosssections import Candidate, PlaneCuts, circle_of_points
from ..objects.loading import GraspObject
from ..runtime.deadline import NEVER, Deadline
from ..runtime.progress import Track, untracked

#: Largest tilt of a refined plane's normal, rad (about).
MAX_TILT = 0.35


def screen(robot: Robot, candidate: Candidate, model_number: int) -> bool:
    """Whether the candidate's circle meets the geometric necessary conditions
    of ``model_number`` and a closed form finds a configuration on it (True
    where no closed form exists: the solver decides)."""
    if not meets_conditions(robot, model_number, candidate.circle):
        return False
    model = GraspModel(model_number, robot.n_sections)
    kind = structure(robot, model)
    if kind == COSPHERICAL:
        return first_solution(robot, candidate.circle) is not None
    if kind == MODEL2:
        return any(
            check_configuration(c, robot, model, candidate.circle).accepted
            for c in model2_candidates(robot, candidate.circle)
        )
    return True


def _model2_phrase(robot: Robot, circles: list[ObjectCircle]) -> str:
    """Why the Model-2 construction accepts nothing on circles that meet the necessary
    conditions: the tangency miss and how far its arcs stray, or no arc within the ranges."""
    model = GraspModel(2, robot.n_sections)
    miss, strays, none = [], [], 0
    for circle in circles:
        configs = model2_candidates(robot, circle)
        if len(configs) == 0:
            none += 1
            continue
        miss.append(model2_measure(circle))
        strays.append(min(check_configuration(c, robot, model, circle).deviation for c in configs))
    said = []
    if strays:
        said.append(
            f"on {circles_text(len(strays))} z0 misses that tangency by {span_text(miss, 3)} (sine) and the "
            f"construction's best arc strays {span_text(strays, 2)} cm from the circle, more than "
            f"delta = {robot.delta:g} cm"
        )
    if none:
        said.append(f"on {circles_text(none)} no arc of section 1 within its ranges reaches a tangent point")
    return "Model 2 needs z0 tangent to the sphere through the circle and the base: " + "; ".join(said)


def screen_failures(robot: Robot, pairs: list[tuple[Candidate, int]]) -> list[str]:
    """Why the (circle, model) pairs fail :func:`screen`, in words with numbers: the
    necessary conditions failed (:func:`necessary.describe`), then per model the circles
    that meet them but not the closed form.  For pairs that all fail."""
    failures, closed_form = [], {}
    for cand, m in pairs:
        found = shortfall(robot, m, cand.circle)
        if found is not None:
            failures.append(found)
        else:
            closed_form.setdefault(m, []).append(cand.circle)
    out = describe(robot, failures)
    for m, circles in sorted(closed_form.items()):
        kind = structure(robot, GraspModel(m, robot.n_sections))
        if kind == MODEL2:
            out.append(_model2_phrase(robot, circles))
        elif kind == COSPHERICAL:
            out.append(f"Model {m}: the closed form finds no configuration on {circles_text(len(circles))}")
    return out


def _tilted(
    obj: GraspObject, robot: Robot, candidate: Candidate, tilt: np.ndarray, cuts: PlaneCuts
) -> Candidate | None:
    """The candidate of the plane tilted by ``tilt`` (2 angles, rad), no models set; ``cuts``
    cuts the object's mesh through its grasp point."""
    if np.linalg.norm(tilt) > MAX_TILT:
        return None
    u, v = plane_basis(candidate.plane_normal)
    normal = candidate.plane_normal + tilt[0] * u + tilt[1] * v
    normal = normal / np.linalg.norm(normal)
    rel = next(cuts(normal[None]))
    if len(rel) == 0:
        return None
    centre, radius, fit, certified = circle_of_points(obj.point, normal, rel)
    circle = ObjectCircle(centre, normal, radius + robot.width / 2 - robot.delta)
    return Candidate(normal, radius, circle, (), fit, candidate.plane, certified)


def refine(
    obj: GraspObject, robot: Robot, candidate: Candidate, model_number: int, options: GraspOptions, plane: int = -1
) -> Candidate | None:
    """Tilt a candidate's plane to improve its circle for ``model_number``:
    the cut's fit (Model 1) or the Model-2 measure (Model 2).

    Returns
    -------
    Candidate or None
        The refined candidate (numbered ``plane``) when it suits the model
        and passes the screen, else None.
    """
    cuts = PlaneCuts(obj.mesh, obj.point)
    seen: dict[bytes, Candidate | None] = {}  # tilt -> its candidate: the start and the best are asked again

    def tilted_by(tilt: np.ndarray) -> Candidate | None:
        key = np.asarray(tilt, dtype=float).tobytes()
        if key not in seen:
            seen[key] = _tilted(obj, robot, candidate, tilt, cuts)
        return seen[key]

    def score(tilt: np.ndarray) -> float:
        tilted = tilted_by(tilt)
        if tilted is None:
            return 2.0
        return -tilted.fit if model_number == 1 else model2_measure(tilted.circle)

    best = minimize(
        score,
        np.zeros(2),
        method="Nelder-Mead",
        options={"xatol": 1e-4, "fatol": 1e-7, "maxfev": 60, "initial_simplex": [[0, 0], [0.05, 0], [0, 0.05]]},
    )
    tilted = tilted_by(best.x)
    if tilted is None or score(best.x) >= score(np.zeros(2)) - 1e-9:
        return None
    models = tuple(suitable_models(tilted.circle.radius, robot, options.wrap, options.wrap_rule))
    if model_number not in models:
        return None
    refined = replace(tilted, models=(model_number,), plane=plane)
    return refined if screen(robot, refined, model_number) else None


Refiner = Callable[[list[tuple[Candidate, int, GraspOptions]]], Iterable["Candidate | None"]]


def _refined(
    obj: GraspObject,
    robot: Robot,
    pairs: list[tuple[Candidate, int]],
    passed: list,
    options: GraspOptions,
    next_plane: int,
    refiner: Refiner | None = None,
    deadline: Deadline = NEVER,
    track: Track = untracked,
) -> tuple[list[tuple[Candidate, int]], bool]:
    """Refined circles: per model the ``options.refine`` best candidates (by
    fit for Model 1, the Model-2 measure for the Model-2 circles the screen
    failed), each tilted once (all by ``refiner``, a process pool's say; by
    default :func:`refine` here), then numbered in order, repeats dropped;
    and whether the time limit stopped it (fewer results than jobs)."""
    jobs: list[tuple[Candidate, int, GraspOptions]] = []
    model2_ok = {id(c) for c, m in passed if m == 2}
    for model_number in (1, 2):
        if model_number > robot.n_sections:
            continue
        kind = structure(robot, GraspModel(model_number, robot.n_sections))
        if model_number == 1 and kind == COSPHERICAL:
            pool = sorted((c for c, m in pairs if m == 1), key=lambda c: (-c.fit, c.plane))
        elif model_number == 2 and kind == MODEL2:
            failed = (c for c, m in pairs if m == 2 and id(c) not in model2_ok)
            pool = sorted(failed, key=lambda c: (model2_measure(c.circle), c.plane))
        else:
            continue
        jobs.extend((cand, model_number, options) for cand in pool[: options.refine])
    refining = refine_all(obj, robot, jobs, deadline) if refiner is None else refiner(jobs)
    results = list(track(refining, "refining planes", len(jobs), "plane"))
    out: list[tuple[Candidate, int]] = []
    for (_, model_number, _), better in zip(jobs, results):
        known = [c.circle for c, _ in pairs] + [c.circle for c, _ in out]
        if better is not None and not any(_same_circle(better.circle, other) for other in known):
            out.append((replace(better, plane=next_plane + len(out)), model_number))
    return out, len(results) < len(jobs)


def _same_circle(a: ObjectCircle, b: ObjectCircle, tol_cm: float = 1e-6) -> bool:
    """Whether two circles are one: centres and radii within ``tol_cm``,
    planes parallel to ``tol_cm`` over the radius."""
    tilt = float(np.linalg.norm(cross(a.normal, b.normal)))  # np.cross's products, without its overhead
    return bool(
        np.linalg.norm(a.center - b.center) <= tol_cm
        and abs(a.radius - b.radius) <= tol_cm
        and tilt * a.radius <= tol_cm
    )


def refine_all(
    obj: GraspObject,
    robot: Robot,
    jobs: list[tuple[Candidate, int, GraspOptions]],
    deadline: Deadline = NEVER,
) -> Iterator[Candidate | None]:
    """:func:`refine` of each (candidate, model number, options) job, in
    order, lazily, those started before ``deadline.expired()``."""
    for cand, m, opts in jobs:
        if deadline.expired():
            return
        yield refine(obj, robot, cand, m, opts)


def screen_all(robot: Robot, pairs: list[tuple[Candidate, int]]) -> Iterator[bool]:
    """:func:`screen` of each (candidate, model number) pair, in order, lazily."""
    return (screen(robot, cand, m) for cand, m in pairs)


def screened_pairs(
    obj: GraspObject,
    robot: Robot,
    candidates: list[Candidate],
    options: GraspOptions,
    track: Track = untracked,
    deadline: Deadline = NEVER,
    verdicts: Callable[[list[tuple[Candidate, int]]], Iterator[bool]] | None = None,
    refiner: Refiner | None = None,
) -> tuple[list[tuple[Candidate, int]], int, int, bool]:
    """Every (circle, model) pair of the candidates that passes the screen,
    plus refined circles.

    Parameters
    ----------
    track : callable
        Counts the screen and the refinement as stages of a progress bar
        (:data:`progress.Track`); by default nothing is counted.
    deadline : Deadline, optional
        The time limit: the screen stops once it has passed; none by default.
    verdicts : callable, optional
        ``verdicts(pairs)`` yields :func:`screen` of each pair in order (a
        process pool's, say; fewer verdicts than pairs: stopped by the time
        limit); by default :func:`screen_all` in this process.
    refiner : callable, optional
        ``refiner(jobs)``: :func:`refine` of each (candidate, model number,
        options) job, in order (a process pool's, say; fewer results than
        jobs: stopped by the time limit).

    Returns
    -------
    pairs : list of (Candidate, model number)
    total : int
        Pairs before the screen.
    refined : int
        Refined circles that passed.
    stopped : bool
        Whether the time limit stopped the screen or the refinement.
    """
    pairs = [(cand, m) for cand in candidates for m in cand.models]
    answers: Iterable[tuple[tuple[Candidate, int], bool]] = track(
        zip(pairs, screen_all(robot, pairs) if verdicts is None else verdicts(pairs)),
        "screening circles",
        len(pairs),
        "circle",
    )
    passed: list[tuple[Candidate, int]] = []
    answered = 0
    for pair, ok in answers:
        if deadline.expired():
            return passed, len(pairs), 0, True
        answered += 1
        if ok:
            passed.append(pair)
    if answered < len(pairs):  # the verdicts stopped at the time limit
        return passed, len(pairs), 0, True
    next_plane = 1 + max((c.plane for c in candidates), default=-1)
    if options.refine == 0:
        return passed, len(pairs), 0, False
    extra, stopped = _refined(obj, robot, pairs, passed, options, next_plane, refiner, deadline, track)
    return passed + extra, len(pairs), len(extra), stopped
