"""Objects as packages ship them (issue 20, items 7 and 8): a folder batch reads only
meshes and object files, not the images, materials and URDF beside them; unit-less
meshes get a scale factor (``--scale``, ``scale =``), applied with the units, before the pose.

The grasp searches are small: a disc of 32 sections (radius 15 cm, 4 cm thick) at the
OctArm's ``--at 30 37.5 60``, cut by one spiral plane besides the principal axes' (about
a second each); the batch objects are out of reach (milliseconds).
"""

from __future__ import annotations

import json
import warnings
from pathlib import Path

import numpy as np
import pytest
import trimesh
from PIL import Image

from octgrasp_nlp import InputError, grasp_batch, load_object
from octgrasp_nlp.batch.jobs import ManifestError, collect_jobs, job_keys
from octgrasp_nlp.cli.commands import main
from octgrasp_nlp.grasping.pipeline import grasp
from octgrasp_nlp.objects.loading import make_object, mesh_file, object_kind, to_cm
from octgrasp_nlp.objects.placement import placement_warnings

ROOT = Path(__file__).resolve().parents[1]
AT = [30.0, 37.5, 60.0]
# weightless (mass 0): the scale tests compare the geometry of grasps, not whether they hold
FAST = {"planes": 1, "top": 2, "mass": 0}
FAST_ARGS = ["--planes", "1", "--top", "2", "--mass", "0", "--no-timing"]


def records(out: Path) -> list[dict]:
    return [e for e in map(json.loads, out.read_text().splitlines()) if "key" in e]


def far_box(path: Path, x: float = 500.0) -> None:
    """A box out of the arm's reach: its record is an infeasible search of milliseconds."""
    box = trimesh.creation.box(extents=[20.0, 20.0, 4.0])
    box.apply_translation([x, 0.0, 0.0])
    box.export(path)


def tray_folder(root: Path) -> Path:
    """A folder shaped like pybullet_data's tray: the mesh, its material and texture, the URDF
    that scales it, another texture; and beside them an object file, another mesh, a robot
    file and a problem file."""
    folder = root / "tray"
    folder.mkdir()
    far_box(folder / "tray.obj")
    obj = (folder / "tray.obj").read_text()
    (folder / "tray.obj").write_text("mtllib tray.mtl\nusemtl tray\n" + obj)  # as pybullet's: with its material
    (folder / "tray.mtl").write_text("newmtl tray\nKd 1.0 1.0 1.0\nmap_Kd tray.jpg\n")
    (folder / "tray.urdf").write_text(
        '<robot name="tray"><link name="base"><visual><geometry><mesh filename="tray.obj" scale="0.5 0.5 0.5"/>'
        "</geometry></visual></link></robot>\n"
    )
    Image.new("RGB", (4, 4), (200, 10, 10)).save(folder / "tray.jpg")
    Image.new("RGB", (4, 4), (10, 200, 10)).save(folder / "texture.png")
    (folder / "cube.toml").write_text('[object]\nshape = "box"\nextents = [10, 10, 10]\ntranslation = [600, 0, 0]\n')
    far_box(folder / "plate.stl", 700.0)
    (folder / "arm4.toml").write_text((ROOT / "problems" / "arm4.toml").read_text())  # a robot file
    (folder / "row1.toml").write_text((ROOT / "problems" / "table1-row1.toml").read_text())  # a problem file
    return folder


SKIPPED = "skipped 6 files that are neither meshes trimesh reads nor object files ([object] TOML): "
SKIPPED_NAMES = "arm4.toml, row1.toml, texture.png, tray.jpg, tray.mtl, tray.urdf"


def test_a_folder_batch_takes_only_meshes_and_object_files(tmp_path, capsys):
    folder = tray_folder(tmp_path)
    out = tmp_path / "out.jsonl"
    assert main(["batch", str(folder), "--out", str(out), "--planes", "4"]) == 0
    err = capsys.readouterr().err
    assert err.count("skipped") == 1 and f"{folder}: {SKIPPED}{SKIPPED_NAMES}\n" in err  # once, with count and names
    found = {Path(r["file"]).name: r["status"] for r in records(out)}
    assert found == {"cube.toml": "infeasible", "plate.stl": "infeasible", "tray.obj": "infeasible"}
    # a resume redoes nothing and writes nothing for the skipped files
    assert main(["batch", str(folder), "--out", str(out), "--planes", "4"]) == 0
    err = capsys.readouterr().err
    assert err.count("skipped") == 1 and f"{out}: 3 of 3 jobs already recorded, 0 to run" in err
    assert len(records(out)) == 3
    # a glob is filtered alike, and shares the folder's keys
    said: list[str] = []
    assert grasp_batch(str(folder / "*"), out, planes=4, on_message=said.append) == []
    assert said[0].endswith(", ".join(str(folder / n) for n in SKIPPED_NAMES.split(", ")))
    with pytest.warns(UserWarning, match="skipped 6 files"):  # a script without on_message: one warning
        assert grasp_batch(folder, out, planes=4) == []


