"""The closed-form (k1, s1) grid (:mod:`exact.k1s1_grid`)."""

import numpy as np

from helpers import table1_problem
from octgrasp_nlp.core.representation import in_bounds_representation, shapes_once_kappa_range, without_reading
from octgrasp_nlp.exact import k1s1_grid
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


def test_phi3_left_unset_where_no_reading_exists_changes_no_configuration(monkeypatch):
    """configurations computes phi3 and the in-range reading only for rows with a possible
    one (representation.without_reading): the configurations are, to the bit, those with
    both computed for every row."""
    problem = table1_problem(1)
    robot, circle = problem.robot, problem.circle
    kappa1 = np.linspace(*shapes_once_kappa_range(robot.sections[0]), 41)
    grid = K1S1Grid.over(robot, kappa1, 29)
    nodes = grid.all_nodes()
    found = grid.solutions(circle, *nodes)
    skipping = grid.configurations(circle, found, nodes)
    monkeypatch.setattr(k1s1_grid, "without_reading", lambda configs, robot: np.zeros(len(configs), dtype=bool))
    every = grid.configurations(circle, found, nodes)
    assert skipping.tobytes() == every.tobytes() and np.isfinite(every).all(axis=(1, 2)).sum() > 0


def test_rows_without_reading_are_nan_whatever_their_angles():
    """without_reading's rows come out of in_bounds_representation as NaN for any angles;
    the others, on an arm whose angles range over a full turn, are read."""
    robot = table1_problem(1).robot
    rng = np.random.default_rng(5)
    lo, hi = robot.lower, robot.upper
    configs = rng.uniform(lo - 0.3 * (hi - lo), hi + 0.3 * (hi - lo), size=(400,) + lo.shape)
    flagged = without_reading(configs, robot)
    assert 0 < flagged.sum() < len(configs)
    for _ in range(5):
        configs[..., 2] = rng.uniform(-4.0, 4.0, size=configs.shape[:-1])
        assert np.isnan(in_bounds_representation(configs, robot)[flagged]).all()
    configs[..., 2] = 0.0  # the arm's angles range over a full turn: every other row reads
    assert np.all(lo[:, 2] <= -np.pi + 1e-9) and np.all(hi[:, 2] >= np.pi - 1e-9)
    assert np.isfinite(in_bounds_representation(configs, robot)[~flagged]).all()
