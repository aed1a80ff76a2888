"""The area of a planar point set's convex hull, compiled: :func:`planes.plane_fit`'s measure.

Every cut of the search is scored by its hull's area (some 260 cuts an object, and as many
again for the tilted planes of the refinement).  qhull's 2-D hull (scipy's ``ConvexHull``)
costs about 90 microseconds a call whatever the size, most of it set-up: Andrew's monotone
chain over the points sorted by x then y, and the shoelace sum over its vertices, take a few.
The two agree to about 1e-15 of the area (their sums differ in order, not in the hull).
"""

from __future__ import annotations

import numpy as np

from ..core.jit import compiled


def convex_hull_area(points: np.ndarray) -> float:
    """The area of the convex hull of (N, 2) points, in the square of their unit (0 for fewer
    than three points, or all of them on one line)."""
    points = np.asarray(points, dtype=float)
    if len(points) < 3:
        return 0.0
    ordered = np.ascontiguousarray(points[np.lexsort((points[:, 1], points[:, 0]))])
    return float(_sorted_hull_area(ordered))


@compiled
def _sorted_hull_area(points: np.ndarray) -> float:
    """:func:`convex_hull_area` of points sorted by x, then y ((N, 2), N >= 3).

    The lower chain left to right, then the upper right to left (:func:`_pushed`: collinear and
    repeated points drop out); the chains close at the first point, and the shoelace sum of
    the closed loop is twice the area."""
    count = len(points)
    hull = np.empty((2 * count, 2))
    size = 0
    for i in range(count):
        size = _pushed(hull, size, 2, points[i, 0], points[i, 1])
    lower = size + 1  # the upper chain keeps the lower one's vertices
    for i in range(count - 2, -1, -1):
        size = _pushed(hull, size, lower, points[i, 0], points[i, 1])
    twice = 0.0
    for k in range(size - 1):  # the last vertex is the first again
        twice += hull[k, 0] * hull[k + 1, 1] - hull[k + 1, 0] * hull[k, 1]
    return max(0.5 * twice, 0.0)


@compiled
def _pushed(hull: np.ndarray, size: int, floor: int, x: float, y: float) -> int:
    """The chain ``hull[:size]`` with the point (x, y) appended, after dropping its last vertex
    while it does not turn left (but the first ``floor - 1``): the chain's new length."""
    while size >= floor:
        ax, ay = hull[size - 2, 0], hull[size - 2, 1]
        bx, by = hull[size - 1, 0], hull[size - 1, 1]
        if (bx - ax) * (y - ay) - (by - ay) * (x - ax) > 0:
            break
        size -= 1
    hull[size, 0], hull[size, 1] = x, y
    return size + 1
