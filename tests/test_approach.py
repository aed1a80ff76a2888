"""A safe approach: a path through the object refused, reach-then-wrap accepted.

The case: Table II's first Model-1 grasp (Table I row 1, solved exactly at
its pin), the object the circle's own disc, and a start that is the straight
arm with section 2's plane turned by pi: straight-line interpolation then
bends section 2 through the other side while section 3 curls, and sweeps
section 3 through the disc; reaching first with section 3 straight and
curling it last does not.  The penetration and the resolution are checked
here with trimesh's signed distances and the numpy backbone, not FCL.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
import trimesh

from helpers import TABLE2_MODEL1, mapped, table1_problem
from octgrasp_nlp import backbone_points, solve
from octgrasp_nlp.approach import disc_obstacle, plan_approach, straight_start
from octgrasp_nlp.cli import main
from octgrasp_nlp.collision import ObjectModel


@pytest.fixture(scope="module")
def case():
    problem = table1_problem(1)
    printed = mapped(TABLE2_MODEL1[0][1])
    roots = solve(problem, pin_k1=printed[0, 0], pin_phi1=printed[0, 2]).solutions
    grasp = min(roots, key=lambda s: np.abs(s.config - printed).max()).config
    start = straight_start(grasp)
    start[1, 2] = math.remainder(start[1, 2] + math.pi, 2 * math.pi)
    disc = disc_obstacle(problem.circle, problem.robot)
    return problem, grasp, start, disc


def tube_depth(mesh, config, radius):
    """(n,) how deep each section's tube sinks into the mesh, cm (independent of FCL)."""
    points = backbone_points(config, 32)
    inside = trimesh.proximity.signed_distance(mesh, points.reshape(-1, 3)).reshape(points.shape[:2])
    return np.max(radius + inside, axis=1)


def test_straight_interpolation_through_the_object_is_refused_and_reach_then_wrap_accepted(case):
    problem, grasp, start, disc = case
    robot = problem.robot
    approach = plan_approach(disc, robot, grasp, problem.model.first_on_circle, start=start)
    straight, wrap = approach.plans
    assert (straight.name, straight.free, wrap.name, wrap.free) == ("straight", False, "reach-then-wrap", True)
    assert approach.chosen is wrap and approach.path is wrap.configs
    hit = straight.collision
    assert hit.section == 3 and hit.depth_cm > robot.delta
    assert tube_depth(disc, straight.configs[hit.sample], robot.width / 2)[2] > robot.delta + 0.05
    depths = np.array([tube_depth(disc, c, robot.width / 2) for c in wrap.configs[::4]])
    assert depths.max() <= robot.delta + 0.02  # the grasp itself presses by delta
    for plan in approach.plans:
        np.testing.assert_allclose(plan.configs[0], start, atol=1e-12)
        np.testing.assert_allclose(plan.configs[-1], grasp, atol=1e-12)
        points = np.array([backbone_points(c, 32) for c in plan.configs])
        assert np.max(np.linalg.norm(np.diff(points, axis=0), axis=-1)) <= approach.resolution_cm + 1e-9
    # reach first: sections 1-2 reach their shape while section 3 stays straight
    reached = np.nonzero(np.all(np.abs(wrap.configs[:, :2] - grasp[:2]) < 1e-12, axis=(1, 2)))[0][0]
    assert np.all(wrap.configs[: reached + 1, 2, 0] == 0.0)
    assert wrap.clearance_cm > 0
    data = json.loads(json.dumps(approach.to_dict()))
    assert data["plan"] == "reach-then-wrap" and data["free"] and len(data["path"]) == len(wrap.configs)
    assert data["plans"][0]["first_collision"]["section"] == 3


def test_the_default_start_is_the_straight_arm_and_a_free_straight_line_is_kept(case):
    problem, _grasp, _start, disc = case
    grasp = solve(problem).solutions[1].config
    approach = plan_approach(ObjectModel(disc), problem.robot, grasp, problem.model.first_on_circle)
    np.testing.assert_allclose(approach.start[:, 0], 0.0)
    np.testing.assert_allclose(approach.start[:, 1:], grasp[:, 1:])
    assert [p.name for p in approach.plans] == ["straight"] and approach.chosen.free


def test_solve_near_with_approach_on_the_command_line(case, tmp_path, capsys):
    _problem, grasp, start, _disc = case
    args = [
        "solve",
        "problems/table1-row1.toml",
        "--objective",
        "near",
        "--reference",
        ",".join(map(str, grasp.ravel())),
    ]
    picture = tmp_path / "approach.png"
    start_text = ",".join(map(str, start.ravel()))
    assert main(args + ["--approach", "--start", start_text, "--json", "-", "--plot", str(picture)]) == 0
    data = json.loads(capsys.readouterr().out)
    approach = data["stats"]["approach"]
    assert approach["object"] == "disc" and approach["plan"] == "reach-then-wrap" and approach["free"]
    assert np.allclose(approach["path"][-1], data["solutions"][0]["config"])
    assert picture.stat().st_size > 10_000
    assert main(args + ["--object", "problems/objects/disc.toml"]) == 2  # an option of --approach
    assert "--approach" in capsys.readouterr().err


def test_grasp_with_approach_plans_to_the_best_grasp_against_the_mesh(tmp_path, capsys):
    """On the duck example the straight line from the straight arm is free:
    the JSON path runs from the straight arm to the best grasp, and no sample
    of it sinks deeper than delta (trimesh's signed distances, not FCL)."""
    from octgrasp_nlp.objects import load_object

    args = ["grasp", "problems/objects/duck.toml", "--planes", "16", "--top", "1", "--no-timing"]
    assert main(args + ["--approach", "--json", "-"]) == 0
    data = json.loads(capsys.readouterr().out)
    approach = data["stats"]["approach"]
    assert approach["grasp"] == 0 and approach["plan"] == "straight" and approach["free"]
    path = np.array(approach["path"])
    np.testing.assert_allclose(path[-1], data["grasps"][0]["config"], atol=1e-12)
    np.testing.assert_allclose(path[0, :, 0], 0.0)
    mesh = load_object("problems/objects/duck.toml").mesh
    depths = np.array([tube_depth(mesh, c, data["width"] / 2) for c in path[::3]])
    assert depths.max() <= data["delta"] + 0.06  # the grasp presses by delta; capsules shrink by TOUCH_CM
    assert main(args + ["--start", "0,40,0,0,40,0,0,50,0"]) == 2  # an option of --approach
    assert "--approach" in capsys.readouterr().err
