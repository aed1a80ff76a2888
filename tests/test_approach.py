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
from octgrasp_nlp.cli.commands import main
from octgrasp_nlp.motion.approach import disc_obstacle, plan_approach, straight_start
from octgrasp_nlp.objects.collision import ObjectModel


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


def test_grasp_with_approach_plans_to_the_best_grasp_against_the_mesh(tmp_path, capsys, monkeypatch):
    """On the duck example the straight line from the straight arm is free:
    the JSON path runs from the straight arm to the best grasp, and no sample
    of it sinks deeper than delta (trimesh's signed distances, not FCL)."""
    from octgrasp_nlp.objects.loading import load_object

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
    import octgrasp_nlp.grasping.pipeline

    def no_search(*_args, **_kwargs):
        raise AssertionError("a bad --start is refused before the search")

    monkeypatch.setattr(octgrasp_nlp.grasping.pipeline, "grasp_object", no_search)
    assert main(args + ["--approach", "--start", "0,40,x,0,40,0,0,50,0"]) == 2
    assert capsys.readouterr().err.strip() == "error: start value 'x' is not a number"
    assert main(args + ["--approach", "--start", "0,100,0,0,40,0,0,50,0"]) == 2
    assert capsys.readouterr().err.strip() == "error: start is outside the arm's ranges"


def test_path_search_goes_round_a_wall_in_configuration_space():
    """RRT-Connect on a made-up obstacle: a wall across k1's range (the middle
    fifth of it) with a gap at the top of s1's.  The path found starts and ends
    where asked, every edge clears the wall when re-checked densely, it passes
    through the gap, the same seed gives the same path, and a search that can
    never pass ends at its budget with no path."""
    from octgrasp_nlp import octarm
    from octgrasp_nlp.motion.configpath import interpolate
    from octgrasp_nlp.motion.pathsearch import MAX_EDGES, search_path

    robot = octarm()
    lo, hi = robot.lower, robot.upper
    unit = lambda c: (c[..., 0, :2] - lo[0, :2]) / (hi[0, :2] - lo[0, :2])  # noqa: E731 (k1, s1) in [0, 1]

    def clear(a, b, count):
        u = unit(interpolate(a, b, np.linspace(0, 1, count)))
        return not np.any((np.abs(u[:, 0] - 0.5) < 0.1) & (u[:, 1] < 0.8))

    start = 0.5 * (lo + hi)
    goal = start.copy()
    start[0, :2] = lo[0, :2] + [0.1, 0.1] * (hi[0, :2] - lo[0, :2])
    goal[0, :2] = lo[0, :2] + [0.9, 0.1] * (hi[0, :2] - lo[0, :2])
    assert not clear(start, goal, 50)
    # nine dimensions, the wall in two: more edges than the default budget
    found = search_path(robot, start, goal, lambda a, b: clear(a, b, 50), seed=0, max_edges=10 * MAX_EDGES)
    path = found.waypoints
    assert path is not None
    np.testing.assert_allclose(path[0], start)
    np.testing.assert_allclose(path[-1], goal)
    assert all(clear(a, b, 2000) for a, b in zip(path[:-1], path[1:]))
    crossing = unit(np.concatenate([interpolate(a, b, np.linspace(0, 1, 200)) for a, b in zip(path[:-1], path[1:])]))
    assert crossing[np.abs(crossing[:, 0] - 0.5) < 0.1, 1].min() >= 0.8  # through the gap
    again = search_path(robot, start, goal, lambda a, b: clear(a, b, 50), seed=0, max_edges=10 * MAX_EDGES)
    np.testing.assert_array_equal(again.waypoints, path)
    blocked = search_path(robot, start, goal, lambda a, b: False, seed=3)
    assert blocked.waypoints is None and blocked.edges_checked == MAX_EDGES


def test_on_the_tilted_bottle_both_fixed_plans_are_refused_and_the_searched_one_is_free(tmp_path, capsys):
    """The bottle example (a real mesh, posed at a tilt): the straight line
    and reach-then-wrap from the straight arm sink section 3 into it, the
    searched plan does not.  Its path runs from the straight arm to the best
    grasp at the approach's resolution, and no sample of it sinks deeper than
    delta by trimesh's signed distances (not FCL: the planner's check)."""
    from octgrasp_nlp.objects.loading import load_object

    args = ["grasp", "problems/objects/bottle.toml", "--planes", "16", "--top", "1", "--no-timing"]
    assert main(args + ["--approach", "--json", "-"]) == 0
    data = json.loads(capsys.readouterr().out)
    approach = data["stats"]["approach"]
    names = [(p["name"], p["free"]) for p in approach["plans"]]
    assert names == [("straight", False), ("reach-then-wrap", False), ("searched", True)]
    assert approach["plan"] == "searched" and approach["free"]
    assert all(p["first_collision"]["section"] == 3 for p in approach["plans"][:2])
    path = np.array(approach["path"])
    np.testing.assert_allclose(path[-1], data["grasps"][0]["config"], atol=1e-12)
    np.testing.assert_allclose(path[0, :, 0], 0.0)
    points = np.array([backbone_points(c, 32) for c in path])
    assert np.max(np.linalg.norm(np.diff(points, axis=0), axis=-1)) <= approach["resolution_cm"] + 1e-9
    mesh = load_object("problems/objects/bottle.toml").mesh
    depths = np.array([tube_depth(mesh, c, data["width"] / 2) for c in path])
    assert depths.max() <= data["delta"] + 0.06  # the grasp presses by delta; capsules shrink by TOUCH_CM
    assert main(args + ["--approach"]) == 0  # the same seed: the same path, and the line says so
    assert f"approach: searched, free, {len(path)} samples" in capsys.readouterr().out


