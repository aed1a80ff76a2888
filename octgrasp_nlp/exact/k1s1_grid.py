"""The (k1, s1) grid: the map's members it misses, and the links that join them.

Where s1 changes fast with phi1 (seen on one of ten random circles: tens of
cm of s1 per 0.07 rad of phi1) a family is a band in (k1, phi1) thinner than
the adaptive map's grid: it breaks the band into pieces, or, when even its
coarse pass misses the band, loses the family altogether (seen on 16 of 535
screened circles of five example objects: a dense 321 x 720 product grid
and this grid found solutions there, the map none).  Over (k1, s1) the same
family is broad, and phi1 follows in closed form (:mod:`closedform`), so a
(k1, s1) grid samples it densely with no root finding.  Its valid solutions
join the map as members (at the map cell nearest to their (k1, phi1)),
linked to each other like the map's (every branch present, nearest shape:
:func:`families.neighbour_pairs`) and to the nearest map member within
:data:`families.LINK_CM`, so that the map's families are the connected
pieces of the union.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree

from ..core.circle import ObjectCircle
from ..core.models import GraspModel, on_circle_curvature, on_circle_lengths
from ..core.representation import in_bounds_representation, shapes_once_kappa_range
from ..core.robot import Robot
from .closedform import solutions
from .cospherical import phi_onto_circle
from .families import LINK_CM, components, neighbour_pairs, shape_points
from .k1phi1_grid import GridSolutions

#: k1 values of the (k1, s1) grid at most (every so many of the map's own) and s1 values.
K1_POINTS = 81
S1_POINTS = 57


def s1_solutions(
    robot: Robot, circle: ObjectCircle, kappa1: np.ndarray, s1_points: int = S1_POINTS
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Every in-bounds closed-form solution on the grid ``kappa1 x`` s1's range.

    Parameters
    ----------
    kappa1 : (K,) float
        1/cm.

    Returns
    -------
    configs : (M, 3, 3) float
        In representations inside the bounds.
    k_index : (M,) int
        Index into ``kappa1`` of each solution.
    branch : (M,) int
        Which phi1 root and tangent point (0-3).
    pairs : (L, 2) int
        Links between them (neighbours on the grid, one branch each).
    """
    kappa3 = on_circle_curvature(robot, GraspModel(1, robot.n_sections), circle.radius)
    none = (np.zeros((0, 3, 3)), np.zeros(0, int), np.zeros(0, int), np.zeros((0, 2), int))
    if kappa3 is None:
        return none
    sg = np.linspace(*robot.sections[0].length, s1_points)
    ik, js = (a.reshape(-1) for a in np.meshgrid(np.arange(len(kappa1)), np.arange(s1_points), indexing="ij"))
    # listed by (node, branch), as candidates' slots are: the same solutions in the same order
    found = solutions(circle, kappa1[ik], sg[js])
    node, branch = found["node"], found["layer"]
    if len(node) == 0:
        return none
    configs = np.zeros((len(node), 3, 3))
    configs[:, 0] = np.stack([kappa1[ik[node]], sg[js[node]], found["phi1"]], axis=-1)
    configs[:, 1] = np.stack([found[k] for k in ("kappa2", "s2", "phi2")], axis=-1)
    configs[:, 2, :2] = [kappa3, on_circle_lengths(robot, GraspModel(1, 3), circle.radius)[0]]
    configs[:, 2, 2] = phi_onto_circle(configs, circle, kappa3)
    configs = in_bounds_representation(configs, robot)
    valid = np.all(np.isfinite(configs), axis=(-2, -1))
    # Links are made with every branch present (valid or not), so that the
    # nearest candidate is a branch's own continuation; then kept between valid ones.
    points = np.stack([found["p1"], found["p2"]], axis=1)
    cells = np.stack([ik[node], js[node]], axis=-1)
    pairs = neighbour_pairs(points, cells, (len(kappa1), s1_points), False, LINK_CM, all_branches=True)
    pairs = pairs[valid[pairs[:, 0]] & valid[pairs[:, 1]]]
    index = -np.ones(len(node), dtype=int)
    index[valid] = np.arange(int(valid.sum()))
    return configs[valid], ik[node][valid], branch[valid], index[pairs]


