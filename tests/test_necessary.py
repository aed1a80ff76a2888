"""The models' geometric necessary conditions (issue 20, item 4): sound against brute force and
the solvers, and hopeless objects answered at once with the condition and its numbers."""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np
import pytest
import trimesh
from scipy.spatial import cKDTree

from helpers import table1_problem
from octgrasp_nlp import ObjectCircle, grasp, octarm, solve
from octgrasp_nlp.core.kinematics import frames_from_config
from octgrasp_nlp.core.models import GraspModel
from octgrasp_nlp.core.problem import Problem, load_robot, random_problem
from octgrasp_nlp.core.robot import Robot, Section
from octgrasp_nlp.exact.necessary import Workspace, base_distances, meets_conditions, shortfall
from octgrasp_nlp.objects.crosssections import candidate_circles

ROOT = Path(__file__).resolve().parents[1]
ARMS = {name: load_robot(ROOT / "problems" / f"{name}.toml") for name in ("arm4", "arm5")} | {"octarm": octarm()}
#: section 1 turns up to 12 rad: its workspace is bounded by its length alone
CURLY = Robot((Section((-0.3, 0.25), (10.0, 40.0)),) + octarm().sections[1:], name="curly")
ARMS["curly"] = CURLY
TOL = 0.5 + 1e-3  # cm: ACCEPT_DEVIATION * delta + the junction's slack


def _tips(kappa: np.ndarray, s: np.ndarray, phi: np.ndarray) -> np.ndarray:
    """Section 1's tips by the forward kinematics, (M, 3) cm."""
    config = np.zeros((len(kappa), 1, 3))
    config[:, 0] = np.stack([kappa, s, phi], axis=-1)
    return frames_from_config(config).points[:, -1]


def _section1_samples(rng: np.random.Generator, count: int, robot: Robot | None = None) -> np.ndarray:
    """Uniform (kappa1, s1, phi1) rows of the arm's section 1 (the OctArm's by default), the
    corners of (kappa1, s1) included."""
    robot = octarm() if robot is None else robot
    lo, hi = robot.lower[0], robot.upper[0]
    rows = lo + (hi - lo) * rng.random((count, 3))
    corners = np.array([[k, s] for k in (lo[0], 0.0, hi[0]) for s in (lo[1], hi[1])])
    rows[: len(corners), :2] = corners
    return rows


def test_section1s_workspace_holds_every_tip_and_rejects_only_points_away_from_it():
    rng = np.random.default_rng(0)
    space = Workspace.of(octarm())
    rows = _section1_samples(rng, 20000)
    tips = _tips(*rows.T)
    d = np.linalg.norm(tips, axis=1)
    assert space.near(d, np.arccos(tips[:, 2] / d), 1e-9).all()
    # the nearest and farthest tips: the tightest shortest arc's chord, the straight longest arc
    assert space.distance_range == pytest.approx((2 * math.sin(0.0228 * 28 / 2) / 0.0228, 42.0), rel=1e-8)
    # random points: any the test rejects is farther than eps from a dense grid of the tips' (rho, z)
    kappa, s = np.meshgrid(np.linspace(0, 0.0228, 500), np.linspace(28, 42, 500))
    grid = _tips(kappa.ravel(), s.ravel(), np.full(kappa.size, math.pi))  # phi = pi: in the x > 0 half plane
    tree = cKDTree(np.stack([grid[:, 0], grid[:, 2]], axis=-1))
    points = rng.uniform(-60, 60, (50000, 3))
    gap, _ = tree.query(np.stack([np.hypot(points[:, 0], points[:, 1]), points[:, 2]], axis=-1))
    d = np.linalg.norm(points, axis=1)
    for eps in (0.5, 3.0, 20.0):
        rejected = ~space.near(d, np.arccos(points[:, 2] / d), eps)
        assert rejected.sum() > 1000 and np.all(gap[rejected] > eps - 0.05)  # 0.05 cm: the grid's spacing


def test_a_section_that_can_turn_a_full_circle_is_bounded_by_its_length():
    curly = CURLY
    space = Workspace.of(curly)
    assert not space.closed_form and space.distance_range == (0.0, pytest.approx(40.0))
    tips = _tips(*_section1_samples(np.random.default_rng(2), 20000, curly).T)
    d = np.linalg.norm(tips, axis=1)
    assert d.max() <= 40.0 and space.near(d, np.arccos(np.clip(tips[:, 2] / d, -1, 1)), 1e-9).all()
    assert not space.near(np.array([40.6]), np.array([0.3]), 0.5)[0]


