"""Determinism, limits and side effects. (The README's and docs' examples run as their own tests:
tests/docexamples.py, tests/test_docs.py.)"""

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from octgrasp_nlp import load_problem, solve
from octgrasp_nlp.cli.commands import main

ROOT = Path(__file__).resolve().parents[1]
ROW1 = str(ROOT / "problems" / "table1-row1.toml")
ROW3 = str(ROOT / "problems" / "table1-row3.toml")


@pytest.mark.parametrize("args", [["solve", ROW1, "--seed", "3"], ["solve", ROW3, "--seed", "5"]])
def test_same_seed_same_json_bytes(args, tmp_path):
    a, b = tmp_path / "a.json", tmp_path / "b.json"
    assert main(args + ["--json", str(a), "--no-timing"]) == 0
    assert main(args + ["--json", str(b), "--no-timing"]) == 0
    assert a.read_bytes() == b.read_bytes()
    assert "seconds" not in json.loads(a.read_text())


def test_time_limit_returns_what_it_has_as_partial():
    result = solve(load_problem(ROW1), time_limit=1e-3)
    assert result.status == "partial" and result.stats["stopped_by_time_limit"]
    for s in result.solutions:  # still verified
        assert s.check.residual < 1e-6
    assert solve(load_problem(ROW1)).status == "ok"


def test_the_tool_writes_only_its_output_paths(tmp_path):
    home, work = tmp_path / "home", tmp_path / "work"
    home.mkdir()
    work.mkdir()
    env = dict(os.environ, HOME=str(home), XDG_CACHE_HOME=str(home / ".cache"), MPLCONFIGDIR=str(home / "mpl"))
    out = work / "out.json"
    for args in (["solve", ROW1, "--json", str(out)], ["compare", ROW3, "--json", str(out)]):
        proc = subprocess.run([sys.executable, "-m", "octgrasp_nlp", *args], cwd=work, env=env, capture_output=True)
        assert proc.returncode == 0, proc.stderr
    assert sorted(p.name for p in work.iterdir()) == ["out.json"]
    assert list(home.rglob("*")) == []


def test_options_values_are_the_api_and_keywords_still_work():
    """solve(problem, options=SolveOptions(...)) and grasp(mesh, options=GraspOptions(...)) give what
    the same keywords give; both at once is refused."""
    from octgrasp_nlp import GraspOptions, InputError, SolveOptions, grasp, load_problem, solve

    problem = load_problem(ROOT / "problems" / "table1-row1.toml")
    by_value = solve(problem, options=SolveOptions(method="exact"))
    by_keyword = solve(problem, method="exact")
    assert by_value.method == "exact" and by_value.to_json(timing=False) == by_keyword.to_json(timing=False)
    with pytest.raises(InputError, match="not both"):
        solve(problem, method="exact", options=SolveOptions(method="exact"))
    disc = ROOT / "problems" / "objects" / "disc.toml"
    settings = {"planes": 4, "top": 2}
    one = grasp(disc, options=GraspOptions(**settings))
    two = grasp(disc, **settings)
    assert one.to_json(timing=False) == two.to_json(timing=False) and one.grasps
    with pytest.raises(InputError, match="not both"):
        grasp(disc, planes=4, options=GraspOptions(planes=4))


def test_a_script_s_wrong_types_are_input_errors_not_attribute_errors():
    """A new user's scripts (2026-12-21): a dict as pose or options and a path as robot raised
    AttributeError deep inside; numbers as text passed in vectors while refused as scalars; a
    placement given with a GraspObject was dropped without a word."""
    import numpy as np
    import trimesh

    from octgrasp_nlp import InputError, grasp, load_object
    from octgrasp_nlp.objects.pose import Pose

    ball = trimesh.creation.icosphere(subdivisions=2, radius=0.15)
    disc = load_object("problems/objects/disc.toml")
    cases = [
        (lambda: grasp(ball, pose={"units": "m"}), "pose must be a Pose (objects.Pose(units=..., at=...)), not dict"),
        (lambda: grasp(ball, options={"planes": 8}), "options must be a GraspOptions (or give its fields as keywords)"),
        (lambda: grasp(ball, units="m", at=(30, 37.5, 60), robot="problems/arm4.toml", planes=4), "robot must be a"),
        (lambda: grasp(ball, units="m", at=("30", "37.5", "60")), "at (cm) must be three numbers, got ('30'"),
        (lambda: Pose(rotation=("0", "0", "1")), "rotation vector (rad) must be three numbers"),
        (lambda: Pose(at="306"), "at (cm) must be three numbers, got '306'"),
        (lambda: grasp(disc, at=(30, 37.5, 60)), "at given with a GraspObject, which is posed already: give it to"),
        (lambda: grasp(disc, units="m", scale=2.0), "units, scale given with a GraspObject"),
    ]
    for call, message in cases:
        with pytest.raises(InputError) as raised:
            call()
        assert str(raised.value).startswith(message) or message in str(raised.value), str(raised.value)
    # numbers, numpy's included, are still numbers
    assert Pose(at=np.array([30.0, 37.5, 60.0])).at == Pose(at=(30, 37.5, np.float32(60.0))).at == (30.0, 37.5, 60.0)


