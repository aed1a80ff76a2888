"""Cheap evidence that a (circle, model) pair admits a grasp, before solving.

For Model 1 of a 3-section arm the closed-form
:func:`cospherical.first_solution` (about 1 ms); for Model 2 the co-spherical
construction, accepted within the compliance delta.  Model 2 is
over-determined (a generic circle has no exact solution), so the Model-2
circles nearest to admitting one (smallest :func:`model2.model2_measure`) get
their cutting plane tilted locally (Nelder-Mead on two tilt angles) until the
measure is as small as the cut allows, and are screened again.
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import minimize
from tqdm import tqdm

from .circle import ObjectCircle, suitable_models
from .closedform import first_solution
from .crosssections import Candidate, bounding_circle_of_cut
from .model2 import model2_candidates, model2_measure
from .models import COSPHERICAL, MODEL2, GraspModel, check_configuration, structure
from .objects import GraspObject
from .robot import Robot


def screen(robot: Robot, candidate: Candidate, model_number: int) -> bool:
    """Whether a closed form finds a configuration of ``model_number`` on the
    candidate's circle (True where no closed form exists: the solver decides)."""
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


def refine_model2(
    obj: GraspObject, robot: Robot, candidate: Candidate, wrap: float, max_tilt: float = 0.35
) -> Candidate | None:
    """Tilt a cutting plane (about the grasp point) to bring its circle as
    close as it goes to admitting an exact Model-2 solution.

    Parameters
    ----------
    max_tilt : float
        Largest tilt of the plane's normal, rad (approximately).

    Returns
    -------
    Candidate or None
        The refined candidate when its Model-2 construction is then accepted
        (within delta), else None.
    """
    u, v = ObjectCircle(np.zeros(3), candidate.plane_normal, 1.0).basis()
    grow = robot.width / 2 - robot.delta

    def circle_at(tilt: np.ndarray) -> ObjectCircle | None:
        if np.linalg.norm(tilt) > max_tilt:
            return None
        normal = candidate.plane_normal + tilt[0] * u + tilt[1] * v
        normal /= np.linalg.norm(normal)
        cut = bounding_circle_of_cut(obj.mesh, obj.point, normal)
        return None if cut is None else ObjectCircle(cut[0], normal, cut[1] + grow)

    def measure(tilt: np.ndarray) -> float:
        circle = circle_at(tilt)
        return 1.0 if circle is None else model2_measure(circle)

    best = minimize(
        measure,
        np.zeros(2),
        method="Nelder-Mead",
        options={"xatol": 1e-4, "fatol": 1e-7, "maxfev": 60, "initial_simplex": [[0, 0], [0.05, 0], [0, 0.05]]},
    )
    circle = circle_at(best.x)
    if circle is None or 2 not in suitable_models(circle.radius, robot, wrap):
        return None
    refined = Candidate(circle.normal, circle.radius - grow, circle, (2,))
    return refined if screen(robot, refined, 2) else None


def screened_pairs(
    obj: GraspObject, robot: Robot, candidates: list[Candidate], wrap: float, refine: int, progress: bool = False
) -> tuple[list[tuple[Candidate, int]], int, int]:
    """Every (circle, model) pair of the candidates that passes the screen,
    plus refined Model-2 circles.

    Parameters
    ----------
    refine : int
        Failed Model-2 circles (smallest measure first) whose plane is tilted.
    progress : bool
        Show a tqdm bar on stderr.

    Returns
    -------
    pairs : list of (Candidate, model number)
    total : int
        Pairs before the screen.
    refined : int
        Refined Model-2 circles that passed.
    """
    pairs = [(cand, m) for cand in candidates for m in cand.models]
    iterator = tqdm(pairs, desc=f"{obj.name}: screening circles", unit="circle", leave=False) if progress else pairs
    passed = [(c, m) for c, m in iterator if screen(robot, c, m)]
    refined = 0
    if refine > 0 and structure(robot, GraspModel(min(2, robot.n_sections), robot.n_sections)) == MODEL2:
        ok_ids = {id(c) for c, m in passed if m == 2}
        failed = sorted((c for c, m in pairs if m == 2 and id(c) not in ok_ids), key=lambda c: model2_measure(c.circle))
        for cand in failed[:refine]:
            better = refine_model2(obj, robot, cand, wrap)
            if better is not None:
                passed.append((better, 2))
                refined += 1
    return passed, len(pairs), refined
