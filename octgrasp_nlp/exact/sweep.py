"""The paper's method, faithfully: Algorithm 1 over a (k1, phi1) sweep.

This is the baseline the other methods are compared with, so it follows the
paper's steps and keeps its equation numbers; only the loops over initial
guesses are vectorised with numpy.

Model 1 (Section IV), for each (k1, phi1) of a grid with a step of 3 % of
each range (the paper's choice; k1's upper bound included):

1. section 1's circle from k1, phi1 (eqs. 6, 7); p1 on it by the angle
   theta1 (eq. 14) and p2 on the object circle by theta3 (eq. 15);
2. theta1 and theta3 gridded over [0, 2 pi); pairs violating the length
   conditions (16) and (17) discarded; the pairs that nearly satisfy the
   constraint equations (local minima of their violation) kept as initial
   guesses;
3. Newton's method on Constraint 1, eq. (8), and Constraint 2, eq. (11),
   with the tangent lines l12, l23 of eqs. (4), (5) (in the parallel case
   the same two equations hold, eqs. (12)-(13), and are solved alike);
4. section 2's circle: centre at the midpoint (eq. 18) when l12 and l23 are
   parallel, else at the intersection of the normal lines l1, l2 in their
   plane; radius by eq. (19); then s1, k2, s2, phi2, phi3; s3 at its maximum.

Model 2 (Section V): p1 on the object circle by theta2 (eq. 25), l12 by
eq. (20), Constraint A (eq. 21) and Constraint B (eq. 22) solved for theta2
in the least-squares sense (the model is over-determined, docs/circles.md,
"What the methods do": a generic circle satisfies both only
approximately); the configuration through that junction is
:func:`model2.config_through_junction`, shared with the exact construction.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..core.circle import ObjectCircle
from ..core.kinematics import frames_from_config, wrap_to_pi
from ..core.models import GraspModel, on_circle_curvature, on_circle_lengths, require_method
from ..core.representation import in_bounds_representation
from ..core.robot import Robot
from ..runtime.deadline import NEVER, Deadline
from .cospherical import phi_onto_circle
from .model2 import config_through_junction


def _dot(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return np.einsum("...i,...i->...", a, b)


def _unit(a: np.ndarray) -> np.ndarray:
    return a / np.linalg.norm(a, axis=-1, keepdims=True)


def sweep_grid(robot: Robot, step: float = 0.03) -> tuple[np.ndarray, np.ndarray]:
    """The paper's discretisation: k1 and phi1 at ``step`` of each range.

    k1 runs from its lower bound in steps of ``step * range`` and ends with
    its upper bound itself; phi1 likewise (its upper bound dropped when the
    range is a full turn, as it repeats the lower).
    """
    axes = []
    for lo, hi, periodic in ((*robot.sections[0].kappa, False), (*robot.sections[0].phi, robot.sections[0].full_turn)):
        width = hi - lo
        values = lo + width * step * np.arange(int(math.floor(1.0 / step + 1e-9)) + 1)
        values = values[values < hi - 1e-12]
        if not periodic:
            values = np.append(values, hi)
        axes.append(values)
    return axes[0], axes[1]


@dataclass(frozen=True)
class SweepSolutions:
    """What the sweep found.

    Attributes
    ----------
    configs : (N, n, 3) float
    cell : (N, 2) int
        (i_k1, i_phi1) of each configuration's pin on the sweep grid.
    kappa1_grid, phi1_grid : (K,), (P,) float
    guesses : int
        Initial guesses handed to Newton's method.
    converged : int
        Guesses Newton's method converged from.
    periodic : bool
        Whether phi1 wraps around.
    stopped : bool
        The deadline stopped the sweep before its last k1 row.
    """

    configs: np.ndarray
    cell: np.ndarray
    kappa1_grid: np.ndarray
    phi1_grid: np.ndarray
    guesses: int
    converged: int
    periodic: bool = True
    stopped: bool = False

    @property
    def grid_shape(self) -> tuple[int, int]:
        return len(self.kappa1_grid), len(self.phi1_grid)


def _section1_circle(kappa1: np.ndarray, phi1: np.ndarray) -> dict[str, np.ndarray]:
    """Section 1's circle (eqs. 6, 7) with the local axes of eq. (14):
    u1 points from the centre to the base, v1 = z0 (so theta1 = 0 at the
    base and grows along the arm)."""
    c, s = np.cos(phi1), np.sin(phi1)
    zero = np.zeros_like(c)
    x1 = np.stack([c, s, zero], axis=-1)
    y1 = np.stack([-s, c, zero], axis=-1)  # eq. (6): y1 = R(z1, phi1) y0
    radius = 1.0 / np.abs(kappa1)
    center = -x1 / kappa1[..., None]  # eq. (7)
    u1 = np.sign(kappa1)[..., None] * x1
    v1 = np.broadcast_to(np.array([0.0, 0.0, 1.0]), x1.shape)
    return {"center": center, "radius": radius, "u": u1, "v": v1, "y": y1, "x": x1}


def _constraints(
    theta1: np.ndarray, theta3: np.ndarray, sec1: dict, circle: ObjectCircle, u3: np.ndarray, v3: np.ndarray
) -> tuple[np.ndarray, np.ndarray, dict]:
    """Eqs. (14), (15), (4), (5), (8), (9)-(11) at (theta1, theta3).

    Returns the violation of Constraint 1 (eq. 8, divided by
    |p2 - p1| |l12| |l23| to make it a sine) and of Constraint 2 (eq. 11,
    sin(alpha1) - sin(alpha2)), and the points and lines.
    """
    r1 = sec1["radius"][..., None]
    p1 = sec1["center"] + r1 * (np.cos(theta1)[..., None] * sec1["u"] + np.sin(theta1)[..., None] * sec1["v"])  # (14)
    p2 = circle.center + circle.radius * (np.cos(theta3)[..., None] * u3 + np.sin(theta3)[..., None] * v3)  # (15)
    l12 = np.cross(sec1["y"], p1 - sec1["center"])  # (4)
    l23 = np.cross(circle.normal, p2 - circle.center)  # (5)
    chord = p2 - p1
    n_chord = np.linalg.norm(chord, axis=-1)
    n12, n23 = np.linalg.norm(l12, axis=-1), np.linalg.norm(l23, axis=-1)
    with np.errstate(invalid="ignore", divide="ignore"):
        eq8 = _dot(chord, np.cross(l12, l23)) / (n_chord * n12 * n23)  # (8)
        sin_a1 = np.linalg.norm(np.cross(l12, chord), axis=-1) / (n12 * n_chord)  # (9)
        sin_a2 = np.linalg.norm(np.cross(l23, chord), axis=-1) / (n23 * n_chord)  # (10)
    return eq8, sin_a1 - sin_a2, {"p1": p1, "p2": p2, "l12": l12, "l23": l23}  # (11)


def _local_minima(values: np.ndarray) -> np.ndarray:
    """Cells of the last two axes (both periodic) not above any of their 8 neighbours."""
    out = np.isfinite(values)
    for di in (-1, 0, 1):
        for dj in (-1, 0, 1):
            if di or dj:
                out &= values <= np.roll(np.roll(values, di, axis=-2), dj, axis=-1)
    return out


def _initial_guesses(
    sec1: dict, circle: ObjectCircle, u3: np.ndarray, v3: np.ndarray, robot: Robot, theta: np.ndarray, tol: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Step 2 of Algorithm 1 at one k1 and every phi1: (theta1, theta3) grid
    pairs meeting the length conditions (16), (17) whose violation of eqs.
    (8), (11) is a local minimum below ``tol``; returns (phi1 index, theta1,
    theta3), each (G,)."""
    s1_lo, s1_hi = robot.sections[0].length
    s2_lo, s2_hi = robot.sections[1].length
    sec1_grid = {k: v[:, None, None] for k, v in sec1.items()}
    eq8, eq11, geo = _constraints(theta[None, :, None], theta[None, None, :], sec1_grid, circle, u3, v3)
    chord = np.linalg.norm(geo["p2"] - geo["p1"], axis=-1)
    reach = np.linalg.norm(geo["p1"], axis=-1)
    lengths_ok = (chord >= s2_lo) & (chord <= s2_hi) & (reach >= s1_lo) & (reach <= s1_hi)  # (16), (17)
    violation = np.where(lengths_ok, np.hypot(eq8, eq11), np.inf)
    ip, i1, i3 = np.nonzero(_local_minima(violation) & (violation < tol))
    return ip, theta[i1].copy(), theta[i3].copy()


