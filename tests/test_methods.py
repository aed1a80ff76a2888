"""The three methods side by side: sweep (the paper), exact, nlp."""

import json
from pathlib import Path

import numpy as np
import pytest

from helpers import TABLE2_MODEL1, mapped, table1_problem
from octgrasp_nlp import frames_from_config, solve
from octgrasp_nlp.cli.commands import main
from octgrasp_nlp.core.models import GraspModel
from octgrasp_nlp.core.problem import Problem, random_problem
from octgrasp_nlp.core.robot import octarm
from octgrasp_nlp.exact.cospherical import section1_tip, sphere_tangency, tangent_points
from octgrasp_nlp.exact.model2 import model2_measure
from octgrasp_nlp.solving.comparison import compare

ROW1 = str(Path(__file__).resolve().parents[1] / "problems" / "table1-row1.toml")


@pytest.mark.parametrize("row, config", TABLE2_MODEL1)
def test_sweep_reproduces_table2_when_pinned(row, config):
    want = mapped(config)
    result = solve(table1_problem(row), method="sweep", pin_k1=want[0, 0], pin_phi1=want[0, 2])
    want_pts = frames_from_config(want).points
    gaps = [
        np.max(np.linalg.norm(frames_from_config(s.config).points[1:3] - want_pts[1:3], axis=-1))
        for s in result.solutions
    ]
    assert gaps and min(gaps) < 1.0
    best = result.solutions[int(np.argmin(gaps))]
    assert abs(best.config[0, 1] - want[0, 1]) < 0.5 and abs(best.config[1, 1] - want[1, 1]) < 0.5


def _random_pinned_problems(count, seed):
    rng = np.random.default_rng(seed)
    return [random_problem(octarm(), GraspModel(1, 3), rng, max_radius=np.inf) for _ in range(count)]


def _points(solutions):
    return [frames_from_config(s.config).points for s in solutions]


def test_exact_and_nlp_agree_root_for_root_at_50_random_pins():
    found_exact = found_nlp = 0
    for config, problem in _random_pinned_problems(50, seed=2024):
        ex = solve(problem, method="exact", pin_k1=config[0, 0], pin_phi1=config[0, 2])
        nl = solve(problem, method="nlp", pin_k1=config[0, 0], pin_phi1=config[0, 2], starts=4)
        want = frames_from_config(config).points
        found_exact += any(np.max(np.abs(p - want)) < 1e-6 for p in _points(ex.solutions))
        found_nlp += any(np.max(np.abs(p - want)) < 1e-6 for p in _points(nl.solutions))
        # the same roots, one for one
        assert len(ex.solutions) == len(nl.solutions)
        for p in _points(ex.solutions):
            assert min(np.max(np.abs(p - q)) for q in _points(nl.solutions)) < 1e-6
    assert found_exact == 50 and found_nlp == 50


def test_sphere_tangency_vanishes_exactly_at_valid_configurations():
    # F is zero for every true Model-1 configuration (section 2 touches both circles)
    for config, problem in _random_pinned_problems(20, seed=5):
        p1, t1, _ = section1_tip(config[0, 0], config[0, 1], config[0, 2])
        scale = problem.circle.radius * np.linalg.norm(problem.circle.center - p1) ** 2
        assert abs(sphere_tangency(p1, t1, problem.circle)) < 1e-9 * scale


def test_trigonometric_form_of_the_sphere_condition():
    """F = alpha + A cos(phi1) + B sin(phi1) (exact.trig_coefficients) is the
    sphere condition of its definition, at random (k1, s1, phi1)."""
    from octgrasp_nlp.exact.cospherical import trig_coefficients

    rng = np.random.default_rng(9)
    for _, problem in _random_pinned_problems(5, seed=8):
        k1, s1, phi1 = rng.uniform(-0.03, 0.03, 50), rng.uniform(20, 50, 50), rng.uniform(-np.pi, np.pi, 50)
        p1, t1, _ = section1_tip(k1, s1, phi1)
        alpha, a, b = trig_coefficients(k1, s1, problem.circle)
        direct = sphere_tangency(p1, t1, problem.circle)
        np.testing.assert_allclose(
            alpha + a * np.cos(phi1) + b * np.sin(phi1), direct, atol=1e-9 * np.abs(direct).max()
        )


