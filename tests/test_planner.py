"""Re-planning as the object moves: warm answers equal the cold near search's."""

from __future__ import annotations

import importlib.util
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from helpers import table1_problem
from octgrasp_nlp import ObjectCircle, check_configuration, solve
from octgrasp_nlp.core.problem import Problem
from octgrasp_nlp.exact import background_grid as sentinel
from octgrasp_nlp.online.planner import Planner
from octgrasp_nlp.online.tracking import track_lines

ROOT = Path(__file__).resolve().parents[1]
REFERENCE = np.array([[0.01, 35.0, 0.5], [0.02, 35.0, 1.0], [0.0444, 53.5, 0.0]])


def moving(circle, steps, step_cm=0.8, turn_rad=0.015):
    """The circle moving along a fixed direction, its normal turning about a fixed axis."""
    direction = np.array([0.3, -0.8, 0.5]) / np.linalg.norm([0.3, -0.8, 0.5])
    axis = np.cross(circle.normal, [0.0, 1.0, 0.0])
    axis /= np.linalg.norm(axis)
    out = []
    for k in range(steps):
        angle = k * turn_rad
        normal = circle.normal * np.cos(angle) + np.cross(axis, circle.normal) * np.sin(angle)
        out.append(ObjectCircle(circle.center + k * step_cm * direction, normal, circle.radius))
    return out


def _bench_planner():
    """benchmarks/bench_planner.py as a module (its trajectories and reference)."""
    spec = importlib.util.spec_from_file_location("bench_planner", ROOT / "benchmarks" / "bench_planner.py")
    bench = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(bench)
    return bench


def same_as_cold(problem, circle, answer):
    cold = solve(Problem(problem.robot, problem.model, circle), objective="near", reference=answer.reference)
    return abs(cold.stats["distance"] - answer.distance) <= 1e-6


@pytest.mark.parametrize("reference", [None, REFERENCE], ids=["follow", "fixed"])
def test_warm_answers_equal_the_cold_search_over_a_moving_circle(reference):
    problem = table1_problem(1)
    planner = Planner(problem.robot, problem.model, reference=reference)
    answers = [planner.update(c) for c in moving(problem.circle, 12)]
    assert not answers[0].warm and answers[0].reason == "first update"
    assert sum(a.warm for a in answers[1:]) >= 10
    for circle, answer in zip(moving(problem.circle, 12), answers):
        assert answer.status == "ok"
        assert check_configuration(answer.config, problem.robot, problem.model, circle).accepted
        assert answer.check.accepted and same_as_cold(problem, circle, answer)
        assert answer.seconds > 0


@pytest.mark.parametrize("reference", [None, REFERENCE], ids=["follow", "fixed"])
def test_when_the_answers_family_ends_the_grid_recovers_the_cold_answer(reference):
    # Two steps of bench_planner.py's seed-1 trajectory (steps 94-95): the
    # answer's family leaves the ranges between them; the next grasp is
    # another family's, 0.6-0.8 away in the metric.
    problem = table1_problem(1)
    before = ObjectCircle([39.916134, 50.740892, 53.60672], [-0.72109048, 0.18480441, 0.66773935], 22.5)
    after = ObjectCircle([40.280837, 50.257709, 52.810777], [-0.73393717, 0.1878644, 0.65271984], 22.5)
    planner = Planner(problem.robot, problem.model, reference=reference)
    first = planner.update(before)
    answer = planner.update(after)
    assert first.kind == "full" and answer.kind == "recovered" and not answer.warm
    assert answer.reason == "the warm start failed: recovered from the grid"
    assert answer.status == "ok" and answer.check.accepted and same_as_cold(problem, after, answer)
    assert check_configuration(answer.config, problem.robot, problem.model, after).accepted
    assert planner.update(after).warm  # the recovered tracks serve the next update


def test_a_second_minimum_next_to_the_answer_is_found_at_once():
    # bench_planner.py's seed-2 trajectory with its fixed reference: at steps
    # 21-22 a minimum 0.09 from the answer's track (the same k1 rows) becomes
    # the nearest; the slice's rows alone found it three updates late.
    bench = _bench_planner()
    problem = table1_problem(1)
    circles = bench.trajectory(problem.robot, problem.circle, 23, seed=2)
    planner = Planner(problem.robot, problem.model, reference=bench.FIXED_REFERENCE)
    answers = [planner.update(circle) for circle in circles]
    assert all(a.warm for a in answers[1:])
    for step in (21, 22):
        assert same_as_cold(problem, circles[step], answers[step]), step


