"""Model-1 solutions in closed form at given (k1, s1).

F, the co-spherical condition of :mod:`cospherical`, is a first-order
trigonometric polynomial in phi1, so at a given (k1, s1) its (at most two)
phi1 roots are closed form, and at each the two tangent points give section
2: up to four solutions per (k1, s1) pair, with no root finding at all.
That gives the fastest first grasp (:func:`first_solution`, about 1 ms) and
a dense sampling of families steep in phi1 (:mod:`s1grid`).
"""

from __future__ import annotations

import math
from functools import lru_cache

import numpy as np

from ..core.circle import ObjectCircle
from ..core.kinematics import wrap_to_pi
from ..core.models import COSPHERICAL, GraspModel, on_circle_curvature, on_circle_lengths, structure
from ..core.representation import in_bounds_representation, section_slack, shapes_once_kappa_range
from ..core.robot import Robot
from .closedform_kernel import arcs, coefficient_roots, root_tips, tangent_chords
from .cospherical import PlanarTips, phi_onto_circle
from .resolutions import FIRST_SOLUTION_SIZES

#: Relative margin over rounding of :func:`solutions`' ``reach``: a section 2 is dropped for
#: its length only when its chord (or the tip's distance to the circle) exceeds the reach by this.
REACH_RTOL = 1e-9


def solutions(
    circle: ObjectCircle, kappa1: np.ndarray, s1: np.ndarray, reach: float | None = None, tips: PlanarTips | None = None
) -> dict[str, np.ndarray]:
    """Every geometric Model-1 solution at given (k1, s1) pairs, listed:
    :func:`candidates` without the slots that hold none.

    Parameters
    ----------
    kappa1, s1 : (N,) float
    reach : float, optional
        Leave out the solutions whose section 2 is surely longer than this (cm): an arc is at
        least as long as its chord, and the chord from section 1's tip to a point of the circle
        at least the tip's distance to the circle, so the roots whose tip lies farther than
        ``reach`` from the circle are dropped before the tangent points, and the tangent
        points farther than it from the tip before the arcs (both with :data:`REACH_RTOL`
        over rounding).  A caller that rejects section 2 beyond ``reach`` sees the same
        solutions; on the screen's failing circles most tips lie out of reach.
    tips : PlanarTips, optional
        :meth:`cospherical.PlanarTips.of` ``(kappa1, s1)``, when the caller has it (a grid
        shared by many circles: the same floats).

    Returns
    -------
    dict of (M,) arrays
        ``node`` (index into the pairs) and ``layer`` (0-3: phi1 root x 2 +
        tangent point), ``phi1``, ``kappa2`` (>= 0), ``s2``, ``phi2``, and
        ``p1``, ``p2`` ((M, 3), cm), ``t1``, ``x1`` ((M, 3): section 1's tip
        tangent and x-axis).
    """
    planar = PlanarTips.of(kappa1, s1) if tips is None else tips
    centre, normal, radius = circle.center, circle.normal, circle.radius
    # F's coefficients (compiled), numpy's arccos and arctan2 of them (its own rounding)
    k0, e = float(centre @ normal), radius**2 - float(centre @ centre)
    pins = np.broadcast_shapes(np.shape(kappa1), np.shape(s1))
    # (the tips are mostly of the pairs' shape already: broadcast only where not, 20 us a call)
    arrays = [np.ascontiguousarray(a if np.shape(a) == pins else np.broadcast_to(a, pins), dtype=float).reshape(-1)
              for a in (planar.radial, planar.axial, planar.st, planar.ct, planar.q, planar.rr)]  # fmt: skip
    a, b, ratio, exists = coefficient_roots(*arrays, centre, normal, k0, e)
    with np.errstate(invalid="ignore"):
        spread, turn = np.arccos(np.clip(ratio, -1.0, 1.0)), np.arctan2(b, a)
    # Section 2 only behind the roots that exist (4-90 % of them on the sentinel's grids), and
    # with a reach only behind the tips in reach: the rest of the work is per root.
    longest = math.inf if reach is None else reach * (1 + REACH_RTOL)
    node, root, phi, p1, t1, x1 = root_tips(turn, spread, exists, *arrays[:4], centre, normal, radius, longest)
    nt, lift = t1 @ normal, (centre - p1) @ normal  # numpy's products, as tangent_points has them
    rows, tips, touch, short, chord, length, along = tangent_chords(p1, t1, nt, lift, centre, normal, radius, longest)
    if reach is not None:
        node, root, phi, p1, t1, x1 = node[rows], root[rows], phi[rows], p1[rows], t1[rows], x1[rows]
    with np.errstate(invalid="ignore", divide="ignore"):
        beta = np.arccos(np.clip(along / length, -1.0, 1.0))
    kappa2, s2, across, out = arcs(beta, chord, length, along, t1, x1)
    phi2 = wrap_to_pi(np.arctan2(across, out))
    at, branch = np.nonzero(touch[:, None] & short & np.isfinite(kappa2) & np.isfinite(s2))
    return {
        "node": node[at],
        "layer": 2 * root[at] + branch,
        "phi1": phi[at],
        "kappa2": kappa2[at, branch],
        "s2": s2[at, branch],
        "phi2": phi2[at, branch],
        "p1": p1[at],
        "p2": tips[at, branch],
        "t1": t1[at],
        "x1": x1[at],
    }


