"""The compiled lookup behind :meth:`collision.ObjectModel.distance_floor`.

The search asks for distance floors some 2,000 times an object, for a few hundred to a few
thousand points each: as numpy passes (the box's distance, the cell index, the lookup) the
passes' own overhead was most of the 0.2 ms a call.  One loop over the points gives the same
floats (the same operations in the same order).  numba compiles it on first use and caches it
on disk (:mod:`..core.jit`).
"""

from __future__ import annotations

import math

import numpy as np

from ..core.jit import compiled


@compiled
def floor_lookup(
    points: np.ndarray,
    origin: np.ndarray,
    cell: float,
    padded: np.ndarray,
    shape: np.ndarray,
    strides: np.ndarray,
    box: np.ndarray,
    margin: float,
) -> np.ndarray:
    """Lower bounds on the distances of points to a surface, cm: the larger of the distance to
    its bounding box and its voxel grid's floor, less ``margin``.

    Parameters
    ----------
    points : (k, 3) float
        cm.
    origin : (3,) float
        The grid's origin, cm.
    cell : float
        Its cell size, cm.
    padded : (c,) float
        The grid's floors padded by a layer of -inf cells, flattened (C order), cm.
    shape, strides : (3,) int
        The padded grid's shape and strides, in cells.
    box : (2, 3) float
        The surface's bounding box, cm.
    margin : float
        cm.

    Returns
    -------
    (k,) float
        NaN for a point with a NaN coordinate.
    """
    out = np.empty(len(points))
    for p in range(len(points)):
        x, y, z = points[p, 0], points[p, 1], points[p, 2]
        if x != x or y != y or z != z:
            out[p] = np.nan
            continue
        ox = max(max(box[0, 0] - x, x - box[1, 0]), 0.0)
        oy = max(max(box[0, 1] - y, y - box[1, 1]), 0.0)
        oz = max(max(box[0, 2] - z, z - box[1, 2]), 0.0)
        beyond = math.sqrt((ox * ox + oz * oz) + oy * oy)  # as np.einsum sums three squares
        flat = 0
        for axis, value in enumerate((x, y, z)):
            index = int(math.floor((value - origin[axis]) / cell)) + 1
            index = min(max(index, 0), shape[axis] - 1)  # beyond the grid: its -inf layer
            flat += index * strides[axis]
        out[p] = max(beyond, padded[flat]) - margin
    return out
