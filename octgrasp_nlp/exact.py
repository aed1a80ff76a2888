"""The co-spherical reduction: Model 1 solved by bracketed 1-D root finding.

Two circles that touch tangentially lie on one sphere (design.md section 3).
For given section-1 variables (k1, phi1, s1), let S be the sphere through the
object circle C (centre c, unit normal n, radius r) and section 1's tip p1:
its centre is ``q = c + h n`` with ``h = (r^2 - |c - p1|^2) / (2 n . (c - p1))``.
Section 2's circle, touching C, lies on S, so section 1's tip tangent t1 must
be tangent to S: ``t1 . (p1 - q) = 0``.  Multiplied by ``2 n . (c - p1)``
this reads

    F(s1) = -2 a (t1 . d) - (r^2 - |d|^2) (t1 . n),  d = c - p1,  a = n . d,

a smooth function without the pole of the sphere degenerating into C's
plane (``a = 0``; there ``F = 0`` only when t1 lies in the plane, the genuine
planar case).  At each root, the line ``p1 + lambda t1`` crosses C's plane at
X; the two tangent lines from X to C touch it at section 2's end points p2
(none when X lies inside C).  Section 2 is then the arc from p1, tangent to
t1, through p2, and section 3 follows C.

In section 1's frame F is a first-order trigonometric polynomial in phi1
(:func:`trig_coefficients`), which makes a grid row cheap and gives phi1 in
closed form at given (k1, s1) (:func:`phi1_roots`, :func:`first_solution`).
Also here: the Model-2 construction through the base line's tangent points
(:func:`model2_candidates`, :func:`model2_measure`) and the reduction behind
a fixed prefix for n-section arms (:func:`solve_after_prefix`).  The family
map built on all this lives in :mod:`familymap`.

Everything is vectorised over the pins.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .circle import ObjectCircle
from .kinematics import frames_from_config, section_offset, sinc, wrap_angle
from .models import GraspModel, on_circle_curvature, on_circle_lengths
from .robot import Robot, Section


def section1_tip(kappa1: np.ndarray, s1: np.ndarray, phi1: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Tip, tip tangent and tip x-axis of section 1 (closed form of the
    kinematics for ``R_1 = Rz(phi1)``).

    Parameters
    ----------
    kappa1, s1, phi1 : (...) float
        1/cm, cm, rad; broadcast together.

    Returns
    -------
    p1, t1, x1 : (..., 3) float
        Tip in cm, unit tangent and unit x-axis of the tip frame.
    """
    radial, axial, st, ct = _planar_tip(kappa1, s1)
    c, s = np.cos(phi1), np.sin(phi1)
    p1 = np.stack(np.broadcast_arrays(radial * c, radial * s, axial), axis=-1)
    t1 = np.stack(np.broadcast_arrays(-st * c, -st * s, ct), axis=-1)
    x1 = np.stack(np.broadcast_arrays(ct * c, ct * s, st), axis=-1)
    return p1, t1, x1


def sphere_tangency(p1: np.ndarray, t1: np.ndarray, circle: ObjectCircle) -> np.ndarray:
    """F of the module docstring, in cm^3: zero where t1 is tangent to the
    sphere through C and p1.

    Parameters
    ----------
    p1, t1 : (..., 3) float
    """
    d = circle.center - p1
    a = d @ circle.normal
    return -2.0 * a * np.einsum("...i,...i->...", t1, d) - (circle.radius**2 - np.einsum("...i,...i->...", d, d)) * (
        t1 @ circle.normal
    )


def _planar_tip(kappa1: np.ndarray, s1: np.ndarray) -> tuple[np.ndarray, ...]:
    """Section 1's tip and tangent in the plane of its frame (x, z components):
    ``radial, axial`` (cm) and ``sin(k s), cos(k s)``."""
    radial, _, axial = section_offset(kappa1, s1)  # the kinematics' own sinc form, exact at k = 0
    theta = kappa1 * s1
    return radial, axial, np.sin(theta), np.cos(theta)