THREADS = """
from concurrent.futures import ThreadPoolExecutor
from octgrasp_nlp import grasp, load_problem, solve
problems = [load_problem(f"problems/{n}.toml") for n in ("table1-row1", "table1-row2")]
alone = [solve(p).to_json(timing=False) for p in problems]
with ThreadPoolExecutor(2) as pool:
    both = list(pool.map(lambda p: solve(p, objective="min-s1").to_json(timing=False), problems * 2))
print(both == [solve(p, objective="min-s1").to_json(timing=False) for p in problems] * 2)
with ThreadPoolExecutor(2) as pool:
    print(list(pool.map(lambda p: solve(p).to_json(timing=False), problems * 3)) == alone * 3)
objects = ["problems/objects/disc.toml", "problems/objects/box.toml"]
alone = [grasp(o, planes=16, top=3, mass=0.5, workers=1).to_json(timing=False) for o in objects]
with ThreadPoolExecutor(2) as pool:
    print(list(pool.map(lambda o: grasp(o, planes=16, top=3, mass=0.5, workers=1).to_json(timing=False),
                        objects * 2)) == alone * 2)
"""


def test_calls_from_two_threads_give_the_answers_they_give_alone():
    """Two threads calling solve crashed the process (CasADi), and two calling grasp made HiGHS
    fail and a load margin come back 0 (a user's trial, 2026-12-22): the entry points now run one at
    a time (runtime.serial). In a process of its own, so that a crash fails this test."""
    run = subprocess.run([sys.executable, "-c", THREADS], capture_output=True, text=True, cwd=ROOT, timeout=600)
    assert run.returncode == 0, run.stderr[-2000:]
    assert run.stdout.split() == ["True", "True", "True"]


def test_numpy_scalars_are_numbers_and_wrong_types_are_said_in_one_line(tmp_path):
    """A pipeline's numbers come as numpy scalars (np.int64(4), np.float32(0.7)): they were refused
    ("starts must be a non-negative integer, got np.int64(4)"), and a path, a tuple or a mesh where
    an object was wanted failed deep inside (a user's trial, 2026-12-22)."""
    import numpy as np
    import trimesh

    from octgrasp_nlp import InputError, ObjectCircle, Planner, World, grasp, load_object, make_object

    problem = load_problem(ROOT / "problems" / "table1-row1.toml")
    want = solve(problem, starts=4, seed=3).to_json(timing=False)
    assert solve(problem, starts=np.int64(4), seed=np.int32(3)).to_json(timing=False) == want
    pinned = solve(problem, pin_k1=np.float64(0.0228), pin_phi1=np.float32(-2.62), starts=np.int64(0))
    assert pinned.to_json(timing=False) == solve(problem, pin_k1=0.0228, pin_phi1=float(np.float32(-2.62)),
                                                 starts=0).to_json(timing=False)  # fmt: skip
    disc = ROOT / "problems" / "objects" / "disc.toml"
    plain = grasp(disc, planes=4, top=2, mass=0.5, friction=0.5, workers=1).to_json(timing=False)
    numpy = grasp(disc, planes=np.int64(4), top=np.int32(2), mass=np.float64(0.5), friction=np.float32(0.5),
                  workers=np.int64(1)).to_json(timing=False)  # fmt: skip
    assert numpy == plain
    down = grasp(disc, planes=4, top=2, mass=0.5, gravity=np.array([0.0, 0.0, -1.0]), workers=1)  # an array stays one
    assert down.to_json(timing=False) == plain
    world = World(clearance=np.float32(0.5), support=np.float64(-3.5))
    assert (world.clearance, world.support) == (0.5, -3.5) and type(world.clearance) is float
    assert Planner(problem.robot, model=np.int64(1), starts=np.int64(4)).grasp_model.number == 1
    with pytest.raises(InputError, match=r"problem must be a Problem \(load_problem\(path\) reads a file\), not str"):
        solve("problems/table1-row1.toml")
    with pytest.raises(InputError, match=r"circle must be an ObjectCircle\(center, normal, radius\), not tuple"):
        Planner(problem.robot, 1).update((problem.circle.center, problem.circle.normal, 22.5))
    with pytest.raises(InputError, match="load_object reads a file: give its path, not a Trimesh"):
        load_object(trimesh.creation.box())
    bad = trimesh.Trimesh([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 99999]], process=False)
    with pytest.raises(InputError, match=r"has faces naming vertices it does not have \(indices must be 0..2\)"):
        make_object(bad)
    with pytest.raises(InputError, match="obstacles are mesh files"):
        World(obstacles=(trimesh.creation.box(),))
    assert World(obstacles="wall.stl").obstacles == ("wall.stl",)  # one path, not its letters
    with pytest.raises(InputError, match=r"obstacles must be mesh paths \(a tuple or a list\), not int"):
        World(obstacles=5)
    with pytest.raises(InputError, match=r"time limit must be a positive, finite number of seconds \(None: no limit\)"):
        solve(problem, time_limit=float("inf"))
    found = grasp(disc, planes=4, top=2, mass=0.5, workers=1)
    for index in (5, -1, 1.0):
        with pytest.raises(InputError, match=f"grasp index {index!r} is out of range: disc has 2 grasp"):
            found.plot(tmp_path / "g.png", index)
    assert isinstance(ObjectCircle(np.float32([1, 2, 3]), np.float32([0, 0, 2]), np.float32(5)).radius, float)
