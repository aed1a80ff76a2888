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

from ..core.kinematics import frames_from_config
from .link_kernel import component_labels, neighbour_links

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
    # one compiled pass (link_kernel): the numpy passes it replaces cost 3 ms a circle of the search
    steep_cm = STEEP_FACTOR * link_cm if all_branches else -np.inf
    flat = np.ascontiguousarray(feats.reshape(len(feats), -1), dtype=float)
    cells = np.ascontiguousarray(cells, dtype=np.int64)
    return neighbour_links(flat, cells, grid_shape[0], grid_shape[1], periodic_phi, link_cm, steep_cm, UNIQUE_RATIO)


def components(n_nodes: int, pairs: np.ndarray) -> np.ndarray:
    """Connected components of a graph, numbered by decreasing size (ties:
    by smallest member)."""
    if n_nodes == 0:
        return np.zeros(0, dtype=int)
    return component_labels(n_nodes, np.ascontiguousarray(np.asarray(pairs).reshape(-1, 2), dtype=np.int64))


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
