"""The grasp wrench space of primitive wrenches: epsilon, volume, load margin.

GraspIt!'s L1 grasp wrench space (``src/gws.cpp`` ``L1GWS::build``) is the
convex hull of every contact's primitive wrenches (:mod:`wrenches`): the
wrenches the contacts resist with a total normal force of at most 1.  Its
Ferrari-Canny epsilon (``src/quality/qualEpsilon.cpp``) is the distance from
the origin to its nearest facet, 0 when the origin is not strictly inside
(no force closure); its volume (``qualVolume.cpp``) the hull's 6-D volume.
The load margin (not in GraspIt) is a small linear program: the largest
multiple of a load wrench (the object's weight) the contacts hold within
their cones per unit of total normal force.
"""

from __future__ import annotations

import functools
import logging
from typing import Any

import numpy as np
from scipy.optimize import linprog
from scipy.spatial import ConvexHull

try:  # scipy's own HiGHS build, the one linprog(method="highs") runs: the same answers to the bit
    from scipy.optimize._highspy import _core as _highs  # type: ignore[attr-defined]
except ImportError:  # a scipy without it (a private module): linprog itself
    _highs = None

from .wrenches import EDGES, as_edges, as_friction, as_points, as_unit_normals, as_vector, primitive_wrenches

FORCE_CLOSURE_TOL = 1e-9
"""Epsilon at or below this (dimensionless wrench units, primitives of size
about 1) is taken as 0: the origin on the hull's boundary to round-off."""

_log = logging.getLogger("octgrasp_nlp")

_RANK_TOL = 1e-10  # relative singular value below which a wrench set is flat


def _hull(wrenches: np.ndarray) -> ConvexHull | None:
    """qhull's hull of a full-dimensional set, or None if qhull gives up
    (with either option set).

    First "QJ", GraspIt's joggled input: it always gives a simplicial hull,
    is 2.5 times faster than exact merging on cone pyramids (whose
    neighbouring edges along an arc are nearly parallel), and its joggle is
    seeded, so the same wrenches give the same hull in any process; it moves
    epsilon by up to ~1e-9.  Then "Qx Q12": exact pre-merges with wide
    merges allowed.  Never "Qbb": scipy then rescales the input in place and
    returns facets in the rescaled coordinates.
    """
    for options in ("QJ", "Qx Q12"):
        try:
            return ConvexHull(wrenches.copy(), qhull_options=options)
        except RuntimeError:  # scipy.spatial.QhullError is a RuntimeError
            continue
    return None


def epsilon_volume(wrenches) -> tuple[float | None, float | None]:
    """Ferrari-Canny epsilon and volume of the convex hull of a wrench set.

    Parameters
    ----------
    wrenches : (N, 6) float
        Points of the wrench space (dimensionless).

    Returns
    -------
    epsilon : float or None
        Radius of the largest origin-centred ball inside the hull: the
        distance from the origin to the nearest facet; 0 when the origin is
        outside, on the boundary, or within `FORCE_CLOSURE_TOL` of it.  None
        when qhull fails on a full-dimensional set (logged as a warning): not
        computed, which is not "no force closure".
    volume : float or None
        The hull's 6-D volume; 0 for a set that spans less than 6
        dimensions; None when qhull fails.
    """
    wrenches = np.asarray(wrenches, dtype=float)
    if wrenches.ndim != 2 or wrenches.shape[1] != 6:
        raise ValueError(f"wrenches must be an (N, 6) array, got shape {wrenches.shape}")
    if not np.all(np.isfinite(wrenches)):
        raise ValueError("wrenches must be finite")
    if len(wrenches) < 7:
        return 0.0, 0.0  # fewer than a 6-simplex's vertices: flat
    # Flat sets (mu = 0, one contact, wrenches in a subspace) would make qhull
    # fail or, worse, joggle them into a sliver with a meaningless epsilon.
    singular = np.linalg.svd(wrenches - wrenches.mean(axis=0), compute_uv=False)
    if singular[-1] <= _RANK_TOL * max(singular[0], 1.0):
        return 0.0, 0.0
    hull = _hull(wrenches)
    if hull is None:
        _log.warning(
            "qhull failed on %d wrenches of rank 6 (smallest singular value %.3g): epsilon and volume not computed",
            len(wrenches),
            singular[-1],
        )
        return None, None
    # Facets n.x + b <= 0 inside, |n| = 1: -b is the origin's distance to each.
    nearest = float(np.min(-hull.equations[:, -1]))
    epsilon = nearest if nearest > FORCE_CLOSURE_TOL else 0.0
    return epsilon, float(hull.volume)


