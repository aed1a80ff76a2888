"""Families of solutions: the paper's continuous neighbourhoods (its Fig. 10).

Model-1 solutions form a two-parameter set over (k1, phi1).  A *family* is a
connected piece of it.  On a (k1, phi1) grid, a solution at one cell is
linked to the nearest solution at each of its 8 neighbouring nodes (k1 and
phi1 one step away, diagonals included, periodic in phi1) when the two are close as shapes (section
end points p1 and p2 within ``link_cm``); families are the connected
components of these links (union-find).  Two solutions at the same pin are
never linked directly, but may still be joined through a fold elsewhere.
"""

from __future__ import annotations

import numpy as np
from scipy import ndimage, sparse
from scipy.sparse import csgraph

from ..core.kinematics import frames_from_config

#: Largest end-point distance (cm) at which two solutions count as one shape.
SAME_SHAPE_CM = 1e-3
#: Largest end-point distance (cm) between linked neighbours of a fine grid
#: (the family map's), and between a solution and the map node it belongs to.
LINK_CM = 5.0
#: The same between neighbouring nodes of a coarse grid (the map's coarse
#: pass, the sweep's 3 % grid), whose phi1 step (up to 0.19 rad) moves
#: section ends by several cm.
COARSE_LINK_CM = 15.0


def shape_points(configs: np.ndarray, skip: tuple[int, ...] = ()) -> np.ndarray:
    """Representation-free description of shapes: the section end points.

    Parameters
    ----------
    configs : (N, n, 3) float
    skip : tuple of int
        Indices i of end points ``p_i`` (1..n) to leave out: the junction of
        two sections tied onto one circle, whose position only says how one
        arc is split into two lengths.

    Returns
    -------
    (N, m, 3) float, cm
        m = n - len(skip) points per shape.
    """
    points = frames_from_config(configs).points
    keep = [i for i in range(1, points.shape[-2]) if i not in skip]
    return points[:, keep]


def nearest_shape(reference: np.ndarray, points: np.ndarray, limit_cm: float) -> int | None:
    """The reference shape nearest to ``points``, if it is within ``limit_cm``.

    Shapes are compared by the largest distance between corresponding end
    points (:func:`shape_points`).

    Parameters
    ----------
    reference : (N, m, 3) float
    points : (m, 3) float
    limit_cm : float

    Returns
    -------
    int or None
        Index into ``reference``.
    """
    if len(reference) == 0:
        return None
    dist = np.max(np.linalg.norm(reference - points, axis=-1), axis=-1)
    nearest = int(np.argmin(dist))
    return nearest if dist[nearest] <= limit_cm else None


#: A link longer than ``link_cm`` is still made when the nearest candidate is
#: at most this fraction of the distance to the next one (and within
#: ``STEEP_FACTOR * link_cm``): where s1 moves fast with phi1, one grid step
#: can move section ends by more than ``link_cm`` while the other branches
#: stay far away.
UNIQUE_RATIO = 0.5
STEEP_FACTOR = 8.0


