"""Options that once had no effect, or another than the docs said (issue 20, item 9): the
starts of a problem without closed-form seeds, the grasp search's method and objective per
model, ``GraspResult.plot(contacts=...)``, and strict JSON everywhere, ``track`` included."""

from __future__ import annotations

import ast
import io
import json
import sys
from pathlib import Path

import numpy as np
import pytest
import trimesh

from octgrasp_nlp import InputError, load_object, problem_from_dict, solve
from octgrasp_nlp.cli.commands import main
from octgrasp_nlp.core.models import on_circle_lengths
from octgrasp_nlp.core.options import GraspOptions
from octgrasp_nlp.exact.k1s1_grid import s1_families
from octgrasp_nlp.exact.resolutions import SEARCH_S1_GRID
from octgrasp_nlp.grasping import search
from octgrasp_nlp.grasping.pipeline import grasp_object
from octgrasp_nlp.objects.loading import make_object
from octgrasp_nlp.online.plananswer import PlanAnswer
from octgrasp_nlp.online.planner import Planner
from octgrasp_nlp.online.tracking import json_lines
from octgrasp_nlp.viz.views import views

ROOT = Path(__file__).resolve().parents[1]
DISC = ROOT / "problems" / "objects" / "disc.toml"
#: Model 3 has no closed-form seed: Sobol starts are the NLP's only starts.
MODEL3 = {"model": 3, "circle": {"center": [45.0, 0.0, 0.0], "normal": [0.0, 1.0, 0.0], "radius": 45.0}}
#: A Model-1 circle out of reach: the family map (the seeds) is empty.
FAR = {"model": 1, "circle": {"center": [300.0, 0.0, 60.0], "normal": [0.0, 0.0, 1.0], "radius": 22.5}}


def test_starts_are_used_as_given_and_zero_is_refused_where_nothing_could_start(tmp_path, capsys):
    # an explicit count was raised to 64 wherever no closed-form seed exists
    assert solve(problem_from_dict(MODEL3), starts=2).stats["random_calls"] == 2
    with pytest.raises(InputError, match="starts = 0 leaves the nlp method no start: model 3 of a 3-section arm"):
        solve(problem_from_dict(MODEL3), starts=0)
    path = tmp_path / "model3.toml"
    path.write_text("model = 3\n[circle]\ncenter = [45.0, 0.0, 0.0]\nnormal = [0.0, 1.0, 0.0]\nradius = 45.0\n")
    assert main(["solve", str(path), "--starts", "0"]) == 2
    out, err = capsys.readouterr()
    assert out == "" and err.count("\n") == 1 and err.startswith("error: starts = 0 leaves the nlp method no start")
    # where seeds exist but none was found for this circle, 0 means no IPOPT call, and says so
    far = solve(problem_from_dict(FAR), starts=0)
    assert far.status == "infeasible" and far.stats["ipopt_calls"] == 0
    assert far.stats["reason"] == "no closed-form seed for this circle and starts = 0: no IPOPT start was made"
    assert solve(problem_from_dict(FAR), starts=2).stats["random_calls"] == 2


def test_min_s1_without_the_nlp_is_refused(capsys):
    for method in ("exact", "sweep"):
        with pytest.raises(InputError, match=f"objective min-s1 needs method nlp: {method} does not optimise"):
            GraspOptions(method=method, objective="min-s1")
        GraspOptions(method=method, objective="max-wrap")  # satisfied by every configuration (below)
    assert main(["grasp", str(DISC), "--planes", "4", "--method", "sweep", "--objective", "min-s1"]) == 2
    out, err = capsys.readouterr()
    assert out == "" and err.count("\n") == 1 and err.startswith("error: objective min-s1 needs method nlp")


def test_the_grasp_search_says_where_its_members_come_from(monkeypatch):
    disc = load_object(DISC)
    found = {m: grasp_object(disc, planes=4, top=3, method=m) for m in ("nlp", "exact")}
    searched = found["nlp"].stats["searched"]
    assert searched > 0 and found["nlp"].stats["polished"] == 0
    for method in ("nlp", "exact"):
        assert found[method].stats["member_sources"] == {"1": {"exact-grid": searched}}
    # the exact reduction seeds the NLP and is exact already: nlp and exact give the same grasps
    assert [g.config.tolist() for g in found["nlp"].grasps] == [g.config.tolist() for g in found["exact"].grasps]
    grasp = found["exact"].grasps[0]
    members, _ = s1_families(found["exact"].robot, grasp.circle, SEARCH_S1_GRID)
    assert np.min(np.abs(members - grasp.config).max(axis=(1, 2))) == 0.0
    # sweep: the paper's Algorithm 1 gives the members (at a 10 % step here: 3 % takes 14 s a circle)
    calls = []

    def quicker_solve(problem, **options):
        calls.append(solve(problem, **options, sweep_step=0.1))
        return calls[-1]

    monkeypatch.setattr(search, "solve", quicker_solve)
    swept = grasp_object(disc, planes=1, refine=0, max_solves=1, method="sweep")
    assert swept.stats["member_sources"] == {"1": {"sweep": 1}}
    assert [c.method for c in calls] == ["sweep"] and swept.grasps
    assert any(np.array_equal(s.config, swept.grasps[0].config) for s in calls[0].solutions)