def test_the_sentinels_root_test_is_phi1_roots_existence():
    """F's coefficients from the pins' basis and the circle's weights (the
    expansion the sentinel tests the whole grid with) equal
    trig_coefficients, and has_phi1_roots says where phi1_roots finds roots."""
    from octgrasp_nlp.exact.cospherical import has_phi1_roots, phi1_roots, trig_basis, trig_coefficients, trig_weights

    rng = np.random.default_rng(4)
    for _, problem in _random_pinned_problems(5, seed=3):
        k1, s1 = rng.uniform(-0.03, 0.03, 2000), rng.uniform(20, 50, 2000)
        basis = trig_basis(k1, s1)
        expected = np.array(trig_coefficients(k1, s1, problem.circle))
        np.testing.assert_allclose(
            (basis @ trig_weights(problem.circle)).T, expected, atol=1e-11 * np.abs(expected).max()
        )
        _, exists = phi1_roots(k1, s1, problem.circle)
        alpha, a, b = expected
        clear = np.abs(np.abs(alpha) / np.hypot(a, b) - 1.0) > 1e-9  # not a double root to rounding
        assert 100 < exists[:, 0].sum() < 1900
        np.testing.assert_array_equal(has_phi1_roots(basis, problem.circle)[clear], exists[clear, 0])


def test_the_k1s1_grids_two_phi3s_agree_and_its_configurations_are_grasps():
    """K1S1Grid.configurations with phi3 from the closed form's own vectors
    (the planner's grid) and from the kinematics (the grasp search's) agree
    to rounding on every solution of the grid; and the grid's configurations
    are grasps by forward kinematics (check_configuration)."""
    from octgrasp_nlp.core.models import check_configuration
    from octgrasp_nlp.exact.k1s1_grid import K1S1Grid
    from octgrasp_nlp.exact.resolutions import SEARCH_S1_GRID

    for row in (1, 2):
        problem = table1_problem(row)
        robot = problem.robot
        grid = K1S1Grid.over(robot, np.linspace(-0.03, 0.045, SEARCH_S1_GRID[0]), SEARCH_S1_GRID[1])
        nodes = grid.all_nodes()
        assert len(nodes[0]) == SEARCH_S1_GRID[0] * SEARCH_S1_GRID[1]
        found = grid.solutions(problem.circle, *nodes)
        assert len(found["node"]) > 100
        by_kinematics = grid.configurations(problem.circle, found, nodes)
        by_vectors = grid.configurations(problem.circle, found, nodes, None, "tip vectors")
        np.testing.assert_allclose(by_vectors, by_kinematics, rtol=0, atol=1e-9, equal_nan=True)
        valid = np.all(np.isfinite(by_kinematics), axis=(1, 2))
        assert valid.sum() > 10
        for config in by_kinematics[valid][::5]:
            assert check_configuration(config, robot, problem.model, problem.circle).accepted
    with pytest.raises(ValueError, match="phi3_from"):
        grid.configurations(problem.circle, found, nodes, None, "kinematic")


def test_tangent_points_touch_the_circle():
    problem = table1_problem(1)
    rng = np.random.default_rng(1)
    for _ in range(20):
        p1 = rng.uniform(-40, 40, 3)
        t1 = rng.normal(size=3)
        t1 /= np.linalg.norm(t1)
        pts, valid = tangent_points(p1, t1, problem.circle)
        if not valid:
            continue
        c, n = problem.circle.center, problem.circle.normal
        lam = n @ (c - p1) / (n @ t1)
        x = p1 + lam * t1
        for t in pts:
            assert abs((t - c) @ n) < 1e-9 and abs(np.linalg.norm(t - c) - problem.circle.radius) < 1e-9
            assert abs((x - t) @ (t - c)) < 1e-7 * np.linalg.norm(x - t) * problem.circle.radius  # tangent line


def test_model2_measure_of_table1_row3():
    assert model2_measure(table1_problem(3).circle) == pytest.approx(0.0105, abs=2e-4)


def test_compare_lists_all_three_methods_on_row1(tmp_path, capsys):
    png = tmp_path / "map.png"
    assert main(["compare", ROW1, "--json", "-", "--plot", str(png)]) == 0
    data = json.loads(capsys.readouterr().out)
    assert set(data["methods"]) == {"nlp", "exact", "sweep"}
    assert data["union_families"] >= 2
    for name in ("nlp", "exact"):
        assert data["missed"][name] == []
        assert data["methods"][name]["status"] == "ok"
    assert png.stat().st_size > 10_000 and png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_compare_model2_relates_all_methods():
    comparison = compare(table1_problem(3))
    assert comparison.union == 1
    assert all(ids == [0] for ids in comparison.found.values())