def neighbour_pairs(
    feats: np.ndarray,
    cells: np.ndarray,
    grid_shape: tuple[int, int],
    periodic_phi: bool,
    link_cm: float,
    all_branches: bool = False,
) -> np.ndarray:
    """Links between solutions at neighbouring grid nodes.

    Each solution is linked to the nearest solution (by the largest distance
    between corresponding points) at each of the 4 "forward" neighbours of
    its node (k1 + 1; phi1 + 1; and both diagonals), when that distance is
    at most ``link_cm``, or, when ``all_branches``, unambiguous (see
    :data:`UNIQUE_RATIO`); with the backward directions implied, every node
    meets its 8 neighbours.

    Parameters
    ----------
    feats : (N, m, 3) float
        Points describing each solution's shape, cm.
    cells : (N, 2) int
    grid_shape : (K, P)
    periodic_phi : bool
    link_cm : float
    all_branches : bool
        The solutions include every branch at every node, in bounds or not,
        so that a branch's own continuation is always a candidate: only then
        may an unambiguous longer link be trusted (with valid solutions
        alone, the nearest one can belong to another family).

    Returns
    -------
    pairs : (L, 2) int
        Indices (a, b) of linked solutions.
    """
    K, P = grid_shape
    flat = cells[:, 0] * P + cells[:, 1]
    order = np.argsort(flat, kind="stable")
    # the solutions of each node, as searchsorted on the sorted cells would find them: from
    # start[node], count[node] of them
    count = np.bincount(flat, minlength=K * P)
    start = np.cumsum(count) - count
    pairs = []
    for di, dj in ((1, 0), (0, 1), (1, 1), (1, -1)):
        ni, nj = cells[:, 0] + di, cells[:, 1] + dj
        if periodic_phi:
            nj = nj % P
        ok = (ni < K) & (nj >= 0) & (nj < P)
        target = np.where(ok, ni * P + nj, 0)
        lo = start[target]
        counts = np.where(ok, count[target], 0)
        if counts.sum() == 0:
            continue
        source, candidate, d1, d2 = _nearest_two(feats, order, lo, counts)
        unambiguous = all_branches & (d1 <= STEEP_FACTOR * link_cm) & (d1 <= UNIQUE_RATIO * d2)
        keep = (d1 <= link_cm) | unambiguous
        pairs.append(np.stack([source[keep], candidate[keep]], axis=-1))
    return np.concatenate(pairs) if pairs else np.zeros((0, 2), dtype=int)


def _nearest_two(
    feats: np.ndarray, order: np.ndarray, lo: np.ndarray, counts: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """For each solution with candidates (``counts[i]`` of them, at
    ``order[lo[i]:lo[i] + counts[i]]``), its nearest candidate and the
    distances (cm) to the nearest and the second nearest (inf if none).

    Returns
    -------
    source, nearest : (S,) int
    first, second : (S,) float
    """
    total = int(counts.sum())
    source = np.repeat(np.arange(len(feats)), counts)
    group_start = np.cumsum(counts) - counts
    within = np.arange(total) - np.repeat(group_start, counts)
    candidate = order[np.repeat(lo, counts) + within]
    flat = feats.reshape(len(feats), -1)  # (N, 3 m): take's row gather is several times faster than [candidate]'s
    diff = flat.take(candidate, axis=0) - np.repeat(flat, counts, axis=0)  # feats[source], by a block copy
    diff *= diff
    # each point's squared distance summed as np.einsum("...i,...i->...") sums three terms (two
    # accumulators: x^2 + z^2, then + y^2): the same floats, without its per-call cost
    parts = diff.reshape(total, -1, 3)
    squares = parts[..., 0] + parts[..., 2]  # (total, m)
    squares += parts[..., 1]
    largest = squares[:, 0].copy()
    for k in range(1, squares.shape[1]):  # a reduction over a short last axis costs more than this
        np.maximum(largest, squares[:, k], out=largest)
    dist = np.sqrt(largest)
    # Order each source's candidates by (source, distance) in one float key, stably: the
    # sources' groups are contiguous and ascending, so that this is the order one stable sort
    # of all the keys gives; sorted row by row, a row a group, padded with inf.
    key = source + dist / (2.0 * float(dist.max()) + 1.0)
    nonempty = counts > 0
    starts, sizes = group_start[nonempty], counts[nonempty]
    rows = np.full((len(sizes), int(sizes.max())), np.inf)
    rows[np.repeat(np.arange(len(sizes)), sizes), within] = key
    if np.isnan(key).any():  # NaN sorts last but is argmin's first: the stable sort's ranks
        ranked = np.argsort(rows, axis=1, kind="stable")
        nearest, runner_up = ranked[:, 0], (ranked[:, 1] if rows.shape[1] > 1 else 0)
    else:
        # The stable sort's first two ranks, cheaper: argmin is the first of the least keys,
        # and, that one masked, again the first of the least of the rest.
        nearest = np.argmin(rows, axis=1)
        rows[np.arange(len(sizes)), nearest] = np.inf
        runner_up = np.argmin(rows, axis=1)
    first = starts + nearest
    after = np.minimum(starts + runner_up, total - 1)  # a padding's where sizes == 1: unused
    second = np.where(sizes > 1, dist[after], np.inf)
    return source[first], candidate[first], dist[first], second


def components(n_nodes: int, pairs: np.ndarray) -> np.ndarray:
    """Connected components of a graph, numbered by decreasing size (ties:
    by smallest member)."""
    if n_nodes == 0:
        return np.zeros(0, dtype=int)
    # built as CSR, the format connected_components works on (from COO it converts, at a cost
    # like the search's); ranked makes the labels independent of the traversal
    graph = sparse.csr_array((np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])), shape=(n_nodes, n_nodes))
    _, raw = csgraph.connected_components(graph, directed=False)
    return ranked(raw)