def tangent_points(p1: np.ndarray, t1: np.ndarray, circle: ObjectCircle) -> tuple[np.ndarray, np.ndarray]:
    """Where the tangent lines from X (the line p1 + lambda t1 meeting C's
    plane) touch C.

    Written with ``m = (n . t1)(p1 - c) + a t1 = (n . t1)(X - c)`` so that
    it stays finite when t1 is parallel to the plane (X at infinity: the
    tangent points are then ``c +- r (n x t1)/|n x t1|``).

    Returns
    -------
    points : (..., 2, 3) float
        The two tangent points (NaN where X lies inside C).
    valid : (...) bool
    """
    n, c, r = circle.normal, circle.center, circle.radius
    nt = t1 @ n
    a = (c - p1) @ n
    m = nt[..., None] * (p1 - c) + a[..., None] * t1
    m2 = np.einsum("...i,...i->...", m, m)
    with np.errstate(invalid="ignore", divide="ignore"):
        ratio2 = r * r * nt * nt / m2  # (r / |X - c|)^2
        valid = (ratio2 <= 1.0) & (m2 > 0)
        along = (r * r * nt / m2)[..., None] * m
        across = (r * np.sqrt(np.clip(1.0 - ratio2, 0.0, None)) / np.sqrt(m2))[..., None] * np.cross(n, m)
    pts = np.stack([c + along + across, c + along - across], axis=-2)
    pts[~valid] = np.nan
    return pts, valid


