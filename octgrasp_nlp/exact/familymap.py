"""The family map: Model-1 solutions over (k1, phi1) and their families.

A *family* (the paper's neighbourhood, its Fig. 10) is a connected piece of
the two-parameter solution set.  :func:`family_map` builds the map a problem
needs (the adaptive map of :mod:`adaptivemap`, a product grid, or the roots
at a pin), labels its families (links, components, and the (k1, s1) grid of
:mod:`s1grid`), and returns a :class:`FamilyMap` that the solver, the
comparison and the results script share: representatives to seed or report,
and the family a configuration found elsewhere belongs to.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from ..core.circle import ObjectCircle
from ..core.robot import Robot
from ..core.stats import Stats
from ..runtime.deadline import NEVER, Deadline
from .families import LINK_CM, components, interior_member, link_families, nearest_shape, shape_points
from .k1phi1_grid import GridSolutions, default_grid, product_map
from .k1s1_grid import complete_through_s1
from .map_refinement import adaptive_map
from .resolutions import PIN_S1_SAMPLES, PINNED_GRID, S1_SAMPLES, SOLVE_RESOLUTION


@dataclass(eq=False)
class MapStats(Stats):
    """A family map's counts: its solutions (nodes) and families."""

    map_solutions: int
    map_families: int


@dataclass(frozen=True)
class FamilyMap:
    """Solutions on a (k1, phi1) grid with their family labels.

    Attributes
    ----------
    nodes : GridSolutions
    labels : (N,) int
        Family of each node, 0 = largest; at a single pin every root is its
        own family.
    finished : bool
        False when a deadline stopped a product grid before its last k1 row.
    """

    nodes: GridSolutions
    labels: np.ndarray
    finished: bool = True

    @property
    def n_families(self) -> int:
        return int(self.labels.max()) + 1 if len(self.labels) else 0

    @property
    def family_method(self) -> str:
        """``"pin"`` (every root at one pin its own family) or ``"map"``."""
        return "pin" if self.nodes.single_pin else "map"

    def stats(self) -> MapStats:
        """Counts for a result's ``stats``."""
        return MapStats(int(len(self.nodes.configs)), self.n_families)

    def representatives(self, per_family: int) -> list[tuple[int, int]]:
        """(node index, family) pairs: at a single pin every root; otherwise
        each family's most interior member first (largest distance to the
        family's edge on the grid), then up to ``per_family - 1`` more members
        spread over the family."""
        if self.nodes.single_pin:
            return [(i, int(self.labels[i])) for i in range(len(self.labels))]
        sol, seeds = self.nodes, []
        for fam in range(self.n_families):
            members = np.nonzero(self.labels == fam)[0]
            first = members[interior_member(sol.cell[members], sol.grid_shape, sol.periodic)]
            seeds.append((int(first), fam))
            if per_family > 1 and len(members) > 1:
                for extra in np.linspace(0, len(members) - 1, min(per_family - 1, len(members))).astype(int):
                    if members[extra] != first:
                        seeds.append((int(members[extra]), fam))
        return seeds

    def family_of(self, config: np.ndarray) -> int | None:
        """The family of the map node nearest in shape to ``config`` ((n, 3)),
        if it is within :data:`families.LINK_CM`; None otherwise (a family the
        map does not hold)."""
        config = np.asarray(config, dtype=float)
        if not np.all(np.isfinite(config)):
            return None
        nearest = nearest_shape(self._points, shape_points(config[None])[0], LINK_CM)
        return None if nearest is None else int(self.labels[nearest])

    @cached_property
    def _points(self) -> np.ndarray:
        """(N, 2, 3) float: the nodes' section end points, computed once."""
        return shape_points(self.nodes.configs)


def family_map(
    robot: Robot,
    circle: ObjectCircle,
    pins: dict[int, float] | None = None,
    grid: tuple[int, int] | None = None,
    resolution: tuple[tuple[int, int], int, tuple[int, int]] = SOLVE_RESOLUTION,
    complete: bool = True,
    deadline: Deadline = NEVER,
) -> FamilyMap:
    """The family map of a Model-1 problem of a 3-section arm.

    Without pins, :func:`adaptivemap.adaptive_map` (a fine grid where
    solutions are near), or with ``grid`` given the full product grid of that
    size.  At a single pin (k1 and phi1 both pinned) every root is its own
    family; with one of them pinned, the other runs over a fine 1-D grid.

    Parameters
    ----------
    pins : dict, optional
        Flat variable index to value; only 0 (k1) and 2 (phi1) are used.
    grid : (int, int), optional
        (k1, phi1) points of a product grid.
    resolution : ((int, int), int, (int, int))
        The adaptive map's coarse grid and refinement (:func:`adaptivemap.adaptive_map`)
        and the (k1, s1) grid's size (:func:`s1grid.complete_through_s1`).
    complete : bool
        Add the (k1, s1) grid's solutions and links (:mod:`s1grid`): members
        the (k1, phi1) grid misses where s1 changes fast with phi1, and the
        links that join the pieces it breaks such families into.
    deadline : Deadline, optional
        After it a product grid stops between
        blocks of k1 rows (``finished`` is then False); the adaptive map, a
        few vectorised passes (under a second on the problems here), runs whole.
    """
    pins = {i: v for i, v in (pins or {}).items() if i in (0, 2)}
    periodic = robot.sections[0].full_turn
    if pins:
        kg, pg = default_grid(robot, *(grid or PINNED_GRID), shapes_once=2 not in pins)
        axes = (np.array([pins[0]]) if 0 in pins else kg, np.array([pins[2]]) if 2 in pins else pg)
        single = len(axes[0]) * len(axes[1]) == 1
        samples = PIN_S1_SAMPLES if single else S1_SAMPLES
        sol = product_map(robot, circle, axes, samples, periodic and 2 not in pins, deadline)
        if single:
            return FamilyMap(sol, np.arange(len(sol.configs)))
    elif grid is not None:
        axes = default_grid(robot, *grid)
        sol = product_map(robot, circle, axes, periodic=periodic, deadline=deadline)
    else:
        sol = adaptive_map(robot, circle, coarse=resolution[0], refine=resolution[1])
        axes = (sol.kappa1_grid, sol.phi1_grid)
    if sol.links is not None:
        sol = complete_through_s1(robot, circle, sol, resolution[2]) if complete else sol
        labels = components(len(sol.configs), sol.links if sol.links is not None else np.zeros((0, 2), int))
    else:
        labels = link_families(sol.configs, sol.cell, sol.grid_shape, sol.periodic, LINK_CM)
    return FamilyMap(sol, labels, len(sol.kappa1_grid) == len(axes[0]))
