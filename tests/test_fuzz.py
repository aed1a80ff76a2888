"""Fuzzing: bad input is an InputError (exit 2, one line), valid input an answer.

Properties, each over generated inputs:

- problem files (random and malformed TOML, wrong types, huge and tiny numbers,
  NaN/inf, degenerate normals, radii from 1e-6 to 1e6) load or raise InputError;
  through the CLI they exit 0 with verified solutions or "infeasible", or 2
  with one ``error:`` line;
- robot tables (inverted or empty ranges, NaN, 1 to 8 sections) build or raise
  InputError, and a built robot solves or answers "infeasible";
- pins at and beyond the bounds are accepted exactly when inside;
- meshes (random bytes, empty, degenerate, one triangle, open) load and grasp
  or raise InputError.

``HYPOTHESIS_PROFILE=fuzz`` (tests/conftest.py) runs the long campaign.
"""

import contextlib
import io
import json
import math
import warnings

import numpy as np
import pytest
import trimesh
from hypothesis import given
from hypothesis import strategies as st

from octgrasp_nlp import InputError, load_problem, problem_from_dict, solve
from octgrasp_nlp.cli.commands import main
from octgrasp_nlp.core.models import GraspModel, check_configuration
from octgrasp_nlp.core.robot import robot_from_dict
from octgrasp_nlp.grasping.pipeline import grasp_object
from octgrasp_nlp.objects.loading import load_object, make_object
from octgrasp_nlp.objects.mass import mesh_volume_cm3

ODD_FLOATS = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.floats(min_value=-1e6, max_value=1e6),
    st.sampled_from([0.0, -0.0, 1e-6, -1e-6, 1e6, 1e300, 5e-324, 22.5, 45.0]),
)
VALUES = st.one_of(
    ODD_FLOATS, st.integers(-10, 10), st.booleans(), st.text(max_size=5), st.lists(ODD_FLOATS, max_size=5)
)


def _toml_value(v):
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        if math.isnan(v):
            return "nan"
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)
    if isinstance(v, int):
        return str(v)
    if isinstance(v, str):
        return json.dumps(v)
    return "[" + ", ".join(_toml_value(x) for x in v) + "]"


@st.composite
def valid_problems(draw):
    model = draw(st.sampled_from([1, 1, 1, 2, 3]))
    center = draw(st.lists(st.floats(-150, 150), min_size=3, max_size=3))
    normal = draw(st.lists(st.floats(-1, 1), min_size=3, max_size=3).filter(lambda n: np.linalg.norm(n) > 1e-3))
    radius = draw(st.one_of(st.floats(1e-6, 1e6), st.floats(10.0, 60.0)))
    return {"model": model, "circle": {"center": center, "normal": normal, "radius": radius}}


#: Each field of a generated problem is kept (7 in 9), dropped (1 in 9) or replaced by an odd value.
KEEP, DROP, REPLACE = "keep", "drop", "replace"
FATES = st.sampled_from([KEEP] * 7 + [DROP, REPLACE])


@st.composite
def problem_fields(draw):
    """The fields of a problem file: a valid problem (:func:`valid_problems`), each field then
    kept, dropped or replaced by an odd value (wrong types, NaN and inf, huge and tiny numbers,
    degenerate normals); about a third keep every field."""
    base = draw(valid_problems())
    if draw(st.integers(0, 4)) == 0:
        base["situation"] = draw(st.sampled_from(["general", "special"]))
    odd = {
        "model": st.one_of(st.integers(-1, 5), VALUES),
        "situation": st.one_of(st.sampled_from(["general", "special", "odd"]), VALUES),
        "center": st.one_of(st.lists(ODD_FLOATS, min_size=3, max_size=3), VALUES),
        "normal": st.one_of(st.lists(ODD_FLOATS, min_size=3, max_size=3), VALUES),
        "radius": st.one_of(st.floats(1e-6, 1e6), VALUES),
    }
    fields = {key: base[key] for key in ("model", "situation") if key in base}
    circle = dict(base["circle"])
    for key in odd:
        table = circle if key in circle else fields
        fate = draw(FATES)
        if fate == DROP:
            table.pop(key, None)
        elif fate == REPLACE:
            table[key] = draw(odd[key])
    fields["circle"] = circle if draw(FATES) != REPLACE else draw(VALUES)  # a value, not a table
    return fields


