"""The compiled loops of :mod:`mincircle`: Welzl's pivoting rounds and the minimum circles of
two to four points.

Every cut of the search (some 260 an object, and as many tilted ones) gets its minimum circle:
in Python the rounds' few-point circles, a dozen candidate circles of plain floats each, were
most of the circle's cost.  These loops do the same arithmetic in the same order, so the same
circles to the bit: a distance from a centre to every point is the C library's ``hypot``, as
numpy's is (and numba's), and a distance among the few points of a circle is CPython's
``math.hypot`` (:func:`python_hypot`: CPython's algorithm, which differs from the C library's in
the last bit for about one pair in 170).  numba compiles them on first use and
caches them on disk (:mod:`..core.jit`).
"""

from __future__ import annotations

import math

import numpy as np

from ..core.jit import compiled

#: Veltkamp's constant, 2 ** 27 + 1: it splits a float into two halves of 26 bits.
_SPLIT = 134217729.0
#: The smallest normal float (DBL_MIN).
_SMALLEST_NORMAL = 2.2250738585072014e-308


@compiled
def _two_product(x: float, y: float) -> tuple[float, float]:
    """``x * y`` rounded and its rounding error, exactly (Dekker's product by Veltkamp's split:
    the ``fma(x, y, -x * y)`` CPython's ``dl_mul`` takes)."""
    z = x * y
    t = x * _SPLIT
    xh = t - (t - x)
    xl = x - xh
    t = y * _SPLIT
    yh = t - (t - y)
    yl = y - yh
    return z, ((xh * yh - z) + xh * yl + xl * yh) + xl * yl


@compiled
def python_hypot(a: float, b: float) -> float:
    """``math.hypot(a, b)`` as CPython computes it (``vector_norm`` in Modules/mathmodule.c: the
    squares exact as two floats, summed with compensation, the square root corrected once), not
    the C library's ``hypot``.  It is CPython 3.12's form of the sum; 3.10-3.11 sum otherwise,
    and all give the same bits here: this one matched ``math.hypot`` on 300,000 random pairs
    under each of CPython 3.11, 3.12 and 3.13, and 4 million compiled under 3.11."""
    x0, x1 = abs(a), abs(b)
    if math.isinf(x0) or math.isinf(x1):
        return math.inf
    if math.isnan(x0) or math.isnan(x1):
        return math.nan
    big = x0 if x0 > x1 else x1
    if big == 0.0:
        return big
    exponent = math.frexp(big)[1]
    if exponent < -1023:  # subnormal: made normal first, as CPython does
        return _SMALLEST_NORMAL * python_hypot(x0 / _SMALLEST_NORMAL, x1 / _SMALLEST_NORMAL)
    scale = math.ldexp(1.0, -exponent)
    csum, frac1, frac2 = 1.0, 0.0, 0.0
    for x in (x0 * scale, x1 * scale):
        high, low = _two_product(x, x)
        total = csum + high
        frac2 += (csum - total) + high
        csum = total
        frac1 += low
    h = math.sqrt(csum - 1.0 + (frac1 + frac2))
    high, low = _two_product(-h, h)
    total = csum + high
    frac2 += (csum - total) + high
    csum = total
    frac1 += low
    h += (csum - 1.0 + (frac1 + frac2)) / (2.0 * h)
    return h / scale


#: The rows of every pair, then every triple, of four points, in ``itertools.combinations``'
#: order (the first of equal circles wins, as in the Python loop); -1: no third point.
_SUBSETS = np.array(
    [[0, 1, -1], [0, 2, -1], [0, 3, -1], [1, 2, -1], [1, 3, -1], [2, 3, -1],
     [0, 1, 2], [0, 1, 3], [0, 2, 3], [1, 2, 3]],
    dtype=np.int64,
)  # fmt: skip