def test_skipping_is_by_kind_not_by_name(tmp_path):
    """Any case of a mesh suffix, archives and object TOML count; point clouds, paths, images do not;
    a TOML file that cannot be read is kept, so that its error record says why."""
    assert [mesh_file(n) for n in ("A.STL", "b.Obj", "c.glb", "d.ply", "e.off", "f.tar.gz", "g.zip")] == [True] * 7
    assert not any(mesh_file(n) for n in ("tray.jpg", "t.png", "t.mtl", "t.urdf", "p.xyz", "d.dxf", "s.svg", "x.gz"))
    folder = tray_folder(tmp_path)
    (folder / "broken.toml").write_text("[object\nshape = ")
    (folder / "notes.txt").write_text("a note")
    assert object_kind(folder / "broken.toml") is None  # the CLI's hint still calls it nothing
    jobs = collect_jobs(folder, {}, on_message=lambda line: None)
    assert [j.path.name for j in jobs] == ["broken.toml", "cube.toml", "plate.stl", "tray.obj"]
    written = grasp_batch(folder, tmp_path / "out.jsonl", planes=4, on_message=lambda line: None)
    broken = [r for r in written if r["file"].endswith("broken.toml")][0]
    assert broken["status"] == "error" and "broken.toml" in broken["error"]


def test_only_side_files_is_an_error_naming_them(tmp_path, capsys):
    folder = tmp_path / "textures"
    folder.mkdir()
    Image.new("RGB", (4, 4)).save(folder / "tray.jpg")
    assert main(["batch", str(folder), "--out", str(tmp_path / "out.jsonl")]) == 2
    err = capsys.readouterr().err
    assert err == (
        f"error: no objects match {folder}: skipped 1 file that is neither a mesh trimesh reads nor object files "
        "([object] TOML): tray.jpg\n"
    )


def test_a_folder_names_the_subfolders_it_skips_and_a_double_star_takes_them(tmp_path, capsys):
    """pybullet_data keeps torus/ beside duck.obj: a folder's batch said nothing of the subfolder,
    and ``DIR/**/*.obj`` took only the subfolder's files (a new user's trial, 2026-12-21)."""
    folder = tmp_path / "data"
    (folder / "torus").mkdir(parents=True)
    far_box(folder / "plate.obj")
    far_box(folder / "torus" / "ring.obj", 600.0)
    said: list[str] = []
    assert [j.path.name for j in collect_jobs(folder, {}, on_message=said.append)] == ["plate.obj"]
    assert said == [f"{folder}: skipped 1 folder, whose files {folder / '**' / '*'} would take: torus"]
    said.clear()
    jobs = collect_jobs(str(folder / "**" / "*.obj"), {}, on_message=said.append)
    assert [j.path.relative_to(folder).as_posix() for j in jobs] == ["plate.obj", "torus/ring.obj"] and said == []
    assert main(["batch", str(tmp_path / "nowhere"), "--out", str(tmp_path / "out.jsonl")]) == 2
    assert capsys.readouterr().err == f"error: no such file or folder: {tmp_path / 'nowhere'}\n"


def test_a_manifest_naming_a_side_file_still_errors_for_it(tmp_path):
    tray_folder(tmp_path)  # the files the manifest names
    manifest = tmp_path / "jobs.jsonl"
    manifest.write_text('{"mesh": "tray/tray.jpg"}\n{"mesh": "tray/tray.obj"}\n')
    written = grasp_batch(manifest, tmp_path / "out.jsonl", planes=4)
    assert [(Path(r["file"]).name, r["status"]) for r in written] == [("tray.jpg", "error"), ("tray.obj", "infeasible")]
    assert "tray.jpg" in written[0]["error"]


# --- scale -----------------------------------------------------------------


@pytest.fixture(scope="module")
def discs(tmp_path_factory) -> tuple[Path, Path]:
    """A disc as a binary STL and the same disc doubled: float32 doubles exactly, so the
    doubled file read with scale 0.5 is, vertex for vertex, the first."""
    folder = tmp_path_factory.mktemp("discs")
    trimesh.creation.cylinder(radius=15.0, height=4.0, sections=32).export(folder / "disc.stl")
    loaded = trimesh.load(folder / "disc.stl")
    trimesh.Trimesh(loaded.vertices * 2.0, loaded.faces, process=False).export(folder / "disc2.stl")
    return folder / "disc.stl", folder / "disc2.stl"