@st.composite
def problem_texts(draw):
    """TOML problem files (:func:`problem_fields`), some with a broken line (bad TOML, an
    unknown robot preset), each with whether it is valid (:func:`valid_problem_fields`)."""
    fields = draw(problem_fields())
    lines = [f"{key} = {_toml_value(value)}" for key, value in fields.items() if not isinstance(value, dict)]
    if isinstance(fields.get("circle"), dict):
        lines += ["[circle]"] + [f"{key} = {_toml_value(value)}" for key, value in fields["circle"].items()]
    broken = draw(st.integers(0, 8)) == 0
    if broken:
        lines.append(draw(st.sampled_from(["[[[", "= 3", "x = ", "[robot]\npreset = 'octopus'", "\x00"])))
    return "\n".join(lines) + "\n", not broken and valid_problem_fields(fields)


def _is_number(value) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def _valid_vector(value, nonzero: bool) -> bool:
    """Three finite numbers, of length at most 1e6 cm and (a normal) not zero."""
    if not (isinstance(value, list) and len(value) == 3 and all(_is_number(v) for v in value)):
        return False
    if not all(math.isfinite(v) for v in value) or max(abs(v) for v in value) > 1e6:
        return False
    length = math.hypot(*value)
    return length <= 1e6 and (length > 1e-9 or not nonzero)


def valid_problem_fields(fields: dict) -> bool:
    """Whether a problem file of these fields is valid, by the rules of the design notes and
    the README, written out here (not taken from the loader): a model 1, 2 or 3 (an integer);
    a situation "general" or "special", special for Model 1 only; a [circle] of exactly a
    centre, a non-zero normal (three finite numbers each, within 1e6 cm) and a radius in
    (0, 1e6] cm."""
    model, circle = fields.get("model"), fields.get("circle")
    if not (_is_number(model) and isinstance(model, int) and 1 <= model <= 3):
        return False
    situation = fields.get("situation", "general")
    if situation not in ("general", "special") or (situation == "special" and model != 1):
        return False
    if not isinstance(circle, dict) or set(circle) != {"center", "normal", "radius"}:
        return False
    radius = circle["radius"]
    return (
        _valid_vector(circle["center"], nonzero=False)
        and _valid_vector(circle["normal"], nonzero=True)
        and _is_number(radius)
        and math.isfinite(radius)
        and 0 < radius <= 1e6
    )


@given(problem_texts())
def test_problem_files_load_exactly_when_valid(tmp_path_factory, generated):
    text, valid = generated
    path = tmp_path_factory.mktemp("p") / "p.toml"
    path.write_text(text)
    if not valid:
        with pytest.raises(InputError) as caught:
            load_problem(path)
        assert str(caught.value) and "\n" not in str(caught.value)
        return
    problem = load_problem(path)
    assert problem.circle.radius > 0 and abs(np.linalg.norm(problem.circle.normal) - 1) < 1e-12


#: The methods that handle each OctArm model, as the README describes them (not taken from
#: models.METHOD_SUPPORT): the NLP handles every model; the co-spherical reduction (exact) and
#: the paper's Algorithm 1 (sweep) have constructions for Models 1 and 2 only.
HANDLED = {"nlp": (1, 2, 3), "exact": (1, 2), "sweep": (1, 2)}
#: One flaw a valid problem or its command line may be given, and a word its error must name.
FLAWS = {
    "radius": (st.sampled_from([0.0, -1.0, -1e-6, 2e6, math.inf, math.nan]), "radius"),
    "normal": (st.sampled_from([[0.0, 0.0, 0.0], [0.0, math.nan, 1.0], [2e6, 0.0, 0.0]]), "normal"),
    "center": (st.sampled_from([[2e6, 0.0, 0.0], [0.0, math.inf, 0.0], [8e5, 8e5, 0.0]]), "center"),
    "model": (st.sampled_from([0, 4, -1, 1.5, "one", True]), "model"),
    "method": (st.sampled_from(["exact", "sweep"]), "model 3"),  # on Model 3, which neither handles
    "pin": (st.sampled_from([0.05, -0.03, math.nan]), "pin"),  # k1's range is [-0.0189, 0.0228]
}


