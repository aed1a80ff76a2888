"""The other grasping models: special situation, Model 3, n-section arms."""

from pathlib import Path

import numpy as np
import pytest

from octgrasp_nlp import (
    UnsupportedMethod,
    check_configuration,
    frames_from_config,
    load_robot,
    problem_from_dict,
    solve,
)
from octgrasp_nlp.core.kinematics import circle_from_section
from octgrasp_nlp.core.models import GraspModel
from octgrasp_nlp.core.problem import random_problem


def _circle_table(circle):
    return {"center": circle.center.tolist(), "normal": circle.normal.tolist(), "radius": float(circle.radius)}


def test_special_situation_recovers_a_tied_configuration():
    # sections 1 and 2 on one circle (k2 = k1, phi2 = 0), section 3 on its own
    config = np.array([[0.02, 30.0, 0.5], [0.02, 30.0, 0.0], [0.05, 53.5, 1.0]])
    problem = problem_from_dict(
        {"model": 1, "situation": "special", "circle": _circle_table(circle_from_section(config, 2))}
    )
    result = solve(problem)
    assert result.status == "ok"
    assert len(result.solutions) == 1  # the s1/s2 split of one arc is one shape
    sol = result.solutions[0]
    assert abs(sol.config[0, 0] - 0.02) < 1e-5 and abs(sol.config[0, 2] - 0.5) < 1e-4
    assert abs(sol.config[0, 1] + sol.config[1, 1] - 60.0) < 1e-3
    np.testing.assert_allclose(
        frames_from_config(sol.config).points[3], frames_from_config(config).points[3], atol=1e-3
    )


def test_model3_circle_through_the_base():
    config = np.array([[0.02, 42.0, 0.5], [0.02, 44.0, 0.0], [0.02, 53.5, 0.0]])
    problem = problem_from_dict({"model": 3, "circle": _circle_table(circle_from_section(config, 0))})
    result = solve(problem)
    assert result.status == "ok" and len(result.solutions) == 1
    np.testing.assert_allclose(result.solutions[0].config, config, atol=1e-4)


def test_model3_circle_off_the_base_is_infeasible():
    problem = problem_from_dict(
        {"model": 3, "circle": {"center": [-50.0, 0.0, 10.0], "normal": [0.0, 1.0, 0.0], "radius": 50.0}}
    )
    assert solve(problem).status == "infeasible"


def test_four_section_arm_model1_solutions_are_verified():
    robot = {
        "sections": [{"kappa": [-0.03, 0.03], "length": [20.0, 35.0]}] * 3
        + [{"kappa": [-0.06, 0.06], "length": [30.0, 50.0]}]
    }
    config = np.array([[0.02, 30.0, 0.5], [0.01, 30.0, 1.0], [-0.02, 30.0, 2.0], [0.0444, 50.0, 1.0]])
    problem = problem_from_dict({"model": 1, "robot": robot, "circle": _circle_table(circle_from_section(config, 3))})
    result = solve(problem, starts=16)
    assert result.status == "ok" and result.stats["family_method"] == "distinct"
    # no family map: the headline says the solutions are distinct, not that they make as many families
    head = result.table().splitlines()[0]
    assert f": ok, {len(result.solutions)} distinct solution(s) (no family map), " in head and "family(ies)" not in head
    for sol in result.solutions:
        assert sol.check.residual < 1e-6 and problem.robot.contains(sol.config)
        circle = circle_from_section(sol.config, 3)
        np.testing.assert_allclose(circle.center, problem.circle.center, atol=1e-6)


ARMS = Path(__file__).resolve().parents[1] / "problems"


@pytest.mark.parametrize("arm, model_number", [("arm4", 1), ("arm4", 2), ("arm5", 1), ("arm5", 3)])
def test_n_section_arm_finds_random_configurations_at_their_own_pins(arm, model_number):
    robot = load_robot(ARMS / f"{arm}.toml")
    model = GraspModel(model_number, robot.n_sections)
    rng = np.random.default_rng(model_number * 10 + robot.n_sections)
    j = model.first_on_circle
    for _ in range(3):
        config, problem = random_problem(robot, model, rng)
        pin_idx = list(range(3 * (j - 2))) + [3 * (j - 2), 3 * (j - 2) + 2]
        result = solve(problem, pins={i: float(config.reshape(-1)[i]) for i in pin_idx}, starts=4)
        want = frames_from_config(config).points
        assert any(np.max(np.abs(frames_from_config(s.config).points - want)) < 1e-6 for s in result.solutions)
        for s in result.solutions:
            assert s.check.residual < 1e-6 and robot.contains(s.config)


@pytest.mark.parametrize("arm, model_number", [("arm4", 1), ("arm5", 2)])
def test_n_section_arm_unpinned_solutions_are_verified(arm, model_number):
    robot = load_robot(ARMS / f"{arm}.toml")
    model = GraspModel(model_number, robot.n_sections)
    _, problem = random_problem(robot, model, np.random.default_rng(1))
    result = solve(problem, starts=16)
    assert result.status == "ok" and result.stats["family_method"] == "distinct"
    # no family map: the headline says the solutions are distinct, not that they make as many families
    head = result.table().splitlines()[0]
    assert f": ok, {len(result.solutions)} distinct solution(s) (no family map), " in head and "family(ies)" not in head
    for s in result.solutions:
        check = check_configuration(s.config, robot, model, problem.circle)
        assert check.accepted and check.residual < 1e-6


def test_exact_method_at_a_full_prefix_of_a_five_section_arm():
    robot = load_robot(ARMS / "arm5.toml")
    model = GraspModel(2, robot.n_sections)
    config, problem = random_problem(robot, model, np.random.default_rng(4))
    j = model.first_on_circle
    pins = {i: float(config.reshape(-1)[i]) for i in list(range(3 * (j - 2))) + [3 * (j - 2), 3 * (j - 2) + 2]}
    exact_result = solve(problem, method="exact", pins=pins)
    nlp_result = solve(problem, pins=pins, starts=4)
    want = frames_from_config(config).points
    assert any(np.max(np.abs(frames_from_config(s.config).points - want)) < 1e-6 for s in exact_result.solutions)
    assert len(exact_result.solutions) == len(nlp_result.solutions)
    with pytest.raises(UnsupportedMethod, match="full prefix.*supported here: nlp"):
        solve(problem, method="exact")


def test_check_configuration_takes_the_papers_9_vector_and_a_model_number():
    """The paper's 9-vector was silently rejected (residual inf) and a model number was an
    AttributeError (a user's trial, 2026-12-22): both are read; another size is an InputError."""
    from octgrasp_nlp import check_configuration, load_problem, solve
    from octgrasp_nlp.core.errors import InputError

    problem = load_problem(ARMS / "table1-row1.toml")
    config = solve(problem).solutions[0].config
    want = check_configuration(config, problem.robot, problem.model, problem.circle)
    assert want.accepted
    assert check_configuration(config.reshape(-1), problem.robot, problem.model, problem.circle) == want
    assert check_configuration(config, problem.robot, 1, problem.circle) == want
    with pytest.raises(InputError, match=r"a configuration of this arm is 9 numbers \(3 x 3\), got shape \(2, 3\)"):
        check_configuration(config[:2], problem.robot, problem.model, problem.circle)
    with pytest.raises(InputError, match="model must be a GraspModel or a model number"):
        check_configuration(config, problem.robot, "1", problem.circle)
    nan = config.copy()
    nan[0, 0] = np.nan
    assert not check_configuration(nan, problem.robot, problem.model, problem.circle).accepted
