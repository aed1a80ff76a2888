"""A URDF given where a mesh is expected: the answer names the mesh and the scale the URDF gives."""

from __future__ import annotations

import trimesh

from octgrasp_nlp.cli.commands import main
from octgrasp_nlp.objects.urdf import urdf_mesh

URDF = """<?xml version="1.0"?>
<robot name="block">
  <link name="base">
    <visual><geometry><mesh filename="{visual}" scale="{scale} {scale} {scale}"/></geometry></visual>
    {collision}
  </link>
</robot>
"""


def _write(tmp_path, scale="0.05", collision=True, visual="block.obj"):
    trimesh.creation.box(extents=(4.0, 5.0, 6.0)).export(tmp_path / "block.obj")
    hull = f'<collision><geometry><mesh filename="block.obj" scale="{scale} {scale} {scale}"/></geometry></collision>'
    path = tmp_path / "block.urdf"
    path.write_text(URDF.format(visual=visual, scale=scale, collision=hull if collision else ""))
    return path


def test_the_urdf_names_its_collision_mesh_and_scale(tmp_path):
    mesh, scale = urdf_mesh(_write(tmp_path, visual="other.obj"))
    assert mesh == (tmp_path / "block.obj").resolve() and scale == 0.05


def test_without_a_collision_mesh_the_visual_one_is_named(tmp_path):
    mesh, scale = urdf_mesh(_write(tmp_path, scale="0.2", collision=False))
    assert mesh == (tmp_path / "block.obj").resolve() and scale == 0.2


def test_grasp_of_a_urdf_is_one_line_naming_the_command_for_its_mesh(tmp_path, capsys):
    path = _write(tmp_path)
    assert main(["grasp", str(path), "--planes", "2"]) == 2
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and "Traceback" not in err
    assert err.startswith(f"error: {path} is a URDF, not a mesh")
    assert str((tmp_path / "block.obj").resolve()) in err and "--units m --scale 0.05" in err


def test_an_uneven_or_missing_mesh_is_said_in_one_line(tmp_path, capsys):
    path = tmp_path / "odd.urdf"
    path.write_text(URDF.format(visual="block.obj", scale="1", collision="").replace('scale="1 1 1"', 'scale="1 2 1"'))
    assert main(["grasp", str(path)]) == 2
    assert "is not one factor" in capsys.readouterr().err
    (tmp_path / "none.urdf").write_text("<robot name='x'><link name='a'/></robot>")
    assert main(["grasp", str(tmp_path / "none.urdf")]) == 2
    assert "names no mesh" in capsys.readouterr().err


def test_a_visual_mesh_other_than_the_collision_one_is_named_too(tmp_path, capsys):
    # pybullet's duck_vhacd.urdf: the collision mesh is a convex decomposition, the visual one the duck
    path = _write(tmp_path, visual="duck.obj")
    assert main(["grasp", str(path), "--planes", "2"]) == 2
    err = capsys.readouterr().err.strip()
    assert f"its collision mesh is {(tmp_path / 'block.obj').resolve()} at scale 0.05" in err
    assert f"its visual mesh is {(tmp_path / 'duck.obj').resolve()} at scale 0.05" in err
    # one mesh for both: named once
    assert main(["grasp", str(_write(tmp_path)), "--planes", "2"]) == 2
    assert "visual mesh" not in capsys.readouterr().err


def test_an_uneven_visual_scale_beside_a_collision_mesh_is_not_the_one_taken(tmp_path, capsys):
    path = _write(tmp_path, visual="duck.obj")
    path.write_text(
        path.read_text().replace('filename="duck.obj" scale="0.05 0.05 0.05"', 'filename="duck.obj" scale="1 2 1"')
    )
    mesh, scale = urdf_mesh(path)  # the collision mesh, as before the visual one was read
    assert mesh == (tmp_path / "block.obj").resolve() and scale == 0.05
    assert main(["grasp", str(path), "--planes", "2"]) == 2
    err = capsys.readouterr().err
    assert "its collision mesh is" in err and "visual mesh" not in err


