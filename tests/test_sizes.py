"""Objects too large for the arm, or in the wrong unit, are told so with numbers (issue 20, item 5)."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
import trimesh

from octgrasp_nlp import grasp
from octgrasp_nlp.cli.commands import main
from octgrasp_nlp.objects.loading import load_object, make_object
from octgrasp_nlp.objects.placement import OCTARM_AT, placement_warnings


def test_a_watertight_metre_cube_is_said_too_large_from_its_cuts(tmp_path, capsys):
    cube = trimesh.creation.box(extents=(1.0, 1.0, 1.0))
    assert cube.is_watertight
    # before the cuts nothing can tell: the disc every cut holds, radius 50 cm, fits Model 3's 63.43 cm
    assert placement_warnings(make_object(cube, at=np.array(OCTARM_AT), units="m")) == []
    result = grasp(cube, units="m", at=OCTARM_AT, planes=8)
    cuts = result.report.planes - result.report.empty
    smallest = result.report.radius_range[0]
    assert smallest >= 50 * math.sqrt(2) - 1e-9  # the square cut, the smallest through the centre of a cube
    (said,) = result.object.warnings
    assert result.status == "infeasible" and said.startswith(
        f"object is too large for this arm: each of its {cuts} cuts through its grasp point has a bounding circle "
        f"of radius {smallest:.3g} cm or more ({smallest + 2.5:.3g} cm grown by w/2 - delta), above the largest "
        "object circle it wraps, 63.43 cm (Model 3, wrap a = 0.7); the mesh measures 1 x 1 x 1 (x, y, z, read as "
        "m), and in no other unit (mm, cm, m) would it fit; --scale "
    )
    assert f"{smallest:.3g}" == "70.7"
    # the scale it names, 3 digits rounded down, fits the smallest cut grown into the largest circle
    scale = float(said.split("--scale ")[1].split(" ")[0])
    assert said.endswith(f"--scale {scale:g} or less would let its cuts fit in that circle")
    largest = 63.43  # Model 3's largest circle, as the warning rounds it
    assert scale * smallest + 2.5 <= largest + 0.005 and (scale + 0.001) * smallest + 2.5 > largest - 0.005
    scaled = grasp(cube, units="m", scale=scale, at=OCTARM_AT, planes=8)
    assert not any("too large" in w for w in scaled.object.warnings)
    stl = tmp_path / "cube.stl"
    cube.export(stl)
    args = ["grasp", str(stl), "--units", "m", "--at", *map(str, OCTARM_AT), "--planes", "8", "--json", "-"]
    assert main(args) == 0
    captured = capsys.readouterr()
    (warning,) = json.loads(captured.out)["warnings"]
    assert warning.startswith("cube is too large for this arm: each of its")
    assert captured.err.splitlines() == [f"warning: {warning}"]  # said once, on stderr, after the cuts


def test_a_millimetre_mesh_far_away_is_told_its_height_and_the_unit_that_fits(tmp_path):
    # a 31 cm bottle written in mm, where its file puts it: 813 units from the origin
    bottle = trimesh.creation.cylinder(radius=50.0, height=310.0, sections=64)
    bottle.apply_translation([400.0, 375.0, 600.0])
    stl = tmp_path / "bottle.stl"
    bottle.export(stl)
    (note,) = placement_warnings(load_object(stl))
    distance = math.dist((400.0, 375.0, 600.0), (0, 0, 0))
    assert note.startswith(f"bottle's grasp point is {distance:.0f} cm from the arm's base, beyond")
    assert note.endswith(
        "bottle is 310 cm tall as read (in centimetres), and its cuts may be larger than the largest circle the "
        "arm wraps, 63.43 cm: if it is in millimetres, pass --units mm (it is then 31 cm tall)"
    )
    # and so it is: read as mm it is 31 cm tall, 81.3 cm from the base, within reach, nothing to warn of
    as_mm = load_object(stl, units="mm")
    assert as_mm.mesh.extents[2] == 31.0 and np.linalg.norm(as_mm.point) == distance / 10
    assert placement_warnings(as_mm) == []
    # an object out of reach that is of a graspable size gets no unit hint
    small = make_object(trimesh.creation.box(extents=[20, 20, 20]), np.array([500.0, 0.0, 0.0]), name="far")
    (far,) = placement_warnings(small)
    assert "tall" not in far and "--units" not in far


def test_a_posed_mesh_is_told_its_own_size_along_its_own_axes(tmp_path):
    # robosuite's milk carton (4.4 x 4.4 x 16 cm, in metres) turned half a radian about x: the
    # warning gives the file's numbers, whatever the pose; the turned mesh's box is deeper than 0.044
    milk = trimesh.creation.box(extents=(0.044, 0.044, 0.16))
    stl = tmp_path / "milk.stl"
    milk.export(stl)
    for rotation in (None, [0.5, 0.0, 0.0], [0.3, -0.7, 1.1]):
        obj = load_object(stl, units="m", scale=0.9, at=np.array(OCTARM_AT), rotation=rotation)
        if rotation is not None:
            assert obj.mesh.extents[1] > 0.044 * 90 * 1.05  # posed: its y extent grew
        (note,) = [w for w in placement_warnings(obj) if "too small" in w]
        assert "the mesh measures 0.044 x 0.044 x 0.16 (x, y, z, read as m, before the scale 0.9)" in note


def test_a_mesh_too_small_in_every_unit_is_told_the_scale_that_lets_it_fit():
    """A ball 4 cm wide in a file in metres (0.04 units) is smaller still in cm or mm, so no unit
    fits it; the warning names the scale (3 digits, rounded up) at which its farthest point,
    grown by w/2 - delta, reaches the smallest circle the arm wraps; scaled so, it is no longer
    too small."""
    ball = trimesh.creation.icosphere(subdivisions=3, radius=0.02)
    placed = make_object(ball, at=np.array(OCTARM_AT), units="m")
    (said,) = [w for w in placement_warnings(placed) if "too small" in w]
    assert "and in no other unit (mm, cm, m) would it fit; --scale " in said
    scale = float(said.split("--scale ")[1].split(" ")[0])
    assert said.endswith(f"--scale {scale:g} or more would let its cuts reach that circle")
    far = 100.0 * float(np.max(np.linalg.norm(ball.vertices, axis=1)))  # cm: its centre of mass is its centre
    smallest = 12.38  # Model 1's smallest circle, as the warning rounds it
    assert scale * far + 2.5 >= smallest - 0.005 and (scale - 0.01) * far + 2.5 < smallest + 0.005
    grown = make_object(ball, at=np.array(OCTARM_AT), units="m", scale=scale)
    assert not any("too small" in w for w in placement_warnings(grown))


def test_a_unit_is_suggested_only_where_the_object_would_fit_in_it():
    """A 10 cm cube read as cm is too small; read as metres it would be too large (every cut then
    holds a 5 m disc), so no unit is suggested but a scale (it suggested --units m: a new user's
    trial followed it into "too large")."""
    cube = trimesh.creation.box((10.0, 10.0, 10.0))
    (said,) = [w for w in placement_warnings(make_object(cube, at=np.array(OCTARM_AT))) if "too small" in w]
    assert "--units" not in said and "in no other unit (mm, cm, m) would it fit; --scale " in said
    as_metres = grasp(cube, units="m", at=OCTARM_AT, planes=8)
    assert any("too large" in w for w in as_metres.object.warnings)


def test_before_the_cuts_the_scale_a_too_large_object_needs_and_the_one_every_cut_fits_at():
    """A 3 m cube (a new user's, 2026-12-22): the disc every cut holds (150 cm) fits at 0.406, which the
    warning said "would let its cuts fit"; at that scale its cuts, 212 cm or more, were still too large.
    The disc's scale is now said as needed, beside the one at which every cut fits (its farthest
    vertex: no cut's circle is larger), and that one removes the warning."""
    cube = trimesh.creation.box(extents=(3.0, 3.0, 3.0))
    (said,) = [w for w in placement_warnings(make_object(cube, at=np.array(OCTARM_AT), units="m")) if "too large" in w]
    largest, grow = 63.43, 2.5
    needed = float(said.split("--scale ")[1].split(" ")[0])
    every = float(said.split("and at ")[1].split(" ")[0])
    assert needed == pytest.approx((largest - grow) / 150.0, abs=1e-3) and needed * 150.0 + grow >= largest - 0.005
    assert every == pytest.approx((largest - grow) / (150.0 * math.sqrt(3)), abs=1e-3)
    assert said.endswith(f"--scale {needed:g} or less is needed for a cut to fit in that circle, and at {every:g} "
                         "or less every cut fits")  # fmt: skip
    fits = grasp(cube, units="m", scale=every, at=OCTARM_AT, planes=8)
    assert not any("too large" in w for w in fits.object.warnings)