def load_margin(
    points,
    normals,
    centre,
    mu: float,
    gravity=(0.0, 0.0, -1.0),
    load=None,
    edges: int = EDGES,
    tangents=None,
) -> float:
    """How many times a load the contacts hold per unit of total normal force
    (the linear program of :func:`margin_lp`; a zero load is rejected).

    Parameters
    ----------
    points : (M, 3) float
        Contact points, cm, in sequence order.
    normals : (M, 3) float
        Outward unit normals there.
    centre : (3,) float
        Centre of mass, cm.
    mu : float
        Friction coefficient, >= 0.
    gravity : (3,) float
        Direction of gravity (normalised); the default load is the object's
        weight: force along it, no torque about the centre of mass.
    load : (6,) float, optional
        Any other load wrench ``[force, torque about the centre in cm x
        force]``, in place of the weight.
    edges : int
        Edges per friction pyramid.
    tangents : (M, 3) float, optional
        First edge directions; default `tangents_from_points`.

    Returns
    -------
    float
        ``t``, >= 0; 0 with no contacts.
    """
    points = as_points("points", points)
    normals = as_unit_normals(normals, len(points))
    centre = as_vector("centre", centre)
    mu = as_friction(mu)
    edges = as_edges(edges)
    wrench = load_wrench(gravity, load)
    if len(points) == 0:
        return 0.0
    # Torques in cm x force, unscaled: the load's torque is in those units and
    # the equalities do not care about a common row scale.
    primitives = primitive_wrenches(points, normals, centre, mu, 1.0, edges, tangents).reshape(-1, 6)
    return margin_lp(primitives, wrench)


def load_wrench(gravity, load) -> np.ndarray:
    if load is not None:
        wrench = np.asarray(load, dtype=float).reshape(-1)
        if wrench.shape != (6,) or not np.all(np.isfinite(wrench)):
            raise ValueError(f"load must be a finite 6-vector [force, torque], got {np.shape(load)}")
        if not np.linalg.norm(wrench) > 0:
            raise ValueError("load must not be the zero wrench")
        return wrench
    direction = as_vector("gravity", gravity)
    norm = float(np.linalg.norm(direction))
    if not norm > 0:
        raise ValueError("gravity must not be the zero vector")
    return np.concatenate([direction / norm, np.zeros(3)])


def margin_lp(primitives: np.ndarray, load: np.ndarray) -> float:
    """``max t`` over ``c >= 0, sum c <= 1, primitives.T c + t load = 0``.

    The primitive-wrench coefficients ``c`` are normal forces (each
    primitive has normal force 1) and ``t`` a multiple of the load: the
    contacts cancel ``t`` loads (all six components) with a total normal force
    of at most 1, in the load's unit.  ``t`` is then dimensionless: with a
    squeeze of total normal force ``N`` the grasp holds ``t N`` of that load.

    The budget bounds the LP for any non-zero load: ``t |L| = |sum c_j w_j|
    <= max_j |w_j|``; that bound is given to the solver as ``t``'s upper
    bound, so it never reports an unbounded problem.  ``t = 0`` is always
    feasible (no force, no load), so 0 means the contacts cannot oppose the
    load at all; values within the solver's tolerance of 0 (1e-9) are 0.

    Parameters
    ----------
    primitives : (N, 6) float
    load : (6,) float

    Returns
    -------
    float
        ``t`` >= 0.
    """
    count = len(primitives)
    t_max = float(np.max(np.linalg.norm(primitives, axis=1))) / float(np.linalg.norm(load))
    status, message, x = _solve(primitives, load, t_max)
    if status != 0:
        # The LP is feasible (c = 0, t = 0) and bounded by construction; a
        # solver failure (iteration limit, numerical trouble) claims nothing.
        _log.warning("load margin LP failed (HiGHS status %d: %s); reporting 0", status, message)
        return 0.0
    margin = float(x[count])
    return margin if margin > 1e-9 else 0.0