def candidates(
    circle: ObjectCircle, kappa1: np.ndarray, s1: np.ndarray, reach: float | None = None
) -> dict[str, np.ndarray]:
    """Every geometric Model-1 solution at given (k1, s1) pairs: two phi1
    roots, two tangent points each.

    Parameters
    ----------
    kappa1, s1 : (N,) float
    reach : float, optional
        As in :func:`solutions` (the solutions left out are as those that do not exist).

    Returns
    -------
    dict of arrays with leading shape (N, 4)
        ``phi1``, ``kappa2`` (>= 0), ``s2``, ``phi2``, ``p1``, ``p2`` (cm,
        trailing axis 3), and ``exists`` (bool); NaN where none exists.
    """
    found = solutions(circle, kappa1, s1, reach)
    at = (found["node"], found["layer"])
    out = {"exists": np.zeros((len(kappa1), 4), dtype=bool)}
    out["exists"][at] = True
    for name in ("phi1", "kappa2", "s2", "phi2", "p1", "p2"):
        out[name] = np.full((len(kappa1), 4) + found[name].shape[1:], np.nan)
        out[name][at] = found[name]
    return out


def first_solution(
    robot: Robot, circle: ObjectCircle, sizes: tuple[int, ...] = FIRST_SOLUTION_SIZES
) -> np.ndarray | None:
    """One valid Model-1 configuration, as fast as possible (about 1 ms).

    Closed-form candidates (:func:`phi1_roots`, tangent points) on ever finer
    (k1, s1) grids of ``sizes`` x ``sizes`` nodes, k1 from its upper bound
    down (where Table I's solutions sit), stopping at the first grid that
    holds a configuration inside every range.

    The grids after the first nest in the last (33 in 65: every other node,
    the same floats, since linspace's steps differ by powers of two), so the
    last is evaluated once and the others read from it: a circle with no
    solution (half of those screened on the example objects) costs 81 +
    4225 nodes instead of 81 + 1089 + 4225.

    Returns
    -------
    (3, 3) float or None
        None also for arms the reduction does not cover (not 3 sections).
    """
    model = GraspModel(1, robot.n_sections)
    if structure(robot, model) != COSPHERICAL:
        return None
    kappa3 = on_circle_curvature(robot, model, circle.radius)
    if kappa3 is None:
        return None
    first, *finer = sizes
    nested = bool(finer) and all((finer[-1] - 1) % (size - 1) == 0 for size in finer)
    grids = [(first, None)] + ([(finer[-1], finer)] if nested else [(size, None) for size in finer])
    for size, subsets in grids:
        k1, s1, found, ok = _grid_solutions(robot, circle, size)
        row, column = np.divmod(found["node"], size)
        for step in [(size - 1) // (sub - 1) for sub in subsets] if subsets else [1]:
            # the first listed solution on the subset: the first (node, layer), k1's index major
            chosen = np.flatnonzero(ok & (row % step == 0) & (column % step == 0))
            if len(chosen) == 0:
                continue
            at = chosen[0]
            node = found["node"][at]
            config = np.zeros((1, 3, 3))
            config[0, 0] = [k1[node], s1[node], found["phi1"][at]]
            config[0, 1] = [found["kappa2"][at], found["s2"][at], found["phi2"][at]]
            config[0, 2, :2] = [kappa3, on_circle_lengths(robot, model, circle.radius)[0]]
            config[0, 2, 2] = phi_onto_circle(config, circle, kappa3)[0]
            config = in_bounds_representation(config, robot)
            if np.all(np.isfinite(config)):
                return config[0]
    return None


@lru_cache(maxsize=16)
def _grid(kappa_range: tuple[float, float], length_range: tuple[float, float], size: int) -> tuple:
    """The ``size`` x ``size`` (k1, s1) grid of :func:`first_solution` for section 1's
    ranges (1/cm, cm): k1 and s1 of each node ((size^2,) float, k1 from its upper bound
    down, its index major) and their :class:`cospherical.PlanarTips`, computed once for
    every circle screened (read-only)."""
    kg = np.linspace(kappa_range[1], kappa_range[0], size)
    sg = np.linspace(*length_range, size)
    k1, s1 = (a.reshape(-1) for a in np.meshgrid(kg, sg, indexing="ij"))
    tips = PlanarTips.of(k1, s1)
    for array in (k1, s1, *vars(tips).values()):
        array.setflags(write=False)
    return k1, s1, tips


def _grid_solutions(
    robot: Robot, circle: ObjectCircle, size: int
) -> tuple[np.ndarray, np.ndarray, dict[str, np.ndarray], np.ndarray]:
    """The solutions on the ``size`` x ``size`` (k1, s1) grid of :func:`first_solution`:
    k1 and s1 of each node ((size^2,) float, k1's index major), the solutions listed
    (:func:`solutions`, in (node, layer) order), and which lie inside section 2's ranges
    ((M,) bool; sections 1 and 3 lie inside theirs by construction)."""
    section = robot.sections[0]
    k1, s1, tips = _grid(shapes_once_kappa_range(section), tuple(section.length), size)
    found = solutions(circle, k1, s1, robot.sections[1].length[1], tips)  # longer section-2 arcs are out of range
    slack = section_slack(robot.sections[1], found["kappa2"], found["s2"])
    return k1, s1, found, np.all(slack >= 0, axis=-1)
