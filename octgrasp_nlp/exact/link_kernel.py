"""The compiled loops behind :func:`families.neighbour_pairs` (each solution's nearest and
second-nearest candidate at a neighbouring grid node) and :func:`families.components`.

The grasp search links the closed-form grid's solutions of every circle it meets (some
2,000 a circle, up to four candidates each in four directions).  As numpy array passes that
cost 3 ms a circle, most of it in the passes' own overhead on short arrays; one compiled
loop over the candidates takes a few hundred microseconds and gives the same floats (the
same operations in the same order: squares summed x, z, then y; their largest; its square
root), so the same links.  numba compiles it on first use and caches it on disk
(:mod:`..core.jit`: later processes load it).
"""

from __future__ import annotations

import numpy as np

from ..core.jit import compiled


@compiled
def nearest_two(
    flat: np.ndarray, order: np.ndarray, lo: np.ndarray, counts: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """For each solution with candidates (``counts[i]`` of them, at ``order[lo[i]:lo[i] +
    counts[i]]``), its nearest candidate and the distances to the nearest and the second
    nearest (inf if none), by source.

    Parameters
    ----------
    flat : (N, 3 m) float
        Each solution's m shape points, cm, flattened (x, y, z of each point in turn).
    order : (N,) int
        The solutions sorted by node.
    lo, counts : (N,) int
        Where each solution's candidates start in ``order``, and how many there are.

    Returns
    -------
    source, nearest : (S,) int
        The S solutions with a candidate, and the nearest candidate of each.
    first, second : (S,) float
        Their distances (the largest distance of corresponding points), cm.

    Notes
    -----
    The nearest is the first of the least distances in ``order``, the second nearest the
    first of the least among the rest, where distances compare as the numpy passes this
    replaced ranked them: by the key ``source + distance / (2 max + 1)``, ``max`` over every finite
    distance of the call (keys of near-equal distances can round to one value: then the
    first wins).  A NaN distance (a shape point NaN) ranks after every other, as in a
    stable sort.
    """
    dist = _candidate_distances(flat, order, lo, counts)
    scale = 2.0 * _finite_max(dist) + 1.0
    n = len(flat)
    sources = np.count_nonzero(counts)
    source = np.empty(sources, dtype=np.int64)
    nearest = np.empty(sources, dtype=np.int64)
    first = np.empty(sources)
    second = np.empty(sources)
    k = 0
    s = 0
    for i in range(n):
        size = counts[i]
        if size == 0:
            continue
        best, best_key = 0, _key(i, dist[k], scale)  # the first of the least keys
        for w in range(1, size):
            key = _key(i, dist[k + w], scale)
            if key < best_key:
                best, best_key = w, key
        runner = 1 if best == 0 else 0  # the first of the least of the rest
        runner_key = _key(i, dist[k + runner], scale) if size > 1 else np.inf
        for w in range(runner + 1, size):
            key = _key(i, dist[k + w], scale)
            if w != best and key < runner_key:
                runner, runner_key = w, key
        source[s] = i
        nearest[s] = order[lo[i] + best]
        first[s] = dist[k + best]
        second[s] = dist[k + runner] if size > 1 else np.inf
        k += size
        s += 1
    return source, nearest, first, second


@compiled
def _key(source: int, distance: float, scale: float) -> float:
    """The rank of a candidate of ``source`` at ``distance``: numpy's sort key, a NaN's after
    every other (as inf is, and the first of equal keys wins)."""
    return np.inf if distance != distance else source + distance / scale


@compiled
def neighbour_links(
    flat: np.ndarray,
    cells: np.ndarray,
    rows: int,
    columns: int,
    periodic: bool,
    link_cm: float,
    steep_cm: float,
    unique_ratio: float,
) -> np.ndarray:
    """:func:`families.neighbour_pairs` in one compiled pass (see there; its arguments).

    Parameters
    ----------
    flat : (N, 3 m) float
        The shape points, cm, flattened.
    cells : (N, 2) int
    rows, columns : int
        The grid's shape.
    periodic : bool
        Whether the columns wrap around.
    link_cm : float
        Links at most this long are made.
    steep_cm, unique_ratio : float
        Longer links, up to ``steep_cm``, are made when at most ``unique_ratio`` of the
        distance to the second nearest (``steep_cm = -inf``: no longer links).

    Returns
    -------
    (L, 2) int
        The links, direction by direction ((1, 0), (0, 1), (1, 1), (1, -1)), by source.
    """
    n = len(flat)
    order, start, count = _by_node(cells, rows * columns, columns)
    pairs = np.empty((4 * n, 2), dtype=np.int64)
    made = 0
    lo = np.empty(n, dtype=np.int64)
    counts = np.empty(n, dtype=np.int64)
    for di, dj in ((1, 0), (0, 1), (1, 1), (1, -1)):
        for i in range(n):
            ni, nj = cells[i, 0] + di, cells[i, 1] + dj
            if periodic:
                nj = nj % columns
            if ni < rows and 0 <= nj < columns:
                lo[i], counts[i] = start[ni * columns + nj], count[ni * columns + nj]
            else:
                lo[i], counts[i] = start[0], 0
        source, nearest, first, second = nearest_two(flat, order, lo, counts)
        for s in range(len(source)):
            d1 = first[s]
            if d1 <= link_cm or (d1 <= steep_cm and d1 <= unique_ratio * second[s]):
                pairs[made, 0], pairs[made, 1] = source[s], nearest[s]
                made += 1
    return pairs[:made].copy()


@compiled
def component_labels(n_nodes: int, pairs: np.ndarray) -> np.ndarray:
    """The connected pieces of a graph, numbered 0.. by decreasing size, ties by their first
    member (:func:`families.components`).

    Parameters
    ----------
    n_nodes : int
    pairs : (L, 2) int
        Its edges.

    Returns
    -------
    (n_nodes,) int
    """
    parent = np.arange(n_nodes)
    for e in range(len(pairs)):
        a, b = _root(parent, pairs[e, 0]), _root(parent, pairs[e, 1])
        if a != b:
            parent[max(a, b)] = min(a, b)
    group = -np.ones(n_nodes, dtype=np.int64)  # of each root: numbered by first member
    size = np.zeros(n_nodes, dtype=np.int64)
    member_group = np.empty(n_nodes, dtype=np.int64)
    groups = 0
    for i in range(n_nodes):
        r = _root(parent, i)
        if group[r] < 0:
            group[r] = groups
            groups += 1
        member_group[i] = group[r]
        size[group[r]] += 1
    # rank by decreasing size, ties by first member (group order): a stable counting sort
    at_size = np.zeros(n_nodes + 2, dtype=np.int64)  # the first rank of each size
    for g in range(groups):
        at_size[size[g]] += 1
    placed = 0
    for sized in range(n_nodes + 1, -1, -1):
        placed, at_size[sized] = placed + at_size[sized], placed
    labels = np.empty(n_nodes, dtype=np.int64)
    rank = np.empty(groups, dtype=np.int64)
    for g in range(groups):
        rank[g] = at_size[size[g]]
        at_size[size[g]] += 1
    for i in range(n_nodes):
        labels[i] = rank[member_group[i]]
    return labels


@compiled
def _root(parent: np.ndarray, node: int) -> int:
    """The root of ``node`` in the union-find ``parent``, halving the path on the way."""
    while parent[node] != node:
        parent[node] = parent[parent[node]]
        node = parent[node]
    return node


@compiled
def _candidate_distances(flat: np.ndarray, order: np.ndarray, lo: np.ndarray, counts: np.ndarray) -> np.ndarray:
    """The distances of :func:`nearest_two`'s candidates, cm ((sum(counts),) float, by source):
    the largest distance of corresponding points, each point's squares summed as np.einsum
    sums three (x, z, then y); NaN where a point is."""
    width = flat.shape[1]
    total = 0
    for i in range(len(counts)):
        total += counts[i]
    dist = np.empty(total)
    k = 0
    for i in range(len(flat)):
        for w in range(counts[i]):
            c = order[lo[i] + w]
            largest = np.nan
            for p in range(0, width, 3):
                dx = flat[c, p] - flat[i, p]
                dy = flat[c, p + 1] - flat[i, p + 1]
                dz = flat[c, p + 2] - flat[i, p + 2]
                square = (dx * dx + dz * dz) + dy * dy
                if p == 0 or (largest == largest and (square != square or square > largest)):
                    largest = square  # as np.maximum: a NaN stays
            dist[k] = np.sqrt(largest)
            k += 1
    return dist


@compiled
def _finite_max(values: np.ndarray) -> float:
    """The largest finite value (-inf if none)."""
    largest = -np.inf
    for value in values:
        if np.isfinite(value) and value > largest:
            largest = value
    return largest


@compiled
def _by_node(cells: np.ndarray, nodes: int, columns: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The solutions ((N, 2) int cells) sorted by node, stably (a counting sort: np.argsort's
    would cost seconds to compile), where each node's start in that order, and their counts."""
    count = np.zeros(nodes, dtype=np.int64)
    for i in range(len(cells)):
        count[cells[i, 0] * columns + cells[i, 1]] += 1
    start = np.empty(nodes, dtype=np.int64)
    total = 0
    for c in range(nodes):
        start[c] = total
        total += count[c]
    order, filled = np.empty(len(cells), dtype=np.int64), start.copy()
    for i in range(len(cells)):
        c = cells[i, 0] * columns + cells[i, 1]
        order[filled[c]] = i
        filled[c] += 1
    return order, start, count
