"""Minimum enclosing circles of planar point sets, verified before they are returned.

GEOS's minimum bounding circle (``shapely.minimum_bounding_circle``) is not
always right: with shapely 2.2.0 / GEOS 3.14.1 it returns circles that leave
points outside on cuts of plain meshes, whose segment end points come in
exact and near duplicates (``tests/data/mec-counterexample.csv``: 34 of 84
points outside). So every circle here is checked, and a wrong GEOS circle is
replaced by Welzl's.

What "verified" means: the returned circle contains every point by
construction (its radius is the largest distance from its centre), and it is
minimal because two or three of the points (a support) have a minimum circle
whose radius, computed in closed form from their side lengths
(:func:`_support_radius`), is a lower bound for the radius of any circle
containing all of them; the circle is certified when the two radii agree to
``RTOL``.  The lower bound does not depend on the centre, which is
ill-conditioned where the points are nearly co-circular: a cut through the
middle of a tilted 96-sided disc (``tests/data/mec-cocircular-192.csv``: 192
points within 0.017 cm of one circle) has a diametral pair whose minimum
circle moves its centre by 5e-7 cm, and another point 1e-7 cm farther from
that centre than from Welzl's, while both radii bound the minimum to 1e-15.
So the certificate compares the smallest enclosing radius of the centres
tried (the guess, each support's centre) with the largest lower bound.

A circle that cannot be certified (none has been seen since) is not an
error: GEOS's circle is tried as an independent second computation, and
failing that the smallest enclosing circle found is returned with
``certified`` False and its proven lower bound, and the failure is logged as
a warning on the ``octgrasp_nlp`` logger.  It still contains every point.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass
from typing import Literal

import numpy as np
import shapely

from .mincircle_kernel import small_circle, support_radius, welzl_pivoting

_log = logging.getLogger("octgrasp_nlp")

RTOL = 1e-9
"""Relative tolerance of the checks: a point lies inside a circle when its
distance from the centre is at most ``radius * (1 + RTOL)`` plus the absolute
floor of :func:`_floor`, and a circle is minimal when its radius exceeds the
lower bound by no more than that."""

# Points this close (relative) to the boundary of a verified circle are
# searched for its support; wider than the rounding of any centre computed
# here (about 1e-15 relative) and narrow enough that a support found in the
# band proves minimality well within RTOL.
_SUPPORT_BAND = 1e-10
# A point farther than this (relative) outside the current circle becomes the
# next pivot: above the rounding of a distance (1e-16), below _SUPPORT_BAND.
_PIVOT_RTOL = 1e-12


@dataclass(frozen=True)
class EnclosingCircle:
    """A minimum enclosing circle in the plane.

    Attributes
    ----------
    centre : (2,) float
        Centre, cm (read-only array).
    radius : float
        Radius, cm: the largest distance of a point from ``centre``, so every
        point lies inside.
    method : "geos" or "welzl"
        Whose circle passed the checks: GEOS's (through shapely), or Welzl's
        after GEOS's was rejected or not asked for (uncertified: whose circle
        was the smallest).
    lower_bound : float or None
        cm: no circle containing every point is smaller (the minimum circle
        of a support of the points); None (the default) is ``radius``.
    certified : bool
        Whether ``radius`` is proved minimal: within ``RTOL`` (relative, plus
        a floor of 1e-14 of the coordinates' size) of ``lower_bound``.  False
        only when every check failed: the circle still contains every point,
        and is at most ``radius - lower_bound`` cm too large.
    """

    centre: np.ndarray
    radius: float
    method: Literal["geos", "welzl"]
    lower_bound: float | None = None
    certified: bool = True

    def __post_init__(self) -> None:
        centre = np.array(self.centre, dtype=float).reshape(-1)
        if centre.shape != (2,):
            raise ValueError(f"centre must be a 2-vector, got shape {np.shape(self.centre)}")
        radius = float(self.radius)
        if not (np.all(np.isfinite(centre)) and math.isfinite(radius) and radius >= 0):
            raise ValueError(f"centre must be finite and radius finite and >= 0, got {centre.tolist()}, {radius}")
        if self.method not in ("geos", "welzl"):
            raise ValueError(f"method must be 'geos' or 'welzl', got {self.method!r}")
        lower = radius if self.lower_bound is None else float(self.lower_bound)
        if not (math.isfinite(lower) and 0 <= lower):
            raise ValueError(f"lower_bound must be finite and >= 0, got {self.lower_bound}")
        centre.setflags(write=False)
        object.__setattr__(self, "centre", centre)
        object.__setattr__(self, "radius", radius)
        object.__setattr__(self, "lower_bound", lower)
        object.__setattr__(self, "certified", bool(self.certified))


def enclosing_radius_error(points: np.ndarray, centre: np.ndarray, radius: float) -> float:
    """How far the farthest point lies outside a circle.

    Parameters
    ----------
    points : (N, 2) float
        cm, N >= 1.
    centre : (2,) float
        cm.
    radius : float
        cm.

    Returns
    -------
    float
        ``max |p - centre| - radius`` in cm: <= 0 when every point is inside.
    """
    pts = np.asarray(points, dtype=float)
    return float(_distances(pts, np.asarray(centre, dtype=float)).max() - radius)


def minimum_enclosing_circle(points: np.ndarray, use_geos: bool = True) -> EnclosingCircle:
    """The smallest circle that contains every point.

    GEOS first (through shapely), on the points with exact duplicates dropped;
    its circle is kept when every point lies inside it and it is certified
    (see the module's docstring), otherwise Welzl's algorithm gives the
    circle, and the fallback is logged on the ``octgrasp_nlp`` logger.  Should
    Welzl's circle fail its certificate, GEOS's is tried (if it was not) and
    then the smallest enclosing circle found is returned uncertified, with a
    warning logged: never an exception for valid points.

    Parameters
    ----------
    points : (N, 2) float
        cm, N >= 1, finite; duplicates and collinear points are allowed.
    use_geos : bool
        False skips GEOS (but as the fallback of a failed certificate) and
        goes straight to Welzl's algorithm. GEOS's time grows about
        quadratically with the number of points on the convex hull (tens of
        ms for 1000-2000 points on a convex cut), Welzl's stays below a
        millisecond there; both results are verified.

    Returns
    -------
    EnclosingCircle
        ``certified`` True but where every check failed.

    Raises
    ------
    ValueError
        For no points, a shape other than (N, 2), or values that are not finite.
    """
    pts = np.asarray(points, dtype=float)
    if pts.ndim != 2 or pts.shape[1] != 2:
        raise ValueError(f"points must be an (N, 2) array, got shape {pts.shape}")
    if len(pts) == 0:
        raise ValueError("points must hold at least one point, got none")
    if not np.all(np.isfinite(pts)):
        raise ValueError("points must be finite")
    unique = _unique_rows(pts)
    floor = _floor(unique)

    tried: list[tuple[Literal["geos", "welzl"], _Bounds]] = []
    if use_geos:
        geos, rejection = _geos_circle(unique, floor)
        if geos is not None and geos.proved(floor):
            return geos.circle("geos")
        tried += [("geos", geos)] if geos is not None else []
    welzl_centre, _, support = _welzl_pivoting(unique, floor)
    welzl = _bounds(unique, welzl_centre, floor, support)
    if welzl.proved(floor):
        if use_geos:
            _log.info("GEOS minimum bounding circle rejected: %s; Welzl's radius %.6f cm", rejection, welzl.radius)
        return welzl.circle("welzl")
    tried.append(("welzl", welzl))
    if not use_geos:  # an independent second computation
        geos, rejection = _geos_circle(unique, floor)
        if geos is not None and geos.proved(floor):
            _log.warning(
                "Welzl's circle of %d points not certified; GEOS's is (radius %.9g cm)", len(unique), geos.radius
            )
            return geos.circle("geos")
        tried += [("geos", geos)] if geos is not None else []
    return _uncertified(tried, floor, len(unique))


@dataclass(frozen=True)
class _Bounds:
    """Bounds on the minimum enclosing radius of a point set.

    Attributes
    ----------
    centre : (2,) float
        cm.
    radius : float
        cm, the largest distance of a point from ``centre``: an upper bound.
    lower : float
        cm, the minimum radius of a support of the points: a lower bound.
    """

    centre: np.ndarray
    radius: float
    lower: float

    def proved(self, floor: float) -> bool:
        """Whether the bounds agree to ``RTOL`` (and ``floor``, cm)."""
        return self.radius <= self.lower * (1 + RTOL) + floor

    def circle(self, method: Literal["geos", "welzl"], certified: bool = True) -> EnclosingCircle:
        return EnclosingCircle(self.centre, self.radius, method, self.lower, certified)


def _uncertified(tried: list[tuple[Literal["geos", "welzl"], _Bounds]], floor: float, count: int) -> EnclosingCircle:
    """The smallest enclosing circle of those tried, with the best lower bound
    of them all; certified if those two agree, else logged as a warning."""
    method, best = min(tried, key=lambda item: item[1].radius)
    joined = _Bounds(best.centre, best.radius, max(b.lower for _, b in tried))
    if joined.proved(floor):
        return joined.circle(method)
    _log.warning(
        "minimum enclosing circle of %d points not certified: radius %.12g cm (%s), lower bound %.12g cm "
        "(%.3g cm apart); used as an enclosing circle",
        count,
        joined.radius,
        method,
        joined.lower,
        joined.radius - joined.lower,
    )
    return joined.circle(method, certified=False)


def _geos_circle(points: np.ndarray, floor: float) -> tuple[_Bounds | None, str]:
    """GEOS's minimum bounding circle, checked.

    Parameters
    ----------
    points : (N, 2) float
        cm, distinct.
    floor : float
        cm, absolute tolerance.

    Returns
    -------
    (bounds from GEOS's centre, "") when GEOS's circle contains every point
    (:meth:`_Bounds.proved` says whether it is minimal); else (None, why it
    was rejected, with GEOS's numbers).
    """
    disc = shapely.minimum_bounding_circle(shapely.multipoints(points))
    if disc.is_empty:
        # Seen for two points 1e-15 cm apart.
        return None, f"an empty geometry for {len(points)} distinct points"
    xmin, ymin, xmax, ymax = disc.bounds
    # GEOS returns its centre buffered into a regular polygon (32 or 16
    # sides) with vertices on both axes, so the middle of the bounding box is
    # its centre and the half-width its radius, to rounding (measured: 1e-16
    # relative): one GEOS call, where minimum_bounding_radius would solve the
    # problem a second time. The centre is only a guess for _bounds, which
    # also tries the centre of the support points.
    centre = np.array([(xmin + xmax) / 2, (ymin + ymax) / 2])
    radius = max(xmax - xmin, ymax - ymin) / 2
    dist = _distances(points, centre)
    outside = int(np.count_nonzero(dist > radius * (1 + RTOL) + floor))
    if outside:
        return None, (
            f"radius {radius:.6f} cm, {outside} of {len(points)} distinct points outside "
            f"(up to {float(dist.max()) - radius:.3g} cm)"
        )
    found = _bounds(points, centre, floor)
    if not found.proved(floor):
        return found, f"radius {radius:.6f} cm holds every point but its support does not prove it minimal"
    return found, ""


def _distances(points: np.ndarray, centre: np.ndarray) -> np.ndarray:
    """(N,) distances in cm; the one formula behind every containment test here."""
    return np.hypot(points[:, 0] - centre[0], points[:, 1] - centre[1])


def _floor(points: np.ndarray) -> float:
    """Absolute tolerance in cm, which matters for circles of radius ~ 0:
    1e-14 of the coordinates' size, some 50 times the rounding of one
    coordinate (a centre cannot be placed more finely than that)."""
    return 1e-14 * (1.0 + float(np.abs(points).max()))


def _unique_rows(points: np.ndarray) -> np.ndarray:
    """The distinct rows of (N, 2) points, sorted by x then y: what
    ``np.unique(points, axis=0)`` returns, in a quarter of its time."""
    # Each row as one complex number: numpy sorts complex values by real
    # part, then imaginary part, and compares both for equality.
    z = np.sort(np.ascontiguousarray(points, dtype=float).view(np.complex128).ravel())
    keep = np.ones(len(z), dtype=bool)
    keep[1:] = z[1:] != z[:-1]
    return z[keep].view(np.float64).reshape(-1, 2)


def _band_support(points: np.ndarray, centre: np.ndarray, floor: float) -> np.ndarray:
    """Two or three points that should support the minimum circle, if
    ``centre`` is near its centre: among the points within ``_SUPPORT_BAND``
    of the largest distance from ``centre``, two or three with the centre in
    their convex hull (chosen by angle around it), (k, 2) float, k in 1..3."""
    dist = _distances(points, centre)
    # Relative to the farthest point, not to a radius: never empty.
    band = points[dist >= float(dist.max()) * (1 - _SUPPORT_BAND) - floor]
    angle = np.arctan2(band[:, 1] - centre[1], band[:, 0] - centre[0])
    order = np.argsort(angle)
    band, angle = band[order], angle[order]
    # Start after the largest angular gap and take the last point within pi of
    # the start and the first beyond: if the centre lies in the band's hull (no
    # gap wider than pi), it lies in the hull of these three as well.
    gaps = np.diff(np.append(angle, angle[0] + 2 * math.pi))
    first = (int(np.argmax(gaps)) + 1) % len(angle)
    turned = np.concatenate([angle[first:], angle[:first] + 2 * math.pi]) - angle[first]
    ring = np.roll(band, -first, axis=0)
    before = int(np.searchsorted(turned, math.pi, side="right")) - 1
    return ring[sorted({0, before, min(before + 1, len(ring) - 1)})]


def _bounds(points: np.ndarray, centre: np.ndarray, floor: float, support: np.ndarray | None = None) -> _Bounds:
    """Upper and lower bounds on the minimum enclosing radius from a guess of its centre.

    The supports are :func:`_band_support`'s points around ``centre`` and,
    when given, ``support`` (Welzl's); the lower bound is the largest of
    their minimum radii (:func:`_support_radius`), the upper bound the
    smallest enclosing radius of the centres tried: ``centre`` and each
    support's minimum-circle centre.  Both are proofs whatever the guess;
    a good guess makes them agree.

    Parameters
    ----------
    points : (N, 2) float
        cm, distinct.
    centre : (2,) float
        cm, the guess (GEOS's or Welzl's centre).
    floor : float
        cm, absolute tolerance.
    support : (k, 2) float, optional
        cm, 1 <= k <= 3 of the points.

    Returns
    -------
    _Bounds
    """
    supports = [_band_support(points, centre, floor)] + ([] if support is None else [support])
    lower = max(_support_radius(s) for s in supports)
    centres = [np.asarray(centre, dtype=float)]
    for s in supports:
        candidate = _small_circle(s)[0]
        if not any(np.array_equal(candidate, c) for c in centres):  # Welzl's own centre: once
            centres.append(candidate)
    radii = [float(_distances(points, c).max()) for c in centres]
    best = int(np.argmin(radii))
    return _Bounds(centres[best], radii[best], lower)


def _support_radius(points: np.ndarray) -> float:
    """Minimum enclosing radius of 1 to 3 points, cm, from their side lengths.

    Half the longest side, or for an acute triangle its circumradius ``abc /
    (2 |cross|)``, the cross product taken at the largest angle (60 to 90
    degrees, so that it loses no digits): well conditioned however nearly
    co-circular the points are, and independent of any centre.

    Parameters
    ----------
    points : (k, 2) float
        cm, 1 <= k <= 3.

    Returns
    -------
    float
        cm, a lower bound for the radius of any circle containing the points (to rounding).
    """
    return float(support_radius(np.ascontiguousarray(points, dtype=float)))  # compiled: the same floats


def _small_circle(points: np.ndarray) -> tuple[np.ndarray, float, np.ndarray]:
    """Minimum circle of 1 to 4 points, by enumeration.

    Every pair's diameter circle and every triple's circumcircle is a
    candidate, with the largest distance from its centre to any of the points
    as its radius, so each one contains them all by construction; the smallest
    is the minimum circle. No in-circle test, hence no tolerance: a nearly
    right or nearly flat triangle, whose circumcentre is ill-conditioned, just
    loses to a pair that is as good to rounding.

    Parameters
    ----------
    points : (k, 2) float
        cm, 1 <= k <= 4; may coincide or be collinear.

    Returns
    -------
    centre : (2,) float
        cm.
    radius : float
        cm, the exact minimum to rounding.
    support : (m,) int
        Rows of ``points`` the circle is built on, m in 1..3.
    """
    # compiled (a dozen candidate circles of plain floats: the Python loop's cost was its own)
    x, y, radius, rows = small_circle(np.ascontiguousarray(points, dtype=float))
    return np.array([x, y]), float(radius), rows


def _welzl_pivoting(points: np.ndarray, floor: float) -> tuple[np.ndarray, float, np.ndarray]:
    """Minimum enclosing circle by Welzl's move-to-front algorithm with pivoting.

    Gartner's pivoting form of Welzl's move-to-front algorithm (B. Gartner,
    "Fast and robust smallest enclosing balls", ESA 1999), with the list kept
    to the current support: the point farthest outside the current circle
    becomes the pivot, and the new circle is the minimum circle of the pivot
    and the current support (at most four points, by enumeration). That
    circle is larger whenever the pivot lies outside, so no support set comes
    back and the loop ends; in practice after one to a handful of rounds, each
    one vectorised distance pass over all points. Iterative (no recursion), and
    no convex hull is needed: computing one costs more than the rounds. With the
    list this short it is also Elzinga and Hearn's (1972) iteration.

    Parameters
    ----------
    points : (N, 2) float
        cm, distinct, N >= 1.
    floor : float
        cm, absolute tolerance.

    Returns
    -------
    centre : (2,) float
        cm.
    radius : float
        cm: every point within ``radius * (1 + _PIVOT_RTOL) + floor`` of
        ``centre``, or the last circle if the round limit stopped the loop
        (the caller's certificate then fails).
    support : (k, 2) float
        cm, the 1 to 3 points the circle is built on.
    """
    # compiled: the rounds' distances are the C library's hypot, as np.hypot's, and their circles
    # _small_circle's, so the same circle as the numpy rounds to the bit
    x, y, radius, support = welzl_pivoting(np.ascontiguousarray(points, dtype=float), float(floor), _PIVOT_RTOL)
    return np.array([x, y]), float(radius), support