def arc_through(
    p1: np.ndarray, t1: np.ndarray, x1: np.ndarray, p2: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The arc leaving p1 along t1 that passes through p2, as section-2
    variables relative to section 1's tip frame.

    Parameters
    ----------
    p1, t1, x1 : (..., 3) float
        Base point, tangent and x-axis of the tip frame of section 1.
    p2 : (..., 3) float

    Returns
    -------
    kappa2 : (...) float
        Curvature >= 0 in 1/cm (the chord turns by twice the angle beta
        between t1 and the chord).
    s2 : (...) float
        Arc length in cm.
    phi2 : (...) float
        Turn of the plane about t1, in [-pi, pi).
    """
    chord = p2 - p1
    length = np.linalg.norm(chord, axis=-1)
    cos_b = np.clip(np.einsum("...i,...i->...", chord, t1) / length, -1.0, 1.0)
    beta = np.arccos(cos_b)
    kappa2 = 2.0 * np.sin(beta) / length
    s2 = length / sinc(beta)
    # For kappa > 0 the arc bends towards -x of its frame.
    bend = chord - np.einsum("...i,...i->...", chord, t1)[..., None] * t1
    y1 = np.cross(t1, x1)
    phi2 = np.arctan2(-np.einsum("...i,...i->...", bend, y1), -np.einsum("...i,...i->...", bend, x1))
    return kappa2, s2, wrap_angle(phi2)


@dataclass(frozen=True)
class ExactSolutions:
    """Model-1 configurations found at (k1, phi1) nodes of a grid.

    Attributes
    ----------
    configs : (N, n, 3) float
        Configurations, each written in a representation inside the bounds.
    cell : (N, 2) int
        Grid indices (i_k1, i_phi1) of each configuration's pin.
    branch : (N,) int
        0 or 1: which tangent point of C ends section 2.
    kappa1_grid : (K,) float
    phi1_grid : (P,) float
        The grid's axes; phi1 is periodic when ``periodic`` (its last point is
        not -pi + 2 pi).  Only some nodes may have been evaluated (see
        :func:`familymap.adaptive_map`).
    periodic : bool
    links : (L, 2) int or None
        Links between solutions of one branch at neighbouring nodes, made
        while every geometric solution (valid or not) was present, so that
        the nearest candidate is the same branch; None when not computed.
    """

    configs: np.ndarray
    cell: np.ndarray
    branch: np.ndarray
    kappa1_grid: np.ndarray
    phi1_grid: np.ndarray
    periodic: bool = True
    links: np.ndarray | None = None

    @property
    def grid_shape(self) -> tuple[int, int]:
        return len(self.kappa1_grid), len(self.phi1_grid)


def bracket_roots(values: np.ndarray) -> np.ndarray:
    """Sign changes between samples k and k + 1 of the last axis, as an
    (M, ndim) integer array (``np.argwhere`` form).  An exact zero at a
    sample counts once (as the interval it starts)."""
    left, right = values[..., :-1], values[..., 1:]
    return np.argwhere(((left < 0) & (right >= 0)) | ((left > 0) & (right <= 0)) | ((left == 0) & (right != 0)))


def _illinois(func, a: np.ndarray, b: np.ndarray, fa: np.ndarray, fb: np.ndarray, iterations: int) -> np.ndarray:
    """Vectorised Illinois method on brackets [a, b] with f(a) f(b) <= 0.

    Regula falsi whose retained end has its value halved when it is kept
    twice, so that neither end sticks; every step keeps a bracket.
    """
    a, b, fa, fb = (np.array(v, dtype=float) for v in (a, b, fa, fb))
    for _ in range(iterations):
        denom = fb - fa
        with np.errstate(invalid="ignore", divide="ignore"):
            c = np.where(denom != 0, b - fb * (b - a) / denom, 0.5 * (a + b))
        c = np.where(np.isfinite(c), c, 0.5 * (a + b))
        fc = func(c)
        crossed = np.sign(fc) != np.sign(fb)
        # crossed: the old b becomes the other end; else keep a, halve its value
        a, fa = np.where(crossed, b, a), np.where(crossed, fb, 0.5 * fa)
        b, fb = c, fc
    return b


def _pin_solutions(
    robot: Robot, circle: ObjectCircle, kappa1: np.ndarray, phi1: np.ndarray, s1_samples: int, iterations: int
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The work of :func:`solve_pins`, without bounds and without phi3
    (NaN), plus the points p1, p2 of each solution ((M, 2, 3), cm)."""
    if robot.n_sections != 3:
        raise NotImplementedError("the co-spherical reduction is implemented for 3-section arms")
    model = GraspModel(1, robot.n_sections)
    kappa3 = on_circle_curvature(robot, model, circle.radius)
    kappa1 = np.asarray(kappa1, dtype=float).reshape(-1)
    phi1 = np.asarray(phi1, dtype=float).reshape(-1)
    none = (np.zeros((0, 3, 3)), np.zeros(0, int), np.zeros(0, int), np.zeros((0, 2, 3)))
    if kappa3 is None or kappa1.size == 0:
        return none
    s_lo, s_hi = robot.sections[0].length
    s_grid = np.linspace(s_lo, s_hi, s1_samples)
    # F = alpha + A cos(phi1) + B sin(phi1) with alpha, A, B functions of
    # (k1, s1) only: evaluate them once per distinct k1.
    unique_k, k_index = np.unique(kappa1, return_inverse=True)
    alpha, A, B = trig_coefficients(unique_k[:, None], s_grid[None, :], circle)
    cos_p, sin_p = np.cos(phi1)[:, None], np.sin(phi1)[:, None]
    values = alpha[k_index] + A[k_index] * cos_p + B[k_index] * sin_p
    idx = bracket_roots(values)
    if len(idx) == 0:
        return none
    pin, isamp = idx.T
    k_b, phi_b = kappa1[pin], phi1[pin]
    c_b, s_b = np.cos(phi_b), np.sin(phi_b)

    def tangency(s: np.ndarray) -> np.ndarray:
        al, a_, b_ = trig_coefficients(k_b, s, circle)
        return al + a_ * c_b + b_ * s_b

    s1 = _illinois(tangency, s_grid[isamp], s_grid[isamp + 1], values[pin, isamp], values[pin, isamp + 1], iterations)
    p1r, t1r, x1r = section1_tip(k_b, s1, phi_b)
    tips, valid = tangent_points(p1r, t1r, circle)  # (M, 2, 3)
    kappa2, s2, phi2 = arc_through(p1r[:, None], t1r[:, None], x1r[:, None], tips)  # (M, 2)
    M = len(s1)
    configs = np.zeros((M, 2, 3, 3))
    configs[..., 0, 0] = k_b[:, None]
    configs[..., 0, 1] = s1[:, None]
    configs[..., 0, 2] = phi_b[:, None]
    configs[..., 1, 0] = kappa2
    configs[..., 1, 1] = s2
    configs[..., 1, 2] = phi2
    configs[..., 2, 0] = kappa3
    configs[..., 2, 1] = on_circle_lengths(robot, model, circle.radius)[0]
    configs[..., 2, 2] = np.nan  # set by the caller, only where needed
    pins = np.broadcast_to(pin[:, None], (M, 2))
    branch = np.broadcast_to(np.arange(2), (M, 2))
    points = np.stack([np.broadcast_to(p1r[:, None], tips.shape), tips], axis=-2)  # (M, 2, 2, 3)
    keep = valid[:, None] & np.isfinite(kappa2) & np.isfinite(s2)
    return configs[keep], np.ascontiguousarray(pins[keep]), np.ascontiguousarray(branch[keep]), points[keep]


