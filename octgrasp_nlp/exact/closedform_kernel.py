"""The compiled passes behind :func:`closedform.solutions`.

Every circle the screen tests and every circle the search searches solves the closed form
on a grid of (k1, s1) nodes (81 to 4,225): as numpy passes, some hundred a call, their own
overhead was most of a small grid's cost (0.4 ms of the 81-node grid's 0.5).  These loops do
the same arithmetic in a few passes: F's coefficients and the roots' existence, the roots'
tips, the tangent points and the arcs through them.

The floats are the numpy passes' to the bit.  What numpy computes by a library of its own
stays numpy's, between the passes: the arccos and arctan2 of whole arrays (its SIMD
implementations round otherwise than the C library's) and the products with the circle's
normal (``@``, BLAS's order of operations).  The rest is the same operations in the same
order: np.einsum sums three products as ``(x + z) + y``, np.linalg.norm as ``(x + y) + z``,
and numba's sin, cos, sqrt and hypot are the C library's, as numpy's are on x86-64.  numba
compiles the passes on first use and caches them on disk; a division by zero gives inf or
NaN, as numpy's does (``error_model="numpy"``).
"""

from __future__ import annotations

import numpy as np

from ..core.fk_kernel import sinc
from ..core.jit import compiled


@compiled(error_model="numpy")
def coefficient_roots(
    radial: np.ndarray,
    axial: np.ndarray,
    st: np.ndarray,
    ct: np.ndarray,
    q: np.ndarray,
    rr: np.ndarray,
    centre: np.ndarray,
    normal: np.ndarray,
    k0: float,
    e: float,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """:func:`cospherical.trig_coefficients` and :func:`cospherical._root_ratio` of N pins.

    Parameters
    ----------
    radial, axial, st, ct, q, rr : (N,) float
        The pins' :class:`cospherical.PlanarTips`.
    centre, normal : (3,) float
        The circle's centre (cm) and unit normal.
    k0, e : float
        ``centre . normal`` (cm) and ``radius^2 - centre . centre`` (cm^2), as numpy has them.

    Returns
    -------
    a, b : (N,) float
        F's coefficients of cos(phi1) and sin(phi1), cm^3.
    ratio : (N,) float
        ``-alpha / hypot(A, B)`` (inf or NaN where F is constant).
    exists : (N,) bool
        Whether F has roots there.
    """
    n = len(radial)
    a, b, ratio = np.empty(n), np.empty(n), np.empty(n)
    exists = np.empty(n, dtype=np.bool_)
    cx, cy, cz = centre[0], centre[1], centre[2]
    nx, ny, nz = normal[0], normal[1], normal[2]
    for i in range(n):
        lever = k0 - axial[i] * nz
        power = e - rr[i] + 2 * axial[i] * cz
        alpha = -2 * lever * (ct[i] * cz + q[i]) - power * ct[i] * nz
        beta = 2 * lever * st[i] - 2 * radial[i] * ct[i] * nz
        gamma = 2 * radial[i] * (ct[i] * cz + q[i]) + power * st[i]
        a[i] = beta * cx + gamma * nx
        b[i] = beta * cy + gamma * ny
        ratio[i] = -alpha / np.hypot(a[i], b[i])
        exists[i] = np.isfinite(ratio[i]) and abs(ratio[i]) <= 1.0
    return a, b, ratio, exists


@compiled(error_model="numpy")
def _wrap(angle: float) -> float:
    """:func:`kinematics.wrap_to_pi` of a number (Python's float modulo is numpy's)."""
    return (angle + np.pi) % (2 * np.pi) - np.pi


@compiled(error_model="numpy")
def _circle_distance(x: float, y: float, z: float, centre: np.ndarray, normal: np.ndarray, radius: float) -> float:
    """:meth:`ObjectCircle.distance` of a point (cm), the product with the normal summed in order."""
    rx, ry, rz = x - centre[0], y - centre[1], z - centre[2]
    height = (rx * normal[0] + ry * normal[1]) + rz * normal[2]
    ix, iy, iz = rx - height * normal[0], ry - height * normal[1], rz - height * normal[2]
    return np.hypot(height, np.sqrt((ix * ix + iy * iy) + iz * iz) - radius)


@compiled(error_model="numpy")
def root_tips(
    turn: np.ndarray,
    spread: np.ndarray,
    exists: np.ndarray,
    radial: np.ndarray,
    axial: np.ndarray,
    st: np.ndarray,
    ct: np.ndarray,
    centre: np.ndarray,
    normal: np.ndarray,
    radius: float,
    longest: float,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The roots phi1 = ``turn +- spread`` where they exist, and section 1's tip frame at each.

    Parameters
    ----------
    turn, spread : (N,) float
        ``arctan2(B, A)`` and ``arccos(ratio)`` (numpy's).
    exists : (N,) bool
    radial, axial, st, ct : (N,) float
        The pins' planar tips.
    centre, normal, radius
        The circle, cm.
    longest : float
        Roots whose tip lies farther than this from the circle (cm) are left out (inf: none).
        The test is the numpy pass's but for the product with the normal: a tip within
        rounding of ``longest`` can go either way, which changes nothing a caller keeps (its
        section 2 is longer than the reach the caller rejects).

    Returns
    -------
    node, root : (R,) int
        The pin and the root (0: ``+``, 1: ``-``) of each, in (node, root) order.
    phi : (R,) float
        The root, in [-pi, pi).
    p1, t1, x1 : (R, 3) float
        Section 1's tip (cm), its tangent and its x-axis.
    """
    count = 0
    for i in range(len(exists)):
        if exists[i]:
            count += 2
    node, root = np.empty(count, dtype=np.int64), np.empty(count, dtype=np.int64)
    phi = np.empty(count)
    p1, t1, x1 = np.empty((count, 3)), np.empty((count, 3)), np.empty((count, 3))
    kept = 0
    for i in range(len(exists)):
        if not exists[i]:
            continue
        for r in range(2):
            angle = _wrap(turn[i] + spread[i] if r == 0 else turn[i] - spread[i])
            cos_phi, sin_phi = np.cos(angle), np.sin(angle)
            px, py, pz = radial[i] * cos_phi, radial[i] * sin_phi, axial[i]
            if longest < np.inf and _circle_distance(px, py, pz, centre, normal, radius) > longest:
                continue  # the tip out of reach: the root dropped
            node[kept], root[kept], phi[kept] = i, r, angle
            p1[kept, 0], p1[kept, 1], p1[kept, 2] = px, py, pz
            t1[kept, 0], t1[kept, 1], t1[kept, 2] = -st[i] * cos_phi, -st[i] * sin_phi, ct[i]
            x1[kept, 0], x1[kept, 1], x1[kept, 2] = ct[i] * cos_phi, ct[i] * sin_phi, st[i]
            kept += 1
    return node[:kept], root[:kept], phi[:kept], p1[:kept], t1[:kept], x1[:kept]


@compiled(error_model="numpy")
def tangent_chords(
    p1: np.ndarray,
    t1: np.ndarray,
    nt: np.ndarray,
    lift: np.ndarray,
    centre: np.ndarray,
    normal: np.ndarray,
    radius: float,
    longest: float,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """:func:`cospherical.tangent_points` from section 1's tips, and the chords to them.

    Parameters
    ----------
    p1, t1 : (R, 3) float
        The tips (cm) and their tangents.
    nt, lift : (R,) float
        ``t1 @ normal`` and ``(centre - p1) @ normal`` (cm), numpy's.
    centre, normal, radius
        The circle, cm.
    longest : float
        Tangent points farther than this from the tip (cm) are left out, and the tips with
        none left (inf: none).

    Returns
    -------
    rows : (R',) int
        The tips kept.
    points : (R', 2, 3) float
        Their two tangent points, cm (NaN where the tip's line meets the plane inside C).
    touch : (R',) bool
        Whether there are tangent points.
    short : (R', 2) bool
        The tangent points kept (not farther than ``longest``).
    chord : (R', 2, 3) float
        From each tip to its tangent points, cm.
    length, along : (R', 2) float
        Their lengths and ``chord . t1``, cm.
    """
    n = len(p1)
    points = np.empty((n, 2, 3))
    touch = np.empty(n, dtype=np.bool_)
    short = np.empty((n, 2), dtype=np.bool_)
    rows = np.empty(n, dtype=np.int64)
    kept = 0
    for k in range(n):
        valid = _tangent_pair(p1[k], t1[k], nt[k], lift[k], centre, normal, radius, points[kept])
        for j in range(2):
            g0, g1, g2 = points[kept, j, 0] - p1[k, 0], points[kept, j, 1] - p1[k, 1], points[kept, j, 2] - p1[k, 2]
            short[kept, j] = not (np.sqrt((g0 * g0 + g1 * g1) + g2 * g2) > longest)
        if longest < np.inf and not (short[kept, 0] or short[kept, 1]):
            continue  # no tangent point in reach: the tip dropped (a NaN point counts as in reach, as in numpy's test)
        touch[kept], rows[kept] = valid, k
        kept += 1
    chord = np.empty((kept, 2, 3))
    length, along = np.empty((kept, 2)), np.empty((kept, 2))
    for r in range(kept):
        t = t1[rows[r]]
        for j in range(2):
            k = rows[r]
            c0, c1, c2 = points[r, j, 0] - p1[k, 0], points[r, j, 1] - p1[k, 1], points[r, j, 2] - p1[k, 2]
            chord[r, j, 0], chord[r, j, 1], chord[r, j, 2] = c0, c1, c2
            length[r, j] = np.sqrt((c0 * c0 + c1 * c1) + c2 * c2)
            along[r, j] = (c0 * t[0] + c2 * t[2]) + c1 * t[1]
    return rows[:kept], points[:kept], touch[:kept], short[:kept], chord, length, along


@compiled(error_model="numpy")
def _tangent_pair(
    p1: np.ndarray,
    t1: np.ndarray,
    nt: float,
    lift: float,
    centre: np.ndarray,
    normal: np.ndarray,
    radius: float,
    out: np.ndarray,
) -> bool:
    """The two tangent points ((2, 3) cm, into ``out``; NaN where none) of one tip (``p1``,
    ``t1``, (3,) each; ``nt``, ``lift`` its products with the normal), and whether there are."""
    # scalars throughout: an array a row would cost an allocation each
    m0 = nt * (p1[0] - centre[0]) + lift * t1[0]
    m1 = nt * (p1[1] - centre[1]) + lift * t1[1]
    m2_ = nt * (p1[2] - centre[2]) + lift * t1[2]
    m2 = (m0 * m0 + m2_ * m2_) + m1 * m1
    ratio2 = radius * radius * nt * nt / m2
    valid = ratio2 <= 1.0 and m2 > 0
    scale = radius * radius * nt / m2
    rest = 1.0 - ratio2
    if rest < 0.0:  # np.clip(., 0, None): a NaN stays
        rest = 0.0
    side = radius * np.sqrt(rest) / np.sqrt(m2)
    m = (m0, m1, m2_)
    across = (normal[1] * m2_ - normal[2] * m1, normal[2] * m0 - normal[0] * m2_, normal[0] * m1 - normal[1] * m0)
    for i in range(3):
        value = centre[i] + scale * m[i]
        out[0, i] = value + side * across[i] if valid else np.nan
        out[1, i] = value - side * across[i] if valid else np.nan
    return valid


@compiled(error_model="numpy")
def arcs(
    beta: np.ndarray, chord: np.ndarray, length: np.ndarray, along: np.ndarray, t1: np.ndarray, x1: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """:func:`cospherical.arc_through` of the chords but its last arctan2.

    Parameters
    ----------
    beta : (R, 2) float
        The angles between the tangents and the chords, ``arccos(clip(along / length))``
        (numpy's).
    chord, length, along : (R, 2, 3), (R, 2), (R, 2) float
        From :func:`tangent_chords`.
    t1, x1 : (R, 3) float
        The tips' tangents and x-axes.

    Returns
    -------
    kappa2, s2 : (R, 2) float
        Section 2's curvature (1/cm, >= 0) and length (cm).
    across, out : (R, 2) float
        ``-bend . y1`` and ``-bend . x1`` (cm): phi2 is their arctan2.
    """
    n = len(beta)
    kappa2, s2 = np.empty((n, 2)), np.empty((n, 2))
    across, out = np.empty((n, 2)), np.empty((n, 2))
    for r in range(n):
        t, x = t1[r], x1[r]
        y = (t[1] * x[2] - t[2] * x[1], t[2] * x[0] - t[0] * x[2], t[0] * x[1] - t[1] * x[0])
        for j in range(2):
            kappa2[r, j] = 2.0 * np.sin(beta[r, j]) / length[r, j]
            s2[r, j] = length[r, j] / sinc(beta[r, j])
            c = chord[r, j]
            b0, b1, b2 = c[0] - along[r, j] * t[0], c[1] - along[r, j] * t[1], c[2] - along[r, j] * t[2]
            across[r, j] = -((b0 * y[0] + b2 * y[2]) + b1 * y[1])
            out[r, j] = -((b0 * x[0] + b2 * x[2]) + b1 * x[1])
    return kappa2, s2, across, out