def s1_families(
    robot: Robot, circle: ObjectCircle, grid: tuple[int, int] = (K1_POINTS, S1_POINTS)
) -> tuple[np.ndarray, np.ndarray]:
    """The (k1, s1) grid's solutions over section 1's whole curvature range
    (each shape once) and their families, with no (k1, phi1) map.

    Parameters
    ----------
    grid : (int, int)
        k1 and s1 values.

    Returns
    -------
    configs : (M, 3, 3) float
    labels : (M,) int
        Families, 0 = largest (connected pieces of the grid's links).
    """
    kappa1 = np.linspace(*shapes_once_kappa_range(robot.sections[0]), grid[0])
    configs, _, _, pairs = s1_solutions(robot, circle, kappa1, grid[1])
    return configs, components(len(configs), pairs)


def _map_cells(sol: GridSolutions, k_index: np.ndarray, phi1: np.ndarray) -> np.ndarray:
    """(M, 2) int: the map cells nearest to solutions at k1 nodes ``k_index`` with these phi1."""
    grid = sol.phi1_grid
    if sol.periodic:
        step = 2 * np.pi / len(grid)
        column = np.round((phi1 - grid[0]) / step).astype(int) % len(grid)
    else:
        column = np.clip(np.round(np.interp(phi1, grid, np.arange(len(grid)))).astype(int), 0, len(grid) - 1)
    return np.stack([k_index, column], axis=-1)


def complete_through_s1(
    robot: Robot, circle: ObjectCircle, sol: GridSolutions, grid: tuple[int, int] = (K1_POINTS, S1_POINTS)
) -> GridSolutions:
    """The map with the (k1, s1) grid's solutions added as members and linked
    (see the module docstring).

    Parameters
    ----------
    sol : GridSolutions
        An adaptive map (with its links) of a 3-section arm's Model 1.
    grid : (int, int)
        k1 values at most (every so many of the map's own) and s1 values of the (k1, s1) grid.

    Returns
    -------
    GridSolutions
        The map's nodes first, then the added ones; links of both and between them.
    """
    step = max(1, (len(sol.kappa1_grid) - 1) // max(grid[0] - 1, 1))
    k_nodes = np.arange(0, len(sol.kappa1_grid), step)
    configs, k_index, branch, pairs = s1_solutions(robot, circle, sol.kappa1_grid[k_nodes], grid[1])
    if len(configs) == 0:
        return sol
    n_map = len(sol.configs)
    links = [np.asarray(sol.links if sol.links is not None else np.zeros((0, 2), int)), n_map + pairs]
    if n_map:
        map_points = shape_points(sol.configs).reshape(n_map, -1)
        new_points = shape_points(configs).reshape(len(configs), -1)
        # the largest point distance is at most the stacked points' distance: a
        # generous first cut (within twice the link), then the exact test
        dist, nearest = cKDTree(map_points).query(new_points, distance_upper_bound=2 * LINK_CM)
        hit = np.nonzero(np.isfinite(dist))[0]
        diff = (map_points[nearest[hit]] - new_points[hit]).reshape(len(hit), -1, 3)
        gap = np.max(np.linalg.norm(diff, axis=-1), axis=-1)
        close = hit[gap <= LINK_CM]
        links.append(np.stack([nearest[close], n_map + close], axis=-1))
    # a phi1 from the closed form is an angle of the map's representation once written in bounds
    cells = _map_cells(sol, k_nodes[k_index], configs[:, 0, 2])
    return GridSolutions(
        np.concatenate([sol.configs, configs]),
        np.concatenate([sol.cell, cells]),
        np.concatenate([sol.branch, branch]),
        sol.kappa1_grid,
        sol.phi1_grid,
        sol.periodic,
        np.concatenate(links),
    )