def _newton(
    th1: np.ndarray, th3: np.ndarray, sec1: dict, circle: ObjectCircle, u3: np.ndarray, v3: np.ndarray, steps: int
) -> tuple[np.ndarray, np.ndarray, np.ndarray, dict]:
    """Step 3: Newton's method on eqs. (8), (11) with a finite-difference
    Jacobian (steps clipped to 0.2 rad); returns theta1, theta3, the
    converged mask and the points and lines at the last iterate."""
    h = 1e-7
    for _ in range(steps):
        f8, f11, _ = _constraints(th1, th3, sec1, circle, u3, v3)
        a8, a11, _ = _constraints(th1 + h, th3, sec1, circle, u3, v3)
        b8, b11, _ = _constraints(th1, th3 + h, sec1, circle, u3, v3)
        j11, j12, j21, j22 = (a8 - f8) / h, (b8 - f8) / h, (a11 - f11) / h, (b11 - f11) / h
        det = j11 * j22 - j12 * j21
        with np.errstate(invalid="ignore", divide="ignore"):
            d1 = (j22 * f8 - j12 * f11) / det
            d3 = (-j21 * f8 + j11 * f11) / det
        d1 = np.where(np.isfinite(d1), np.clip(d1, -0.2, 0.2), 0.0)
        d3 = np.where(np.isfinite(d3), np.clip(d3, -0.2, 0.2), 0.0)
        th1, th3 = th1 - d1, th3 - d3
    f8, f11, geo = _constraints(th1, th3, sec1, circle, u3, v3)
    return th1, th3, np.hypot(f8, f11) < 1e-10, geo