def test_a_grasp_born_at_a_range_end_is_found_at_once(monkeypatch):
    # Steps 68-69 of bench_planner.py's seed-5 trajectory with its fixed
    # reference: between them grasps with s2 at its upper end appear, 0.52
    # from the answer and 0.056 nearer the reference, at nodes that held no
    # grasp at step 68 (section 2 just outside its ranges there).  The slice's
    # rows alone miss them; the near nodes, re-evaluated every update, do not.
    problem = table1_problem(1)
    before = ObjectCircle([24.279325, 39.968557, 79.131389], [-0.42124535, -0.21615368, 0.88081209], 22.5)
    after = ObjectCircle([24.526703, 39.601914, 78.234519], [-0.42427803, -0.19663197, 0.88392535], 22.5)
    fixed = np.array([[0.01, 35.0, 0.5], [0.02, 35.0, 1.0], [0.0444, 53.5, 0.0]])  # bench_planner's
    default, answers = sentinel.NEAR, {}
    for near in (default, 0.0):
        monkeypatch.setattr(sentinel, "NEAR", near)
        planner = Planner(problem.robot, problem.model, reference=fixed)
        planner.update(before)
        answers[near] = planner.update(after)
    answer = answers[default]
    assert answer.kind == "warm" and answer.check.accepted and same_as_cold(problem, after, answer)
    assert answer.config[1, 1] == pytest.approx(problem.robot.upper[1, 1])
    assert answers[False].distance > answer.distance + 0.05  # without the near nodes: the farther grasp


def test_answers_equal_an_independent_multistart_on_a_trajectory_the_planner_was_not_tuned_on():
    # bench_planner.py's seed-7 trajectory (the planner's constants were tuned on seeds 0-5),
    # fixed reference, steps 0-4: a full search, warm updates, and at step 3 a family that
    # ends (recovered from the grid).  The reference answer is IPOPT alone from the reference
    # and 24 random starts: no family map, no closed-form grid, no Newton steps, no tracks.
    bench = _bench_planner()
    problem = table1_problem(1)
    circles = bench.trajectory(problem.robot, problem.circle, 5, seed=7)
    multistart = bench.MultistartReference(problem.robot, problem.model, 24)
    planner = Planner(problem.robot, problem.model, reference=bench.FIXED_REFERENCE)
    answers = [planner.update(circle) for circle in circles]
    assert [a.kind for a in answers] == ["full", "warm", "warm", "recovered", "warm"]
    for step, (circle, answer) in enumerate(zip(circles, answers)):
        found, config = multistart(circle, answer.reference, step)
        assert abs(answer.distance - found) <= bench.DISTANCE_TOL, step
        assert check_configuration(config, problem.robot, problem.model, circle).accepted


def test_the_multistart_finds_the_grasp_the_planner_misses_without_its_near_nodes(monkeypatch):
    # The reference can fail the planner: steps 68-69 of the seed-5 trajectory, fixed
    # reference (test_a_grasp_born_at_a_range_end_is_found_at_once): without the near nodes
    # the planner keeps a grasp 0.056 farther, and the multistart reports the nearer one.
    bench = _bench_planner()
    problem = table1_problem(1)
    before = ObjectCircle([24.279325, 39.968557, 79.131389], [-0.42124535, -0.21615368, 0.88081209], 22.5)
    after = ObjectCircle([24.526703, 39.601914, 78.234519], [-0.42427803, -0.19663197, 0.88392535], 22.5)
    monkeypatch.setattr(sentinel, "NEAR", 0.0)
    planner = Planner(problem.robot, problem.model, reference=bench.FIXED_REFERENCE)
    planner.update(before)
    missed = planner.update(after)
    found, config = bench.MultistartReference(problem.robot, problem.model, 24)(after, missed.reference)
    assert missed.distance > found + 0.05
    assert config[1, 1] == pytest.approx(problem.robot.upper[1, 1])  # s2 at its upper end, as the planner's own