def _named_alike(record: dict) -> dict:
    """A grasp record without the fields that name its file or job."""
    return {k: v for k, v in record.items() if k not in ("object", "file", "key", "job")}


def test_scale_half_of_a_doubled_mesh_gives_the_original_grasps(discs):
    disc, doubled = discs
    np.testing.assert_array_equal(load_object(doubled, scale=0.5).mesh.vertices, load_object(disc).mesh.vertices)
    original = grasp(disc, at=AT, **FAST).to_dict(timing=False)
    assert original["status"] == "ok" and len(original["grasps"]) == 2
    scaled = grasp(doubled, at=AT, scale=0.5, **FAST).to_dict(timing=False)
    assert scaled["object"] == "disc2" and _named_alike(scaled) == _named_alike(original)
    mesh = trimesh.load(doubled)  # a Trimesh from a script takes the scale too
    assert _named_alike(grasp(mesh, at=AT, scale=0.5, **FAST).to_dict(timing=False)) == _named_alike(original)


def test_scale_on_the_command_line_gives_the_same_json(discs, capsys):
    disc, doubled = discs
    assert main(["grasp", str(disc), "--at", *map(str, AT), *FAST_ARGS, "--json", "-"]) == 0
    original = capsys.readouterr().out
    assert main(["grasp", str(doubled), "--scale", "0.5", "--at", *map(str, AT), *FAST_ARGS, "--json", "-"]) == 0
    scaled = capsys.readouterr().out
    assert '"object": "disc2"' in scaled and scaled.replace('"disc2"', '"disc"') == original  # byte for byte


def test_a_manifest_line_with_scale_is_its_own_job(discs, tmp_path):
    disc, doubled = discs
    jsonl = tmp_path / "jobs.jsonl"
    lines = [{"mesh": str(disc), "at": AT}, {"mesh": str(doubled), "at": AT, "scale": 0.5}]
    jsonl.write_text("".join(json.dumps(dict(line, **FAST)) + "\n" for line in lines))
    out = tmp_path / "out.jsonl"
    first, half = grasp_batch(jsonl, out, timing=False)
    assert half["job"]["scale"] == 0.5 and first["status"] == "ok"
    assert _named_alike(half) == _named_alike(first)
    # the same mesh at another scale is not done: its key differs
    jsonl.write_text(jsonl.read_text() + json.dumps({"mesh": str(doubled), "at": AT, "scale": 0.25, **FAST}) + "\n")
    again = grasp_batch(jsonl, out, timing=False)
    assert [r["job"]["scale"] for r in again] == [0.25]
    # a CSV column gives the JSON line's key (its cell "0.5" is the number 0.5; 1 and 1.0 are one key)
    csv = tmp_path / "jobs.csv"
    csv.write_text(f'mesh,at,scale,planes,top,mass\n{doubled},"30 37.5 60",0.5,1,2,0\n')
    assert job_keys(collect_jobs(csv, {})) == job_keys(collect_jobs(jsonl, {}))[1:2]
    one = collect_jobs([{"mesh": str(disc), "scale": 1}, {"mesh": str(disc), "scale": 1.0, "top": 3}], {})
    assert job_keys(one)[0] == job_keys(one)[1].replace(',"top":3', "")


def test_a_run_scale_is_in_the_header_and_a_change_of_it_is_refused(discs, tmp_path):
    folder = tmp_path / "objs"
    folder.mkdir()
    far_box(folder / "a.stl")
    out = tmp_path / "out.jsonl"
    grasp_batch(folder, out, planes=4)
    header = json.loads(out.read_text().splitlines()[0])
    assert "scale" not in header["options"]  # as before scales existed: their outputs resume
    with pytest.raises(InputError, match=r"other options \(scale None -> 0.5\).*--force"):
        grasp_batch(folder, out, planes=4, scale=0.5)
    other = tmp_path / "other.jsonl"
    grasp_batch(folder, other, planes=4, scale=0.5)
    assert json.loads(other.read_text().splitlines()[0])["options"]["scale"] == 0.5
    assert grasp_batch(folder, other, planes=4, scale=0.5) == []


def test_scale_multiplies_before_the_units_and_the_pose():
    mesh = trimesh.creation.box(extents=[2.0, 4.0, 6.0])
    obj = make_object(mesh, translation=np.array([10.0, 0.0, 0.0]), units="m", scale=0.05)
    expected = to_cm(mesh.vertices * 0.05, "m") + [10.0, 0.0, 0.0]  # scaled, in cm, then moved
    np.testing.assert_array_equal(obj.mesh.vertices, expected)
    np.testing.assert_allclose(obj.mesh.extents, [10.0, 20.0, 30.0], rtol=1e-12)  # 0.05 m units = 5 cm
    assert (obj.units, obj.scale) == ("m", 0.05)


