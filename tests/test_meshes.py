"""Meshes as users bring them (issue 10): units, placement, warnings, object-file keys,
pictures, 3-D scenes, and the command line's small courtesies."""

from __future__ import annotations

import json
import subprocess
import sys
import warnings
from decimal import Decimal
from pathlib import Path

import numpy as np
import pytest
import trimesh
from scipy.spatial.transform import Rotation

from octgrasp_nlp import InputError, load_object, load_problem, octarm, solve, suitable_models
from octgrasp_nlp.cli.commands import COMMANDS, main
from octgrasp_nlp.core.circle import model_radii, wrappable_radii
from octgrasp_nlp.grasping.pipeline import grasp_object
from octgrasp_nlp.objects.loading import make_object, to_cm
from octgrasp_nlp.objects.placement import placement_warnings
from octgrasp_nlp.viz.plot import axis_limits, family_map_figure, grasp_figure, solutions_figure

ROOT = Path(__file__).resolve().parents[1]
ROW1 = ROOT / "problems" / "table1-row1.toml"
ROW3 = ROOT / "problems" / "table1-row3.toml"
TABLE1_AT = ["45", "37.5", "60"]
TILT = ["0", "-0.585217095432", "0"]  # turns z onto Table I row 1's normal [-0.55, 0, 0.83]
FAST = ["--planes", "8", "--wrap", "0.7", "--top", "1", "--no-timing", "--mass", "0"]  # geometry: weightless


def _obj_text(mesh: trimesh.Trimesh, exponent: int) -> str:
    """OBJ text of ``mesh`` (cm) with every coordinate rounded to 1e-4 cm and written as the
    same decimal digits times 10**exponent: the same numbers in another unit."""
    ticks = np.round(np.asarray(mesh.vertices) * 1e4).astype(int)
    lines = ["v " + " ".join(str(Decimal(int(t)).scaleb(exponent - 4)) for t in row) for row in ticks]
    lines += ["f " + " ".join(str(i + 1) for i in face) for face in mesh.faces]
    return "\n".join(lines) + "\n"


def _disc_files(tmp_path: Path) -> dict[str, Path]:
    """A disc of radius 20 cm, 4 cm thick, centred at the origin, as OBJ files in cm, mm and m
    (one folder per unit, one file name)."""
    disc = trimesh.creation.cylinder(radius=20.0, height=4.0, sections=48)
    files = {}
    for unit, exponent in (("cm", 0), ("mm", 1), ("m", -2)):
        (tmp_path / unit).mkdir()
        files[unit] = tmp_path / unit / "disc.obj"
        files[unit].write_text(_obj_text(disc, exponent))
    return files


def _grasp_json(capsys, *args: str) -> str:
    assert main(["grasp", *args, "--json", "-"]) == 0
    return capsys.readouterr().out


def test_to_cm_moves_the_decimal_point_instead_of_multiplying():
    assert 0.453 * 100 != 45.3  # why: a product rounds
    assert to_cm([0.453, 1e-20, -2.5e-3], "m").tolist() == [45.3, 1e-18, -0.25]
    assert to_cm([453.0, 0.1], "mm").tolist() == [45.3, 0.01]
    with pytest.raises(InputError, match="unknown units 'km' .known: mm, cm, m"):
        to_cm([1.0], "km")


def test_units_reproduce_the_cm_answer_byte_for_byte(tmp_path, capsys):
    files = _disc_files(tmp_path)
    outputs = {
        unit: _grasp_json(capsys, str(path), "--units", unit, "--at", *TABLE1_AT, "--rotate", *TILT, *FAST)
        for unit, path in files.items()
    }
    data = json.loads(outputs["cm"])
    assert data["status"] == "ok" and data["point"] == [45.0, 37.5, 60.0] and data["warnings"] == []
    assert data["grasps"][0]["circle"]["radius"] == pytest.approx(22.5, abs=1e-3)
    assert outputs["mm"] == outputs["cm"] and outputs["m"] == outputs["cm"]