def test_max_wrap_chooses_as_feasible_on_model_1_since_every_member_wraps_the_most():
    disc = load_object(DISC)
    best = grasp_object(disc, planes=4, top=3)  # max-wrap, the default
    robot, circle = best.robot, best.grasps[0].circle
    configs, _ = s1_families(robot, circle, SEARCH_S1_GRID)
    assert len(configs) > 50
    longest = on_circle_lengths(robot, best.grasps[0].model, circle.radius)  # the paper's rule, [s3]
    np.testing.assert_allclose(configs[:, 2, 1], longest[0], rtol=0, atol=1e-12)
    feasible = grasp_object(disc, planes=4, top=3, objective="feasible")
    assert [g.config.tolist() for g in feasible.grasps] == [g.config.tolist() for g in best.grasps]


def test_model_2_members_come_from_the_method_asked_for():
    mesh = trimesh.creation.cylinder(radius=30.0, height=6.0, sections=64)
    obj = make_object(mesh, at=np.array([35.0, 0.0, 35.0]), rotation=np.array([0.0, -1.2, 0.0]))
    for method in ("nlp", "exact"):
        sources = grasp_object(obj, planes=8, top=1, method=method).stats["member_sources"]
        assert set(sources) == {"2"} and set(sources["2"]) == {method}


def test_the_grasp_picture_takes_contacts(tmp_path):
    result = grasp_object(load_object(DISC), planes=4, top=1)
    own = result.grasps[0].contact_points
    assert len(own) > 3

    def drawn(fig) -> list[np.ndarray]:
        first = [ax for ax in fig.axes if ax.get_title()][0]
        return [np.asarray(c.get_offsets()) for c in first.collections if "contact" in c.get_label()]

    face_on = views(result.grasps[0].circle)[0]  # a true projection: tests/test_pictures.py
    (mine,) = drawn(result.figure())
    np.testing.assert_allclose(mine, face_on(own), atol=1e-9)
    assert drawn(result.figure(contacts=False)) == []
    points = np.array([[45.0, 37.5, 60.0], [40.0, 30.0, 55.0]])
    (given,) = drawn(result.figure(contacts=points))
    np.testing.assert_allclose(given, face_on(points), atol=1e-9)
    png = result.plot(tmp_path / "disc.png", 0, contacts=points)  # the README's call: a TypeError before
    assert png.read_bytes()[:4] == b"\x89PNG"
    with pytest.raises(InputError, match=r"contacts must be \(k, 3\) finite points in cm, got shape \(3,\)"):
        result.figure(contacts=np.zeros(3))


def _broken_update(self, circle, reference=None):
    """An answer with a NaN in it: what a bug would give."""
    return PlanAnswer("ok", np.full((3, 3), np.nan), 0.0, None, "warm", "")


def test_track_writes_strict_json_even_when_an_answer_holds_a_nan(monkeypatch, capsys):
    circle = json.dumps({"center": [45.0, 37.5, 60.0], "normal": [-0.55, 0.0, 0.83], "radius": 22.5})
    monkeypatch.setattr(Planner, "update", _broken_update)
    robot = problem_from_dict(FAR).robot
    lines = list(json_lines(Planner(robot, 1), [circle, "", "{oops"], timing=False))
    records = [json.loads(line, parse_constant=lambda name: pytest.fail(f"{name} in JSON")) for line in lines]
    assert [(r["line"], r["status"]) for r in records] == [(1, "error"), (3, "error")]
    assert records[0]["error"].startswith("the answer held a non-finite number (a bug")
    monkeypatch.setattr(sys, "stdin", io.StringIO(circle + "\n"))
    assert main(["track"]) == 0
    (line,) = capsys.readouterr().out.splitlines()
    assert "NaN" not in line and json.loads(line)["status"] == "error"


def _json_calls_without_strictness(path: Path) -> list[str]:
    found = []
    for node in ast.walk(ast.parse(path.read_text())):
        func = getattr(node, "func", None)
        is_json = isinstance(func, ast.Attribute) and getattr(func.value, "id", "") == "json"
        if is_json and func.attr in ("dump", "dumps"):
            strict = any(k.arg == "allow_nan" and getattr(k.value, "value", None) is False for k in node.keywords)
            if not strict:
                found.append(f"{path.relative_to(ROOT)}:{node.lineno}")
    return found


def test_every_json_writer_is_strict():
    files = sorted((ROOT / "octgrasp_nlp").rglob("*.py")) + sorted((ROOT / "benchmarks").glob("*.py"))
    assert len(files) > 50
    assert [where for path in files for where in _json_calls_without_strictness(path)] == []


def test_a_gravity_whose_squares_overflow_or_underflow_keeps_its_direction():
    """``--gravity 0 0 1e300`` (a new user's, 2026-12-22): its squares overflowed, the unit vector
    came out 0 and the search stopped with an internal error (exit 1)."""
    from octgrasp_nlp.core.options import GraspOptions

    assert GraspOptions(gravity=(0.0, 0.0, 1e300)).gravity == (0.0, 0.0, 1.0)
    assert GraspOptions(gravity=(1e200, 0.0, 0.0)).gravity == (1.0, 0.0, 0.0)
    assert GraspOptions(gravity=(0.0, 1e-200, -1e-200)).gravity == pytest.approx((0.0, 0.5**0.5, -(0.5**0.5)))
    assert GraspOptions(gravity=(0.0, 0.0, -9.81)).gravity == (0.0, 0.0, -1.0)