def solve_model1(
    robot: Robot,
    circle: ObjectCircle,
    kappa1: np.ndarray | None = None,
    phi1: np.ndarray | None = None,
    step: float = 0.03,
    theta_points: int = 120,
    guess_tol: float = 0.1,
    newton_steps: int = 20,
    deadline: Deadline = NEVER,
) -> SweepSolutions:
    """Algorithm 1 for Model 1 (general situation) of a 3-section arm.

    Parameters
    ----------
    kappa1, phi1 : (K,), (P,) float, optional
        The sweep's pins; by default :func:`sweep_grid` with ``step``.
        k1 = 0 (a straight section 1, which has no circle) is skipped.
    theta_points : int
        Grid points of theta1 and of theta3 over [0, 2 pi).
    guess_tol : float
        Largest violation (eqs. 8 and 11, sines) of a grid pair kept as a guess.
    newton_steps : int
    deadline : Deadline, optional
        After it no k1 row starts (``stopped``); none by default.
    """
    model = GraspModel(1, robot.n_sections)
    require_method("sweep", robot, model)
    kappa3 = on_circle_curvature(robot, model, circle.radius)
    kg, pg = sweep_grid(robot, step)
    kappa1 = np.asarray(kg if kappa1 is None else kappa1, float).reshape(-1)
    phi1 = np.asarray(pg if phi1 is None else phi1, float).reshape(-1)
    periodic = robot.sections[0].full_turn
    u3, v3 = circle.basis()
    theta = 2 * np.pi * np.arange(theta_points) / theta_points
    found, cells = [np.zeros((0, 3, 3))], [np.zeros((0, 2), int)]
    n_guesses, n_converged, stopped = 0, 0, False
    for ik, k1 in enumerate(kappa1):
        if stopped := deadline.expired():
            break
        if k1 == 0 or kappa3 is None:
            continue
        sec1 = _section1_circle(np.full(len(phi1), k1), phi1)
        ip, th1, th3 = _initial_guesses(sec1, circle, u3, v3, robot, theta, guess_tol)
        n_guesses += len(ip)
        sec1_g = {k: v[ip] for k, v in sec1.items()}
        th1, th3, ok, geo = _newton(th1, th3, sec1_g, circle, u3, v3, newton_steps)
        n_converged += int(ok.sum())
        if not ok.any():
            continue
        configs = _configs_from_circles(
            np.mod(th1[ok], 2 * np.pi),
            {k: v[ok] for k, v in sec1_g.items()},
            {k: v[ok] for k, v in geo.items()},
            k1,
            phi1[ip[ok]],
            robot,
            circle,
            kappa3,
        )
        keep = np.all(np.isfinite(configs), axis=(-2, -1))
        found.append(configs[keep])
        cells.append(np.stack([np.full(int(keep.sum()), ik), ip[ok][keep]], axis=-1))
    configs, cell = _distinct_per_cell(np.concatenate(found), np.concatenate(cells))
    return SweepSolutions(configs, cell, kappa1, phi1, n_guesses, n_converged, periodic, stopped)


