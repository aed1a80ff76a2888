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
from scipy import ndimage

from .kinematics import frames_from_config


class _UnionFind:
    def __init__(self, size: int) -> None:
        self.parent = np.arange(size)

    def find(self, a: int) -> int:
        root = a
        while self.parent[root] != root:
            root = self.parent[root]
        while self.parent[a] != root:
            self.parent[a], a = root, self.parent[a]
        return root

    def union(self, a: int, b: int) -> None:
        ra, rb = self.find(a), self.find(b)
        if ra != rb:
            self.parent[max(ra, rb)] = min(ra, rb)


def shape_features(configs: np.ndarray, skip: tuple[int, ...] = ()) -> np.ndarray:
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
    (N, 3 m) float, cm
        m = n - len(skip) points per shape.
    """
    points = frames_from_config(configs).points
    keep = [i for i in range(1, points.shape[-2]) if i not in skip]
    return points[:, keep].reshape(len(configs), len(keep) * 3)


def link_families(configs: np.ndarray, cells: np.ndarray, grid_shape: tuple[int, int], periodic_phi: bool,
                  link_cm: float) -> np.ndarray:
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
    feats = shape_features(configs).reshape(n_nodes, -1, 3)
    K, P = grid_shape
    flat = cells[:, 0] * P + cells[:, 1]
    order = np.argsort(flat, kind="stable")
    sorted_flat = flat[order]
    uf = _UnionFind(n_nodes)
    for di, dj in ((1, 0), (0, 1), (1, 1), (1, -1)):
        ni, nj = cells[:, 0] + di, cells[:, 1] + dj
        if periodic_phi:
            nj = nj % P
        ok = (ni < K) & (nj >= 0) & (nj < P)
        target = ni * P + nj
        lo = np.searchsorted(sorted_flat, target, side="left")
        hi = np.searchsorted(sorted_flat, target, side="right")
        for a in np.nonzero(ok & (hi > lo))[0]:
            others = order[lo[a]:hi[a]]
            dist = np.max(np.linalg.norm(feats[others] - feats[a], axis=-1), axis=-1)
            best = int(np.argmin(dist))
            if dist[best] <= link_cm:
                uf.union(int(a), int(others[best]))
    roots = np.array([uf.find(i) for i in range(n_nodes)])
    uniq, inverse, counts = np.unique(roots, return_inverse=True, return_counts=True)
    rank = np.empty(len(uniq), dtype=int)
    rank[np.lexsort((uniq, -counts))] = np.arange(len(uniq))
    return rank[inverse]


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
        depth = depth[:, 1 + width:1 + 2 * width]
        depth = np.pad(depth, ((0, 0), (1, 1)))
    else:
        depth = ndimage.distance_transform_edt(mask)
    return int(np.argmax(depth[rows, cols]))
