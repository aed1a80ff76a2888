"""A MuJoCo model (robosuite's objects) given where a mesh is expected: one line naming the mesh
and scale it gives, or a readable mesh beside one trimesh cannot read."""

from __future__ import annotations

import trimesh

from octgrasp_nlp.cli.commands import main

# robosuite 1.4.1's milk.xml, cut to what matters (its mesh is meshes/milk.msh, MuJoCo's binary format)
MILK = """<mujoco model="milk">
  {compiler}
  <asset>
    <mesh file="{file}" name="milk_mesh" scale="{scale}"/>
    <texture file="../textures/ceramic.png" name="tex-ceramic" type="2d"/>
  </asset>
  <worldbody><body><body name="object"><geom mesh="milk_mesh" type="mesh"/></body></body></worldbody>
</mujoco>
"""


def _model(tmp_path, file="meshes/milk.stl", scale="0.9 0.9 0.9", compiler="", meshes=("milk.stl",)):
    folder = tmp_path / "meshes"
    folder.mkdir(exist_ok=True)
    for name in meshes:
        if name.endswith(".msh"):
            (folder / name).write_bytes(b"\x00" * 64)  # not a format trimesh reads
        else:
            trimesh.creation.box(extents=(0.044, 0.044, 0.16)).export(folder / name)
    path = tmp_path / "milk.xml"
    path.write_text(MILK.format(file=file, scale=scale, compiler=compiler))
    return path


def _error(args, capsys) -> str:
    assert main(args) == 2
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and "Traceback" not in err
    return err


def test_the_model_names_its_mesh_scale_and_the_options(tmp_path, capsys):
    path = _model(tmp_path)
    err = _error(["grasp", str(path)], capsys)
    mesh = (tmp_path / "meshes" / "milk.stl").resolve()
    assert err == (
        f"error: {path} is a MuJoCo model, not a mesh: it names {mesh} at scale 0.9 (metres); grasp {mesh} "
        "with --units m --scale 0.9 (and --at X Y Z to place it in reach)"
    )


def test_a_binary_msh_points_to_the_readable_mesh_beside_it(tmp_path, capsys):
    path = _model(tmp_path, file="meshes/milk.msh", meshes=("milk.msh", "milk.stl"))
    err = _error(["grasp", str(path)], capsys)
    assert "milk.msh at scale 0.9 (metres), a format trimesh does not read; milk.stl lies beside it" in err
    stl = (tmp_path / "meshes" / "milk.stl").resolve()
    assert err.endswith(f"grasp {stl} with --units m --scale 0.9 (and --at X Y Z to place it in reach)")
    alone = tmp_path / "alone"
    alone.mkdir()
    err = _error(["grasp", str(_model(alone, file="meshes/milk.msh", meshes=("milk.msh",)))], capsys)
    assert err.endswith("a format trimesh does not read, and no .stl or .obj of that name lies beside it")


def test_the_compilers_meshdir_and_an_uneven_scale(tmp_path, capsys):
    path = _model(tmp_path, file="milk.stl", compiler='<compiler meshdir="meshes"/>')
    assert f"it names {(tmp_path / 'meshes' / 'milk.stl').resolve()} at scale 0.9" in _error(
        ["grasp", str(path)], capsys
    )
    path = _model(tmp_path, scale="1.5 1 1")  # robosuite's lemon.xml
    assert _error(["grasp", str(path)], capsys).endswith(
        "at scale [1.5, 1.0, 1.0], not one factor (octgrasp takes one scale)"
    )


def test_another_xml_is_still_a_file_trimesh_cannot_read(tmp_path, capsys):
    path = tmp_path / "notes.xml"
    path.write_text("<notes><note>a</note></notes>")
    err = _error(["grasp", str(path)], capsys)
    assert err.startswith(f"error: cannot read {path}") and "MuJoCo" not in err


def test_a_msh_given_itself_names_the_mesh_beside_it(tmp_path, capsys):
    """robosuite's milk.msh given directly (not through milk.xml): trimesh does not read MuJoCo's
    binary meshes; the .stl beside it is named (a new user's trial, 2026-12-21)."""
    (tmp_path / "milk.msh").write_bytes(b"\x00\x01binary")
    assert main(["grasp", str(tmp_path / "milk.msh")]) == 2
    assert capsys.readouterr().err == f"error: cannot read {tmp_path / 'milk.msh'}: trimesh does not read MSH files\n"
    trimesh.creation.box((1.0, 1.0, 1.0)).export(tmp_path / "milk.stl")
    assert main(["grasp", str(tmp_path / "milk.msh")]) == 2
    assert capsys.readouterr().err.endswith("trimesh does not read MSH files; beside it: milk.stl\n")


def test_the_geom_s_density_or_mass_is_carried_into_the_options(tmp_path, capsys):
    """robosuite's milk geom says density="100" (and some objects a mass): the options given carry
    it (they were left to 1000 kg/m^3, ten times the milk's); a geom with neither gets neither."""
    path = _model(tmp_path)
    mesh = (tmp_path / "meshes" / "milk.stl").resolve()
    for attribute, option in (('density="100"', "--density 100"), ('mass="0.25"', "--mass 0.25")):
        path.write_text(path.read_text().replace('type="mesh"', f'type="mesh" {attribute}', 1))
        kind, unit = option.split()[0], "kg/m^3" if "density" in option else "kg"
        assert _error(["grasp", str(path)], capsys).endswith(
            f"grasp {mesh} with --units m --scale 0.9 {option} ({kind}: the model's, {unit}; and --at X Y Z to "
            "place it in reach)"
        )
        path = _model(tmp_path)