def _problem_file(folder, data) -> str:
    circle = data["circle"]
    path = folder / "p.toml"
    path.write_text(
        f"model = {_toml_value(data['model'])}\n[circle]\ncenter = {_toml_value(circle['center'])}\n"
        f"normal = {_toml_value(circle['normal'])}\nradius = {_toml_value(circle['radius'])}\n"
    )
    return str(path)


#: Seconds a generated problem is given: the search for a circle without a grasp can take 64
#: IPOPT starts of 200 iterations each (5-15 s here); the limit makes such answers partial.
CLI_TIME_LIMIT = 1.0


def _solve_cli(folder, data, method, pin_k1=None):
    """``octgrasp solve`` of the problem (in this process): (exit code, stderr, the JSON or None)."""
    out = folder / "out.json"
    args = ["solve", _problem_file(folder, data), "--method", method, "--starts", "1", "--json", str(out)]
    args += ["--time-limit", str(CLI_TIME_LIMIT)]
    if method == "sweep" and data["model"] == 1 or pin_k1 is not None:
        args += ["--pin-k1", repr(0.0228 if pin_k1 is None else pin_k1), "--pin-phi1", "-2.7"]
    err_buffer, out_buffer = io.StringIO(), io.StringIO()
    with contextlib.redirect_stderr(err_buffer), contextlib.redirect_stdout(out_buffer):
        code = main(args)
    return code, err_buffer.getvalue(), json.loads(out.read_text()) if out.exists() else None


@st.composite
def handled_problems(draw):
    """A valid problem and a method that handles its model."""
    data = draw(valid_problems())
    return data, draw(st.sampled_from([m for m, models in HANDLED.items() if data["model"] in models]))


@given(handled_problems())
def test_cli_answers_every_valid_problem_with_verified_solutions(tmp_path_factory, generated):
    data, method = generated
    code, err, result = _solve_cli(tmp_path_factory.mktemp("c"), data, method)
    assert code == 0 and "error" not in err and "Traceback" not in err, (code, err)
    assert result["status"] in ("ok", "infeasible", "partial")
    assert (result["status"] == "partial") == bool(result["stats"].get("stopped_by_time_limit"))
    assert result["status"] != "ok" or result["solutions"]
    problem = problem_from_dict(data)
    for sol in result["solutions"]:
        check = check_configuration(np.array(sol["config"]), problem.robot, problem.model, problem.circle)
        assert check.accepted


@st.composite
def flawed_problems(draw):
    """A valid problem with one flaw (:data:`FLAWS`): (problem, method, pin on k1 or None, the
    word its error must name)."""
    data, method = draw(handled_problems())
    flaw = draw(st.sampled_from(sorted(FLAWS)))
    value, word = draw(FLAWS[flaw][0]), FLAWS[flaw][1]
    pin = None
    if flaw in ("radius", "normal", "center"):
        data["circle"][flaw] = value
    elif flaw == "model":
        data["model"] = value
        method = "nlp"
    elif flaw == "method":
        data["model"], method = 3, value
    else:
        data["model"], pin = 1, value
        method = draw(st.sampled_from(["nlp", "exact", "sweep"]))
    return data, method, pin, word


@given(flawed_problems())
def test_cli_refuses_every_flawed_problem_with_one_error_line(tmp_path_factory, generated):
    data, method, pin, word = generated
    code, err, result = _solve_cli(tmp_path_factory.mktemp("c"), data, method, pin)
    assert code == 2 and err.startswith("error: ") and err.count("\n") == 1, (code, err)
    assert word in err and result is None, err