def test_units_in_an_object_file_scale_its_sizes_exactly(tmp_path, capsys):
    texts = {"cm": "radius = 20.0\nheight = 4.0\n", "m": 'units = "m"\nradius = 0.2\nheight = 0.04\n'}
    outputs = {}
    for unit, sizes in texts.items():
        (tmp_path / unit).mkdir()
        path = tmp_path / unit / "disc.toml"
        path.write_text(
            f'[object]\nshape = "cylinder"\n{sizes}at = [45.0, 37.5, 60.0]\nrotation = [0.0, -0.585217095432, 0.0]\n'
        )
        outputs[unit] = _grasp_json(capsys, str(path), *FAST)
    assert json.loads(outputs["cm"])["status"] == "ok" and outputs["m"] == outputs["cm"]
    # the CLI's --units replaces the file's
    assert load_object(tmp_path / "m" / "disc.toml", units="cm").mesh.extents.max() == pytest.approx(0.4)


def test_at_puts_the_grasp_point_there():
    box = trimesh.creation.box(extents=[0.2, 0.3, 0.4])
    obj = make_object(box, rotation=np.array([0.3, 0.0, 0.2]), at=np.array([30.0, 20.0, 70.0]), units="m")
    assert obj.point.tolist() == [30.0, 20.0, 70.0] and obj.point_source == "centre of mass"
    np.testing.assert_allclose(obj.mesh.center_mass, [30.0, 20.0, 70.0], atol=1e-9)
    turned = Rotation.from_rotvec([0.3, 0.0, 0.2]).apply(box.vertices * 100.0)  # scaled, then rotated
    np.testing.assert_allclose(obj.mesh.vertices, turned + [30.0, 20.0, 70.0], atol=1e-9)
    # a file's grasp point (the mug's handle) moves with the object
    mug = ROOT / "problems" / "objects" / "mug.toml"
    as_written = load_object(mug)
    moved = load_object(mug, at=np.array([50.0, 30.0, 55.0]))
    assert moved.point.tolist() == [50.0, 30.0, 55.0] and moved.point_source == "grasp point"
    shift = moved.mesh.vertices - as_written.mesh.vertices
    np.testing.assert_allclose(shift, np.broadcast_to([5.0, -7.5, -5.0], shift.shape), atol=1e-9)
    # ... and with a translation that replaces the file's: the handle's centre is 20.5 cm off the body's
    assert load_object(mug, translation=np.zeros(3)).point.tolist() == [20.5, 0.0, 0.0]
    # a grasp point given with at is a point of the object rotated but not yet moved: (0, 5, 0) of
    # a 30 x 20 x 40 cm box (turned by 90 degrees about z) goes to (40, 0, 60)
    quarter = np.array([0.0, 0.0, np.pi / 2])
    handle = make_object(
        box, rotation=quarter, grasp_point=np.array([0.0, 5.0, 0.0]), at=np.array([40.0, 0, 60]), units="m"
    )
    np.testing.assert_allclose(handle.mesh.bounds, [[25.0, -15.0, 40.0], [55.0, 5.0, 80.0]], atol=1e-9)
    with pytest.raises(InputError, match="translation or at"):
        load_object(mug, translation=np.zeros(3), at=np.zeros(3))