def _with_and_without(monkeypatch, seed, steps, module, name, off):
    """The planner's last answer over the first ``steps`` circles of
    bench_planner.py's ``seed`` trajectory with its fixed reference: as it
    is, and with ``module.name`` set to ``off`` (a mechanism switched off).
    Returns (the circles, the answer as it is, the answer without)."""
    bench = _bench_planner()
    problem = table1_problem(1)
    circles = bench.trajectory(problem.robot, problem.circle, steps, seed=seed)
    answers = []
    for value in (getattr(module, name), off):
        monkeypatch.setattr(module, name, value)
        planner = Planner(problem.robot, problem.model, reference=bench.FIXED_REFERENCE)
        answers.append([planner.update(circle) for circle in circles][-1])
    answer = answers[0]
    assert answer.kind == "warm" and answer.check.accepted and same_as_cold(problem, circles[-1], answer)
    return circles, answer, answers[1]


def test_a_grasp_born_where_phi1s_roots_appear_is_found_at_once(monkeypatch):
    # Steps 93-94 of bench_planner.py's seed-3 trajectory with its fixed
    # reference: between them phi1's roots appear at nodes of rows the slice
    # does not hold (F gains a double root near phi1 = pi), and the grasps
    # born there are nearer than every track.  The whole grid's roots are
    # tested every update; without that test (roots everywhere, always: none
    # ever appears) the farther grasp is kept until the slice reaches those rows.
    everywhere = lambda basis, _circle: np.ones(len(basis), dtype=bool)  # noqa: E731
    _, answer, without = _with_and_without(monkeypatch, 3, 95, sentinel, "has_phi1_roots", everywhere)
    assert abs(answer.config[0, 2]) > 3.0  # phi1 near pi, where the roots appeared
    assert without.distance > answer.distance + 1e-3


def test_a_second_minimum_beside_the_answers_track_is_polished(monkeypatch):
    # Step 135 of bench_planner.py's seed-4 trajectory with its fixed
    # reference: the sentinel holds two minima within NOVELTY of the one
    # track, its own and one 0.03 from it; that one leads to a minimum 0.043
    # from the track's and 0.0007 nearer.  Without TWIN the track is kept.
    from octgrasp_nlp.online import polish_choice as watch

    _, answer, without = _with_and_without(monkeypatch, 4, 136, watch, "TWIN", np.inf)
    assert without.distance > answer.distance + 5e-4


def test_a_sliver_of_grasps_between_the_grids_nodes_is_found(monkeypatch):
    # Step 25 of bench_planner.py's seed-4 trajectory with its fixed
    # reference: the nearest grasps, 0.07 nearer than every track, have s1
    # and s2 at their upper ends and k1 within 1e-4 1/cm of where phi1's
    # roots appear: between two rows of the grid, whose nodes there hold
    # section 2 just past its length.  Polished from such a node, they are
    # found; without the sliver starts the farther grasp is kept.
    _, answer, without = _with_and_without(monkeypatch, 4, 26, sentinel, "SLIVER", 0.0)
    upper = table1_problem(1).robot.upper
    assert answer.config[0, 1] == pytest.approx(upper[0, 1]) and answer.config[1, 1] == pytest.approx(upper[1, 1])
    assert without.distance > answer.distance + 0.05


def test_a_jump_of_the_circle_or_of_the_reference_forces_the_full_search():
    problem = table1_problem(1)
    planner = Planner(problem.robot, problem.model)
    circles = moving(problem.circle, 3)
    for circle in circles:
        planner.update(circle)
    assert planner.last.warm
    jumped = ObjectCircle(circles[-1].center + [0.0, 0.0, 12.0], circles[-1].normal, circles[-1].radius)
    answer = planner.update(jumped)
    assert not answer.warm and "jumped" in answer.reason
    assert answer.status == "ok" and same_as_cold(problem, jumped, answer)
    answer = planner.update(jumped, reference=REFERENCE)
    assert not answer.warm and "reference moved" in answer.reason
    assert same_as_cold(problem, jumped, answer)
    assert planner.update(jumped, reference=REFERENCE).warm  # the same question again: warm