def _configs_from_circles(
    theta1: np.ndarray,
    sec1: dict,
    geo: dict,
    kappa1: float,
    phi1: np.ndarray,
    robot: Robot,
    circle: ObjectCircle,
    kappa3: float,
) -> np.ndarray:
    """Section 2's circle by eq. (18) or the normal-line intersection, eq.
    (19), then the configuration (Section IV.B.2)."""
    p1, p2, l12, l23 = geo["p1"], geo["p2"], geo["l12"], geo["l23"]
    normal2 = np.cross(l12, l23)
    parallel = np.linalg.norm(normal2, axis=-1) < 1e-9 * np.linalg.norm(l12, axis=-1) * np.linalg.norm(l23, axis=-1)
    centre = 0.5 * (p1 + p2)  # (18)
    m = _unit(np.where(parallel[:, None], np.array([1.0, 0.0, 0.0]), normal2))
    d1, d2 = np.cross(m, l12), np.cross(m, l23)  # the normal lines l1 and l2 in section 2's plane
    # p1 + a d1 = p2 + b d2 in the least-squares sense (normal equations, 2 x 2)
    g11, g12, g22 = _dot(d1, d1), -_dot(d1, d2), _dot(d2, d2)
    rhs1, rhs2 = _dot(d1, p2 - p1), -_dot(d2, p2 - p1)
    det = g11 * g22 - g12 * g12
    with np.errstate(invalid="ignore", divide="ignore"):
        a = (g22 * rhs1 - g12 * rhs2) / det
    use_mid = parallel | ~np.isfinite(a)
    meet = p1 + np.where(use_mid, 0.0, a)[:, None] * d1
    centre = np.where(use_mid[:, None], centre, meet)
    r2 = np.linalg.norm(p1 - centre, axis=-1)  # (19)

    r1 = sec1["radius"]
    s1 = r1 * theta1
    t1 = -np.sin(theta1)[:, None] * sec1["u"] + np.cos(theta1)[:, None] * sec1["v"]  # travel direction at p1
    # Section 2 bends towards its centre: its frame's x-axis is (p1 - c2)/r2 for kappa2 = +1/r2.
    x2 = (p1 - centre) / r2[:, None]
    angle1 = kappa1 * s1
    tip_x = np.stack([np.cos(angle1) * np.cos(phi1), np.cos(angle1) * np.sin(phi1), np.sin(angle1)], axis=-1)
    phi2 = np.arctan2(_dot(x2, sec1["y"]), _dot(x2, tip_x))
    axis = np.cross(p1 - centre, t1)
    turned = np.arctan2(
        _dot(axis / np.linalg.norm(axis, axis=-1, keepdims=True), np.cross(p1 - centre, p2 - centre)),
        _dot(p1 - centre, p2 - centre),
    )
    s2 = r2 * np.mod(turned, 2 * np.pi)
    model = GraspModel(1, 3)
    configs = np.zeros((len(s1), 3, 3))
    configs[:, 0] = np.stack([np.full(len(s1), kappa1), s1, phi1], axis=-1)
    configs[:, 1] = np.stack([1.0 / r2, s2, wrap_to_pi(phi2)], axis=-1)
    configs[:, 2, 0] = kappa3
    configs[:, 2, 1] = on_circle_lengths(robot, model, circle.radius)[0]
    configs[:, 2, 2] = phi_onto_circle(configs, circle, kappa3)
    return in_bounds_representation(configs, robot)


