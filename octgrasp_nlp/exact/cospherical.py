"""The co-spherical reduction: Model 1 solved by bracketed 1-D root finding.

Two circles that touch tangentially lie on one sphere (docs/circles.md, "What the
methods do").  For given section-1 variables (k1, phi1, s1), let S be the sphere
through the object circle C (centre c, unit normal n, radius r) and section
1's tip p1: its centre is ``q = c + h n`` with
``h = (r^2 - |c - p1|^2) / (2 n . (c - p1))``.  Section 2's circle, touching
C, lies on S, so section 1's tip tangent t1 must be tangent to S:
``t1 . (p1 - q) = 0``.  Multiplied by ``2 n . (c - p1)`` this reads

    F(s1) = -2 a (t1 . d) - (r^2 - |d|^2) (t1 . n),  d = c - p1,  a = n . d,

a smooth function without the pole of the sphere degenerating into C's
plane (``a = 0``; there ``F = 0`` only when t1 lies in the plane, the genuine
planar case).  At each root, the line ``p1 + lambda t1`` crosses C's plane at
X; the two tangent lines from X to C touch it at section 2's end points p2
(none when X lies inside C).  Section 2 is then the arc from p1, tangent to
t1, through p2, and section 3 follows C.

In section 1's frame F is a first-order trigonometric polynomial in phi1
(:func:`trig_coefficients`), which makes a grid row cheap and gives phi1 in
closed form at given (k1, s1) (:func:`phi1_roots`, used by :mod:`closedform`).
Everything here is for a 3-section chain (:data:`models.COSPHERICAL`) and
vectorised over the pins; the family map built on it is :mod:`familymap`,
the same reduction behind a fixed prefix of a longer arm :mod:`prefix`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields

import numpy as np

from ..core.circle import ObjectCircle
from ..core.kinematics import cross, frames_from_config, section_offset, sinc, wrap_to_pi
from ..core.models import GraspModel, on_circle_curvature, on_circle_lengths
from ..core.representation import in_bounds_representation
from ..core.robot import Robot
from .resolutions import ROOT_ITERATIONS, S1_SAMPLES
from .roots import bracket_roots, illinois


def planar_tip(kappa1: np.ndarray, s1: np.ndarray) -> tuple[np.ndarray, ...]:
    """Section 1's tip and tangent in the plane of its frame (x, z components):
    ``radial, axial`` (cm) and ``sin(k s), cos(k s)``, each of the pins'
    shape: what F depends on besides phi1 and the circle."""
    radial, _, axial = section_offset(kappa1, s1)  # the kinematics' own sinc form, exact at k = 0
    theta = kappa1 * s1
    return radial, axial, np.sin(theta), np.cos(theta)


@dataclass(frozen=True)
class PlanarTips:
    """:func:`planar_tip` of pins and the two products of it that F's
    coefficients use, each of the pins' shape: computed once for a grid that
    many circles share (:func:`closedform.first_solution`), and the same
    floats as computed from the pins each time.

    Attributes
    ----------
    radial, axial : (...) float
        Section 1's tip in its frame's plane, cm.
    st, ct : (...) float
        ``sin(k s), cos(k s)``.
    q : (...) float
        ``st radial - ct axial``, cm.
    rr : (...) float
        ``radial^2 + axial^2``, cm^2.
    """

    radial: np.ndarray
    axial: np.ndarray
    st: np.ndarray
    ct: np.ndarray
    q: np.ndarray
    rr: np.ndarray

    @classmethod
    def of(cls, kappa1: np.ndarray, s1: np.ndarray) -> PlanarTips:
        """The tips of pins (kappa1 in 1/cm, s1 in cm, broadcast together)."""
        radial, axial, st, ct = planar_tip(kappa1, s1)
        return cls(radial, axial, st, ct, st * radial - ct * axial, radial * radial + axial * axial)

    def take(self, index: np.ndarray) -> PlanarTips:
        """The tips of the pins ``index`` picks (elementwise: the same floats)."""
        return PlanarTips(*(getattr(self, f.name)[index] for f in fields(self)))


def section1_tip(
    kappa1: np.ndarray, s1: np.ndarray, phi1: np.ndarray, tips: PlanarTips | None = None
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Tip, tip tangent and tip x-axis of section 1 (closed form of the
    kinematics for ``R_1 = Rz(phi1)``).

    Parameters
    ----------
    kappa1, s1, phi1 : (...) float
        1/cm, cm, rad; broadcast together.
    tips : PlanarTips, optional
        :meth:`PlanarTips.of` ``(kappa1, s1)``, when the caller has it.

    Returns
    -------
    p1, t1, x1 : (..., 3) float
        Tip in cm, unit tangent and unit x-axis of the tip frame.
    """
    tips = PlanarTips.of(kappa1, s1) if tips is None else tips
    c, s = np.cos(phi1), np.sin(phi1)
    return (tip_point(tips.radial, tips.axial, c, s), *tip_axes(tips.st, tips.ct, c, s))