@functools.cache
def _solver() -> Any:
    """This process's HiGHS solver with linprog's options (making one costs a fifth of a solve)."""
    highs = _highs._Highs()
    options = _highs.HighsOptions()
    options.presolve = "on"
    options.output_flag = options.log_to_console = False
    highs.passOptions(options)
    return highs


def _solve(primitives: np.ndarray, load: np.ndarray, t_max: float) -> tuple[int, str, np.ndarray | None]:
    """:func:`margin_lp`'s program solved: linprog's status (0: optimal), message and solution
    ``[c, t]`` ((N + 1,) float; None unless optimal).

    HiGHS is called directly, given exactly what ``linprog(method="highs")`` gives it (its
    rows, bounds and options), so the answer is linprog's to the bit at a fifth of its cost
    (linprog's checks and option handling cost four times the solve of these small programs).
    The module is scipy's private one: where its names differ (another scipy), linprog itself.
    """
    if _highs is not None:
        try:
            return _solve_directly(primitives, load, t_max)
        except (AttributeError, TypeError):  # a scipy whose private HiGHS module is not this one
            pass
    count = len(primitives)
    result = linprog(
        np.append(np.zeros(count), -1.0),
        A_ub=np.concatenate([np.ones(count), [0.0]])[None, :],
        b_ub=[1.0],
        A_eq=np.hstack([primitives.T, load[:, None]]),
        b_eq=np.zeros(6),
        bounds=[(0.0, None)] * count + [(0.0, t_max)],
        method="highs",
    )
    return result.status, result.message, result.x


def _solve_directly(primitives: np.ndarray, load: np.ndarray, t_max: float) -> tuple[int, str, np.ndarray | None]:
    """:func:`_solve` by scipy's HiGHS build itself."""
    count = len(primitives)
    cost = np.zeros(count + 1)
    cost[-1] = -1.0
    # linprog's matrix: the budget row over the six equalities, column-wise, its zeros left out
    dense = np.vstack([np.concatenate([np.ones(count), [0.0]]), np.hstack([primitives.T, load[:, None]])])
    columns = dense.T
    nonzero = columns != 0
    lp = _highs.HighsLp()
    lp.num_col_, lp.num_row_ = count + 1, 7
    matrix = lp.a_matrix_
    matrix.num_col_, matrix.num_row_, matrix.format_ = count + 1, 7, _highs.MatrixFormat.kColwise
    lp.col_cost_ = cost
    lp.col_lower_ = np.zeros(count + 1)
    lp.col_upper_ = np.append(np.full(count, np.inf), t_max)
    lp.row_lower_ = np.concatenate([[-np.inf], np.zeros(6)])
    lp.row_upper_ = np.concatenate([[1.0], np.zeros(6)])
    matrix.start_ = np.concatenate([[0], np.cumsum(nonzero.sum(axis=1))]).astype(np.int32)
    matrix.index_ = np.nonzero(nonzero)[1].astype(np.int32)
    matrix.value_ = columns[nonzero]
    highs = _solver()
    highs.passModel(lp)  # which clears the last program's basis and solution: as a new solver
    highs.run()
    status = highs.getModelStatus()
    if status != _highs.HighsModelStatus.kOptimal:
        return 4, highs.modelStatusToString(status), None
    return 0, "optimal", np.array(highs.getSolution().col_value)