@compiled
def small_circle(points: np.ndarray) -> tuple[float, float, float, np.ndarray]:
    """:func:`mincircle._small_circle` of 1 to 4 points ((k, 2) float): the centre's x and y,
    the radius and the rows the circle is built on."""
    count = len(points)
    if count == 1:
        return points[0, 0], points[0, 1], 0.0, np.zeros(1, dtype=np.int64)
    best_x, best_y, best_radius = points[0, 0], points[0, 1], math.inf
    best = np.zeros(1, dtype=np.int64)
    for subset in _SUBSETS:
        size = 2 if subset[2] < 0 else 3
        if subset[size - 1] >= count:
            continue
        ax, ay = points[subset[0], 0], points[subset[0], 1]
        bx, by = points[subset[1], 0], points[subset[1], 1]
        if size == 2:
            x, y = (ax + bx) / 2, (ay + by) / 2
        else:
            # relative to the first point, to keep the digits of nearby points
            bx, by = bx - ax, by - ay
            cx, cy = points[subset[2], 0] - ax, points[subset[2], 1] - ay
            det = 2.0 * (bx * cy - by * cx)
            if det == 0.0:
                continue  # collinear: a pair does it
            b2, c2 = bx * bx + by * by, cx * cx + cy * cy
            x, y = ax + (cy * b2 - by * c2) / det, ay + (bx * c2 - cx * b2) / det
        radius = -math.inf
        for k in range(count):
            radius = max(radius, python_hypot(points[k, 0] - x, points[k, 1] - y))
        if radius < best_radius:
            best_x, best_y, best_radius = x, y, radius
            best = subset[:size].copy()
    return best_x, best_y, best_radius, best


@compiled
def support_radius(points: np.ndarray) -> float:
    """:func:`mincircle._support_radius` of 1 to 3 points ((k, 2) float), cm."""
    count = len(points)
    if count == 1:
        return 0.0
    if count == 2:
        return python_hypot(points[0, 0] - points[1, 0], points[0, 1] - points[1, 1]) / 2
    sides = np.empty(3)  # sides[i] is the side opposite vertex i
    for i in range(3):
        p, q = (i + 1) % 3, (i + 2) % 3
        sides[i] = python_hypot(points[p, 0] - points[q, 0], points[p, 1] - points[q, 1])
    apex = 0  # the vertex opposite the longest side (the first of equal ones) has the largest angle
    for i in range(1, 3):
        if sides[i] > sides[apex]:
            apex = i
    ax, ay = points[apex, 0], points[apex, 1]
    ux, uy = points[(apex + 1) % 3, 0] - ax, points[(apex + 1) % 3, 1] - ay
    vx, vy = points[(apex + 2) % 3, 0] - ax, points[(apex + 2) % 3, 1] - ay
    half = sides[apex] / 2
    if ux * vx + uy * vy <= 0:
        return half  # right or obtuse: the longest side is a diameter
    cross = abs(ux * vy - uy * vx)
    return max(half, sides[0] * sides[1] * sides[2] / (2 * cross))


@compiled
def welzl_pivoting(points: np.ndarray, floor: float, pivot_rtol: float) -> tuple[float, float, float, np.ndarray]:
    """:func:`mincircle._welzl_pivoting` of distinct points ((N, 2) float, N >= 1): the centre's
    x and y, the radius and the support ((k, 2) float)."""
    count = len(points)
    support = points[:1].copy()
    x, y, radius = points[0, 0], points[0, 1], 0.0
    candidates = np.empty((4, 2))
    for _ in range(4 * count + 16):
        far, farthest = 0, -math.inf
        for k in range(count):
            distance = math.hypot(points[k, 0] - x, points[k, 1] - y)  # the C library's, as np.hypot
            if distance > farthest:
                far, farthest = k, distance
        if farthest <= radius * (1 + pivot_rtol) + floor:
            break
        size = len(support) + 1
        candidates[0] = points[far]
        candidates[1:size] = support
        x, y, radius, rows = small_circle(candidates[:size])
        support = candidates[:size][rows].copy()
    return x, y, radius, support