def test_a_collision_primitive_is_said_as_the_object_table_that_grasps_it(tmp_path, capsys):
    """pybullet_data's cube.urdf and sphere2.urdf collide as primitives beside a visual mesh (a new
    user's trial, 2026-12-21: the advice named only the visual mesh, which was not beside the URDF)."""
    cube = tmp_path / "cube.urdf"
    cube.write_text(
        '<robot name="cube"><link name="base"><visual><geometry><mesh filename="cube.obj" scale="1 1 1"/>'
        '</geometry></visual><collision><geometry><box size="0.2 0.3 0.4"/></geometry></collision></link></robot>'
    )
    can = tmp_path / "can.urdf"
    can.write_text(
        '<robot name="can"><link name="base"><collision><geometry><cylinder radius="0.05" length="0.25"/>'
        "</geometry></collision></link></robot>"
    )
    assert main(["grasp", str(cube)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and f"its visual mesh is {tmp_path / 'cube.obj'} (not there) at scale 1" in err
    assert err.endswith(
        'its collision shape is a box: an [object] table with shape = "box", extents = [20, 30, 40] (cm) grasps it\n'
    )
    assert main(["grasp", str(can)]) == 2
    assert capsys.readouterr().err == (
        f"error: {can} is a URDF, not a mesh: its collision shape is a cylinder: an [object] table with "
        'shape = "cylinder", radius = 5, height = 25 (cm) grasps it\n'
    )


def test_the_urdf_s_inertial_mass_is_carried_into_the_advice(tmp_path, capsys):
    """pybullet_data's duck URDF weighs its duck 0.1 kg: the command it advises gives that mass
    (it was left to the default density, 1000 kg/m^3, about 100 times heavier); a mass of 0, a
    fixed body to pybullet, is not carried; a primitive's [object] table gets it as `mass`."""
    inertial = '<inertial><mass value="{}"/></inertial>'
    path = _write(tmp_path)
    text = path.read_text()
    path.write_text(text.replace('<link name="base">', '<link name="base">' + inertial.format("0.1")))
    assert main(["grasp", str(path)]) == 2
    err = capsys.readouterr().err
    assert "grasp that mesh with --units m --scale 0.05 --mass 0.1 (--mass: the URDF's inertial mass, kg; and" in err
    path.write_text(text.replace('<link name="base">', '<link name="base">' + inertial.format("0")))
    assert main(["grasp", str(path)]) == 2
    err = capsys.readouterr().err
    assert "--mass" not in err and "grasp that mesh with --units m --scale 0.05 (and --at X Y Z" in err
    can = tmp_path / "can.urdf"
    can.write_text(
        f'<robot name="can"><link name="base">{inertial.format("0.35")}<collision><geometry>'
        '<cylinder radius="0.05" length="0.25"/></geometry></collision></link></robot>'
    )
    assert main(["grasp", str(can)]) == 2
    assert capsys.readouterr().err.endswith(
        'shape = "cylinder", radius = 5, height = 25 (cm), mass = 0.35 (kg) grasps it\n'
    )


def test_a_robots_mesh_gets_its_own_links_mass(tmp_path, capsys):
    """pybullet_data's r2d2 (a new user's, 2026-12-22): the advice paired its first mesh, a gripper
    finger's, with the base link's 10 kg; it is now the finger link's 0.05 kg, and the link named."""
    trimesh.creation.box(extents=(4.0, 5.0, 6.0)).export(tmp_path / "finger.stl")
    path = tmp_path / "robot.urdf"
    path.write_text(
        '<robot name="r"><link name="base"><inertial><mass value="10"/></inertial><collision><geometry>'
        '<cylinder radius="0.2" length="0.6"/></geometry></collision></link>'
        '<link name="finger"><inertial><mass value="0.05"/></inertial><collision><geometry>'
        '<mesh filename="finger.stl"/></geometry></collision></link></robot>'
    )
    assert main(["grasp", str(path)]) == 2
    err = capsys.readouterr().err
    assert "its collision mesh (of link finger, the first of its 2 links with one) is " in err
    assert "--units m --scale 1 --mass 0.05 (--mass: the URDF's inertial mass, kg;" in err
    assert err.endswith(
        "its collision shape (of link base, the first of its 2 links with one) is a cylinder: an [object] table "
        'with shape = "cylinder", radius = 20, height = 60 (cm), mass = 10 (kg) grasps it\n'
    )
    # the primitive's mass is its own link's too, not the first link's (a handle of 3 kg with no collision)
    path.write_text(
        '<robot name="r"><link name="handle"><inertial><mass value="3"/></inertial></link>'
        '<link name="can"><inertial><mass value="0.35"/></inertial><collision><geometry>'
        '<cylinder radius="0.05" length="0.25"/></geometry></collision></link></robot>'
    )
    assert main(["grasp", str(path)]) == 2
    assert capsys.readouterr().err == (
        f"error: {path} is a URDF, not a mesh: its collision shape (of link can, the first of its 2 links with one) "
        'is a cylinder: an [object] table with shape = "cylinder", radius = 5, height = 25 (cm), mass = 0.35 (kg) '
        "grasps it\n"
    )