def tip_point(radial: np.ndarray, axial: np.ndarray, cos_phi: np.ndarray, sin_phi: np.ndarray) -> np.ndarray:
    """:func:`section1_tip`'s tip from the planar one (:class:`PlanarTips`) and phi1's
    cosine and sine ((...) each, broadcast): (..., 3) float, cm."""
    return np.stack(np.broadcast_arrays(radial * cos_phi, radial * sin_phi, axial), axis=-1)


def tip_axes(st: np.ndarray, ct: np.ndarray, cos_phi: np.ndarray, sin_phi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """:func:`section1_tip`'s tip tangent and x-axis from ``sin(k s), cos(k s)`` and phi1's
    cosine and sine ((...) each, broadcast): (..., 3) float each, unit."""
    t1 = np.stack(np.broadcast_arrays(-st * cos_phi, -st * sin_phi, ct), axis=-1)
    x1 = np.stack(np.broadcast_arrays(ct * cos_phi, ct * sin_phi, st), axis=-1)
    return t1, x1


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


def trig_coefficients(
    kappa1: np.ndarray, s1: np.ndarray, circle: ObjectCircle, tips: PlanarTips | None = None
) -> tuple[np.ndarray, ...]:
    """``alpha, A, B`` with ``F(k1, s1, phi1) = alpha + A cos(phi1) + B sin(phi1)``
    (F of :func:`sphere_tangency`, cm^3).

    In section 1's frame Rz(phi1) its tip is ``(radial, 0, axial)`` and its
    tangent ``(-sin, 0, cos)``; only the x components ``cx``, ``nx`` of C's
    centre and normal depend on phi1 there, F is ``alpha + beta cx + gamma nx``
    (the terms in ``cx nx`` cancel), and ``cx``, ``nx`` are first-order in
    ``cos(phi1), sin(phi1)``.  ``tips``: :meth:`PlanarTips.of` ``(kappa1, s1)``, when
    the caller has it.
    """
    tips = PlanarTips.of(kappa1, s1) if tips is None else tips
    radial, axial, st, ct, q = tips.radial, tips.axial, tips.st, tips.ct, tips.q
    (Cx, Cy, Cz), (Nx, Ny, Nz) = circle.center, circle.normal
    k0 = float(circle.center @ circle.normal)
    e = circle.radius**2 - float(circle.center @ circle.center)
    lever = k0 - axial * Nz
    power = e - tips.rr + 2 * axial * Cz
    alpha = -2 * lever * (ct * Cz + q) - power * ct * Nz
    beta = 2 * lever * st - 2 * radial * ct * Nz
    gamma = 2 * radial * (ct * Cz + q) + power * st
    return alpha, beta * Cx + gamma * Nx, beta * Cy + gamma * Ny


def _root_ratio(alpha: np.ndarray, A: np.ndarray, B: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``-alpha / hypot(A, B)`` (the roots' cosine about their centre) and
    whether F has roots: where it is finite and at most 1 in magnitude."""
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):  # inf, NaN: no root (exists)
        ratio = -alpha / np.hypot(A, B)
    return ratio, np.isfinite(ratio) & (np.abs(ratio) <= 1.0)


def trig_basis(kappa1: np.ndarray, s1: np.ndarray) -> np.ndarray:
    """The pins' factors of F's coefficients: ``alpha, A, B`` of
    :func:`trig_coefficients` are ``trig_basis(k1, s1) @ trig_weights(circle)``.

    Expanding :func:`trig_coefficients`, each coefficient is a sum of nine
    products of section 1's tip terms (radial, axial, sin, cos and
    ``q = sin radial - cos axial``) with the circle's; on a fixed grid under
    a moving circle the tip's part is computed once.

    Returns
    -------
    (..., 9) float
    """
    radial, axial, st, ct = planar_tip(kappa1, s1)
    q = st * radial - ct * axial
    rr = radial * radial + axial * axial
    return np.stack([ct, q, axial * q, rr * ct, st, axial * st, radial * ct, radial * q, rr * st], axis=-1)


def trig_weights(circle: ObjectCircle) -> np.ndarray:
    """The circle's factors of F's coefficients (:func:`trig_basis`), (9, 3):
    the columns give ``alpha, A, B``."""
    (Cx, Cy, Cz), (Nx, Ny, Nz) = circle.center, circle.normal
    k0 = float(circle.center @ circle.normal)
    e = circle.radius**2 - float(circle.center @ circle.center)
    alpha = [-2 * k0 * Cz - e * Nz, -2 * k0, 2 * Nz, Nz, 0.0, 0.0, 0.0, 0.0, 0.0]
    beta = [0.0, 0.0, 0.0, 0.0, 2 * k0, -2 * Nz, -2 * Nz, 0.0, 0.0]
    gamma = [0.0, 0.0, 0.0, 0.0, e, 2 * Cz, 2 * Cz, 2.0, -1.0]
    b, g = np.array(beta), np.array(gamma)
    return np.stack([np.array(alpha), Cx * b + Nx * g, Cy * b + Ny * g], axis=-1)


def has_phi1_roots(basis: np.ndarray, circle: ObjectCircle) -> np.ndarray:
    """Whether any phi1 satisfies the sphere condition at pins given by their
    :func:`trig_basis` ((..., 9)): the existence test of :func:`phi1_roots`,
    (...) bool.  (Rounding differs from :func:`phi1_roots`'s in the last bits:
    the two can disagree only where F's two roots coincide to rounding.)"""
    alpha, A, B = np.moveaxis(basis @ trig_weights(circle), -1, 0)
    return _root_ratio(alpha, A, B)[1]


def phi1_roots(
    kappa1: np.ndarray, s1: np.ndarray, circle: ObjectCircle, tips: PlanarTips | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """The (at most two) phi1 at which (k1, s1) satisfies the sphere condition.

    ``F = alpha + A cos(phi1) + B sin(phi1)`` (:func:`trig_coefficients`) has
    the roots ``atan2(B, A) +- arccos(-alpha / hypot(A, B))``.

    Parameters
    ----------
    kappa1, s1 : (...) float
    tips : PlanarTips, optional
        :meth:`PlanarTips.of` ``(kappa1, s1)``, when the caller has it.

    Returns
    -------
    phi1 : (..., 2) float
        Both roots, wrapped to [-pi, pi) (NaN where there is none).
    exists : (..., 2) bool
    """
    alpha, A, B = trig_coefficients(kappa1, s1, circle, tips)
    ratio, exists = _root_ratio(alpha, A, B)
    spread = np.arccos(np.clip(ratio, -1.0, 1.0))
    centre = np.arctan2(B, A)
    phi = np.stack([centre + spread, centre - spread], axis=-1)
    both = np.stack([exists, exists], axis=-1)
    return np.where(both, wrap_to_pi(phi), np.nan), both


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
    # degenerate and far-off tangents give inf or NaN here: masked by valid
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
        ratio2 = r * r * nt * nt / m2  # (r / |X - c|)^2
        valid = (ratio2 <= 1.0) & (m2 > 0)
        along = (r * r * nt / m2)[..., None] * m
        across = (r * np.sqrt(np.clip(1.0 - ratio2, 0.0, None)) / np.sqrt(m2))[..., None] * cross(n, m)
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
    y1 = cross(t1, x1)
    phi2 = np.arctan2(-np.einsum("...i,...i->...", bend, y1), -np.einsum("...i,...i->...", bend, x1))
    return kappa2, s2, wrap_to_pi(phi2)


def phi_onto_circle(configs: np.ndarray, circle: ObjectCircle, kappa3: float) -> np.ndarray:
    """phi3 that turns section 3's plane into C's: its x-axis must be
    ``sign(kappa3) (p2 - c) / r`` for its centre ``p2 - x3 / kappa3`` to be c.

    Parameters
    ----------
    configs : (N, 3, 3) float
        Sections 1 and 2 set (section 3's phi is ignored).

    Returns
    -------
    (N,) float, rad
    """
    frames = frames_from_config(configs[:, :2])  # sections 1 and 2 give p2 and its frame: the same floats
    tip = frames.tip_frames[:, 2]
    return phi_onto_frame(frames.points[:, 2], tip[:, :, 0], tip[:, :, 1], circle, kappa3)


def phi_onto_frame(
    p2: np.ndarray, x_tip: np.ndarray, y_tip: np.ndarray, circle: ObjectCircle, kappa3: float
) -> np.ndarray:
    """phi3 as :func:`phi_onto_circle`, from section 2's tip ``p2`` (cm) and
    its tip frame's x- and y-axes (each (N, 3) float) however computed.

    Returns
    -------
    (N,) float, rad
    """
    x3 = math.copysign(1.0, kappa3) * (p2 - circle.center)
    return wrap_to_pi(np.arctan2(np.einsum("ni,ni->n", x3, y_tip), np.einsum("ni,ni->n", x3, x_tip)))


def _s1_roots(
    robot: Robot, circle: ObjectCircle, kappa1: np.ndarray, phi1: np.ndarray, s1_samples: int, iterations: int
) -> tuple[np.ndarray, np.ndarray]:
    """Every root s1 of F at each pin, bracketed on ``s1_samples`` samples of
    s1's range and refined; returns (pin index (M,) int, s1 (M,) float)."""
    s_grid = np.linspace(*robot.sections[0].length, s1_samples)
    # F = alpha + A cos(phi1) + B sin(phi1) with alpha, A, B functions of
    # (k1, s1) only: evaluate them once per distinct k1.
    unique_k, k_index = np.unique(kappa1, return_inverse=True)
    alpha, A, B = trig_coefficients(unique_k[:, None], s_grid[None, :], circle)
    values = alpha[k_index] + A[k_index] * np.cos(phi1)[:, None] + B[k_index] * np.sin(phi1)[:, None]
    idx = bracket_roots(values)
    if len(idx) == 0:
        return np.zeros(0, int), np.zeros(0)
    pin, isamp = idx.T
    k_b, c_b, s_b = kappa1[pin], np.cos(phi1[pin]), np.sin(phi1[pin])

    def tangency(s: np.ndarray) -> np.ndarray:
        al, a_, b_ = trig_coefficients(k_b, s, circle)
        return al + a_ * c_b + b_ * s_b

    lo, hi = s_grid[isamp], s_grid[isamp + 1]
    return pin, illinois(tangency, lo, hi, values[pin, isamp], values[pin, isamp + 1], iterations)


def pin_solutions(
    robot: Robot, circle: ObjectCircle, kappa1: np.ndarray, phi1: np.ndarray, s1_samples: int, iterations: int
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Every geometric Model-1 solution at each pin, without bounds and
    without phi3 (NaN): the work of :func:`solve_pins`.

    Returns
    -------
    configs : (M, 3, 3) float
        kappa2 >= 0 as computed; sections 1 and 3 as pinned and on C.
    pin : (M,) int
    branch : (M,) int
        Which tangent point of C ends section 2.
    points : (M, 2, 3) float
        p1 and p2 of each solution, cm.
    """
    model = GraspModel(1, robot.n_sections)
    kappa3 = on_circle_curvature(robot, model, circle.radius)
    kappa1 = np.asarray(kappa1, dtype=float).reshape(-1)
    phi1 = np.asarray(phi1, dtype=float).reshape(-1)
    none = (np.zeros((0, 3, 3)), np.zeros(0, int), np.zeros(0, int), np.zeros((0, 2, 3)))
    if kappa3 is None or kappa1.size == 0:
        return none
    pin, s1 = _s1_roots(robot, circle, kappa1, phi1, s1_samples, iterations)
    if len(pin) == 0:
        return none
    k_b, phi_b = kappa1[pin], phi1[pin]
    p1r, t1r, x1r = section1_tip(k_b, s1, phi_b)
    tips, valid = tangent_points(p1r, t1r, circle)  # (M, 2, 3)
    kappa2, s2, phi2 = arc_through(p1r[:, None], t1r[:, None], x1r[:, None], tips)  # (M, 2)
    M = len(s1)
    configs = np.zeros((M, 2, 3, 3))
    configs[..., 0, :] = np.stack([k_b, s1, phi_b], axis=-1)[:, None]
    configs[..., 1, :] = np.stack([kappa2, s2, phi2], axis=-1)
    configs[..., 2, :] = [kappa3, on_circle_lengths(robot, model, circle.radius)[0], np.nan]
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
    s1_samples: int = S1_SAMPLES,
    iterations: int = ROOT_ITERATIONS,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Every Model-1 (general situation) configuration inside the bounds at each of N pins.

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
        Illinois (regula falsi) steps per bracket.

    Returns
    -------
    configs : (M, 3, 3) float
        Configurations (M may exceed N: up to two arcs per root), each
        rewritten as (-kappa, phi + pi) where needed to lie inside the bounds.
    pin : (M,) int
        Index of each configuration's pin.
    branch : (M,) int
        Which tangent point of C ends section 2.
    """
    configs, pins, branch, _ = pin_solutions(robot, circle, kappa1, phi1, s1_samples, iterations)
    if len(configs) == 0:
        return configs, pins, branch
    configs[:, 2, 2] = phi_onto_circle(configs, circle, configs[0, 2, 0])
    configs = in_bounds_representation(configs, robot)
    inside = np.all(np.isfinite(configs), axis=(-2, -1))
    return configs[inside], pins[inside], branch[inside]
