"""The closed-form (k1, s1) grid: Model-1 solutions at its nodes with no root
finding, the map's members it misses, and the links that join them.

At given (k1, s1), phi1 and section 2 follow in closed form
(:mod:`closedform`): up to four solutions a node.  :class:`K1S1Grid` holds
such a grid's axes and turns its nodes' solutions into configurations; its
users are the grasp search (:func:`s1_families`), a solve's family map
(:func:`complete_through_s1`) and the grid the on-line planner keeps current
(:mod:`background_grid`).  Their sizes are named in :mod:`resolutions`.

Where s1 changes fast with phi1 (seen on one of ten random circles: tens of
cm of s1 per 0.07 rad of phi1) a family is a band in (k1, phi1) thinner than
the adaptive map's grid: it breaks the band into pieces, or, when even its
coarse pass misses the band, loses the family altogether (seen on 16 of 535
screened circles of five example objects: a dense 321 x 720 product grid
and this grid found solutions there, the map none).  Over (k1, s1) the same
family is broad, so a (k1, s1) grid samples it densely.  Its valid solutions
join the map as members (at the map cell nearest to their (k1, phi1)),
linked to each other like the map's (every branch present, nearest shape:
:func:`families.neighbour_pairs`) and to the nearest map member within
:data:`families.LINK_CM`, so that the map's families are the connected
pieces of the union.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from scipy.spatial import cKDTree

from ..core.circle import ObjectCircle
from ..core.kinematics import cross
from ..core.models import GraspModel, on_circle_curvature, on_circle_lengths
from ..core.representation import in_bounds_representation, shapes_once_kappa_range, without_reading
from ..core.robot import Robot
from .closedform import solutions
from .cospherical import PlanarTips, phi_onto_circle, phi_onto_frame
from .families import LINK_CM, components, neighbour_pairs, shape_points
from .k1phi1_grid import GridSolutions
from .resolutions import SOLVE_S1_GRID

#: How :meth:`K1S1Grid.configurations` computes phi3: by the kinematics of
#: sections 1 and 2 (:func:`cospherical.phi_onto_circle`), or from the closed
#: form's own vectors (:func:`tip_axes`: a tenth of the time, equal to
#: rounding).  The grasp search and the family map use the first (their
#: answers were recorded with it), the planner's grid the second.
PHI3_SOURCES = ("kinematics", "tip vectors")

#: The grid's model: Model 1 of a 3-section arm, general situation (the closed form's).
MODEL_1 = GraspModel(1, 3)


def tip_axes(found: dict[str, np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
    """Section 2's tip-frame x- and y-axes ((N, 3) float each) from the
    closed-form solutions' vectors (:func:`closedform.solutions`: section 1's
    tip frame ``t1``, ``x1`` and section 2's ``kappa2`` (>= 0), ``s2``,
    ``phi2``) rather than the kinematics."""
    t1, x1 = found["t1"], found["x1"]
    turn = found["phi2"][:, None]
    y1 = cross(t1, x1)
    x2 = np.cos(turn) * x1 + np.sin(turn) * y1  # section 2's base frame: x2, y2, t1
    y2 = np.cos(turn) * y1 - np.sin(turn) * x1
    bend = (found["kappa2"] * found["s2"])[:, None]
    return np.cos(bend) * x2 + np.sin(bend) * t1, y2  # its tip frame (Ry(-bend)): x_tip, y2


@dataclass(frozen=True)
class K1S1Grid:
    """A (k1, s1) grid of a 3-section arm's Model-1 solutions in closed form.

    Its nodes are the pairs of ``kappa1 x s1``, indexed by row (k1) and
    column (s1); up to four solutions a node (:func:`closedform.solutions`'
    layers: two phi1 roots, two tangent points each).

    Parameters
    ----------
    robot : Robot
    kappa1 : (K,) float
        The grid's k1 values, 1/cm.
    s1 : (S,) float
        Its s1 values, cm (:meth:`over`: over section 1's length range).
    model : GraspModel
        Model 1, general situation: sets section 3's curvature and length.
    """

    robot: Robot
    kappa1: np.ndarray
    s1: np.ndarray
    model: GraspModel = MODEL_1

    @classmethod
    def over(cls, robot: Robot, kappa1: np.ndarray, s1_points: int, model: GraspModel = MODEL_1) -> K1S1Grid:
        """The grid ``kappa1 x`` ``s1_points`` s1 values over section 1's whole length range."""
        return cls(robot, kappa1, np.linspace(*robot.sections[0].length, s1_points), model)

    @property
    def shape(self) -> tuple[int, int]:
        return len(self.kappa1), len(self.s1)

    def all_nodes(self) -> tuple[np.ndarray, np.ndarray]:
        """Row and column indices ((K S,) int each) of every node, k1's index major."""
        return _all_nodes(len(self.kappa1), len(self.s1))

    def solutions(
        self, circle: ObjectCircle, row: np.ndarray, col: np.ndarray, tips: PlanarTips | None = None
    ) -> dict[str, np.ndarray]:
        """Every geometric solution at the nodes (row and column indices, (N,)
        int each): :func:`closedform.solutions`, its ``node`` indexing them;
        ``tips``: the nodes' :class:`cospherical.PlanarTips`, when the caller has them."""
        return solutions(circle, self.kappa1[row], self.s1[col], tips=tips)

    def configurations(
        self,
        circle: ObjectCircle,
        found: dict[str, np.ndarray],
        nodes: tuple[np.ndarray, np.ndarray],
        pick: np.ndarray | None = None,
        phi3_from: str = "kinematics",
        onto_ranges: bool = False,
    ) -> np.ndarray:
        """Solutions at ``nodes`` (what ``found`` of :meth:`solutions` indexes)
        as configurations in their in-bounds reading.

        Parameters
        ----------
        pick : (M,) bool, optional
            Which of ``found`` (all when None).
        phi3_from : str
            One of :data:`PHI3_SOURCES`.
        onto_ranges : bool
            Section 2's curvature and length first set onto their ranges (a
            start, no longer a solution; phi3 from the unset arc's tip).

        Returns
        -------
        (P, 3, 3) float
            For the P picked; NaN rows where a solution has no in-bounds reading
            (section 3 has none: the circle is out of its reach).
        """
        if phi3_from not in PHI3_SOURCES:
            raise ValueError(f"phi3_from must be one of {PHI3_SOURCES}, got {phi3_from!r}")
        row, col = nodes
        if pick is None:
            pick = np.ones(len(found["node"]), dtype=bool)
        node = found["node"][pick]
        kappa3 = on_circle_curvature(self.robot, self.model, circle.radius)
        configs = np.zeros((len(node), 3, 3))
        if len(node) == 0 or kappa3 is None:
            return configs if kappa3 is not None else np.full_like(configs, np.nan)
        configs[:, 0] = np.stack([self.kappa1[row[node]], self.s1[col[node]], found["phi1"][pick]], axis=-1)
        configs[:, 1] = np.stack([found[k][pick] for k in ("kappa2", "s2", "phi2")], axis=-1)
        if onto_ranges:
            second = self.robot.sections[1]
            configs[:, 1, 0] = np.clip(configs[:, 1, 0], *shapes_once_kappa_range(second))
            configs[:, 1, 1] = np.clip(configs[:, 1, 1], *second.length)
        configs[:, 2, :2] = kappa3, on_circle_lengths(self.robot, self.model, circle.radius)[0]
        # phi3 and the in-range reading (row by row) only where a row can have one: most
        # rows of a grid have none whatever their angles (NaN rows)
        read = ~without_reading(configs, self.robot)
        if phi3_from == "kinematics":
            configs[read, 2, 2] = phi_onto_circle(configs[read], circle, kappa3)
        else:
            picked = {k: found[k][pick] for k in ("t1", "x1", "p2", "kappa2", "s2", "phi2")}
            configs[:, 2, 2] = phi_onto_frame(picked["p2"], *tip_axes(picked), circle, kappa3)
        out = np.full_like(configs, np.nan)
        # the flips of the in-range reading turn phi3 with section 2 (representation.flip)
        out[read] = in_bounds_representation(configs[read], self.robot)
        return out


def s1_solutions(
    robot: Robot, circle: ObjectCircle, kappa1: np.ndarray, s1_points: int = SOLVE_S1_GRID[1]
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
    none = (np.zeros((0, 3, 3)), np.zeros(0, int), np.zeros(0, int), np.zeros((0, 2), int))
    if on_circle_curvature(robot, GraspModel(1, robot.n_sections), circle.radius) is None:
        return none
    grid = K1S1Grid.over(robot, kappa1, s1_points)
    ik, js, tips = _grid_nodes(tuple(grid.kappa1.tolist()), tuple(grid.s1.tolist()))
    # listed by (node, branch), as candidates' slots are: the same solutions in the same order
    found = grid.solutions(circle, ik, js, tips)
    node, branch = found["node"], found["layer"]
    if len(node) == 0:
        return none
    configs = grid.configurations(circle, found, (ik, js))
    valid = np.all(np.isfinite(configs), axis=(-2, -1))
    # Links are made with every branch present (valid or not), so that the
    # nearest candidate is a branch's own continuation; then kept between valid ones.
    points = np.stack([found["p1"], found["p2"]], axis=1)
    cells = np.stack([ik[node], js[node]], axis=-1)
    pairs = neighbour_pairs(points, cells, grid.shape, False, LINK_CM, all_branches=True)
    pairs = pairs[valid[pairs[:, 0]] & valid[pairs[:, 1]]]
    index = -np.ones(len(node), dtype=int)
    index[valid] = np.arange(int(valid.sum()))
    return configs[valid], ik[node][valid], branch[valid], index[pairs]


def _all_nodes(rows: int, columns: int) -> tuple[np.ndarray, np.ndarray]:
    """Row and column indices ((rows columns,) int each) of a grid's nodes, the row's index major."""
    return tuple(a.reshape(-1) for a in np.meshgrid(np.arange(rows), np.arange(columns), indexing="ij"))


@lru_cache(maxsize=16)
def _grid_nodes(kappa1: tuple[float, ...], s1: tuple[float, ...]) -> tuple[np.ndarray, np.ndarray, PlanarTips]:
    """:meth:`K1S1Grid.all_nodes` of the grid ``kappa1 x s1`` (1/cm, cm) and its nodes'
    :class:`cospherical.PlanarTips`: the same for every circle the search meets, so computed
    once (read-only; the same floats)."""
    ik, js = _all_nodes(len(kappa1), len(s1))
    tips = PlanarTips.of(np.array(kappa1)[ik], np.array(s1)[js])
    for array in (ik, js, *vars(tips).values()):
        array.setflags(write=False)
    return ik, js, tips


def s1_families(
    robot: Robot, circle: ObjectCircle, grid: tuple[int, int] = SOLVE_S1_GRID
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
    robot: Robot, circle: ObjectCircle, sol: GridSolutions, grid: tuple[int, int] = SOLVE_S1_GRID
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