@pytest.mark.parametrize("arm", sorted(ARMS))
def test_a_circle_with_a_solution_is_never_rejected(arm):
    robot, rng = ARMS[arm], np.random.default_rng(3)
    for number in range(1, robot.n_sections + 1):
        model = GraspModel(number, robot.n_sections)
        for _ in range(150):
            config, problem = random_problem(robot, model, rng)
            assert shortfall(robot, number, problem.circle) is None, (number, config.tolist())
    for row in (1, 2, 3):  # Table I: Model 1, Model 1, Model 2
        problem = table1_problem(row)
        assert shortfall(octarm(), problem.model.number, problem.circle) is None


def _moved(problem: Problem, rng: np.random.Generator, most: float) -> ObjectCircle:
    """A solvable circle moved by up to ``most`` cm in a random direction: near the boundary."""
    step = rng.normal(size=3)
    step *= rng.uniform(0, most) / np.linalg.norm(step)
    return ObjectCircle(problem.circle.center + step, problem.circle.normal, problem.circle.radius)


def _rejected(number: int, count: int, most: float, seed: int) -> list[ObjectCircle]:
    rng, robot, found = np.random.default_rng(seed), octarm(), []
    while len(found) < count:
        moved = _moved(random_problem(robot, GraspModel(number, 3), rng, max_radius=80.0)[1], rng, most)
        if shortfall(robot, number, moved) is not None:
            found.append(moved)
    return found


def test_no_section1_tip_lies_on_a_rejected_model2_circle_brute_force():
    """Model 2 circles near the boundary that the condition rejects: no tip of 100 000 section-1
    shapes (corners included) lies within the tolerance of any of them."""
    tips = _tips(*_section1_samples(np.random.default_rng(1), 100000).T)
    for circle in _rejected(2, 30, 15.0, seed=5):
        assert float(np.min(circle.distance(tips))) > TOL


@pytest.mark.parametrize("number, count, most", [(1, 6, 40.0), (2, 2, 15.0), (3, 1, 3.0)])
def test_a_rejected_circle_has_no_solution_by_the_exact_method_or_the_nlp(number, count, most):
    method = "exact" if number == 1 else "nlp"
    for circle in _rejected(number, count, most, seed=7):
        result = solve(Problem(octarm(), GraspModel(number, 3), circle), method=method, starts=8)
        assert result.solutions == [], (number, circle.to_dict())


@pytest.mark.parametrize("arm", sorted(ARMS))
def test_the_screens_test_agrees_with_the_shortfall_on_circles_either_side_of_the_boundary(arm):
    """meets_conditions (the screen's test, without the messages' numbers) is True exactly where
    shortfall finds nothing, on solvable circles moved up to 40 cm (many rejected, of every kind)."""
    robot, rng, kinds = ARMS[arm], np.random.default_rng(11), set()
    for number in range(1, robot.n_sections + 1):
        model = GraspModel(number, robot.n_sections)
        for _ in range(60):
            moved = _moved(random_problem(robot, model, rng, max_radius=80.0)[1], rng, 40.0)
            found = shortfall(robot, number, moved)
            assert meets_conditions(robot, number, moved) == (found is None)
            kinds.add(None if found is None else found.kind)
    assert None in kinds and len(kinds) >= 3, kinds


def _cut_circles(result) -> list[ObjectCircle]:
    return [c.circle for c in candidate_circles(result.object, octarm(), 8)[0]]


def _points(circle: ObjectCircle, count: int = 20000) -> np.ndarray:
    t = np.linspace(0, 2 * math.pi, count, endpoint=False)
    u, v = circle.basis()
    return circle.center + circle.radius * (np.cos(t)[:, None] * u + np.sin(t)[:, None] * v)


def _span(values: list[float]) -> str:
    return f"{min(values):.2f}-{max(values):.2f}"