def test_track_lines_answers_every_line_and_reports_bad_ones():
    problem = table1_problem(1)
    good = {"center": problem.circle.center.tolist(), "normal": problem.circle.normal.tolist(), "radius": 22.5}
    moved = dict(good, center=(problem.circle.center + [0.5, 0.0, 0.0]).tolist())
    lines = [
        json.dumps(good),
        "",
        "{not json",
        json.dumps(dict(good, radius=-1.0)),
        json.dumps(dict(good, colour="red")),
        json.dumps(dict(moved, reference=[1.0])),
        json.dumps(moved),
        json.dumps(dict(good, center=[400.0, 0.0, 0.0])),
    ]
    out = list(track_lines(Planner(problem.robot, problem.model), lines, timing=False))
    assert [o["line"] for o in out] == [1, 3, 4, 5, 6, 7, 8]
    assert [o["status"] for o in out] == ["ok", "error", "error", "error", "error", "ok", "infeasible"]
    assert "radius" in out[2]["error"] and "colour" in out[3]["error"] and "9 numbers" in out[4]["error"]
    assert out[5]["warm"] and out[5]["distance"] < 0.1 and "seconds" not in out[5]
    assert out[6]["config"] is None and "jumped" in out[6]["reason"]
    assert out[6]["reason"].endswith("; the full search found no configuration on this circle")  # why none


def test_track_lines_bound_circles_as_problem_files_do():
    # A radius of 1e300 overflowed the closed form (a traceback, and the lines
    # after it unanswered); a centre of 1e9 cm was answered "infeasible".
    problem = table1_problem(1)
    good = {"center": problem.circle.center.tolist(), "normal": problem.circle.normal.tolist(), "radius": 22.5}
    lines = [
        json.dumps(dict(good, radius=1e300)),
        json.dumps(dict(good, center=[1e9, 0.0, 0.0])),
        json.dumps(dict(good, normal=[0.0, 0.0, 0.0])),
        json.dumps(good),
    ]
    out = list(track_lines(Planner(problem.robot, problem.model), lines, timing=False))
    assert [o["status"] for o in out] == ["error", "error", "error", "ok"]
    assert out[0]["error"] == "radius must be a positive number up to 1e+06 cm, got 1e+300"
    assert out[1]["error"].startswith("center [1000000000.0, 0.0, 0.0] is out of range")
    assert out[2]["error"] == "normal must not be the zero vector"


def test_the_track_command_reads_stdin_and_writes_one_line_each():
    problem = table1_problem(2)
    lines = [
        json.dumps(
            {
                "center": (problem.circle.center + [0.3 * k, 0, 0]).tolist(),
                "normal": [-0.84, 0.24, 0.48],
                "radius": 22.5,
            }
        )
        for k in range(3)
    ]
    run = subprocess.run(
        [sys.executable, "-m", "octgrasp_nlp", "track", "--reference", "0.02,38,-2.8,0.01,41,-2.9,0.0444,53.5,-2.3"],
        input="\n".join(lines + ["oops"]) + "\n",
        capture_output=True,
        text=True,
        check=True,
    )
    records = [json.loads(line) for line in run.stdout.splitlines()]
    assert [r["status"] for r in records] == ["ok", "ok", "ok", "error"]
    assert [r["warm"] for r in records[:3]] == [False, True, True]
    for record, line in zip(records[:3], lines):
        circle = ObjectCircle(**json.loads(line))
        assert check_configuration(np.array(record["config"]), problem.robot, problem.model, circle).accepted


def test_the_sentinels_near_nodes_are_those_with_a_solution_just_outside_section_2s_ranges():
    """Near nodes (re-evaluated every update) against the rule written out
    from closedform.candidates: some layer's solution exists with section 2
    outside its ranges by at most NEAR; and the grid's stored solutions are
    exactly the candidates inside every range."""
    from octgrasp_nlp.core.representation import section_slack
    from octgrasp_nlp.exact.closedform import candidates

    problem = table1_problem(1)
    robot = problem.robot
    s1_axis = np.linspace(*robot.sections[0].length, sentinel.COLUMNS)
    for circle in moving(problem.circle, 3):
        grid = sentinel.BackgroundGrid(robot, problem.model)
        grid.reset(circle, np.array([0.005, 0.02]))
        row, col = (a.reshape(-1) for a in np.meshgrid(np.arange(sentinel.ROWS), s1_axis, indexing="ij"))
        cand = candidates(circle, grid.kappa1[row], col)
        with np.errstate(invalid="ignore"):
            slack = np.min(section_slack(robot.sections[1], cand["kappa2"], cand["s2"]), axis=-1)  # (N, 4)
            near = np.any(cand["exists"] & (slack < 0) & (slack >= -sentinel.NEAR), axis=1)
            inside = cand["exists"] & (slack >= 0)
        assert near.sum() > 50
        np.testing.assert_array_equal(grid.near.reshape(-1), near)
        held = np.isfinite(grid.configs[..., 0, 0]).reshape(-1, 4)
        np.testing.assert_array_equal(held, inside)
        # every stored solution is a grasp, by forward kinematics (phi3 too)
        stored = grid.configs.reshape(-1, 3, 3)[held.reshape(-1)]
        assert all(check_configuration(c, robot, problem.model, circle).accepted for c in stored[::7])


