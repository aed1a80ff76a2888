"""What the grasp answer records and what the command line refuses up front (the new-user trial)."""

from __future__ import annotations

import importlib.util
import json
import math
from pathlib import Path

import pytest

from octgrasp_nlp import GraspOptions, InputError, grasp, load_object
from octgrasp_nlp.cli.commands import main
from octgrasp_nlp.grasping.pipeline import grasp_object

ROOT = Path(__file__).resolve().parents[1]
DISC = str(ROOT / "problems" / "objects" / "disc.toml")
FAST = ["--planes", "8", "--wrap", "0.7", "--top", "1", "--no-timing"]


def test_the_answer_records_friction_and_gravity_as_the_batch_header_names_them(capsys):
    assert main(["grasp", DISC, *FAST, "--friction", "0.9", "--gravity", "3", "0", "-4", "--json", "-"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["friction"] == 0.9
    assert data["gravity"] == [0.6, 0.0, -0.8]  # the unit vector along (3, 0, -4)
    assert math.isclose(math.hypot(*data["gravity"]), 1.0)
    assert main(["grasp", DISC, *FAST, "--friction", "0.9", "--gravity", "3", "0", "-4"]) == 0
    weight = [line for line in capsys.readouterr().out.splitlines() if line.startswith("object ")]
    assert len(weight) == 1 and "safety factor 2, mu 0.9, gravity (0.6, 0, -0.8); arm limits" in weight[0]


@pytest.mark.parametrize("flag", ["--top", "--planes"])
def test_top_0_is_refused_like_planes_0(flag, capsys):
    assert main(["grasp", DISC, *FAST, flag, "0"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: ") and err.count("\n") == 1 and ">= 1" in err, err


def test_the_api_refuses_top_0_naming_it():
    with pytest.raises(InputError, match=r"top must be an integer >= 1, got 0"):
        GraspOptions(top=0)
    assert GraspOptions(top=1).top == 1


@pytest.mark.parametrize(
    "option, name, message",
    [
        ("--json", "missing/x.json", "its folder does not exist"),
        ("--json", ".", "it is a directory"),
        ("--plot", "missing/x.png", "its folder does not exist"),
        ("--plot", "out.txt", "cannot write a picture as .txt"),
        ("--scene", "missing/x.glb", "its folder does not exist"),
        ("--scene", "x.png", "must end in .glb or .html"),
    ],
)
def test_bad_output_paths_are_refused_before_the_search(option, name, message, tmp_path, capsys, monkeypatch):
    import octgrasp_nlp.grasping.pipeline as pipeline  # noqa: PLC0415 (patched: the search must not run)

    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr(pipeline, "grasp_object", lambda *a, **k: pytest.fail("the search ran"))
    assert main(["grasp", DISC, *FAST, option, name]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: ") and err.count("\n") == 1 and message in err, err
    assert sorted(p.name for p in tmp_path.iterdir()) == []  # nothing written


def test_good_output_paths_are_written(tmp_path, capsys):
    out = [tmp_path / "a.json", tmp_path / "a.png", tmp_path / "a.glb"]
    args = ["--json", str(out[0]), "--plot", str(out[1]), "--scene", str(out[2])]
    assert main(["grasp", DISC, *FAST, "--mass", "0", *args]) == 0
    assert json.loads(out[0].read_text())["status"] == "ok"
    assert out[1].read_bytes()[:4] == b"\x89PNG" and out[2].read_bytes()[:4] == b"glTF"


@pytest.mark.parametrize("keyword", [{"rotate": (0.5, 0.0, 0.0)}, {"bogus": 1}])
def test_a_bad_grasp_keyword_is_an_input_error_before_the_mesh_loads(keyword, monkeypatch):
    import octgrasp_nlp.grasping.pipeline as pipeline  # noqa: PLC0415 (patched: the mesh must not load)

    monkeypatch.setattr(pipeline, "load_object", lambda *a, **k: pytest.fail("the mesh was loaded"))
    name = next(iter(keyword))
    with pytest.raises(InputError, match=rf"unknown grasp keyword '{name}' \(the settings: planes, wrap") as caught:
        grasp(DISC, **keyword)
    assert "pose (Pose: units, scale, translation, rotation, at" in str(caught.value)


def test_grasp_object_names_a_bad_keyword_and_the_valid_ones():
    with pytest.raises(InputError, match=r"unknown grasp keyword 'bogus' \(the settings: planes, .*safety; besides"):
        grasp_object(load_object(DISC), bogus=1)


def test_the_holding_results_are_read_from_python_as_the_json_gives_them():
    found = grasp(DISC, planes=8, top=1, mass=0.2)
    best = found.grasps[0]
    hold = best.holding()
    quality = found.to_dict()["grasps"][0]["quality"]
    assert {k: quality[k] for k in hold} == hold  # the JSON's quality holds the same values
    assert hold["safety_factor"] == pytest.approx(hold["payload_N"] / (0.2 * 9.81))
    assert hold["holds"] is best.holds is (hold["safety_factor"] >= 2)


def test_density_0_is_refused_on_the_command_line_in_the_api_and_in_object_files(tmp_path, capsys):
    assert main(["grasp", DISC, *FAST, "--density", "0"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: ") and err.count("\n") == 1 and "density must be > 0" in err and "mass 0" in err
    with pytest.raises(InputError, match="density must be > 0"):
        GraspOptions(density=0)
    assert GraspOptions(density=1e-9).density == 1e-9
    toml = tmp_path / "light.toml"
    toml.write_text('[object]\nshape = "box"\nextents = [10.0, 10.0, 10.0]\ndensity = 0\n')
    with pytest.raises(InputError, match="object.density must be > 0"):
        load_object(toml)


def test_weightless_squeeze_is_0_where_the_cones_hold_a_weight_and_null_where_they_hold_none():
    found = grasp(DISC, planes=8, top=5, mass=0)
    qualities = [g.holding() for g in found.grasps]
    assert qualities and all(q["safety_factor"] is None and q["holds"] for q in qualities)
    for q in qualities:  # as docs/objects.md says
        assert (q["required_squeeze_N"] == 0.0) if q["payload_N"] > 0 else (q["required_squeeze_N"] is None)


COLLADA = """<?xml version="1.0" encoding="utf-8"?>
<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
  <asset><unit name="meter" meter="1"/><up_axis>Z_UP</up_axis></asset>
</COLLADA>
"""


def test_a_collada_file_without_pycollada_says_to_install_it(tmp_path, capsys):
    if importlib.util.find_spec("collada") is not None:
        pytest.skip("pycollada is installed: trimesh reads the file")
    dae = tmp_path / "duck.dae"
    dae.write_text(COLLADA)  # valid XML: the missing package is the cause
    assert main(["grasp", str(dae), *FAST]) == 2
    err = capsys.readouterr().err
    assert err == f"error: cannot read {dae}: trimesh needs pycollada to read DAE files (pip install pycollada)\n"


@pytest.mark.parametrize(
    "name, text, module, kind",
    [
        ("part.step", "ISO-10303-21;\nHEADER;\nENDSEC;\nEND-ISO-10303-21;\n", "cascadio", "STEP"),
        ("part.stp", "ISO-10303-21;\nHEADER;\nENDSEC;\nEND-ISO-10303-21;\n", "cascadio", "STP"),
        ("part.3mf", None, "lxml", "3MF"),
    ],
)
def test_step_and_3mf_files_without_their_package_say_which_to_install(tmp_path, capsys, name, text, module, kind):
    """A UTF-8 STEP file was said to be "neither a binary STEP file nor UTF-8 text" (a new user's,
    2026-12-22): trimesh wanted cascadio for it, and lxml for 3MF."""
    import zipfile

    if importlib.util.find_spec(module) is not None:
        pytest.skip(f"{module} is installed: trimesh gets further")
    path = tmp_path / name
    if text is None:
        with zipfile.ZipFile(path, "w") as archive:
            archive.writestr("3D/3dmodel.model", "<model/>")
    else:
        path.write_text(text)
    assert main(["grasp", str(path), *FAST]) == 2
    err = capsys.readouterr().err
    assert err == f"error: cannot read {path}: trimesh needs {module} to read {kind} files (pip install {module})\n"
