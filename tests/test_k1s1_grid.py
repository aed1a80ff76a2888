"""The closed-form (k1, s1) grid (:mod:`exact.k1s1_grid`)."""

import numpy as np

from helpers import table1_problem
from octgrasp_nlp.core.representation import shapes_once_kappa_range
from octgrasp_nlp.exact.k1s1_grid import K1S1Grid, s1_solutions


def test_s1_solutions_with_the_grids_tips_computed_once_are_the_fresh_ones():
    """s1_solutions reads the grid's nodes and section-1 tips from a cache (the same for
    every circle): its configurations are, to the bit, those of the grid solved from scratch,
    circle after circle (the cache hit after the first)."""
    for row in (1, 2, 3):
        problem = table1_problem(row)
        robot, circle = problem.robot, problem.circle
        kappa1 = np.linspace(*shapes_once_kappa_range(robot.sections[0]), 41)
        grid = K1S1Grid.over(robot, kappa1, 29)
        nodes = grid.all_nodes()
        fresh = grid.configurations(circle, grid.solutions(circle, *nodes), nodes)
        fresh = fresh[np.all(np.isfinite(fresh), axis=(-2, -1))]
        for _ in range(2):
            configs = s1_solutions(robot, circle, kappa1, 29)[0]
            assert len(configs) > 0 and configs.shape == fresh.shape
            assert configs.tobytes() == fresh.tobytes()