def test_the_watch_chooses_below_the_answer_first_then_novel_then_a_twin():
    """watch.choose on made-up samples around one track (metric units: a
    step of the range's width / 100 in s1)."""
    from types import SimpleNamespace

    from octgrasp_nlp.online import polish_choice as watch

    robot = table1_problem(1).robot
    track_config = np.array([[0.01, 35.0, 0.5], [0.02, 35.0, 1.0], [0.0444, 53.5, 0.0]])
    track = SimpleNamespace(ident=1, distance=0.5, config=track_config)
    width = robot.upper[0, 1] - robot.lower[0, 1]

    def sample(steps):  # s1 moved by steps hundredths of its range: metric steps / 100
        config = track_config.copy()
        config[0, 1] += steps * width / 100
        return config

    def choose(offsets, dists, explained=None):
        samples = np.array([sample(k) for k in offsets])
        found = (samples, np.array(dists), np.arange(len(offsets)))
        fresh = watch.worth(found, [track], explained or {}, lambda c: [c])
        return watch.choose(found, fresh, [track], robot)

    assert choose([0.5, 20], [0.51, 0.49]) == 1  # below the answer: taken first
    assert choose([0.5, 20], [0.51, 0.52]) == 1  # the novel one (0.2 from the track)
    assert choose([0.5], [0.51]) is None  # the track's own sample
    assert choose([0.5, 3], [0.51, 0.515]) == 1  # a second one beside the track, 0.03 from it
    assert choose([0.5, 0.8], [0.51, 0.515]) is None  # both within TWIN: one minimum
    assert choose([20], [0.6]) is None  # beyond the discovery margin
    assert choose([0.5, 20], [0.51, 0.52], explained={1: 1}) is None  # led to the track before
    assert choose([0.5, 20], [0.51, 0.49], explained={1: 1}) == 1  # ... but nearer than it: another basin
    starts = (np.array([sample(20), sample(2)]), np.array([0.4, 0.45]), np.arange(2))
    kept, _, cells = watch.novel(starts, [track], 0.5, robot)
    assert list(cells) == [0] and kept[0][0, 1] == pytest.approx(sample(20)[0, 1])  # only the novel sliver start


def test_editing_an_answer_or_a_reused_circle_buffer_changes_nothing_kept():
    """An answer's config was the planner's own state (an in-place edit turned the next warm update
    into a recovery 4.3 away), and a circle kept the caller's array (a buffer reused for the next
    centre hid the jump from the planner and rewrote a result's circle): a user's trial, 2026-12-22."""
    from octgrasp_nlp import ObjectCircle, Planner, load_problem, solve

    problem = load_problem(ROOT / "problems" / "table1-row1.toml")
    circle = problem.circle
    moved = ObjectCircle(circle.center + [0.3, 0.0, 0.0], circle.normal, circle.radius)
    untouched = Planner(problem.robot, problem.model)
    untouched.update(circle)
    want = untouched.update(moved)
    edited = Planner(problem.robot, problem.model)
    first = edited.update(circle)
    first.config[:] = 0.0  # an in-place unit conversion, say
    got = edited.update(moved)
    assert (got.kind, got.distance) == (want.kind, want.distance) and want.kind == "warm"
    buffer = np.array(circle.center)
    kept = ObjectCircle(buffer, circle.normal, circle.radius)
    result = solve(type(problem)(problem.robot, problem.model, kept))
    buffer[0] += 5.0  # the next centre written into the same buffer
    assert result.to_dict()["circle"]["center"] == circle.center.tolist() and kept.center is not buffer
    jumped = Planner(problem.robot, problem.model)
    buffer[:] = circle.center
    jumped.update(ObjectCircle(buffer, circle.normal, circle.radius))
    buffer[0] += 7.0
    assert jumped.update(ObjectCircle(buffer, circle.normal, circle.radius)).reason.startswith("the circle jumped 7")