def test_a_metre_sphere_in_reach_is_infeasible_at_once_naming_the_base_condition():
    sphere = trimesh.creation.icosphere(subdivisions=2, radius=0.5)
    result = grasp(sphere, units="m", at=(30.0, 37.5, 60.0), planes=8)
    assert result.status == "infeasible" and result.stats["pairs"] > 0
    assert result.stats["screened"] == 0 and result.stats["searched"] == 0
    # every cut passes through the sphere's centre, 76.85 cm from the base; the base's distance
    # from each circle from its points, sampled densely
    circles = _cut_circles(result)
    centre = math.dist((30.0, 37.5, 60.0), (0, 0, 0))
    nearest = [float(np.min(np.linalg.norm(_points(c), axis=1))) for c in circles]
    assert result.reason.endswith(
        f"Model 3 needs the arm's base on the circle (within 0.501 cm): the base is {centre:.2f} cm from the centre "
        f"of {_span([c.radius for c in circles])} cm circles, {_span(nearest)} cm off them ({len(circles)} circles)"
    )


def test_a_model2_sphere_beyond_section1s_reach_names_its_reach():
    sphere = trimesh.creation.icosphere(subdivisions=2, radius=30.0)
    result = grasp(sphere, at=(0.0, 0.0, 120.0), planes=8)
    assert result.status == "infeasible" and result.stats["searched"] == 0
    circles = _cut_circles(result)
    nearest = [float(np.min(np.linalg.norm(_points(c), axis=1))) for c in circles]
    assert min(nearest) > 42.0 + TOL  # beyond the straight section 1
    np.testing.assert_allclose([base_distances(c)[0] for c in circles], nearest, atol=1e-5)
    assert result.reason.endswith(
        "Model 2 needs section 1's tip on the circle (within 0.501 cm): section 1's tip lies 27.53-42.00 cm from "
        f"the base, within 27.4 deg of z0; the nearest points of {len(circles)} circles are {_span(nearest)} cm "
        "from the base"
    )


def _sphere_fit_measure(circle: ObjectCircle) -> float:
    """design.md's Model-2 measure from the sphere through the base and three points of the
    circle, solved for as a linear system: |z0 . q| / |q| for its centre q."""
    points = _points(circle, 3)
    q = np.linalg.solve(2 * points, np.sum(points**2, axis=1))  # |x - q|^2 = |q|^2 for each point x
    return abs(q[2]) / float(np.linalg.norm(q))


def test_model2_circles_near_section1s_reach_say_how_near_and_how_the_construction_misses():
    # above the base: some circles pass just beside section 1's reach, the rest fail the construction
    result = grasp(trimesh.creation.icosphere(subdivisions=2, radius=30.0), at=(0.0, 0.0, 60.0), planes=8, refine=0)
    assert result.status == "infeasible" and result.stats["screened"] == 0
    beside = [c for c in _cut_circles(result) if getattr(shortfall(octarm(), 2, c), "kind", None) == "workspace"]
    said = re.search(r"; (\d+) circles pass about ([\d.]+)-([\d.]+) cm from section 1's tip's reach", result.reason)
    assert said and int(said[1]) == len(beside) > 0
    # the gap, by brute force: the circle's points against a dense cloud of section-1 tips in the
    # half plane through z0 (section 1's workspace is a solid of revolution about z0)
    kappa, s = np.meshgrid(np.linspace(0, 0.0228, 400), np.linspace(28, 42, 400))
    tips = _tips(kappa.ravel(), s.ravel(), np.full(kappa.size, math.pi))
    tree = cKDTree(np.stack([tips[:, 0], tips[:, 2]], axis=-1))
    gaps = [tree.query(np.stack([np.hypot(p[:, 0], p[:, 1]), p[:, 2]], axis=-1))[0].min() for p in map(_points, beside)]
    assert float(said[2]) == pytest.approx(min(gaps), abs=0.15) and float(said[3]) == pytest.approx(max(gaps), abs=0.15)
    assert result.reason.endswith("no arc of section 1 within its ranges reaches a tangent point")
    # beside the base: one circle's construction misses tangency, by design.md's measure
    result = grasp(trimesh.creation.icosphere(subdivisions=2, radius=30.0), at=(30.0, 0.0, 30.0), planes=8, refine=0)
    missed = re.search(
        r"on 1 circle z0 misses that tangency by ([\d.]+) \(sine\) and the construction's best arc "
        r"strays ([\d.]+) cm from the circle, more than delta = 0.5 cm",
        result.reason,
    )
    assert missed, result.reason
    measures = [_sphere_fit_measure(c) for c in _cut_circles(result) if shortfall(octarm(), 2, c) is None]
    assert any(abs(m - float(missed[1])) < 1e-3 for m in measures) and float(missed[2]) > 0.5
