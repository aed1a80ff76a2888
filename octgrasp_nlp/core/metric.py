"""The distance between two configurations: the one metric of ``near``.

Both configurations are first written in the output representation
(:func:`canonical_form`: every phi wrapped, then kappa >= 0 wherever the range allows; a
flip (kappa, phi) -> (-kappa, phi + pi) also turns the next section's phi by
pi), so that two ways of writing one shape are at distance 0.  Then

    d(a, b) = sqrt( sum_i [ ((kappa_a - kappa_b) / range(kappa_i))^2
                          + ((s_a - s_b) / range(s_i))^2
                          + (wrap(phi_a - phi_b) / (2 pi))^2 ] )

with ``wrap`` onto (-pi, pi] and ``range`` the width of section i's range
(a range of zero width adds nothing: both values are then equal anyway).
A unit of d is the whole range of one variable.  A straight section
(kappa = 0) is the one place where the canonical form is not unique
(phi and phi + pi, the next phi turned by pi too, are one shape): there the
nearer reading counts (:func:`representations`).

The same sum is written for CasADi (:func:`squared_distance`), so that the
NLP's ``near`` objective is this metric exactly, not a surrogate: the phi
term is ``atan2(sin d, cos d)^2``.  That is smooth everywhere but at
d = +-pi, where it has a kink at its *maximum* (the farthest phi), a ridge
no minimiser rests on.  ``2 - 2 cos d`` would be smooth there too, but it is
a different function (d^2 - d^4/12 + ...; 4 instead of pi^2 at d = pi):
its minimiser is not the metric's nearest grasp.
"""

from __future__ import annotations

import math
from functools import lru_cache
from typing import Any

import casadi as ca
import numpy as np

from .errors import InputError
from .kinematics import wrap_to_pi
from .representation import canonical, flip
from .robot import Robot

#: The scale of a phi difference (rad): a full turn.
PHI_SCALE = 2 * math.pi
#: A section with |kappa| at most this (1/cm) is straight: its phi reads the
#: same as phi + pi (with the next section's phi + pi), and the metric takes
#: the nearer reading.
ZERO_CURVATURE = 1e-12


def canonical_form(configs: np.ndarray, robot: Robot) -> np.ndarray:
    """:func:`representation.canonical` after wrapping every phi to
    [-pi, pi): a phi written as 3.18 is -3.10, not a reason to flip.

    Parameters
    ----------
    configs : (N, n, 3) or (n, 3) float

    Returns
    -------
    (N, n, 3) float
        NaN rows where no representation lies inside the ranges.
    """
    out = np.array(configs, dtype=float).reshape(-1, robot.n_sections, 3)
    out[..., 2] = np.where(np.isfinite(out[..., 2]), wrap_to_pi(out[..., 2]), out[..., 2])
    return canonical(out, robot)


@lru_cache(maxsize=64)
def metric_weights(robot: Robot) -> np.ndarray:
    """One over each variable's scale: its range's width (kappa in 1/cm, s
    in cm), a full turn for phi; 0 for a range of zero width.  Computed once
    per robot (a robot is immutable); the array is read-only.

    Returns
    -------
    (n, 3) float
        cm, 1/cm and 1/rad.
    """
    width = robot.upper - robot.lower
    weights = np.where(width > 1e-12, 1.0 / np.where(width > 1e-12, width, 1.0), 0.0)
    weights[:, 2] = 1.0 / PHI_SCALE
    weights.setflags(write=False)
    return weights


def squared_distance(x: Any, x_ref: Any, robot: Robot) -> Any:
    """The metric's square between two configurations as written (no
    change of representation), for numpy and CasADi alike.

    Parameters
    ----------
    x, x_ref : (..., 3n) float arrays, or CasADi (3n, 1) vectors
        Flat ``[k1, s1, phi1, k2, ...]`` (1/cm, cm, rad).
    robot : Robot

    Returns
    -------
    (...) float, or a CasADi expression; dimensionless.
    """
    weights = metric_weights(robot).reshape(-1)
    if isinstance(x, (ca.SX, ca.MX)) or isinstance(x_ref, (ca.SX, ca.MX)):
        total: Any = 0.0
        for index, weight in enumerate(weights):
            d = x[index] - x_ref[index]
            if index % 3 == 2:
                d = ca.atan2(ca.sin(d), ca.cos(d))
            if weight != 0.0:
                total = total + (weight * d) ** 2
        return total
    d = np.asarray(x, dtype=float) - np.asarray(x_ref, dtype=float)
    d[..., 2::3] = np.arctan2(np.sin(d[..., 2::3]), np.cos(d[..., 2::3]))
    return np.sum((weights * d) ** 2, axis=-1)