def test_families_broken_on_the_phi1_grid_are_merged_through_s1():
    """A family along which s1 moves fast with phi1 (draw 6 of rng(7)) falls
    into many pieces on the (k1, phi1) grid; over (k1, s1) it is broad, and
    the (k1, s1) grid's members and links join the pieces.  Table I's two
    families stay two."""
    from octgrasp_nlp import ObjectCircle
    from octgrasp_nlp.core.kinematics import circle_from_section
    from octgrasp_nlp.exact.families import components
    from octgrasp_nlp.exact.k1s1_grid import complete_through_s1
    from octgrasp_nlp.exact.map_refinement import adaptive_map

    robot = octarm()
    rng = np.random.default_rng(7)
    for _ in range(7):
        config = robot.lower + (robot.upper - robot.lower) * rng.random((3, 3))
        config[2, 1] = 53.5
    c = circle_from_section(config, 2)
    steep = ObjectCircle(c.center, c.normal, float(c.radius))
    sol = adaptive_map(robot, steep)
    pieces = components(len(sol.configs), sol.links)
    whole = complete_through_s1(robot, steep, sol)
    assert pieces.max() + 1 >= 8 and components(len(whole.configs), whole.links).max() + 1 <= 3
    for row in (1, 2):
        problem = table1_problem(row)
        sol = adaptive_map(robot, problem.circle)
        assert components(len(sol.configs), sol.links).max() + 1 == 2
        whole = complete_through_s1(robot, problem.circle, sol)
        assert components(len(whole.configs), whole.links).max() + 1 == 2


def test_the_s1_grid_finds_families_the_phi1_map_misses():
    """Circles where s1 changes so fast with phi1 that the adaptive map's
    coarse pass finds nothing: a cut of the example bottle (plane 160 of 256)
    has hundreds of valid closed-form solutions over (k1, s1), and a dense
    321 x 720 product grid over (k1, phi1) confirms them; the family map now
    has them as members."""
    import warnings

    from octgrasp_nlp import load_object
    from octgrasp_nlp.exact.familymap import family_map
    from octgrasp_nlp.exact.k1phi1_grid import default_grid, product_map
    from octgrasp_nlp.exact.map_refinement import adaptive_map
    from octgrasp_nlp.objects.crosssections import candidate_circles

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        bottle = load_object(Path(__file__).resolve().parents[1] / "problems" / "objects" / "bottle.toml")
    robot = octarm()
    circle = next(c for c in candidate_circles(bottle, robot, 256)[0] if c.plane == 160).circle
    assert len(adaptive_map(robot, circle).configs) == 0
    assert len(product_map(robot, circle, default_grid(robot, 321, 720)).configs) > 0
    fmap = family_map(robot, circle)
    assert fmap.n_families >= 1 and len(fmap.nodes.configs) > 100
    result = solve(Problem(robot, GraspModel(1, 3), circle))
    assert result.status == "ok" and result.families == fmap.n_families


def test_the_sobol_starts_find_a_family_the_map_misses(monkeypatch):
    """The independence check of the nlp method: with one of Table I row 1's
    two families withheld from the family map (its seeds dropped, its
    members unknown to the map), the default Sobol starts still find it, as
    a family of its own."""
    from octgrasp_nlp.exact.familymap import family_map
    from octgrasp_nlp.solving import multistart

    problem = table1_problem(1)
    truth = family_map(problem.robot, problem.circle)
    assert truth.n_families == 2
    real_seeds = multistart._closed_form_seeds

    class MapMissingFamily1:
        n_families = 1

        def family_of(self, config):
            family = truth.family_of(config)
            return None if family == 1 else family

    def seeds_without_family1(*args):
        seeds, _, stats = real_seeds(*args)
        return [s for s in seeds if s.family != 1], MapMissingFamily1(), stats

    monkeypatch.setattr(multistart, "_closed_form_seeds", seeds_without_family1)
    result = solve(problem, method="nlp")
    assert result.families == 2 and result.stats["random_successes"] >= 1
    assert sorted(truth.family_of(s.config) for s in result.solutions) == [0, 1]
