"""Which of the background grid's samples the planner polishes next.

Each update the background grid (:mod:`background_grid`) offers samples of the solution
set: the discrete local minima of the distance over the rows it has just
evaluated, the solutions born at near nodes, and starts that may lead to a
sliver of grasps between its nodes.  The planner (:mod:`planner`) can afford
one polish an update; :func:`worth` says which samples are worth one and
:func:`choose` which of them gets it:

- only samples within :data:`DISCOVERY_MARGIN` of the answer's distance;
- not a sample beside a cell already polished to a live track no farther
  than the sample (the cell's minimum is that track's);
- the nearest sample below the answer's distance first: a sample nearer than
  a local minimum lies outside its basin, so it leads to a nearer minimum;
- else the one farthest from every track, if it is at least :data:`NOVELTY`
  from them (nearer, it is taken for that track's own sample), or a second
  sample beside one track (a track's nearest sample is its own; another one
  :data:`TWIN` or more from it may be another minimum's).

Sliver starts are offered only when they are nearer than the answer and
:data:`NOVELTY` from every track (:func:`novel`): beside the answer, just
past a range's end, the distance goes on falling, and those are the answer's.
They rank after the grid's samples below the answer and before its novel
ones: a sliver start rarely leads to a new grasp (of 10 such polishes on
bench_planner.py's seeds 3-4, 8 led to a known track and 1 failed).
"""

from __future__ import annotations

import math
from typing import Callable, Protocol, Sequence

import numpy as np

from ..core.metric import squared_distance
from ..core.robot import Robot

#: The background grid's nearest sample is polished when it is at most this much
#: (metric) farther than the nearest track: a sample of a new minimum's basin
#: lies above the minimum by about the grid's step times the slope.
DISCOVERY_MARGIN = 0.03
#: A background-grid minimum nearer than this to a track (metric, as written) is
#: taken to be that track's own sample (about a grid step away).
NOVELTY = 0.08
#: A second background-grid minimum beside one track, at least this far from it
#: (metric, as written), is taken for another minimum's sample.  Seen: two
#: minima 0.043 apart, the second nearer the reference by 0.0007 (seed 4,
#: step 135, of bench_planner.py's fixed reference).
TWIN = 0.01


class Track(Protocol):
    """What the choice reads of a planner's track."""

    ident: int
    distance: float
    config: np.ndarray


def _gaps(samples: np.ndarray, configs: Sequence[np.ndarray], robot: Robot) -> np.ndarray:
    """(T, M) float: the metric from each of T configurations (tracks',
    say) to each of M samples, as written."""
    flat = samples.reshape(len(samples), -1)
    return np.sqrt([squared_distance(flat, c.reshape(1, -1), robot) for c in configs])


def novel(
    found: tuple[np.ndarray, np.ndarray, np.ndarray], tracks: Sequence[Track], answer: float, robot: Robot
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The samples (configs (M, 3, 3), distances (M,), cells (M,)) nearer
    the reference than the answer (``answer``, metric) and :data:`NOVELTY`
    or more from every track."""
    samples, dist, cells = found
    keep = dist < answer
    if keep.any():
        keep[keep] = _gaps(samples[keep], [t.config for t in tracks], robot).min(axis=0) >= NOVELTY
    return samples[keep], dist[keep], cells[keep]


def worth(
    found: tuple[np.ndarray, np.ndarray, np.ndarray],
    tracks: Sequence[Track],
    explained: dict[int, int],
    neighbours: Callable[[int], list[int]],
) -> np.ndarray:
    """Which samples are worth a polish at all, (M,) bool: within
    :data:`DISCOVERY_MARGIN` of the answer's distance, and not beside a cell
    already polished to a live track no farther than the sample.

    Parameters
    ----------
    found : (M, 3, 3), (M,), (M,) arrays
        Samples, their distances to the reference, their background-grid cells;
        nearest first.
    tracks : the planner's tracks (``ident``, ``distance``, ``config``)
    explained : dict
        Background-grid cell -> the ident of the track its polish led to.
    neighbours : callable
        A cell -> the cells beside it (:meth:`background_grid.BackgroundGrid.neighbours`).
    """
    _, dist, cells = found
    answer = min(t.distance for t in tracks)
    # a sample can lie in the basin of a track it has led to only if it is
    # no nearer than that track's minimum
    live = {t.ident: t.distance for t in tracks}
    return np.array(
        [
            dist[k] < answer + DISCOVERY_MARGIN
            and all(live.get(explained.get(c, -1), math.inf) > dist[k] for c in neighbours(int(cells[k])))
            for k in range(len(cells))
        ],
        dtype=bool,
    )


def choose(
    found: tuple[np.ndarray, np.ndarray, np.ndarray],
    fresh: np.ndarray,
    tracks: Sequence[Track],
    robot: Robot,
    below_only: bool = False,
) -> int | None:
    """The index of the sample to polish among those worth it (``fresh``,
    from :func:`worth`), by the rules of the module docstring, or None.
    ``below_only``: only a sample nearer than the answer (the first rule)."""
    samples, dist, _ = found
    if not fresh.any():
        return None
    below = np.nonzero(fresh & (dist < min(t.distance for t in tracks)))[0]
    if len(below) or below_only:
        return int(below[0]) if len(below) else None
    gaps = _gaps(samples[fresh], [t.config for t in tracks], robot)  # (T, F)
    novelty = gaps.min(axis=0)
    own = np.zeros(len(novelty), dtype=bool)
    own[np.argmin(gaps, axis=1)] = True
    novelty = np.where(~own & (novelty >= TWIN), np.maximum(novelty, NOVELTY), novelty)
    if novelty.max() < NOVELTY:
        return None
    return int(np.nonzero(fresh)[0][np.argmax(novelty)])