def test_a_start_inside_the_object_gets_a_searched_plan_that_says_so(case, tmp_path):
    problem, grasp, _start, disc = case
    start = grasp.copy()
    start[2, 0] = problem.robot.upper[2, 0]  # section 3 curled tighter than the circle: through the disc
    approach = plan_approach(disc, problem.robot, grasp, problem.model.first_on_circle, start=start)
    assert approach.chosen is None
    searched = approach.plans[-1]
    assert searched.name == "searched" and not searched.free
    assert searched.note == "the start penetrates the object"
    assert approach.to_dict()["plans"][-1]["note"] == "the start penetrates the object"
    # the picture shows the last plan with a path: reach-then-wrap, its first penetrating sample
    assert approach.plot(tmp_path / "refused.png", problem.circle).stat().st_size > 10_000


def test_a_grasp_results_object_is_taken_with_its_obstacles(tmp_path):
    """``plan_approach(result.object, ...)`` raised AttributeError: 'GraspObject' object has no
    attribute 'vertices' (a new user's, 2026-12-22; the docs named only ObjectModel, which was not
    importable from octgrasp_nlp). A GraspObject is now taken, its world's obstacles with it, and
    plans as its mesh with those obstacles does; another type is an InputError."""
    from octgrasp_nlp import InputError, grasp
    from octgrasp_nlp import ObjectModel as Exported
    from octgrasp_nlp.objects.obstacles import obstacle_model

    blocked = tmp_path / "blocked.toml"
    blocked.write_text(
        '[object]\nshape = "cylinder"\nradius = 20.0\nheight = 4.0\nat = [45.0, 37.5, 60.0]\n'
        "rotation = [0.0, -0.585217095432, 0.0]\n\n"
        '[[obstacle]]\nname = "block"\nshape = "box"\nextents = [4.0, 4.0, 4.0]\ntranslation = [-23.0, -22.5, -1.0]\n'
    )
    result = grasp(blocked, planes=4, top=1, mass=0, workers=1)
    best = result.grasps[0]
    first = best.model.first_on_circle
    taken = plan_approach(result.object, result.robot, best.config, first)
    world = obstacle_model(result.object.obstacles, result.object.clearance)
    told = plan_approach(result.object.mesh, result.robot, best.config, first, world=world)
    assert Exported is ObjectModel and [o.name for o in taken.world.obstacles] == ["block"]
    assert json.dumps(taken.to_dict()) == json.dumps(told.to_dict())
    with pytest.raises(InputError, match="obj must be a GraspObject, an ObjectModel or a trimesh mesh, not str"):
        plan_approach(str(blocked), result.robot, best.config, first)


def test_grasp_approach_grasp_plans_to_the_grasp_it_names(tmp_path, capsys):
    """``--approach`` planned only to grasp 0 (a new user's, 2026-12-22): ``--approach-grasp I``
    plans to grasp I; its path ends at that grasp, and an index past the last is one line, exit 2."""
    args = ["grasp", "problems/objects/duck.toml", "--planes", "16", "--top", "3", "--mass", "0.3", "--quiet"]
    out = tmp_path / "duck.json"
    assert main([*args, "--approach", "--approach-grasp", "1", "--json", str(out)]) == 0
    said = capsys.readouterr().out.splitlines()[-1]
    data = json.loads(out.read_text())
    approach = data["stats"]["approach"]
    assert approach["grasp"] == 1 and said.startswith("approach to grasp 1: ")
    assert approach["free"] and np.allclose(approach["path"][-1], data["grasps"][1]["config"], atol=1e-12)
    assert main([*args, "--approach", "--approach-grasp", "3"]) == 2  # refused before the search
    assert capsys.readouterr().err == "error: --approach-grasp 3 is past the grasps reported (--top 3)\n"
    assert main([*args[:-3], "--top", "9", "--mass", "0.3", "--planes", "2", "--quiet", "--approach",
                 "--approach-grasp", "8"]) == 2  # fmt: skip
    assert capsys.readouterr().err.endswith("grasp index 8 is out of range: duck has 4 grasp(s)\n")
    assert main([*args, "--approach-grasp", "1"]) == 2
    assert capsys.readouterr().err == "error: --approach-grasp is an option of --approach\n"


def test_a_grasp_the_arm_cannot_take_or_a_bad_index_is_refused_not_planned():
    """plan_approach returned a "free" path to s1 = 80 cm (the range is 28-42) and failed deep
    inside on a NaN, a model for the index or a robot of None (a user's trial, 2026-12-22)."""
    from octgrasp_nlp import InputError, grasp

    found = grasp("problems/objects/duck.toml", planes=16, top=1, mass=0.3)
    best = found.grasps[0]
    robot, config = found.robot, best.config
    long_s1 = config.copy()
    long_s1[0, 1] = 80.0
    bent = config.copy()
    bent[1, 0] = 0.2
    nan = config.copy()
    nan[0, 0] = math.nan
    outside, finite = "the grasp is outside the arm's ranges", "the grasp needs 9 finite numbers"
    for bad, said in [(long_s1, outside), (bent, outside), (nan, finite), (config[:2], finite)]:
        with pytest.raises(InputError, match=said):
            plan_approach(found.object, robot, bad, 2)
    for first in (3, -1, 2.0, True):
        with pytest.raises(InputError, match=r"first_on_circle must be a section index in \[0, 2\]"):
            plan_approach(found.object, robot, config, first)
    with pytest.raises(InputError, match="robot must be a Robot"):
        plan_approach(found.object, None, config, 2)
    # the 9-vector and the model are the grasp and its index
    flat = plan_approach(found.object, robot, config.reshape(-1), best.model)
    assert json.dumps(flat.to_dict()) == json.dumps(plan_approach(found.object, robot, config, 2).to_dict())