@st.composite
def robot_tables(draw):
    """Robot tables of 1 to 8 sections: a third drawn within plausible ranges (valid, with
    curvature ranges about 0 and lengths of 5-60 cm), the others with odd numbers (inverted
    or empty ranges, NaN, inf, huge and tiny values)."""
    n = draw(st.integers(1, 8))
    plausible = draw(st.integers(0, 2)) == 0
    sections = []
    for _ in range(n):
        if plausible:
            k_lo, k_hi = draw(st.floats(-0.1, 0.0)), draw(st.floats(0.0, 0.1))
            s_lo = draw(st.floats(5.0, 40.0))
            s_hi = draw(st.floats(s_lo, 60.0))
        else:
            k_lo = draw(st.one_of(st.floats(-0.1, 0.0), ODD_FLOATS))
            k_hi = draw(st.one_of(st.floats(0.0, 0.1), ODD_FLOATS))
            s_lo = draw(st.one_of(st.floats(-5.0, 40.0), ODD_FLOATS))
            s_hi = draw(st.one_of(st.floats(10.0, 60.0), st.just(s_lo), ODD_FLOATS))
        sections.append({"kappa": [k_lo, k_hi], "length": [s_lo, s_hi]})
    return {"sections": sections, "width": 6.0 if plausible else draw(st.one_of(st.just(6.0), ODD_FLOATS))}


def valid_robot_table(table: dict) -> bool:
    """Whether a generated robot table is valid, by the rules the README gives for robot
    files (written out here, not taken from robot_from_dict): per section finite ranges
    lo <= hi, lengths in (0, 1e6] cm, |kappa| <= 1e3 1/cm; a finite width whose half exceeds
    the default delta, 0.5 cm."""
    for section in table["sections"]:
        (k_lo, k_hi), (s_lo, s_hi) = section["kappa"], section["length"]
        if not all(math.isfinite(v) for v in (k_lo, k_hi, s_lo, s_hi)):
            return False
        if not (k_lo <= k_hi and 0 < s_lo <= s_hi <= 1e6 and max(abs(k_lo), abs(k_hi)) <= 1e3):
            return False
    width = table["width"]
    return math.isfinite(width) and width / 2 > 0.5


@given(robot_tables(), st.floats(5.0, 80.0))
def test_robots_build_exactly_when_valid_and_built_ones_answer(table, radius):
    if not valid_robot_table(table):
        with pytest.raises(InputError) as caught:
            robot_from_dict(table)
        assert str(caught.value) and "\n" not in str(caught.value)
        return
    robot = robot_from_dict(table)
    problem = problem_from_dict(
        {"model": 1, "circle": {"center": [30.0, 0.0, 60.0], "normal": [0.0, 1.0, 0.0], "radius": radius}},
        robot=robot,
    )
    result = solve(problem, starts=2, time_limit=1.0)
    assert result.status in ("ok", "infeasible", "partial")
    assert (result.status == "partial") == bool(result.stats.get("stopped_by_time_limit"))
    for s in result.solutions:
        assert s.check.accepted and robot.contains(s.config)


@given(st.floats(-0.05, 0.05), st.floats(-4.0, 4.0))
def test_pins_are_accepted_exactly_inside_their_ranges(k1, phi1):
    problem = problem_from_dict(
        {"model": 1, "circle": {"center": [45.0, 37.5, 60.0], "normal": [-0.55, 0.0, 0.83], "radius": 22.5}}
    )
    inside = -0.0189 <= k1 <= 0.0228 and -math.pi <= phi1 <= math.pi
    try:
        result = solve(problem, method="exact", pin_k1=k1, pin_phi1=phi1)
    except InputError as exc:
        assert not inside and "outside its range" in str(exc)
        return
    assert inside and result.status in ("ok", "infeasible")
    model = GraspModel(1, 3)
    for s in result.solutions:
        assert check_configuration(s.config, problem.robot, model, problem.circle).accepted


@st.composite
def meshes(draw):
    n_vertices = draw(st.integers(0, 8))
    vertices = draw(
        st.lists(st.lists(st.floats(-30, 30), min_size=3, max_size=3), min_size=n_vertices, max_size=n_vertices)
    )
    faces = []
    if n_vertices >= 3:
        faces = draw(st.lists(st.lists(st.integers(0, n_vertices - 1), min_size=3, max_size=3), max_size=6))
    return np.array(vertices, float).reshape(-1, 3), np.array(faces, int).reshape(-1, 3)