def solve_pins(
    robot: Robot,
    circle: ObjectCircle,
    kappa1: np.ndarray,
    phi1: np.ndarray,
    s1_samples: int = 64,
    iterations: int = 16,
    in_bounds: bool = True,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Every Model-1 (general situation) configuration at each of N pins.

    Parameters
    ----------
    robot : Robot
        Three sections: sections 1 and 2 are solved, section 3 follows the circle.
    circle : ObjectCircle
    kappa1 : (N,) float
        Curvatures of section 1 in 1/cm.
    phi1 : (N,) float
        Orientations of section 1 in rad.
    s1_samples : int
        Samples of F over [s1_min, s1_max] used to bracket its roots.  Two
        roots closer than one sample step (where the solution set folds) can
        be missed.
    iterations : int
        Illinois (regula falsi) steps per bracket; it converges
        superlinearly, 16 steps leave |F| at rounding level.
    in_bounds : bool
        Keep only configurations inside the robot's ranges (rewritten as
        (-kappa, phi + pi) where needed).  Without it, every geometric
        solution with s1 in its range is returned as computed (kappa2 >= 0).

    Returns
    -------
    configs : (M, 3, 3) float
        Configurations (M may exceed N: up to two arcs per root).
    pin : (M,) int
        Index of each configuration's pin.
    branch : (M,) int
        Which tangent point of C ends section 2.
    """
    configs, pins, branch, _ = _pin_solutions(robot, circle, kappa1, phi1, s1_samples, iterations)
    if len(configs) == 0:
        return configs, pins, branch
    kappa3 = configs[0, 2, 0]
    configs[:, 2, 2] = _phi_onto_circle(configs, circle, kappa3)
    if not in_bounds:
        return configs, pins, branch
    configs = in_bounds_representation(configs, robot)
    inside = np.all(np.isfinite(configs), axis=(-2, -1))
    return configs[inside], pins[inside], branch[inside]


def solve_grid(
    robot: Robot,
    circle: ObjectCircle,
    kappa1: np.ndarray,
    phi1: np.ndarray,
    s1_samples: int = 64,
    iterations: int = 16,
    periodic: bool = True,
) -> ExactSolutions:
    """:func:`solve_pins` at every node of the product grid ``kappa1 x phi1``.

    Parameters
    ----------
    kappa1 : (K,) float
    phi1 : (P,) float
    periodic : bool
        Whether ``phi1`` wraps around (for the family links).
    """
    kappa1 = np.asarray(kappa1, dtype=float).reshape(-1)
    phi1 = np.asarray(phi1, dtype=float).reshape(-1)
    grid_k, grid_p = np.meshgrid(np.arange(len(kappa1)), np.arange(len(phi1)), indexing="ij")
    ik, ip = grid_k.reshape(-1), grid_p.reshape(-1)
    configs, pin, branch = solve_pins(robot, circle, kappa1[ik], phi1[ip], s1_samples, iterations)
    cells = np.stack([ik[pin], ip[pin]], axis=-1).reshape(-1, 2)
    return ExactSolutions(configs, cells, branch, kappa1, phi1, periodic)


def bound_slack(configs: np.ndarray, robot: Robot) -> np.ndarray:
    """How far configurations are inside each range, as fractions of the range.

    A curvature counts as inside when kappa or (for a full phi range) -kappa
    is.  Negative values are violations.

    Parameters
    ----------
    configs : (N, n, 3) float

    Returns
    -------
    (N, 3 n) float
        Per section: curvature slack, ``s - s_min``, ``s_max - s``.
    """
    return np.concatenate(
        [section_slack(sec, configs[:, i, 0], configs[:, i, 1]) for i, sec in enumerate(robot.sections)], axis=-1
    )


def section_slack(section: Section, kappa: np.ndarray, s: np.ndarray) -> np.ndarray:
    """:func:`bound_slack` of one section: (..., 3) float, fractions of its
    ranges (curvature, ``s - s_min``, ``s_max - s``)."""
    k_lo, k_hi = section.kappa
    k_width = max(k_hi - k_lo, 1e-12)
    k_slack = np.minimum(kappa - k_lo, k_hi - kappa)
    if section.full_turn:
        k_slack = np.maximum(k_slack, np.minimum(-kappa - k_lo, k_hi + kappa))
    s_width = max(section.length[1] - section.length[0], 1e-12)
    return np.stack([k_slack / k_width, (s - section.length[0]) / s_width, (section.length[1] - s) / s_width], axis=-1)


def trig_coefficients(kappa1: np.ndarray, s1: np.ndarray, circle: ObjectCircle) -> tuple[np.ndarray, ...]:
    """``alpha, A, B`` with ``F(k1, s1, phi1) = alpha + A cos(phi1) + B sin(phi1)``
    (F of :func:`sphere_tangency`, cm^3).

    In section 1's frame Rz(phi1) its tip is ``(radial, 0, axial)`` and its
    tangent ``(-sin, 0, cos)``; only the x components ``cx``, ``nx`` of C's
    centre and normal depend on phi1 there, F is ``alpha + beta cx + gamma nx``
    (the terms in ``cx nx`` cancel), and ``cx``, ``nx`` are first-order in
    ``cos(phi1), sin(phi1)``.
    """
    radial, axial, st, ct = _planar_tip(kappa1, s1)
    (Cx, Cy, Cz), (Nx, Ny, Nz) = circle.center, circle.normal
    k0 = float(circle.center @ circle.normal)
    e = circle.radius**2 - float(circle.center @ circle.center)
    q = st * radial - ct * axial
    lever = k0 - axial * Nz
    power = e - (radial * radial + axial * axial) + 2 * axial * Cz
    alpha = -2 * lever * (ct * Cz + q) - power * ct * Nz
    beta = 2 * lever * st - 2 * radial * ct * Nz
    gamma = 2 * radial * (ct * Cz + q) + power * st
    return alpha, beta * Cx + gamma * Nx, beta * Cy + gamma * Ny


def phi1_roots(kappa1: np.ndarray, s1: np.ndarray, circle: ObjectCircle) -> tuple[np.ndarray, np.ndarray]:
    """The (at most two) phi1 at which (k1, s1) satisfies the sphere condition.

    Written in section 1's frame, F of :func:`sphere_tangency` is
    ``alpha + beta cx + gamma nx``, where ``cx``, ``nx`` are the x components
    of C's centre and normal in the frame Rz(phi1) and alpha, beta, gamma
    depend on (k1, s1) only (the terms in ``cx nx`` cancel).  So
    ``F = alpha + A cos(phi1) + B sin(phi1)``: a first-order trigonometric
    polynomial, whose roots are ``atan2(B, A) +- arccos(-alpha / hypot(A, B))``.

    Parameters
    ----------
    kappa1, s1 : (...) float

    Returns
    -------
    phi1 : (..., 2) float
        Both roots, wrapped to [-pi, pi) (NaN where there is none).
    exists : (..., 2) bool
    """
    alpha, A, B = trig_coefficients(kappa1, s1, circle)
    rho = np.hypot(A, B)
    with np.errstate(invalid="ignore", divide="ignore"):
        ratio = -alpha / rho
    exists = np.isfinite(ratio) & (np.abs(ratio) <= 1.0)
    spread = np.arccos(np.clip(ratio, -1.0, 1.0))
    centre = np.arctan2(B, A)
    phi = np.stack([centre + spread, centre - spread], axis=-1)
    both = np.stack([exists, exists], axis=-1)
    return np.where(both, wrap_angle(phi), np.nan), both


def _candidates(circle: ObjectCircle, kappa1: np.ndarray, s1: np.ndarray) -> dict[str, np.ndarray]:
    """Every geometric Model-1 solution at given (k1, s1) pairs: two phi1
    roots, two tangent points each.

    Returns a dict of arrays with leading shape (N, 4): ``phi1``, ``kappa2``
    (>= 0), ``s2``, ``phi2``, ``p1``, ``p2`` (cm), and ``exists``.
    """
    phi1, exists = phi1_roots(kappa1, s1, circle)  # (N, 2)
    k_b = np.broadcast_to(kappa1[:, None], phi1.shape)
    s_b = np.broadcast_to(s1[:, None], phi1.shape)
    p1, t1, x1 = section1_tip(k_b, s_b, np.nan_to_num(phi1))  # (N, 2, 3)
    tips, touch = tangent_points(p1, t1, circle)  # (N, 2, 2, 3)
    kappa2, s2, phi2 = arc_through(p1[:, :, None], t1[:, :, None], x1[:, :, None], tips)
    ok = (exists & touch)[:, :, None] & np.isfinite(kappa2) & np.isfinite(s2)
    shape = (len(kappa1), 4)
    return {
        "phi1": np.broadcast_to(phi1[:, :, None], ok.shape).reshape(shape),
        "kappa2": kappa2.reshape(shape),
        "s2": s2.reshape(shape),
        "phi2": phi2.reshape(shape),
        "p1": np.broadcast_to(p1[:, :, None, :], ok.shape + (3,)).reshape(shape + (3,)),
        "p2": tips.reshape(shape + (3,)),
        "exists": ok.reshape(shape),
    }


def _assemble(
    robot: Robot,
    circle: ObjectCircle,
    kappa1: np.ndarray,
    s1: np.ndarray,
    phi1: np.ndarray,
    kappa2: np.ndarray,
    s2: np.ndarray,
    phi2: np.ndarray,
) -> np.ndarray:
    """Full configurations (section 3 on C, at the paper's length) from
    sections 1 and 2, each in a representation inside the bounds."""
    model = GraspModel(1, 3)
    kappa3 = on_circle_curvature(robot, model, circle.radius)
    assert kappa3 is not None, "callers screen circles no on-circle curvature fits"
    configs = np.zeros((len(kappa1), 3, 3))
    configs[:, 0] = np.stack([kappa1, s1, phi1], axis=-1)
    configs[:, 1] = np.stack([kappa2, s2, phi2], axis=-1)
    configs[:, 2, 0] = kappa3
    configs[:, 2, 1] = on_circle_lengths(robot, model, circle.radius)[0]
    configs[:, 2, 2] = _phi_onto_circle(configs, circle, kappa3)
    return in_bounds_representation(configs, robot)


def first_solution(robot: Robot, circle: ObjectCircle, sizes: tuple[int, ...] = (9, 33, 65)) -> np.ndarray | None:
    """One valid Model-1 configuration, as fast as possible.

    Closed-form candidates (:func:`phi1_roots`, tangent points) on ever finer
    (k1, s1) grids, k1 from its upper bound down (where Table I's solutions
    sit), stopping at the first grid that holds a configuration inside every
    range.

    Returns
    -------
    (3, 3) float or None
    """
    if robot.n_sections != 3 or on_circle_curvature(robot, GraspModel(1, 3), circle.radius) is None:
        return None
    k_lo, k_hi = map_kappa1_range(robot)
    for size in sizes:
        kg = np.linspace(k_hi, k_lo, size)
        sg = np.linspace(*robot.sections[0].length, size)
        k1, s1 = (a.reshape(-1) for a in np.meshgrid(kg, sg, indexing="ij"))
        cand = _candidates(circle, k1, s1)
        # sections 1 and 3 lie inside their ranges by construction
        slack = section_slack(robot.sections[1], cand["kappa2"], cand["s2"])
        ok = cand["exists"] & np.all(slack >= 0, axis=-1)
        if ok.any():
            node, branch = np.argwhere(ok)[0]
            config = _assemble(
                robot,
                circle,
                k1[[node]],
                s1[[node]],
                cand["phi1"][[node], branch],
                cand["kappa2"][[node], branch],
                cand["s2"][[node], branch],
                cand["phi2"][[node], branch],
            )
            if np.all(np.isfinite(config)):
                return config[0]
    return None


def map_kappa1_range(robot: Robot) -> tuple[float, float]:
    """The k1 range a family map needs to cover every section-1 shape once.

    With a full phi1 range, (k1, phi1) and (-k1, phi1 + pi) are one shape,
    so k1 >= 0 suffices: [0, max(k_hi, -k_lo)] (for the OctArm [0, 0.0228];
    mapping [-0.0189, 0.0228] would count every family with |k1| <= 0.0189
    twice).  Otherwise the range as it is.
    """
    k_lo, k_hi = robot.sections[0].kappa
    if robot.sections[0].full_turn and k_lo <= 0 <= k_hi:
        return 0.0, max(k_hi, -k_lo)
    return k_lo, k_hi


def _phi_onto_circle(configs: np.ndarray, circle: ObjectCircle, kappa3: float) -> np.ndarray:
    """phi3 that turns section 3's plane into C's: its x-axis must be
    ``sign(kappa3) (p2 - c) / r`` for its centre ``p2 - x3 / kappa3`` to be c."""
    frames = frames_from_config(configs)
    p2 = frames.points[:, 2]
    tip = frames.tip_frames[:, 2]
    x3 = math.copysign(1.0, kappa3) * (p2 - circle.center)
    return wrap_angle(np.arctan2(np.einsum("ni,ni->n", x3, tip[:, :, 1]), np.einsum("ni,ni->n", x3, tip[:, :, 0])))


def in_bounds_representation(configs: np.ndarray, robot: Robot, tol: float = 1e-9) -> np.ndarray:
    """Rewrite each section as (kappa, phi) or (-kappa, phi + pi), whichever
    lies inside its ranges (kappa >= 0 preferred); NaN rows where neither does.

    Flipping section i also shifts phi_{i+1} by pi (see
    :func:`kinematics.flip_section`), so sections are settled base first.

    Parameters
    ----------
    configs : (N, n, 3) float

    Returns
    -------
    (N, n, 3) float
    """
    out = np.array(configs, dtype=float)
    lo, hi = robot.lower, robot.upper
    bad = np.zeros(len(out), dtype=bool)
    for i in range(robot.n_sections):
        kappa, s, phi = out[:, i, 0], out[:, i, 1], out[:, i, 2]
        phi_flip = wrap_angle(phi + np.pi)

        def ok(k: np.ndarray, p: np.ndarray, i: int = i) -> np.ndarray:
            return (k >= lo[i, 0] - tol) & (k <= hi[i, 0] + tol) & (p >= lo[i, 2] - tol) & (p <= hi[i, 2] + tol)

        keep_ok = ok(kappa, phi)
        flip_ok = ok(-kappa, phi_flip)
        prefer_flip = flip_ok & ((kappa < 0) | ~keep_ok)
        out[prefer_flip, i, 0] = -kappa[prefer_flip]
        out[prefer_flip, i, 2] = phi_flip[prefer_flip]
        if i + 1 < robot.n_sections:
            out[prefer_flip, i + 1, 2] = wrap_angle(out[prefer_flip, i + 1, 2] + np.pi)
        bad |= ~(keep_ok | flip_ok) | (s < lo[i, 1] - tol) | (s > hi[i, 1] + tol)
    out[bad] = np.nan
    return out


def section1_through(p1: np.ndarray) -> np.ndarray:
    """Section 1 as the arc from the base, tangent to z0, through p1.

    Parameters
    ----------
    p1 : (M, 3) float

    Returns
    -------
    (M, 3) float
        (kappa1 >= 0, s1, phi1) rows.
    """
    rho = np.hypot(p1[:, 0], p1[:, 1])
    dist2 = np.einsum("ni,ni->n", p1, p1)
    kappa = 2.0 * rho / dist2
    turned = 2.0 * np.arctan2(rho, p1[:, 2])
    with np.errstate(invalid="ignore", divide="ignore"):
        s = np.where(kappa > 0, turned / np.where(kappa > 0, kappa, 1.0), p1[:, 2])
    phi = np.arctan2(-p1[:, 1], -p1[:, 0])  # a positive curvature bends towards -x1
    return np.stack([kappa, s, phi], axis=-1)


def phi_into_plane(configs: np.ndarray, index: int, circle: ObjectCircle, kappa: float) -> np.ndarray:
    """phi of section ``index`` that turns its plane as far into the object
    circle's plane as its base tangent allows: its x-axis along
    ``+-(n x t)`` (so ``x . n = 0``), on the side that puts its centre
    towards the circle's centre."""
    frames = frames_from_config(configs)
    base = frames.points[:, index]
    tip = frames.tip_frames[:, index]
    x_axis = np.cross(circle.normal, tip[:, :, 2])
    x_axis = x_axis / np.linalg.norm(x_axis, axis=-1, keepdims=True)
    side = np.sign(kappa * np.einsum("ni,ni->n", x_axis, base - circle.center))
    x_axis = x_axis * np.where(side == 0, 1.0, side)[:, None]
    return wrap_angle(
        np.arctan2(np.einsum("ni,ni->n", x_axis, tip[:, :, 1]), np.einsum("ni,ni->n", x_axis, tip[:, :, 0]))
    )


def model2_measure(circle: ObjectCircle) -> float:
    """How far a circle is from admitting an exact Model-2 solution.

    With S0 the sphere through the object circle and the base p0 = 0, a
    solution needs z0 tangent to S0; this returns ``z0 . (p0 - q0) / |p0 - q0|``
    (the sine of the tangency miss; 0 for a circle that admits one).
    A circle whose plane contains p0 gives the plane itself: the measure is
    then ``z0 . n`` (z0 must lie in the plane).
    """
    d = circle.center  # c - p0
    a = float(d @ circle.normal)
    if abs(a) < 1e-12:
        return float(abs(circle.normal[2]))
    h = (circle.radius**2 - float(d @ d)) / (2 * a)
    q0 = circle.center + h * circle.normal
    return float(abs(-q0[2]) / np.linalg.norm(q0))


def model2_candidates(robot: Robot, circle: ObjectCircle) -> np.ndarray:
    """Model-2 configurations by the co-spherical construction.

    The line p0 + lambda z0 meets C's plane at X; the tangent lines from X
    touch C at the candidate junctions p1 (as for section 2 in Model 1).
    Section 1 is the arc from the base along z0 through p1, section 2 is
    turned into C's plane as far as its base tangent allows, section 3
    continues it.  Exact when :func:`model2_measure` is 0; otherwise the
    arc misses tangency at p1 by about that much, and the caller's check
    decides (within the compliance delta) whether to accept it.

    Returns
    -------
    (M, 3, 3) float
        M <= 2 in-bounds configurations.
    """
    if robot.n_sections != 3:
        raise NotImplementedError("the co-spherical construction is implemented for 3-section arms")
    model = GraspModel(2, 3)
    kappa2 = on_circle_curvature(robot, model, circle.radius)
    if kappa2 is None:
        return np.zeros((0, 3, 3))
    tips, valid = tangent_points(np.zeros(3), np.array([0.0, 0.0, 1.0]), circle)
    if not valid:
        return np.zeros((0, 3, 3))
    lengths = on_circle_lengths(robot, model, circle.radius)
    configs = np.zeros((2, 3, 3))
    configs[:, 0] = section1_through(tips)
    configs[:, 1] = [kappa2, lengths[0], 0.0]
    configs[:, 2] = [kappa2, lengths[1], 0.0]
    configs[:, 1, 2] = phi_into_plane(configs, 1, circle, kappa2)
    configs = in_bounds_representation(configs, robot)
    return configs[np.all(np.isfinite(configs), axis=(-2, -1))]


def solve_after_prefix(
    robot: Robot,
    model: GraspModel,
    circle: ObjectCircle,
    prefix: np.ndarray,
    kappa: float,
    phi: float,
    s_samples: int = 256,
) -> np.ndarray:
    """The co-spherical reduction for an n-section arm, behind a fixed prefix.

    For a well-determined model whose first on-circle section is j >= 2,
    fix sections 1 .. j-2 (``prefix``) and the curvature and phi of section
    j-1: the object circle, seen from the prefix's tip frame, is then a
    Model-1 problem of the 3-section arm (sections j-1, j, and the first
    on-circle one), solved by :func:`solve_pins`; the other on-circle sections
    continue the circle at the paper's lengths.

    Parameters
    ----------
    prefix : (j - 2, 3) float
        Rows of the sections before the two free ones (may be empty).
    kappa, phi : float
        Curvature (1/cm) and phi (rad) of section j - 1 (0-based j - 2).

    Returns
    -------
    (M, n, 3) float
        Every configuration at this pin, in representations inside the bounds.
    """
    j = model.first_on_circle
    if model.over_determined or model.special or j < 2 or len(prefix) != j - 2:
        raise ValueError("solve_after_prefix needs a well-determined model and a prefix of j - 2 sections")
    kappa_on = on_circle_curvature(robot, model, circle.radius)
    if kappa_on is None:
        return np.zeros((0, robot.n_sections, 3))
    if len(prefix):
        frames = frames_from_config(np.asarray(prefix, dtype=float))
        origin, frame = frames.points[-1], frames.tip_frames[-1]
    else:
        origin, frame = np.zeros(3), np.eye(3)
    local_center, local_normal = frame.T @ (circle.center - origin), frame.T @ circle.normal
    if not (np.all(np.isfinite(local_center)) and np.all(np.isfinite(local_normal))):
        return np.zeros((0, robot.n_sections, 3))  # a prefix beyond floating point (absurd lengths)
    local = ObjectCircle(local_center, local_normal, circle.radius)
    sub = Robot(robot.sections[j - 2 : j + 1], robot.width, robot.delta, robot.name)
    found, _, _ = solve_pins(sub, local, np.array([kappa]), np.array([phi]), s_samples)
    if len(found) == 0:
        return np.zeros((0, robot.n_sections, 3))
    lengths = on_circle_lengths(robot, model, circle.radius)
    out = np.zeros((len(found), robot.n_sections, 3))
    out[:, : j - 2] = prefix
    out[:, j - 2 : j + 1] = found
    # the sub-arm wrote its on-circle section with its own sign and length rule
    sign = np.sign(found[:, 2, 0]) * np.sign(kappa_on)
    out[:, j, 0] = kappa_on
    out[:, j, 2] = np.where(sign < 0, wrap_angle(found[:, 2, 2] + np.pi), found[:, 2, 2])
    for k, i in enumerate(model.on_circle):
        out[:, i, 1] = lengths[k]
        if k > 0:
            out[:, i] = [kappa_on, lengths[k], 0.0]
    return in_bounds_representation(out, robot)
