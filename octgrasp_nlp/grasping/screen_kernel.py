"""The compiled passes behind :func:`search._screen`: each member's figures from its samples'
k-d bounds and distance floors.

The screen meets some 4,000 families on the 13 benchmark objects, each with a few hundred
members of 3 x 9 samples.  They were a dozen numpy passes a family (reductions, masks and fills
of (K, n, m) arrays); one loop over the samples gives the same figures, for 1-1.5 % fewer
instructions a search (the disc 11.20 -> 11.11e9, the torus 16.64 -> 16.42e9): the margins are
minima (a selection, exact in any order; a NaN taken as numpy's ``min`` takes it), the sinks and
contacts comparisons of the same differences.  numba compiles them on first use and caches them
on disk.
"""

from __future__ import annotations

import numpy as np

from ..core.jit import compiled


@compiled
def _least(current: float, value: float) -> float:
    """``min(current, value)`` as numpy's ``min`` reduces: a NaN wins and stays."""
    if value != value or current != current:
        return np.nan
    return value if value < current else current


@compiled
def member_figures(
    floor: np.ndarray, shrunk: np.ndarray, near_bounds: np.ndarray, limit: float, radius: float, delta: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Each member's margin, the least of its far samples' floor margins, its sections that
    surely sink and its contact count.

    Parameters
    ----------
    floor : (K, n, m) float
        Lower bounds on the samples' distances to the surface, cm; a sample is *near* where
        its floor is at most ``limit`` (the others are far: not queried).
    shrunk : (K, n) float
        The exact check's tube radius of each section, cm.
    near_bounds : (N,) float
        The k-d upper bounds of the near samples, cm, in the order of the samples (C order).
    limit, radius, delta : float
        The arm's radius plus delta, its radius, and delta, cm.

    Returns
    -------
    margin : (K,) float
        The least of the near samples' ``bound - shrunk`` (inf if none).
    far_least : (K,) float
        The least of the far samples' ``floor - shrunk`` (inf if none).
    sinks : (K, n) bool
        Sections with a near sample whose bound is below their shrunk radius.
    contact : (K,) int
        Near samples whose bound is within delta of the radius.
    """
    members, sections, samples = floor.shape
    margin = np.full(members, np.inf)
    far_least = np.full(members, np.inf)
    sinks = np.zeros((members, sections), dtype=np.bool_)
    contact = np.zeros(members, dtype=np.int64)
    at = 0
    for k in range(members):
        for i in range(sections):
            tube = shrunk[k, i]
            for j in range(samples):
                below = floor[k, i, j]
                if below <= limit:
                    bound = near_bounds[at]
                    at += 1
                    margin[k] = _least(margin[k], bound - tube)
                    if bound < tube:
                        sinks[k, i] = True
                    if abs(bound - radius) <= delta:
                        contact[k] += 1
                else:
                    far_least[k] = _least(far_least[k], below - tube)
    return margin, far_least, sinks, contact


@compiled
def reopened_margins(
    floor: np.ndarray, shrunk: np.ndarray, near_bounds: np.ndarray, far_bounds: np.ndarray, rows: np.ndarray,
    limit: float,
) -> np.ndarray:  # fmt: skip
    """The margins of the members ``rows`` ((r,) int, increasing) with every sample's k-d bound:
    their near samples' from ``near_bounds`` (as in :func:`member_figures`), their far ones' from
    ``far_bounds`` ((F,) float, those rows' far samples in C order), cm; (r,) float."""
    members, sections, samples = floor.shape
    margin = np.full(len(rows), np.inf)
    at, far_at, row = 0, 0, 0
    for k in range(members):
        wanted = row < len(rows) and rows[row] == k
        for i in range(sections):
            tube = shrunk[k, i]
            for j in range(samples):
                if floor[k, i, j] <= limit:
                    if wanted:
                        margin[row] = _least(margin[row], near_bounds[at] - tube)
                    at += 1
                elif wanted:
                    margin[row] = _least(margin[row], far_bounds[far_at] - tube)
                    far_at += 1
        if wanted:
            row += 1
    return margin