@given(meshes(), st.lists(st.floats(-60, 60), min_size=3, max_size=3))
def test_odd_meshes_grasp_exactly_when_they_have_faces(mesh_data, offset):
    """A mesh given by a script (finite vertices within 30 cm): an InputError exactly when it
    has no face, else an answer, whatever its faces (repeated, degenerate, open), given its mass;
    by default (its mass from its volume) an InputError asking for the mass exactly when it
    encloses no volume."""
    vertices, faces = mesh_data
    mesh = trimesh.Trimesh(vertices=vertices, faces=faces, process=False)
    place = np.array(offset) + [40.0, 0.0, 50.0]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        if len(faces) == 0:
            with pytest.raises(InputError, match="has no faces"):
                make_object(mesh, place)
            return
        obj = make_object(mesh, place)
        result = grasp_object(obj, planes=4, top=1, time_limit=2.0, mass=0.2)
        assert result.status in ("ok", "infeasible", "partial")
        if mesh_volume_cm3(obj.mesh)[0] > 0:
            assert grasp_object(obj, planes=4, top=1, time_limit=2.0).status in ("ok", "infeasible", "partial")
        else:
            with pytest.raises(InputError, match=r"encloses no volume .*give --mass KG"):
                grasp_object(obj, planes=4, top=1, time_limit=2.0)


@given(st.binary(max_size=300), st.sampled_from([".stl", ".obj", ".ply", ".glb", ".off"]))
def test_random_bytes_as_mesh_files(tmp_path_factory, data, suffix):
    path = tmp_path_factory.mktemp("m") / f"m{suffix}"
    path.write_bytes(data)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        try:
            load_object(path)
        except InputError as exc:
            assert str(exc) and "\n" not in str(exc)


# Regressions: inputs the long fuzz campaign found, kept as plain tests.


def test_regression_absurd_section_length_is_an_input_error():
    import pytest

    with pytest.raises(InputError, match="beyond a physical arm"):
        robot_from_dict({"sections": [{"kappa": [0.0, 0.09375], "length": [1.0, 4.564361224954104e154]}]})


def test_regression_sweep_with_nothing_found_is_infeasible():
    problem = problem_from_dict(
        {"model": 1, "circle": {"center": [0.0, 0.0, 1.0], "normal": [0.0, 1.0, 0.0], "radius": 13.0}}
    )
    assert solve(problem, method="sweep", pin_k1=0.0228, pin_phi1=-2.7).status == "infeasible"


def test_regression_cut_of_a_degenerate_mesh_has_a_finite_circle():
    from octgrasp_nlp.objects.crosssections import bounding_circle_of_cut

    mesh = trimesh.Trimesh(
        vertices=[[0.0, 0, 0], [0, 1, 0], [0, 0, 2]], faces=[[0, 0, 1], [0, 0, 2], [0, 1, 1]], process=False
    )
    cut = bounding_circle_of_cut(mesh, np.zeros(3), np.array([1.0, 0.0, 0.0]))
    assert cut is None or (np.all(np.isfinite(cut[0])) and math.isfinite(cut[1]))


@pytest.mark.parametrize(
    "vertices",
    [
        [[0.0, 0, 0], [0, 0, 0], [0, 0, 0]],  # every vertex at one point: no lever arm, no area
        [[0.0, 0, 0], [1, 0, 0], [2, 0, 0]],  # collinear: faces of zero area
    ],
)
def test_regression_flat_meshes_are_searched_without_error(vertices):
    """Found by the fuzz campaign (2,000 examples): a mesh of zero area made
    the k-d samples' probabilities NaN, one of zero extent the torque scale
    undefined; both are answers now, given a mass (they enclose no volume to weigh)."""
    mesh = trimesh.Trimesh(vertices=vertices, faces=[[0, 1, 2]], process=False)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        obj = make_object(mesh, np.array([40.0, 0.0, 50.0]))
    result = grasp_object(obj, planes=4, top=1, time_limit=2.0, mass=0.2)
    assert result.status in ("ok", "infeasible", "partial")
