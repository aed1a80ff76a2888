"""Full enumeration of Table I rows 1 and 2, and the pin property."""

import numpy as np
import pytest

import octgrasp_nlp.exact.cospherical as cospherical
from helpers import NOT_LIBM_TRIG, NUMPY_TRIG_IS_LIBM, table1_problem
from octgrasp_nlp import ObjectCircle, check_configuration, frames_from_config, solve
from octgrasp_nlp.core.kinematics import circle_from_section
from octgrasp_nlp.core.models import GraspModel, on_circle_curvature, on_circle_lengths
from octgrasp_nlp.core.problem import random_problem
from octgrasp_nlp.core.representation import in_bounds_representation, section_slack, shapes_once_kappa_range
from octgrasp_nlp.core.robot import octarm
from octgrasp_nlp.exact.closedform import candidates, first_solution, solutions
from octgrasp_nlp.exact.cospherical import phi_onto_circle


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


def _first_from_candidates(robot, circle, size):
    """first_solution's answer on one grid, the way it was computed before its grids were
    cached: candidates on freshly made nodes, section 2's slack, the first (node, layer)."""
    model = GraspModel(1, 3)
    k_lo, k_hi = shapes_once_kappa_range(robot.sections[0])
    k1, s1 = (
        a.reshape(-1)
        for a in np.meshgrid(np.linspace(k_hi, k_lo, size), np.linspace(*robot.sections[0].length, size), indexing="ij")
    )
    cand = candidates(circle, k1, s1, robot.sections[1].length[1])
    ok = cand["exists"] & np.all(section_slack(robot.sections[1], cand["kappa2"], cand["s2"]) >= 0, axis=-1)
    chosen = np.argwhere(ok)
    if len(chosen) == 0:
        return None
    node, layer = chosen[0]
    kappa3 = on_circle_curvature(robot, model, circle.radius)
    config = np.zeros((1, 3, 3))
    config[0, 0] = [k1[node], s1[node], cand["phi1"][node, layer]]
    config[0, 1] = [cand["kappa2"][node, layer], cand["s2"][node, layer], cand["phi2"][node, layer]]
    config[0, 2, :2] = [kappa3, on_circle_lengths(robot, model, circle.radius)[0]]
    config[0, 2, 2] = phi_onto_circle(config, circle, kappa3)[0]
    config = in_bounds_representation(config, robot)
    return config[0] if np.all(np.isfinite(config)) else None


def test_the_first_solution_computes_its_grids_tips_once(monkeypatch):
    """Section 1's planar tips on first_solution's fixed (k1, s1) grids do not depend on
    the circle: a warm call computes none (before they were cached, two per grid), and its answers are, to
    the bit, those computed from fresh candidates on each grid (found on some circles, not all)."""
    robot, model, rng = octarm(), GraspModel(1, 3), np.random.default_rng(3)
    circles = []
    for _ in range(20):
        _, problem = random_problem(robot, model, rng)
        moved = problem.circle.center + rng.normal(size=3) * 15.0
        circles.append(ObjectCircle(moved, problem.circle.normal, problem.circle.radius))
    first_solution(robot, circles[0])  # warm
    sizes, real = [], cospherical.planar_tip
    monkeypatch.setattr(cospherical, "planar_tip", lambda k, s: sizes.append(np.size(k)) or real(k, s))
    found = 0
    for circle in circles:
        answer = first_solution(robot, circle, (9, 65))
        assert sizes == []  # the grid's tips cached; section 2 from them, per root
        expected = next((c for c in (_first_from_candidates(robot, circle, n) for n in (9, 65)) if c is not None), None)
        sizes.clear()
        assert (answer is None) == (expected is None)
        if answer is not None:
            found += 1
            assert answer.tobytes() == expected.tobytes()
    assert 0 < found < len(circles)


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


