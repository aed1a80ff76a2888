"""Full enumeration of Table I rows 1 and 2, and the pin property."""

import numpy as np
import pytest

from helpers import table1_problem
from octgrasp_nlp import ObjectCircle, check_configuration, frames_from_config, solve
from octgrasp_nlp.core.kinematics import circle_from_section
from octgrasp_nlp.core.models import GraspModel
from octgrasp_nlp.core.problem import random_problem
from octgrasp_nlp.core.robot import octarm
from octgrasp_nlp.exact.closedform import first_solution, solutions


@pytest.mark.parametrize("row", [1, 2])
@pytest.mark.parametrize("objective", ["feasible", "max-wrap", "min-s1"])
def test_full_enumeration_finds_families(row, objective):
    problem = table1_problem(row)
    result = solve(problem, objective=objective)
    assert result.status == "ok"
    assert result.families >= 2
    for sol in result.solutions:
        check = check_configuration(sol.config, problem.robot, problem.model, problem.circle)
        assert check.residual < 1e-6
        assert problem.robot.contains(sol.config)
        # section 3's circle is the object circle
        circle = circle_from_section(sol.config, 2)
        np.testing.assert_allclose(circle.center, problem.circle.center, atol=1e-6)
        assert abs(abs(circle.normal @ problem.circle.normal) - 1) < 1e-9


def test_objectives_order_their_solutions():
    problem = table1_problem(1)
    s1_min = min(s.config[0, 1] for s in solve(problem, objective="min-s1").solutions)
    s1_feasible = min(s.config[0, 1] for s in solve(problem, objective="feasible").solutions)
    assert s1_min <= s1_feasible + 1e-9


def test_random_configurations_are_found_at_their_own_pins():
    robot = octarm()
    rng = np.random.default_rng(11)
    found = tried = 0
    while tried < 8:
        config, problem = random_problem(robot, GraspModel(1, 3), rng, max_radius=500.0)
        tried += 1
        result = solve(problem, pin_k1=config[0, 0], pin_phi1=config[0, 2], starts=4)
        want = frames_from_config(config).points
        gaps = [np.max(np.linalg.norm(frames_from_config(s.config).points - want, axis=-1)) for s in result.solutions]
        found += bool(gaps) and min(gaps) < 1e-4
    assert found == tried


def test_the_first_solution_reads_its_finer_grids_from_the_finest():
    """first_solution evaluates the 65-node grid once for the 33- and
    65-node passes; its answer is, to the bit, the first answer of the
    grids evaluated one by one, and verified."""
    robot, model, rng = octarm(), GraspModel(1, 3), np.random.default_rng(11)
    found_at = []
    for _ in range(60):
        _, problem = random_problem(robot, model, rng)
        circle = problem.circle
        # moved off its configuration's circle, so that some have no solution, or only on a finer grid
        circle = ObjectCircle(circle.center + rng.normal(size=3) * 15.0, circle.normal, circle.radius)
        one_by_one = [first_solution(robot, circle, (size,)) for size in (9, 33, 65)]
        expected = next((c for c in one_by_one if c is not None), None)
        nested = first_solution(robot, circle)
        if expected is None:
            assert nested is None
            found_at.append(None)
            continue
        assert nested is not None and nested.tobytes() == expected.tobytes()
        assert check_configuration(nested, robot, model, circle).accepted
        found_at.append(next(size for size, c in zip((9, 33, 65), one_by_one) if c is not None))
    assert None in found_at and 9 in found_at and ({33, 65} & set(found_at))


def _rows(found):
    """(node, layer) -> row of a solutions() listing."""
    return {(int(n), int(k)): i for i, (n, k) in enumerate(zip(found["node"], found["layer"]))}


def test_solutions_within_reach_are_the_solutions_whose_section_2_is_that_short():
    """solutions(..., reach) leaves out the tips beyond reach of the circle and the chords
    longer than it (first_solution's screen: section 2 can be no longer): what it keeps are,
    to the bit, the solutions without it whose s2 is at most reach (and a few longer, kept for
    rounding's sake), and every one it drops has a longer s2."""
    robot, model, rng = octarm(), GraspModel(1, 3), np.random.default_rng(5)
    k1, s1 = (a.ravel() for a in np.meshgrid(np.linspace(-0.0189, 0.0228, 33), np.linspace(28.0, 42.0, 33)))
    reach = robot.sections[1].length[1]
    dropped = 0
    for _ in range(12):
        _, problem = random_problem(robot, model, rng)
        moved = problem.circle.center + rng.normal(size=3) * 10.0
        circle = ObjectCircle(moved, problem.circle.normal, problem.circle.radius)
        full, near = solutions(circle, k1, s1), solutions(circle, k1, s1, reach)
        every, kept = _rows(full), _rows(near)
        assert set(kept) <= set(every)
        for key, i in every.items():
            if key not in kept:
                assert full["s2"][i] > reach
                dropped += 1
                continue
            j = kept[key]
            for name in full:
                assert np.asarray(full[name][i]).tobytes() == np.asarray(near[name][j]).tobytes(), name
        assert all(key in kept for key, i in every.items() if full["s2"][i] <= reach)
    assert dropped > 100
