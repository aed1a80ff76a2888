"""The compiled bookkeeping of :meth:`collision.ObjectModel.bounded_touch`: which samples of a
section its floors leave open, and which chords its measured samples leave unsure.

The exact check runs section by section, some 2,000-3,500 times an object, on 17 samples each:
as numpy passes (lengths, the open samples, the Lipschitz and ball bounds, a stable sort) their
own overhead was most of the check's cost besides libigl's distances and FCL's capsules.  These
loops do the same arithmetic in the same order (np.linalg.norm sums three squares as
``(x + y) + z``), so the same samples are measured and the same capsules tested, in the same
order.  numba compiles them on first use and caches them on disk.
"""

from __future__ import annotations

import numpy as np

from ..core.jit import compiled


@compiled(error_model="numpy")
def open_plan(points: np.ndarray, lower: np.ndarray, radius: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """:func:`collision.open_samples` of a polyline: its chords' lengths, the chords its lower
    bounds leave unsure and the samples to measure.

    Parameters
    ----------
    points : (m, 3) float
        cm.
    lower : (m,) float
        Lower bounds on the points' distances to the surface, cm.
    radius : float
        The tube's radius, cm.

    Returns
    -------
    length : (m - 1,) float
        cm.
    unsure : (m - 1,) bool
        ``(lower_j + lower_j+1 - L_j) / 2 < radius``.
    samples : (k,) int
        The points whose bound is below the radius and the ends of the unsure chords, ascending.
    """
    m = len(points)
    length = np.empty(m - 1)
    unsure = np.empty(m - 1, dtype=np.bool_)
    is_open = np.empty(m, dtype=np.bool_)
    for j in range(m):
        is_open[j] = lower[j] < radius
    for j in range(m - 1):
        dx, dy, dz = points[j + 1, 0] - points[j, 0], points[j + 1, 1] - points[j, 1], points[j + 1, 2] - points[j, 2]
        length[j] = np.sqrt((dx * dx + dy * dy) + dz * dz)
        unsure[j] = (lower[j] + lower[j + 1] - length[j]) / 2 < radius
        if unsure[j]:
            is_open[j] = is_open[j + 1] = True
    count = 0
    for j in range(m):
        count += is_open[j]
    samples = np.empty(count, dtype=np.int64)
    count = 0
    for j in range(m):
        if is_open[j]:
            samples[count] = j
            count += 1
    return length, unsure, samples


@compiled(error_model="numpy")
def ball_bound(da: float, db: float, length: float) -> float:
    """:func:`collision.ball_clearance` of one chord (its ends' distances and its length, cm)."""
    along = (length * length + da * da - db * db) / (2.0 * length)
    rest = da * da - along * along
    crossing = np.sqrt(rest if rest != rest or rest > 0.0 else 0.0)  # np.maximum(., 0): a NaN stays
    bound = da if along < 0.0 else (db if along > length else crossing)
    if length <= abs(da - db):
        bound = _nan_max(da, db) - length
    if length >= da + db:
        bound = (da + db - length) / 2  # a gap: the Lipschitz bound, <= 0
    if length < 1e-9:
        bound = _nan_min(da, db)
    return bound


@compiled(error_model="numpy")
def ball_bounds(da: np.ndarray, db: np.ndarray, length: np.ndarray) -> np.ndarray:
    """:func:`ball_bound` of each chord ((k,) float each, cm): :func:`collision.ball_clearance`."""
    out = np.empty(len(length))
    for k in range(len(length)):
        out[k] = ball_bound(da[k], db[k], length[k])
    return out


@compiled
def _nan_max(a: float, b: float) -> float:
    """np.maximum of two numbers: a NaN wins, and of equal ones the second."""
    if a != a or b != b:
        return np.nan
    return a if a > b else b


@compiled
def _nan_min(a: float, b: float) -> float:
    """np.minimum of two numbers: a NaN wins, and of equal ones the second."""
    if a != a or b != b:
        return np.nan
    return a if a < b else b


@compiled(error_model="numpy")
def open_chords(
    length: np.ndarray,
    unsure: np.ndarray,
    samples: np.ndarray,
    measured: np.ndarray,
    radius: float,
    margin: float,
) -> tuple[np.ndarray, np.ndarray]:
    """The unsure chords the measured samples leave open, the least clear first.

    A chord is left open when the Lipschitz bound of its ends' distances ``(d_j + d_j+1 -
    L_j) / 2`` is below ``radius`` (ordered by it, stably: :func:`collision._unclear_chords`)
    and its :func:`ball_bound` below ``radius + margin`` (:meth:`collision.ObjectModel.
    _chords_touch`'s first test).

    Parameters
    ----------
    length, unsure : (m - 1,) float, bool
        From :func:`open_plan`.
    samples : (k,) int
        The measured points.
    measured : (k,) float
        Their distances, cm.
    radius, margin : float
        cm.

    Returns
    -------
    chords : (c,) int
        The chords j (from point j to j + 1).
    ends : (m,) float
        The points' measured distances, cm (NaN where not measured).
    """
    estimated = np.empty(len(length) + 1)
    estimated[:] = np.nan
    for k in range(len(samples)):
        estimated[samples[k]] = measured[k]
    # the unsure chords' Lipschitz bounds below the radius, stably by bound (an insertion sort
    # of at most a section's chords: np.argsort would cost seconds to compile)
    chords, clear = np.empty(len(length), dtype=np.int64), np.empty(len(length))
    listed = 0
    for j in range(len(length)):
        bound = (estimated[j] + estimated[j + 1] - length[j]) / 2
        if unsure[j] and bound < radius:
            at = listed
            while at > 0 and clear[at - 1] > bound:
                chords[at], clear[at] = chords[at - 1], clear[at - 1]
                at -= 1
            chords[at], clear[at] = j, bound
            listed += 1
    out = np.empty(listed, dtype=np.int64)
    kept = 0
    for k in range(listed):
        j = chords[k]
        if ball_bound(estimated[j], estimated[j + 1], length[j]) < radius + margin:
            out[kept] = j
            kept += 1
    return out[:kept], estimated