def representations(config: np.ndarray, robot: Robot) -> np.ndarray:
    """Every way of writing a canonical configuration that the metric sees
    as the same shape: a straight section (|kappa| <= :data:`ZERO_CURVATURE`)
    reads the same with phi and phi + pi (the next phi turned by pi too).

    Parameters
    ----------
    config : (n, 3) float
        Canonical.

    Returns
    -------
    (2^z, n, 3) float
        z = the number of straight sections; the input first.
    """
    config = np.asarray(config, dtype=float)
    straight = [i for i in range(robot.n_sections) if abs(config[i, 0]) <= ZERO_CURVATURE]
    out = [config]
    for i in straight:
        out += [flip(c, i) for c in out]
    return np.array(out)


def canonical_distance(configs: np.ndarray, readings: np.ndarray, robot: Robot) -> np.ndarray:
    """:func:`config_distance` for configurations already canonical and a
    reference given by its :func:`representations` (the planner's fast path).

    Parameters
    ----------
    configs : (N, n, 3) float
    readings : (R, n, 3) float

    Returns
    -------
    (N,) float
    """
    n = robot.n_sections
    configs = np.asarray(configs, dtype=float)

    def nearest(flat: np.ndarray) -> np.ndarray:
        return np.min([squared_distance(flat, r.reshape(1, -1), robot) for r in readings], axis=0)

    best = nearest(configs.reshape(-1, 3 * n))
    # A straight section of a configuration: flipping it there is the same
    # as flipping the reference's, which is straight only if it is too.
    straight = np.abs(configs[:, :, 0]) <= ZERO_CURVATURE
    sections = [i for i in range(n) if straight[:, i].any()]
    for mask in range(1, 2 ** len(sections)):
        chosen = [i for k, i in enumerate(sections) if mask >> k & 1]
        rows = np.nonzero(np.all(straight[:, chosen], axis=-1))[0]
        if len(rows) == 0:
            continue
        alt = configs[rows]
        for i in chosen:
            alt = flip(alt, i)
        best[rows] = np.minimum(best[rows], nearest(alt.reshape(len(rows), -1)))
    return np.sqrt(best)


def config_distance(configs: np.ndarray, reference: np.ndarray, robot: Robot) -> Any:
    """The metric between configurations and a reference, both written in
    the canonical representation first (the module docstring), the nearer
    reading taken for a straight section of either.

    Parameters
    ----------
    configs : (N, n, 3), (n, 3) or (3n,) float
    reference : (n, 3) or (3n,) float
        Rows ``(kappa [1/cm], s [cm], phi [rad])``.
    robot : Robot

    Returns
    -------
    (N,) float, or a float for one configuration; dimensionless.  NaN for a
    configuration with no representation inside the ranges.
    """
    n = robot.n_sections
    configs, reference = np.asarray(configs, dtype=float), np.asarray(reference, dtype=float)
    if configs.shape == (3 * n,):  # the paper's 9-vector, as the reference may be
        configs = configs.reshape(n, 3)
    if configs.ndim not in (2, 3) or configs.shape[-2:] != (n, 3) or reference.size != 3 * n:
        raise InputError(
            f"configurations of this arm are (N, {n}, 3) or ({n}, 3) and the reference {3 * n} numbers, got shapes "
            f"{configs.shape} and {reference.shape}"
        )
    readings = representations(canonical_form(reference.reshape(n, 3), robot)[0], robot)
    out = canonical_distance(canonical_form(configs, robot), readings, robot)
    return float(out[0]) if configs.ndim == 2 else out