def ranked(labels: np.ndarray) -> np.ndarray:
    """Labels renumbered 0.. by decreasing group size (ties: by first member)."""
    uniq, inverse, counts = np.unique(labels, return_inverse=True, return_counts=True)
    first = np.full(len(uniq), len(labels))
    np.minimum.at(first, inverse, np.arange(len(labels)))
    rank = np.empty(len(uniq), dtype=int)
    rank[np.lexsort((first, -counts))] = np.arange(len(uniq))
    return rank[inverse]


def link_families(
    configs: np.ndarray, cells: np.ndarray, grid_shape: tuple[int, int], periodic_phi: bool, link_cm: float
) -> np.ndarray:
    """Family label of each grid solution.

    Parameters
    ----------
    configs : (N, n, 3) float
    cells : (N, 2) int
        (i_k1, i_phi1) of each solution.
    grid_shape : (K, P)
    periodic_phi : bool
        Whether phi1's grid wraps around.
    link_cm : float
        Largest end-point distance, in cm, between linked neighbours.

    Returns
    -------
    labels : (N,) int
        0 .. F-1, numbered by decreasing family size.
    """
    n_nodes = len(configs)
    if n_nodes == 0:
        return np.zeros(0, dtype=int)
    feats = shape_points(configs)
    return components(n_nodes, neighbour_pairs(feats, cells, grid_shape, periodic_phi, link_cm))


def interior_member(cells: np.ndarray, grid_shape: tuple[int, int], periodic_phi: bool) -> int:
    """Index (into ``cells``) of the member farthest from its family's edge.

    The farthest cell from the boundary of the family's region on the grid
    (Euclidean distance transform, in grid steps) is the most robust choice:
    small errors in the pin keep it inside the family.  The transform runs on
    the family's bounding box only, cut open at its widest gap in phi1.

    Parameters
    ----------
    cells : (N, 2) int
        (i_k1, i_phi1) of the family's members.
    grid_shape : (K, P)
    periodic_phi : bool
    """
    K, P = grid_shape
    rows = cells[:, 0] - cells[:, 0].min() + 1
    cols = cells[:, 1].copy()
    wraps = False
    if periodic_phi:
        used = np.unique(cols)
        gaps = np.diff(np.concatenate([used, [used[0] + P]]))
        widest = int(np.argmax(gaps))
        if gaps[widest] > 1:
            start = used[(widest + 1) % len(used)]
            cols = (cols - start) % P  # the family now starts at column 0 without wrapping
        else:
            wraps = True
    cols = cols - cols.min() + 1
    mask = np.zeros((rows.max() + 2, cols.max() + 2), dtype=bool)
    mask[rows, cols] = True
    if wraps:  # the family goes all the way round: tile it so the edge is not a boundary
        inner = mask[:, 1:-1]
        width = inner.shape[1]
        depth = ndimage.distance_transform_edt(np.pad(np.tile(inner, (1, 3)), ((0, 0), (1, 1))))
        depth = depth[:, 1 + width : 1 + 2 * width]
        depth = np.pad(depth, ((0, 0), (1, 1)))
    else:
        depth = ndimage.distance_transform_edt(mask)
    return int(np.argmax(depth[rows, cols]))