def test_scale_in_an_object_file(tmp_path, discs):
    disc, doubled = discs
    small = tmp_path / "small.toml"
    small.write_text('[object]\nshape = "cylinder"\nradius = 15.0\nheight = 4.0\n')
    big = tmp_path / "big.toml"
    big.write_text('[object]\nshape = "cylinder"\nradius = 30.0\nheight = 8.0\nscale = 0.5\n')
    np.testing.assert_array_equal(load_object(big).mesh.vertices, load_object(small).mesh.vertices)
    assert load_object(big).scale == 0.5
    np.testing.assert_array_equal(load_object(big, scale=1.0).mesh.extents, [60.0, 60.0, 8.0])  # the caller's wins
    named = tmp_path / "named.toml"
    named.write_text(f'[object]\nshape = "mesh"\nfile = "{doubled}"\nscale = 0.5\n')
    np.testing.assert_array_equal(load_object(named).mesh.vertices, load_object(disc).mesh.vertices)
    # a file's grasp point scales with the object when the caller's scale replaces the file's
    handle = tmp_path / "handle.toml"
    handle.write_text(
        '[object]\nshape = "box"\nextents = [20.0, 20.0, 20.0]\ntranslation = [50.0, 0.0, 0.0]\n'
        "grasp_point = [54.0, 0.0, 0.0]\n"
    )
    assert load_object(handle).point.tolist() == [54.0, 0.0, 0.0]
    assert load_object(handle, scale=2.0).point.tolist() == [58.0, 0.0, 0.0]  # 4 cm from the centre becomes 8


@pytest.mark.parametrize(
    "value, said",
    [
        ("0", "scale must be a number from 1e-06 to 1e+06, got 0.0"),
        ("-1", "scale must be a number from 1e-06 to 1e+06, got -1.0"),
        ("1e7", "scale must be a number from 1e-06 to 1e+06, got 10000000.0"),
        ("1e-7", "scale must be a number from 1e-06 to 1e+06, got 1e-07"),
        ("nan", "argument --scale: not a finite number: 'nan'"),
        ("inf", "argument --scale: not a finite number: 'inf'"),
        ("x", "argument --scale: not a number: 'x'"),
    ],
)
def test_a_bad_scale_is_one_error_line(discs, capsys, value, said):
    disc, _ = discs
    assert main(["grasp", str(disc), "--scale", value, "--planes", "1"]) == 2
    assert capsys.readouterr().err == f"error: {said}\n"


def test_a_scale_that_throws_the_mesh_beyond_bounds_is_refused(discs, capsys):
    disc, _ = discs
    assert main(["grasp", str(disc), "--scale", "1e6", "--planes", "1"]) == 2
    said = "the mesh, read in cm and scaled by 1e+06, reaches 1.5e+07 cm: beyond 1e+06 cm"
    assert capsys.readouterr().err == f"error: {said}\n"


@pytest.mark.parametrize("value", ["0", "-2.0", "true", '"big"', "1e9"])
def test_a_bad_scale_in_an_object_file_or_a_manifest_is_refused(tmp_path, discs, value):
    disc, _ = discs
    obj = tmp_path / "o.toml"
    obj.write_text(f'[object]\nshape = "sphere"\nradius = 10.0\nscale = {value}\n')
    with pytest.raises(InputError, match="object.scale must be a number"):
        load_object(obj)
    jsonl = tmp_path / "jobs.jsonl"
    jsonl.write_text(json.dumps({"mesh": str(disc)}) + "\n" + f'{{"mesh": "{disc}", "scale": {value}}}\n')
    with pytest.raises(ManifestError, match=r"line 2: scale must be a number"):
        collect_jobs(jsonl, {})
    with pytest.raises(InputError, match="scale must be a number"):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            grasp_batch(disc.parent, tmp_path / "out.jsonl", scale=json.loads(value))


def test_the_size_warning_gives_the_files_own_numbers_and_the_scale():
    obj = make_object(trimesh.creation.box(extents=[30.0, 30.0, 4.0]), at=np.array(AT), scale=0.01)
    np.testing.assert_allclose(obj.mesh.extents, [0.3, 0.3, 0.04], rtol=1e-12)
    size = placement_warnings(obj)[0]
    assert size.startswith("object is too small for this arm")
    said = "the mesh measures 30 x 30 x 4 (x, y, z, read as cm, before the scale 0.01): if it is in metres"
    assert size.endswith(f"{said}, pass --units m")