def test_translate_and_at_together_are_refused(capsys):
    mug = str(ROOT / "problems" / "objects" / "mug.stl")
    assert main(["grasp", mug, "--translate", "1", "2", "3", "--at", "4", "5", "6"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: ") and err.count("\n") == 1 and "--at" in err


def test_wrappable_radii_bound_what_suitable_models_accepts():
    arm = octarm()
    r_min, r_max = wrappable_radii(arm)  # the default: wrap at least 0.7 pi r
    assert r_min == pytest.approx(1 / 0.0808) and r_max == pytest.approx(139.5 / (0.7 * np.pi))
    assert model_radii(arm)[2] == pytest.approx((1 / 0.0379, 97.5 / (0.7 * np.pi)))
    assert model_radii(arm, 1.0, "paper")[2] == pytest.approx((1 / 0.0379, 97.5 / np.pi))
    for wrap in (0.3, 0.5, 0.7, 1.0):
        low, high = wrappable_radii(arm, wrap)
        radii = np.linspace(1.0, 400.0, 40000)
        accepted = radii[[bool(suitable_models(r, arm, wrap)) for r in radii]]
        assert low - 0.01 <= accepted.min() <= low + 0.02 and high - 0.02 <= accepted.max() <= high + 0.01
        assert not suitable_models(low * 0.999, arm, wrap) and not suitable_models(high * 1.001, arm, wrap)
    # a >= 1.5: no model's sections are both long enough and able to bend that tightly
    assert np.isnan(wrappable_radii(arm, 1.5)[0]) and not any(suitable_models(r, arm, 1.5) for r in range(1, 400))


def _bottle(radius: float = 0.1, height: float = 0.3) -> trimesh.Trimesh:
    return trimesh.creation.cylinder(radius=radius, height=height, sections=64)


def test_a_metre_mesh_read_as_cm_says_pass_units_m(tmp_path, capsys):
    stl = tmp_path / "bottle.stl"
    _bottle().export(stl)
    assert main(["grasp", str(stl), "--planes", "4", "--json", "-"]) == 0
    captured = capsys.readouterr()
    data = json.loads(captured.out)
    assert data["status"] == "infeasible"
    small = [w for w in data["warnings"] if "too small" in w]
    assert len(small) == 1 and f"warning: {small[0]}" in captured.err
    assert "below the smallest object circle it wraps, 12.38 cm (Model 1, wrap a = 0.7)" in small[0]
    assert "measures 0.2 x 0.2 x 0.3 (x, y, z, read as cm): if it is in metres, pass --units m" in small[0]


def test_a_millimetre_mesh_read_as_cm_says_pass_units_mm():
    obj = make_object(_bottle(120.0, 300.0), at=np.array([45.0, 37.5, 60.0]), name="bottle")
    note, base = placement_warnings(obj)  # centred there, a 2.4 m bottle also sits on the base
    assert base.startswith("bottle overlaps the arm's base")
    assert note.startswith("bottle is too large for this arm: every cut through its grasp point holds a disc")
    assert "above the largest object circle it wraps, 63.43 cm (Model 3, wrap a = 0.7)" in note
    assert note.endswith("measures 240 x 240 x 300 (x, y, z, read as cm): if it is in millimetres, pass --units mm")


def test_a_mesh_on_the_base_and_one_out_of_reach_are_named():
    mug = load_object(ROOT / "problems" / "objects" / "mug.stl")
    (note,) = placement_warnings(mug)
    assert note.startswith("mug overlaps the arm's base: the base point (0, 0, 0) is inside it; move it with --at")
    assert note.endswith("(for the OctArm, --at 30 37.5 60 suits objects it can wrap)")
    near = make_object(trimesh.creation.box(extents=[20, 20, 20]), np.array([0.0, 0.0, 12.0]), name="box")
    assert "is 2.00 cm from its surface, less than w/2 = 3 cm" in placement_warnings(near)[0]
    far = make_object(trimesh.creation.box(extents=[20, 20, 20]), np.array([500.0, 0.0, 0.0]), name="far")
    # finding 3: a ball 60 cm wide, open (faces removed), centred on the base: 30 cm from its surface, inside
    # its convex hull; moved 43 cm off (its box still holds the base), outside the hull and 13 cm from it
    ball = trimesh.creation.icosphere(subdivisions=3, radius=30.0)
    ball.update_faces(np.arange(len(ball.faces)) >= 8)
    assert not ball.is_watertight
    (note,) = placement_warnings(make_object(ball, np.zeros(3), name="ball"))
    assert note.startswith("ball overlaps the arm's base: the base point (0, 0, 0) is inside its convex hull (the mesh")
    off = [
        w for w in placement_warnings(make_object(ball, np.array([25.0, 25.0, 25.0]), name="off")) if "overlaps" in w
    ]
    assert off == []
    result = grasp_object(far, planes=4)
    assert result.object.warnings == [
        "far's grasp point is 500 cm from the arm's base, beyond the arm's total length 139.5 cm; move it with "
        "--at X Y Z (where its grasp point goes, cm) or --translate X Y Z (for the OctArm, --at 30 37.5 60 suits "
        "objects it can wrap)"
    ]
    assert far.warnings == []  # the caller's object is left alone
    assert placement_warnings(load_object(ROOT / "problems" / "objects" / "disc.toml"), wrap=0.7) == []


@pytest.mark.parametrize(
    "text, message",
    [
        ('[object]\nshape = "sphere"\nradius = 10.0\ntranslate = [1.0, 2.0, 3.0]\n', "did you mean translation?"),
        ('[object]\nshape = "sphere"\nradius = 10.0\ngrasp_piont = [0.0, 0.0, 0.0]\n', "did you mean grasp_point?"),
        ('[object]\nshape = "box"\nradius = 10.0\n', "radius is a key of shape cylinder or capsule or sphere"),
        ('[object]\nshape = "sphere"\nradius = 1.0\n[pose]\nat = [1.0, 2.0, 3.0]\n', "unknown key pose in"),
        ('[object]\nshape = "sphere"\nradius = 1.0\n[object.pose]\nx = 1\n', "unknown key pose in [object]"),
        ('[object]\nshape = "sphere"\nradius = 1.0\nunits = "km"\n', "unknown units 'km' (known: mm, cm, m)"),
        (
            '[object]\nshape = "sphere"\nradius = 1.0\nat = [1.0, 2.0, 3.0]\ntranslation = [1.0, 2.0, 3.0]\n',
            "gives translation and at",
        ),
        ('[object]\nshape = "torus"\n', "needs shape = one of cylinder, capsule, sphere, box, mesh, got 'torus'"),
        ((ROOT / "problems" / "table1-row1.toml").read_text(), "is a problem file (model, [circle])"),
    ],
)
def test_object_files_reject_unknown_keys_naming_the_known(tmp_path, capsys, text, message):
    path = tmp_path / "thing.toml"
    path.write_text(text)
    assert main(["grasp", str(path), "--planes", "4"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: ") and err.count("\n") == 1 and message in err, err


def test_the_unknown_key_message_lists_the_shapes_keys(tmp_path):
    path = tmp_path / "ball.toml"
    path.write_text('[object]\nshape = "sphere"\nradius = 10.0\ntranslate = [1.0, 2.0, 3.0]\n')
    with pytest.raises(InputError) as caught:
        load_object(path)
    assert str(caught.value) == (
        'unknown key translate in [object] (shape = "sphere") (known: shape, radius, units, scale, translation, '
        "rotation, at, grasp_point, mass, density); did you mean translation?"
    )


def _drawn_points(ax) -> np.ndarray:
    """Every point a panel draws: its lines, scatters and polygons (matplotlib's own data)."""
    points = [line.get_xydata() for line in ax.lines]
    for collection in ax.collections:
        points += [np.asarray(collection.get_offsets())] + [path.vertices for path in collection.get_paths()]
    return np.concatenate([np.reshape(p, (-1, 2)) for p in points])


def _check_views(fig) -> None:
    """Two flat projections, one scale (equal spans), and every drawn point inside both."""
    views = [ax for ax in fig.axes if ax.get_title()]
    assert [ax.name for ax in views] == ["rectilinear", "rectilinear"]
    for ax in views:
        limits = np.array([ax.get_xlim(), ax.get_ylim()])
        np.testing.assert_allclose(np.diff(limits, axis=1).ravel(), np.diff(limits[:1], axis=1)[0, 0], rtol=1e-9)
        drawn = _drawn_points(ax)
        assert len(drawn) > 100
        assert np.all(drawn >= limits[:, 0]) and np.all(drawn <= limits[:, 1])
        assert any(np.allclose(p, 0.0) for p in drawn)  # the base is drawn
    assert [ax.get_title() for ax in views] == [
        "onto the circle's plane, seen from +n",
        "onto the plane of u and n: the circle edge-on, seen from -v",
    ]
    assert {t.get_text() for t in fig.legends[0].get_texts()} >= {"arm base (0, 0, 0)"}


def test_axis_limits_are_equal_and_contain_every_point():
    rng = np.random.default_rng(0)
    for _ in range(20):
        points = rng.normal(size=(50, 3)) * rng.uniform(0.1, 100.0, size=3) + rng.uniform(-50, 50, size=3)
        limits = axis_limits(points)
        assert np.all(points >= limits[:, 0]) and np.all(points <= limits[:, 1])
        np.testing.assert_allclose(np.diff(limits, axis=1).ravel(), np.diff(limits[:1], axis=1)[0, 0])


def test_the_grasp_picture_shows_everything_twice():
    disc = load_object(ROOT / "problems" / "objects" / "disc.toml")
    result = grasp_object(disc, planes=8, wrap=0.7, top=1, mass=0.0)
    grasp = result.grasps[0]
    contacts = np.array([[45.0, 37.5, 60.0], [30.0, 30.0, 50.0]])
    fig = grasp_figure(result.object.mesh, grasp.circle, grasp.config, "disc", contacts=contacts)
    _check_views(fig)
    labels = {t.get_text() for t in fig.legends[0].get_texts()}
    assert labels >= {"object", "section 1", "section 2", "section 3", "2 contact(s)", "object circle, r = 22.5 cm"}


def test_the_solve_picture_holds_the_base_and_the_arms_top():
    """The old picture cut off the base at z = 0 and the top of the arm."""
    result = solve(load_problem(ROW1))
    fig = solutions_figure(result.problem.circle, [s.config for s in result.solutions], [0, 1], "row 1")
    _check_views(fig)


def test_the_family_map_spans_the_whole_box_and_model2_gets_a_violation_picture(tmp_path):
    problem = load_problem(ROW1)
    ax = family_map_figure(problem, None, None, {}).axes[0]
    assert ax.get_xlim()[0] < -np.pi and ax.get_xlim()[1] > np.pi
    from octgrasp_nlp import compare  # noqa: PLC0415 (the slow part of this test)

    png = compare(load_problem(ROW3), starts=2).plot(tmp_path / "row3.png")
    assert png.read_bytes()[:4] == b"\x89PNG"


def test_scene_of_the_best_grasp_and_of_a_solution(tmp_path, capsys):
    glb, html = tmp_path / "disc.glb", tmp_path / "row1.html"
    disc = str(ROOT / "problems" / "objects" / "disc.toml")
    assert main(["grasp", disc, *FAST, "--scene", str(glb)]) == 0
    names = set(trimesh.load(glb).geometry)  # the grasp's contact points too
    assert names == {"object", "section-1", "section-2", "section-3", "object-circle", "contacts", "base"}
    assert main(["solve", str(ROW1), "--scene", str(tmp_path / "row1.glb")]) == 0
    assert set(trimesh.load(tmp_path / "row1.glb").geometry) == names - {"object", "contacts"}
    assert main(["solve", str(ROW1), "--scene", str(html)]) == 0
    assert html.read_text().lstrip().lower().startswith("<!doctype html>") and "section 3:" in html.read_text()
    capsys.readouterr()
    assert main(["solve", str(ROW1), "--scene", str(tmp_path / "row1.png")]) == 2
    assert "must end in .glb or .html" in capsys.readouterr().err
    assert not (tmp_path / "row1.png").exists()


def test_scene_without_a_grasp_shows_where_the_object_sits(tmp_path):
    far = make_object(trimesh.creation.box(extents=[20, 20, 20]), np.array([500.0, 0.0, 0.0]), name="far")
    result = grasp_object(far, planes=4)
    assert result.status == "infeasible"
    assert set(trimesh.load(result.scene(tmp_path / "far.glb")).geometry) == {"object", "base"}
    row1 = solve(load_problem(ROW1))
    row1.solutions = []
    assert set(trimesh.load(row1.scene(tmp_path / "none.glb")).geometry) == {"object-circle", "base"}


def test_bare_octgrasp_prints_the_usage_on_stderr():
    proc = subprocess.run([sys.executable, "-m", "octgrasp_nlp"], capture_output=True, text=True, cwd=ROOT)
    assert proc.returncode == 2 and proc.stdout == ""
    assert proc.stderr.startswith("usage: octgrasp")
    listed = proc.stderr.split("{", 1)[1].split("}", 1)[0].split(",")
    assert {"solve", "compare", "grasp", "batch"} <= set(listed) and set(listed) == set(COMMANDS)


def test_the_argument_module_repeats_the_numerical_modules_constants_exactly():
    """arguments.py repeats a few constants so that --help imports no numpy; they must not drift."""
    from octgrasp_nlp.batch import reach
    from octgrasp_nlp.cli import arguments
    from octgrasp_nlp.objects import loading as objects

    assert arguments.REACH_PLANES == reach.REACH_PLANES
    assert set(arguments.UNIT_CHOICES) == set(objects.UNITS)


@pytest.mark.parametrize("command", ["solve", "compare"])
def test_solve_given_a_mesh_or_an_object_file_points_to_grasp(command, capsys):
    for path, kind in (("mug.stl", "is a mesh"), ("disc.toml", "is an object file ([object] table)")):
        target = str(ROOT / "problems" / "objects" / path)
        assert main([command, target]) == 2
        err = capsys.readouterr().err
        assert err == f"error: {target} {kind}, not a problem file: use octgrasp grasp {target}\n"


def test_solve_given_a_urdf_or_an_mjcf_model_points_to_grasp(tmp_path, capsys):
    """A robotics package's object description given to solve is named for what it is (it was
    "not valid TOML"), and grasp is the command that says which mesh it holds."""
    urdf = tmp_path / "duck.urdf"
    urdf.write_text('<robot name="duck"><link name="base"/></robot>\n')
    mjcf = tmp_path / "milk.xml"
    mjcf.write_text('<mujoco model="milk"><asset><mesh file="milk.stl"/></asset></mujoco>\n')
    for path, what in ((urdf, "a URDF"), (mjcf, "a MuJoCo model (MJCF)")):
        assert main(["solve", str(path)]) == 2
        assert capsys.readouterr().err == (
            f"error: {path} is {what}, not a problem file: octgrasp grasp {path} names the mesh it holds and the "
            "options that grasp it\n"
        )


def test_batch_takes_units_and_at(tmp_path, capsys):
    files = _disc_files(tmp_path)
    out = tmp_path / "out.jsonl"
    args = ["batch", str(files["m"].parent), "--out", str(out), "--units", "m", "--at", *TABLE1_AT]
    assert main([*args, "--rotate", *TILT, *FAST]) == 0
    header, record = [json.loads(line) for line in out.read_text().splitlines()]
    assert header["format"] == "octgrasp-batch" and header["options"]["units"] == "m"
    assert record["status"] == "ok" and record["point"] == [45.0, 37.5, 60.0] and record["warnings"] == []


def test_the_picture_without_a_grasp_shows_the_arms_size():
    """A metre mesh read as cm is a dot beside the arm held straight up."""
    fig = grasp_figure(_bottle(), None, None, "no grasp", reach=octarm().reach)
    views = [ax for ax in fig.axes if ax.get_title()]
    assert [ax.get_title() for ax in views] == ["from above (+z)", "from the front (-y)"]
    assert views[1].get_ylim()[1] >= 139.5 and views[1].get_ylim()[0] <= -0.15  # z, from the front
    assert "the arm held straight up (139.5 cm)" in {t.get_text() for t in fig.legends[0].get_texts()}


def _obj_split_at_every_uv(mesh: trimesh.Trimesh) -> str:
    """OBJ text of a mesh whose every face corner has its own texture coordinate, as a
    textured export has along its seams: trimesh reads a vertex per (position, uv) pair."""
    lines = [f"v {x!r} {y!r} {z!r}" for x, y, z in mesh.vertices.tolist()]
    lines += [f"vt {(k % 7) / 7!r} {(k % 5) / 5!r}" for k in range(3 * len(mesh.faces))]
    lines += [
        "f " + " ".join(f"{v + 1}/{3 * f + c + 1}" for c, v in enumerate(face))
        for f, face in enumerate(mesh.faces.tolist())
    ]
    return "\n".join(lines) + "\n"


def test_a_mesh_split_at_its_texture_seams_is_closed_and_weighed_by_its_own_volume(tmp_path):
    """A closed L-shaped block (not convex: its hull is 7/6 of it) written with a texture
    coordinate per face corner loads open from trimesh; merged by position it is the closed
    block again: its centre of mass (not its surface centroid), the mass of its own volume
    (the closed form, not the hull's) and no warning that it is open."""
    corners = np.array([[0, 0], [20, 0], [20, 10], [10, 10], [10, 20], [0, 20]], dtype=float)
    block = trimesh.creation.extrude_triangulation(
        corners, np.array([[0, 1, 3], [1, 2, 3], [0, 3, 5], [3, 4, 5]]), 10.0
    )
    assert block.is_watertight and abs(block.volume - 3000.0) < 1e-6
    path = tmp_path / "block.obj"
    path.write_text(_obj_split_at_every_uv(block))
    raw = trimesh.load(str(path))
    assert not raw.is_watertight and len(raw.vertices) > len(block.vertices)  # as trimesh reads it: split
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no "not watertight" warning
        obj = load_object(path, at=np.array([40.0, 40.0, 60.0]))
    assert obj.mesh.is_watertight and len(obj.mesh.vertices) == len(block.vertices)
    assert obj.point_source == "centre of mass"
    # the L of three 10 cm cubes, centred at (5, 5), (15, 5) and (5, 15): its centre of mass is at `at`
    assert np.allclose(obj.point, [40.0, 40.0, 60.0]) and np.allclose(obj.mesh.center_mass, obj.point, atol=1e-9)
    assert np.allclose(obj.mesh.center_mass - obj.mesh.bounds[0], [25 / 3, 25 / 3, 5.0])
    result = grasp_object(obj, planes=8, top=1, workers=1)
    assert result.mass.source == "density x mesh volume"
    assert abs(result.mass.mass_kg - 1000.0 * 3000.0e-6) < 1e-9  # 3,000 cm^3 of water: 3 kg


def test_a_mesh_open_whatever_its_seams_stays_as_it_is():
    """An open box (no lid) has nothing to close: it is kept with its own vertices, and is
    still said to be open."""
    box = trimesh.creation.box((10.0, 10.0, 10.0))
    top = np.flatnonzero(box.face_normals[:, 2] > 0.5)
    open_box = trimesh.Trimesh(box.vertices, np.delete(box.faces, top, axis=0), process=False)
    with pytest.warns(UserWarning, match="not watertight"):
        obj = make_object(open_box, at=np.array([40.0, 40.0, 60.0]))
    assert not obj.mesh.is_watertight and obj.point_source == "centroid"
    assert len(obj.mesh.vertices) == 8 and len(obj.mesh.faces) == 10


@pytest.mark.parametrize("flaw", ["degenerate", "repeated", "inside out", "wound both ways"])
def test_a_closed_mesh_written_with_a_flaw_is_weighed_as_the_solid_it_is(tmp_path, flaw):
    """The bundled mug with one degenerate face, one face twice, every face reversed, or half its
    faces reversed (a new user's, 2026-12-22) was weighed by its convex hull, 22 % heavier, with
    its surface centroid for a centre: now each is repaired into the closed mug it is, the same
    mass and centre of mass and no warning. What was wrong is said when no repair closes it."""
    from octgrasp_nlp.objects.mass import solid_defect

    mug = trimesh.load(ROOT / "problems" / "objects" / "mug.stl")
    faces = {
        "degenerate": np.vstack([mug.faces, [[0, 0, 1]]]),
        "repeated": np.vstack([mug.faces, mug.faces[:1]]),
        "inside out": mug.faces[:, ::-1],
        "wound both ways": np.vstack([mug.faces[::2], mug.faces[1::2, ::-1]]),
    }[flaw]
    flawed = trimesh.Trimesh(mug.vertices, faces, process=False)
    assert not flawed.is_volume  # as written: trimesh does not take it for a solid
    said = {
        "degenerate": "is not watertight",
        "repeated": "is not watertight",
        "inside out": "is inside out (its volume is negative)",
        "wound both ways": "has faces wound both ways",
    }
    assert solid_defect(flawed) == said[flaw]  # fmt: skip
    path = tmp_path / "mug.ply"
    flawed.export(path)
    at = np.array([30.0, 37.5, 60.0])
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no "not watertight" warning
        got = load_object(path, at=at)
        want = load_object(ROOT / "problems" / "objects" / "mug.stl", at=at)
    assert got.point_source == "centre of mass" and got.mesh.is_volume
    assert got.mesh.volume == pytest.approx(mug.volume, rel=1e-12)
    np.testing.assert_allclose(got.mesh.center_mass, want.mesh.center_mass, atol=1e-9)
    result = grasp_object(got, planes=2, top=1, workers=1)
    assert result.mass.source == "density x mesh volume" and result.mass.mass_kg == pytest.approx(15.833, abs=1e-3)


@pytest.mark.parametrize("relative", ["duck.obj", "soccerball.obj", "torus/torus_textured.obj"])
def test_pybullet_data_s_textured_meshes_load_closed(relative):
    """pybullet_data's textured OBJs as shipped (metres, split along their UV seams as trimesh reads
    them) are closed once loaded: weighed by their own volume, planes through their centre of mass."""
    pybullet_data = pytest.importorskip("pybullet_data")
    path = Path(pybullet_data.getDataPath()) / relative
    assert not trimesh.load(str(path)).is_watertight
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        obj = load_object(path, units="m", scale=0.3, at=np.array([30.0, 37.5, 60.0]))
    assert obj.mesh.is_watertight and obj.mesh.is_volume and obj.point_source == "centre of mass"


def test_the_guide_quotes_the_unknown_key_message_the_loader_gives(tmp_path):
    """docs/objects.md quotes the message of a mistyped key in a cylinder's file: it is the
    loader's, word for word (it had drifted: the mass keys were missing)."""
    guide = " ".join((ROOT / "docs" / "objects.md").read_text().split())
    quoted = guide.split('(`unknown key translate in [object] (shape = "cylinder")', 1)[1].split("`)", 1)[0]
    path = tmp_path / "can.toml"
    path.write_text('[object]\nshape = "cylinder"\nradius = 5.0\nheight = 10.0\ntranslate = [1.0, 2.0, 3.0]\n')
    with pytest.raises(InputError) as caught:
        load_object(path)
    assert str(caught.value) == 'unknown key translate in [object] (shape = "cylinder")' + quoted


def test_a_flat_mesh_needs_a_mass_and_says_so_in_one_line(tmp_path, capsys):
    """A flat sheet (pybullet_data's plane.obj, a 24 cm square here) encloses no volume: no
    density gives it a mass, so the default mass is refused in one line, exit 2 (it was read as
    weightless and answered ok); with --mass 0 it is weightless on purpose, and searched."""
    sheet = trimesh.Trimesh([[0, 0, 0], [24, 0, 0], [24, 24, 0], [0, 24, 0]], [[0, 1, 2], [0, 2, 3]], process=False)
    path = tmp_path / "sheet.stl"
    sheet.export(path)
    args = ["grasp", str(path), "--at", "30", "37.5", "60", "--planes", "4", "--top", "1", "--no-timing"]
    assert main(args) == 2
    err = capsys.readouterr().err.splitlines()
    assert err[-1] == (
        "error: sheet encloses no volume (its convex hull is flat): a density cannot give its mass; "
        "give --mass KG (0 for a weightless object)"
    )
    assert not any("RuntimeWarning" in line for line in err)  # trimesh's 0 / 0 of the flat hull kept quiet
    assert main([*args, "--mass", "0"]) == 0
    assert "object weightless" in capsys.readouterr().out