def _distinct_per_cell(configs: np.ndarray, cell: np.ndarray, tol_cm: float = 1e-4) -> tuple[np.ndarray, np.ndarray]:
    """Drop repeats: several guesses of one pin converge to the same root."""
    pts = frames_from_config(configs).points[:, 1:].reshape(len(configs), 3 * configs.shape[1])
    keep: list[int] = []
    for i in range(len(configs)):
        same = [j for j in keep if np.all(cell[j] == cell[i]) and np.max(np.abs(pts[j] - pts[i])) < tol_cm]
        if not same:
            keep.append(i)
    return configs[keep], cell[keep]


def solve_model2(robot: Robot, circle: ObjectCircle, theta_points: int = 720, newton_steps: int = 30) -> np.ndarray:
    """Algorithm 1 for Model 2: theta2 by least squares on eqs. (21), (22).

    Returns
    -------
    (M, 3, 3) float
        Candidate configurations (in bounds), the least-violation ones first.
    """
    model = GraspModel(2, robot.n_sections)
    require_method("sweep", robot, model)
    kappa2 = on_circle_curvature(robot, model, circle.radius)
    if kappa2 is None:
        return np.zeros((0, 3, 3))
    u2, v2 = circle.basis()
    z1 = np.array([0.0, 0.0, 1.0])

    def residuals(theta2: np.ndarray) -> np.ndarray:
        p1 = circle.center + circle.radius * (np.cos(theta2)[:, None] * u2 + np.sin(theta2)[:, None] * v2)  # (25)
        l12 = np.cross(circle.normal, p1 - circle.center)  # (20)
        n12, np1 = np.linalg.norm(l12, axis=-1), np.linalg.norm(p1, axis=-1)
        a = _dot(p1, np.cross(l12, z1)) / (n12 * np1)  # (21)
        b = (np.linalg.norm(np.cross(l12, p1), axis=-1) / n12 - np.linalg.norm(np.cross(z1, p1), axis=-1)) / np1  # (22)
        return np.stack([a, b], axis=-1)

    theta = 2 * np.pi * np.arange(theta_points) / theta_points
    cost = np.sum(residuals(theta) ** 2, axis=-1)
    start = theta[(cost <= np.roll(cost, 1)) & (cost <= np.roll(cost, -1))]
    h = 1e-7
    th = start.copy()
    for _ in range(newton_steps):  # Gauss-Newton: the two equations in one unknown hold only approximately
        f = residuals(th)
        jac = (residuals(th + h) - f) / h
        denom = np.sum(jac * jac, axis=-1)
        th = th - np.where(denom > 0, np.sum(jac * f, axis=-1) / np.where(denom > 0, denom, 1.0), 0.0)
    order = np.argsort(np.sum(residuals(th) ** 2, axis=-1))
    th = th[order]
    p1 = circle.center + circle.radius * (np.cos(th)[:, None] * u2 + np.sin(th)[:, None] * v2)
    return config_through_junction(robot, circle, p1)
