"""One solve of the ``near`` NLP from a start: the canonical side, the reading, Newton then IPOPT.

:func:`polish` is what the ``near`` search (:mod:`near`) and the planner
(:mod:`planner`) call for every start: the start written canonically, the
NLP's bounds cut to its canonical side (:func:`side_bounds`), the reading of
the reference nearest it (:func:`nearest_reading`), Newton steps on the KKT
conditions (:mod:`newton`) and one IPOPT call when they do not converge.
"""

from __future__ import annotations

import math
import time
from typing import Any

import numpy as np

from ..core.kinematics import wrap_to_pi
from ..core.metric import canonical_form, representations, squared_distance
from ..core.representation import fit_to_bounds
from ..core.robot import Robot
from ..optim.newton import near_newton
from ..optim.nlp import GraspNLP, Outcome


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
    nlp: GraspNLP,
    robot: Robot,
    circle: Any,
    start: np.ndarray,
    bounds: tuple[np.ndarray, np.ndarray],
    ref: np.ndarray,
    newton: bool = True,
) -> Outcome:
    """The ``near`` NLP solved from ``start`` ((n, 3)), inside
    :func:`side_bounds`, to the reading of ``ref`` nearest the start
    (:func:`nearest_reading`): Newton steps on its KKT conditions first
    (:mod:`newton`: a fifth of the time, to the same strict local minimum),
    one IPOPT call when they do not converge.  The answer is held inside
    those bounds (IPOPT may leave them by rounding: kappa = -1e-17 would flip
    the canonical form) and its angles are wrapped to [-pi, pi).
    ``newton=False``: IPOPT alone (the caller's Newton steps from this start
    have failed already)."""
    canon = canonical_form(start, robot)[0]
    start = fit_to_bounds(canon if np.all(np.isfinite(canon)) else start, *bounds)
    side = side_bounds(bounds, start, robot)
    reading = nearest_reading(start, ref, robot)
    started = time.perf_counter()
    found = (
        near_newton(robot, nlp.model).solve(start.reshape(-1), nlp.parameters(circle, reading), *side)
        if newton
        else None
    )
    if found is not None:
        value = float(squared_distance(found.x, reading.reshape(-1), robot))
        out = Outcome(found.x.reshape(-1, 3), True, "Newton", found.iterations, time.perf_counter() - started, value)
    else:
        out = nlp.solve(circle, start, side, x_ref=reading)
    out.config = np.clip(out.config.reshape(-1), *side).reshape(-1, 3)
    out.config[:, 2] = wrap_to_pi(out.config[:, 2])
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
