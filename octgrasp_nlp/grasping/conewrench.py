"""The Ferrari-Canny epsilon of exact friction cones: the continuous-contact grasp's epsilon.

GraspIt's epsilon (:mod:`wrenchspace`) hulls friction pyramids; here the cones
are exact.  The L1 grasp wrench space of contacts with exact cones is the
convex hull of their unit-normal-force cone slices; its support function in a
direction ``u = (u_f, u_t)`` (force, torque over the characteristic length L)
is ``h(u) = max_i -n_i.v_i + mu |v_i across n_i|``, ``v_i = u_f + (u_t x r_i) /
L``, and epsilon is ``min over unit u of h(u)`` (:func:`cone_epsilon`).  The
inscribed pyramids' hull bounds it from below, the circumscribed ones' (edges
``mu / cos(pi / edges)``) from above (tests/test_holding.py).
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import minimize
from threadpoolctl import threadpool_limits

from ..core.kinematics import cross
from .quality import BOUND_DIRECTIONS
from .wrenchspace import FORCE_CLOSURE_TOL

#: An epsilon the minimisation leaves at or below this is 0 (the origin on the boundary): the
#: local minimiser's tolerance, looser than the hull's :data:`wrenchspace.FORCE_CLOSURE_TOL`.
MINIMISED_TOL = 1e-6


def _support(
    points: np.ndarray, normals: np.ndarray, centre: np.ndarray, mu: float, length: float, u: np.ndarray
) -> np.ndarray:
    """(d,) float: the support function of the exact cones' L1 wrench space in directions
    ``u`` ((d, 6): force, torque / L parts): ``max_i -n_i.v_i + mu |v_i across n_i|``,
    ``v_i = u_f + (u_t x r_i) / L``."""
    r = (points - centre) / length  # (k, 3)
    v = u[:, None, :3] + cross(u[:, None, 3:], r[None])  # (d, k, 3)
    normal = np.einsum("dki,ki->dk", v, normals)
    across = np.linalg.norm(v - normal[..., None] * normals[None], axis=2)
    return np.max(-normal + mu * across, axis=1)


def cone_epsilon(
    points: np.ndarray, normals: np.ndarray, centre: np.ndarray, mu: float, length: float, starts: int = 2
) -> float:
    """The Ferrari-Canny epsilon of the exact friction cones' L1 grasp wrench space:
    ``min over unit u of h(u)``, h its support function (:func:`_support`; torques about
    ``centre`` (cm) over the characteristic length ``length`` (cm)).

    h is minimised over the sphere from the ``starts`` best of :data:`quality.BOUND_DIRECTIONS`
    (SLSQP on the epigraph ``min t, h_i(u) <= t, |u| = 1``).  Every value of h bounds epsilon
    from above, and the hull of the inscribed pyramids (:mod:`quality`) from below.  0 when
    some direction has ``h <= 0`` (the origin outside: no force closure), or when the minimum
    found is at most :data:`MINIMISED_TOL`.

    Returns
    -------
    float
        Dimensionless (per unit of total normal force), >= 0, to 10 significant digits.
    """
    if len(points) == 0:
        return 0.0
    directions = BOUND_DIRECTIONS
    h = _support(points, normals, centre, mu, length, directions)
    if np.min(h) <= FORCE_CLOSURE_TOL:
        return 0.0
    r = (points - centre) / length
    cache: dict[bytes, tuple[np.ndarray, np.ndarray]] = {}

    def pieces(u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Each contact's support value at u ((k,)) and its gradient ((k, 6)), cached."""
        key = u.tobytes()
        if key not in cache:
            v = u[:3] + cross(u[3:], r)  # (k, 3)
            along = np.sum(v * normals, axis=1)
            across = v - along[:, None] * normals
            size = np.linalg.norm(across, axis=1)
            q = -normals + mu * across / np.maximum(size, 1e-12)[:, None]  # d value / d v
            cache[key] = (-along + mu * size, np.concatenate([q, cross(r, q)], axis=1))  # d v / d u_t: r x q
        return cache[key]

    ones = np.ones((len(r), 1))

    def below(z: np.ndarray) -> np.ndarray:  # h_i(u) <= t
        return z[6] - pieces(z[:6])[0]

    def unit(z: np.ndarray) -> np.ndarray:  # |u|^2 = 1
        return np.array([np.sum(z[:6] * z[:6]) - 1.0])

    constraints = (
        {"type": "ineq", "fun": below, "jac": lambda z: np.hstack([-pieces(z[:6])[1], ones])},
        {"type": "eq", "fun": unit, "jac": lambda z: np.append(2 * z[:6], 0.0)[None]},
    )
    best = float(np.min(h))
    # SLSQP's last digits follow the BLAS's thread count (a Dask worker runs one thread, this process
    # as many as it has cores): run on one, so that every process gives the same bits (rounding to
    # 10 digits alone left a box's grasp 0.000427133908 in-process and 0.0004271339083 on Dask)
    with threadpool_limits(limits=1, user_api="blas"):
        for start in directions[np.argsort(h, kind="stable")[:starts]]:
            z0 = np.append(start, np.max(pieces(start)[0]))
            found = minimize(lambda z: z[6], z0, jac=lambda z: np.eye(7)[6], constraints=constraints,
                             method="SLSQP", options={"maxiter": 30, "ftol": 1e-9})  # fmt: skip
            u = found.x[:6] / np.linalg.norm(found.x[:6])
            best = min(best, float(np.max(pieces(u)[0])))  # h at a unit direction: an upper bound, whatever SLSQP did
    return float(f"{best:.10g}") if best > MINIMISED_TOL else 0.0
