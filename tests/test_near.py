"""The objective near: its metric, and the global nearest grasp over every family.

The metric is re-implemented here from its definition (issue 13), so that
the package's is checked against an independent reading of it, and the
answers are checked against every member of a dense (k1, phi1) family map.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from helpers import table1_problem
from octgrasp_nlp import InputError, check_configuration, load_robot, solve
from octgrasp_nlp.cli.commands import main
from octgrasp_nlp.core.metric import config_distance
from octgrasp_nlp.core.models import GraspModel
from octgrasp_nlp.core.problem import random_problem
from octgrasp_nlp.core.representation import flip
from octgrasp_nlp.exact.familymap import family_map

ROW1 = "problems/table1-row1.toml"
REFERENCE = [0.01, 35.0, 0.5, 0.02, 35.0, 1.0, 0.0444, 53.5, 0.0]


def independent_distance(a, b, robot):
    """The metric as issue 13 words it: both canonical (kappa >= 0 where the
    range allows, a flip turning this phi and the next by pi), each difference
    over its range, phi wrapped to (-pi, pi] over 2 pi, Euclidean norm."""

    def canonical(c):
        c = np.array(c, dtype=float).reshape(-1, 3)
        for i, sec in enumerate(robot.sections):
            if c[i, 0] < 0 and -c[i, 0] <= sec.kappa[1]:
                c[i, 0] = -c[i, 0]
                c[i, 2] += math.pi
                if i + 1 < len(c):
                    c[i + 1, 2] += math.pi
        return c

    d = canonical(a) - canonical(b)
    total = 0.0
    for i, sec in enumerate(robot.sections):
        total += (d[i, 0] / (sec.kappa[1] - sec.kappa[0])) ** 2 + (d[i, 1] / (sec.length[1] - sec.length[0])) ** 2
        phi = math.remainder(d[i, 2], 2 * math.pi)  # onto [-pi, pi]
        total += (phi / (2 * math.pi)) ** 2
    return math.sqrt(total)


def random_configs(robot, rng, count):
    return robot.lower + (robot.upper - robot.lower) * rng.random((count, robot.n_sections, 3))


def test_the_metric_matches_its_definition_and_is_flip_invariant():
    robot = table1_problem(1).robot
    rng = np.random.default_rng(7)
    a, b = random_configs(robot, rng, 40), random_configs(robot, rng, 40)
    for x, y in zip(a, b):
        expected = independent_distance(x, y, robot)
        assert config_distance(x, y, robot) == pytest.approx(expected, abs=1e-12)
        assert config_distance(y, x, robot) == pytest.approx(expected, abs=1e-12)
        for i in range(robot.n_sections):  # another way of writing x: the same point
            if abs(x[i, 0]) <= min(-robot.sections[i].kappa[0], robot.sections[i].kappa[1]):
                assert config_distance(flip(x, i), x, robot) == pytest.approx(0.0, abs=1e-12)
                assert config_distance(flip(x, i), y, robot) == pytest.approx(expected, abs=1e-12)


def test_phi_differences_wrap_and_a_straight_section_reads_both_ways():
    robot = table1_problem(1).robot
    base = np.array([[0.01, 35.0, math.pi - 0.01], [0.02, 35.0, 1.0], [0.04, 50.0, 0.5]])
    other = base.copy()
    other[0, 2] = -math.pi + 0.01  # 0.02 rad away across the seam, not 2 pi - 0.02
    assert config_distance(other, base, robot) == pytest.approx(0.02 / (2 * math.pi), abs=1e-12)
    straight = base.copy()
    straight[1, 0] = 0.0  # section 2 straight: phi2 and phi2 + pi (phi3 + pi) are one shape
    turned = straight.copy()
    turned[1, 2] += math.pi
    turned[2, 2] += math.pi
    assert config_distance(turned, straight, robot) == pytest.approx(0.0, abs=1e-12)
    shortest, longest = straight.copy(), straight.copy()
    shortest[0, 1], longest[0, 1] = 28.0, 42.0  # s1's whole range: a distance of 1
    assert config_distance(longest, shortest, robot) == pytest.approx(1.0, abs=1e-12)
    longest[0, 1] = 42.5  # outside the ranges: no canonical form
    assert math.isnan(config_distance(longest, shortest, robot))


def interpolate(a, b, t):
    out = a + t * (b - a)
    out[:, 2] = a[:, 2] + t * np.vectorize(math.remainder)(b[:, 2] - a[:, 2], 2 * math.pi)
    return out


def references(fmap, robot):
    """References off the solution set: near an edge of each family (its
    member of smallest k1, pushed further down in k1), in another family's
    basin (family 1's representative moved towards family 0's) and two
    random ones."""
    configs, labels = fmap.nodes.configs, fmap.labels
    out = []
    for fam in range(fmap.n_families):
        members = configs[labels == fam]
        edge = members[np.argmin(members[:, 0, 0])].copy()
        edge[0, 0] = max(robot.lower[0, 0], edge[0, 0] - 0.003)
        out.append(edge)
    reps = {fam: configs[node] for node, fam in fmap.representatives(1)}
    for t in (0.45, 0.7):
        out.append(interpolate(reps[1], reps[0], t))
    rng = np.random.default_rng(11)
    out += list(random_configs(robot, rng, 2))
    return out


@pytest.mark.parametrize("row", [1, 2])
def test_near_is_no_farther_than_any_member_of_a_dense_map(row):
    problem = table1_problem(row)
    robot = problem.robot
    dense = family_map(robot, problem.circle, grid=(241, 360))
    assert dense.n_families >= 2 and len(dense.nodes.configs) > 50
    for ref in references(family_map(robot, problem.circle), robot):
        result = solve(problem, objective="near", reference=ref)
        assert result.status == "ok" and len(result.solutions) == 1
        config = result.solutions[0].config
        assert check_configuration(config, robot, problem.model, problem.circle).accepted
        distance = result.stats["distance"]
        assert distance == pytest.approx(independent_distance(config, ref, robot), abs=1e-9)
        nearest_member = min(independent_distance(c, ref, robot) for c in dense.nodes.configs)
        assert distance <= nearest_member + 1e-9
        per_family = [f["distance"] for f in result.stats["nearest_per_family"]]
        assert distance == pytest.approx(min(per_family)) and len(per_family) >= 2


def test_near_on_a_four_section_arm_is_no_farther_than_the_circles_own_grasp():
    arm = load_robot("problems/arm4.toml")
    rng = np.random.default_rng(3)
    for number in (1, 2):
        own, problem = random_problem(arm, GraspModel(number, arm.n_sections), rng)
        ref = own.copy()
        ref[0, 1] = min(ref[0, 1] + 3.0, arm.upper[0, 1])  # 3 cm of s1 away from a grasp of this circle
        result = solve(problem, objective="near", reference=ref, starts=8)
        assert result.status == "ok"
        config = result.solutions[0].config
        assert check_configuration(config, arm, problem.model, problem.circle).accepted
        assert result.stats["distance"] <= independent_distance(own, ref, arm) + 1e-9


def test_near_needs_a_valid_reference_and_the_nlp_method():
    problem = table1_problem(1)
    with pytest.raises(InputError, match="needs a reference"):
        solve(problem, objective="near")
    with pytest.raises(InputError, match="needs 9 numbers"):
        solve(problem, objective="near", reference=[1.0, 2.0])
    with pytest.raises(InputError, match="outside the arm's ranges"):
        solve(problem, objective="near", reference=[0.01, 99.0, 0, 0.02, 35, 0, 0.04, 50, 0])
    with pytest.raises(InputError, match="method nlp"):
        solve(problem, method="exact", objective="near", reference=REFERENCE)
    with pytest.raises(InputError, match="near only"):
        solve(problem, reference=REFERENCE)


def test_solve_near_on_the_command_line(tmp_path, capsys):
    text = ",".join(map(str, REFERENCE))
    assert main(["solve", ROW1, "--objective", "near", "--reference", text, "--json", "-", "--no-timing"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["objective"] == "near" and len(data["solutions"]) == 1
    robot = table1_problem(1).robot
    ref = np.array(REFERENCE).reshape(3, 3)
    config = np.array(data["solutions"][0]["config"])
    assert data["stats"]["distance"] == pytest.approx(independent_distance(config, ref, robot), abs=1e-9)
    as_file = tmp_path / "ref.json"
    as_file.write_text(json.dumps({"config": ref.tolist()}))
    assert main(["solve", ROW1, "--objective", "near", "--reference", str(as_file), "--json", "-"]) == 0
    assert json.loads(capsys.readouterr().out)["stats"]["distance"] == pytest.approx(data["stats"]["distance"])
    assert main(["solve", ROW1, "--objective", "near", "--reference", text]) == 0  # the table, and the distance
    last = capsys.readouterr().out.splitlines()[-1]
    per_family = ", ".join(f"{f['family']}: {f['distance']:.4f}" for f in data["stats"]["nearest_per_family"])
    assert last == f"distance to the reference: {data['stats']['distance']:.4f} (nearest per family: {per_family})"
    assert len(data["stats"]["nearest_per_family"]) >= 2  # Table I row 1 has two families
    for bad in (["--reference", "1,2,x"], ["--reference", "1,2,3"], []):
        assert main(["solve", ROW1, "--objective", "near", *bad]) == 2
        assert capsys.readouterr().err.startswith("error: ")


def test_config_distance_takes_the_9_vector_and_refuses_another_shape():
    """A (2, 3) configuration gave numpy's reshape error (a user's trial, 2026-12-22)."""
    from octgrasp_nlp import config_distance
    from octgrasp_nlp.core.errors import InputError

    problem = table1_problem(1)
    config = solve(problem).solutions[0].config
    assert config_distance(config.reshape(-1), config.reshape(-1), problem.robot) == 0.0
    both = config_distance(np.stack([config, config]), config, problem.robot)
    assert both.tolist() == [0.0, 0.0]
    with pytest.raises(
        InputError, match=r"are \(N, 3, 3\) or \(3, 3\) and the reference 9 numbers, got shapes \(2, 3\)"
    ):
        config_distance(config[:2], config, problem.robot)