def test_phi_onto_circle_of_one_configuration_is_that_of_a_batch():
    """phi_onto_circle takes one configuration on numpy scalars (the screen's case): the
    same floats as in a batch, and section 3's plane then holds the circle's centre."""
    robot, model, rng = octarm(), GraspModel(1, 3), np.random.default_rng(8)
    configs, circle = [], None
    for _ in range(6):
        config, problem = random_problem(robot, model, rng)
        configs.append(config)
        circle = problem.circle if circle is None else circle
    configs = np.array(configs)
    batch = phi_onto_circle(configs, circle, configs[0, 2, 0])
    singles = [phi_onto_circle(configs[i : i + 1], circle, configs[0, 2, 0])[0] for i in range(len(configs))]
    assert np.array(singles).tobytes() == batch.tobytes()
    config = configs[0].copy()
    config[2, 2] = singles[0]
    centre = circle_from_section(config, 2).center
    np.testing.assert_allclose(centre, circle.center, atol=1e-6)


def _numpy_solutions(circle, kappa1, s1, reach=None):
    """closedform.solutions as numpy passes of cospherical's functions (what the compiled
    passes replaced): the reference they must equal to the bit."""
    planar = cospherical.PlanarTips.of(kappa1, s1)
    phi1, exists = cospherical.phi1_roots(kappa1, s1, circle, planar)
    node, root = np.nonzero(exists)
    phi = phi1[node, root]
    cos_phi, sin_phi = np.cos(phi), np.sin(phi)
    p1 = cospherical.tip_point(planar.radial[node], planar.axial[node], cos_phi, sin_phi)
    longest = np.inf if reach is None else reach * (1 + 1e-9)
    if reach is not None:
        near = ~(circle.distance(p1) > longest)
        node, root, p1, cos_phi, sin_phi = node[near], root[near], p1[near], cos_phi[near], sin_phi[near]
    t1, x1 = cospherical.tip_axes(planar.st[node], planar.ct[node], cos_phi, sin_phi)
    tips, touch = cospherical.tangent_points(p1, t1, circle)
    short = np.ones(tips.shape[:2], dtype=bool)
    if reach is not None:
        short = ~(np.linalg.norm(tips - p1[:, None], axis=-1) > longest)
        rows = np.any(short, axis=1)
        node, root, p1, t1, x1 = node[rows], root[rows], p1[rows], t1[rows], x1[rows]
        tips, touch, short = tips[rows], touch[rows], short[rows]
    kappa2, s2, phi2 = cospherical.arc_through(p1[:, None], t1[:, None], x1[:, None], tips)
    at, branch = np.nonzero(touch[:, None] & short & np.isfinite(kappa2) & np.isfinite(s2))
    return {
        "node": node[at], "layer": 2 * root[at] + branch, "phi1": phi1[node[at], root[at]],
        "kappa2": kappa2[at, branch], "s2": s2[at, branch], "phi2": phi2[at, branch],
        "p1": p1[at], "p2": tips[at, branch], "t1": t1[at], "x1": x1[at],
    }  # fmt: skip


@pytest.mark.parametrize("seed", range(4))
@pytest.mark.skipif(not NUMPY_TRIG_IS_LIBM, reason=NOT_LIBM_TRIG)
def test_the_compiled_closed_form_is_the_numpy_passes_to_the_bit(seed):
    """On random circles near the arm, over a (k1, s1) grid with k1 = 0 in it, with and
    without a reach: the same solutions, in the same order, the same floats."""
    robot, rng = octarm(), np.random.default_rng(seed)
    k_range, s_range = shapes_once_kappa_range(robot.sections[0]), robot.sections[0].length
    kappa1, s1 = (a.reshape(-1) for a in np.meshgrid(np.linspace(*k_range, 33), np.linspace(*s_range, 17)))
    kappa1[0] = 0.0
    found = 0
    for _ in range(6):
        centre = rng.uniform([-40, -40, 20], [40, 40, 90])
        circle = ObjectCircle(centre, rng.normal(size=3), rng.uniform(4.0, 25.0))
        for reach in (None, robot.sections[1].length[1]):
            got, want = solutions(circle, kappa1, s1, reach), _numpy_solutions(circle, kappa1, s1, reach)
            assert got.keys() == want.keys()
            for key in want:
                assert got[key].dtype == want[key].dtype and got[key].shape == want[key].shape, key
                assert got[key].tobytes() == want[key].tobytes(), key
            found += len(want["node"])
    assert found > 100  # the circles have solutions to compare
