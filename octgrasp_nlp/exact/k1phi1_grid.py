"""Model-1 solutions on a (k1, phi1) grid: the nodes of the family map.

The paper's Algorithm 1 takes k1 and phi1 as inputs; the co-spherical
reduction (:mod:`cospherical`) gives every solution at such a pin, so a grid
of pins samples the whole two-parameter solution set.  This module holds the
grid's type, its axes, and the plain product grid; the adaptive grid is
:mod:`adaptivemap`, the families over it :mod:`familymap`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..core.circle import ObjectCircle
from ..core.representation import shapes_once_kappa_range
from ..core.robot import Robot
from ..runtime.deadline import NEVER, Deadline
from .cospherical import solve_pins
from .resolutions import PRODUCT_GRID, S1_SAMPLES

#: Pins solved in one vectorised block of k1 rows (the time limit is checked between blocks).
_PINS_PER_BLOCK = 20_000


@dataclass(frozen=True)
class GridSolutions:
    """Model-1 configurations found at (k1, phi1) nodes of a grid.

    Attributes
    ----------
    configs : (N, n, 3) float
        Configurations, each written in a representation inside the bounds.
    cell : (N, 2) int
        Grid indices (i_k1, i_phi1) of each configuration's pin.
    branch : (N,) int
        0 or 1: which tangent point of C ends section 2.
    kappa1_grid : (K,) float
    phi1_grid : (P,) float
        The grid's axes; phi1 is periodic when ``periodic`` (its last point is
        not -pi + 2 pi).  Only some nodes may have been evaluated
        (:func:`adaptivemap.adaptive_map`).
    periodic : bool
    links : (L, 2) int or None
        Links between solutions of one branch at neighbouring nodes, made
        while every geometric solution (valid or not) was present, so that
        the nearest candidate is the same branch; None when not computed.
    """

    configs: np.ndarray
    cell: np.ndarray
    branch: np.ndarray
    kappa1_grid: np.ndarray
    phi1_grid: np.ndarray
    periodic: bool = True
    links: np.ndarray | None = None

    @property
    def grid_shape(self) -> tuple[int, int]:
        return len(self.kappa1_grid), len(self.phi1_grid)

    @property
    def single_pin(self) -> bool:
        """Whether the grid is one (k1, phi1) pin."""
        return len(self.kappa1_grid) * len(self.phi1_grid) == 1

    @staticmethod
    def empty(kappa1: np.ndarray, phi1: np.ndarray, periodic: bool, n_sections: int = 3) -> GridSolutions:
        """No solution on the grid ``kappa1 x phi1`` (links computed: none)."""
        return GridSolutions(
            np.zeros((0, n_sections, 3)),
            np.zeros((0, 2), int),
            np.zeros(0, int),
            kappa1,
            phi1,
            periodic,
            np.zeros((0, 2), int),
        )


def default_grid(
    robot: Robot, k1_points: int = PRODUCT_GRID[0], phi1_points: int = PRODUCT_GRID[1], shapes_once: bool = True
) -> tuple[np.ndarray, np.ndarray]:
    """A (k1, phi1) grid that includes k1's bounds (thin families sit at k1's
    upper bound: one of Table I row 2's spans only k1 in [0.0225, 0.0228]) and
    is periodic in phi1.

    With ``shapes_once``, k1 covers :func:`representation.shapes_once_kappa_range`
    (every section-1 shape once); without, k1's whole range (for a pinned
    phi1, whose value fixes the representation).

    Returns
    -------
    kappa1 : (k1_points,) float, 1/cm
    phi1 : (phi1_points,) float, rad
    """
    k_lo, k_hi = shapes_once_kappa_range(robot.sections[0]) if shapes_once else robot.sections[0].kappa
    p_lo, p_hi = robot.sections[0].phi
    kappa1 = np.linspace(k_lo, k_hi, k1_points)
    if robot.sections[0].full_turn:
        phi1 = -math.pi + 2 * math.pi * np.arange(phi1_points) / phi1_points
    else:
        phi1 = np.linspace(p_lo, p_hi, phi1_points)
    return kappa1, phi1


def product_map(
    robot: Robot,
    circle: ObjectCircle,
    axes: tuple[np.ndarray, np.ndarray],
    s1_samples: int = S1_SAMPLES,
    periodic: bool = True,
    deadline: Deadline = NEVER,
) -> GridSolutions:
    """Every in-bounds solution at every node of the product grid ``kappa1 x phi1``.

    Parameters
    ----------
    axes : ((K,) float, (P,) float)
        The grid's k1 and phi1 values.
    s1_samples : int
        Samples of F over s1's range per pin (:func:`cospherical.solve_pins`).
    periodic : bool
        Whether ``phi1`` wraps around (for the family links).
    deadline : Deadline, optional
        After it no further block of k1 rows starts (with a limit the rows are solved
        in blocks, without one at once); the grid returned then ends with the last row
        solved (its ``kappa1_grid`` is shorter than ``axes[0]``).
    """
    kappa1, phi1 = (np.asarray(a, dtype=float).reshape(-1) for a in axes)
    rows = max(1, _PINS_PER_BLOCK // max(1, len(phi1))) if deadline.limited else len(kappa1)
    found: list[tuple[np.ndarray, np.ndarray, np.ndarray]] = []
    done = 0
    while done < len(kappa1) and (not found or not deadline.expired()):
        grid_k, grid_p = np.meshgrid(
            np.arange(done, min(done + rows, len(kappa1))), np.arange(len(phi1)), indexing="ij"
        )
        ik, ip = grid_k.reshape(-1), grid_p.reshape(-1)
        configs, pin, branch = solve_pins(robot, circle, kappa1[ik], phi1[ip], s1_samples)
        found.append((configs, np.stack([ik[pin], ip[pin]], axis=-1).reshape(-1, 2), branch))
        done = min(done + rows, len(kappa1))
    if not found:
        return GridSolutions.empty(kappa1[:0], phi1, periodic, robot.n_sections)
    configs, cells, branch = (np.concatenate(part) for part in zip(*found))
    return GridSolutions(configs, cells, branch, kappa1[:done], phi1, periodic)
