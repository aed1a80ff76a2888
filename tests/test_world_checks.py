"""Warnings on the world around the object (findings 2 and 9 of the new-user trial): the support
through, above or away from the object, the support near the arm's base with the distance said,
obstacles that overlap the object.

Every number is checked against this file's own: the analytic distance of a point to a box, and
the boxes' own bounds.
"""

from __future__ import annotations

import re
import warnings

import numpy as np
import pytest
import trimesh

from octgrasp_nlp.core.robot import octarm
from octgrasp_nlp.objects.loading import load_object
from octgrasp_nlp.objects.obstacles import ObstacleModel
from octgrasp_nlp.objects.world import World
from octgrasp_nlp.objects.worldcheck import REST_TOLERANCE_CM, obstacle_warnings, support_warnings

AT = (30.0, 37.5, 60.0)
SIZE = (10.0, 10.0, 24.0)  # the block grasped: z 48 to 72 cm at AT


def _block(tmp_path, extents=SIZE, name="block", centre=(0.0, 0.0, 0.0)):
    path = tmp_path / f"{name}.stl"
    mesh = trimesh.creation.box(extents=list(extents))
    mesh.apply_translation(centre)
    mesh.export(path)
    return str(path)


def _load(path, at=AT, **world):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return load_object(path, at=at, world=World(**world))


def test_the_support_near_the_base_says_how_near_and_agrees_with_the_search(tmp_path):
    # finding 9: the slab under a wide block at (50, 0, 15) spans x 0.5 to 99.5, z 1 to 3: the
    # origin is outside it, sqrt(0.5^2 + 1^2) = 1.118 cm from it, nearer than w/2 = 3 cm
    wide = _block(tmp_path, extents=(33.0, 31.0, 24.0), name="wide")
    for support, clearance in ((True, 0.0), (True, 2.0), (-4.5, 0.0), (-4.5, 2.0), (-10.0, 0.0)):
        obj = _load(wide, at=(50.0, 0.0, 15.0), support=support, clearance=clearance)
        lo, hi = obj.obstacles[-1].mesh.bounds
        gap = float(np.linalg.norm(np.maximum(lo - 0.0, 0.0) + np.maximum(0.0 - hi, 0.0)))  # origin to the box
        said = [w for w in support_warnings(obj, octarm()) if "arm's base" in w]
        # the search's own test (FCL distance of the origin to the slab) decides the same way
        blocked = ObstacleModel(obj.obstacles, clearance).base_blocker(octarm().width) is not None
        assert blocked == (gap <= 3.0 + clearance) == bool(said), (support, clearance, gap, said)
        if said:
            number = float(re.search(r"is (\d+\.\d+) cm from the arm's base at the origin", said[0]).group(1))
            assert number == pytest.approx(gap, abs=0.005)
            assert f"not more than {'w/2 + clearance' if clearance else 'w/2'} = {3.0 + clearance:g} cm" in said[0]
    assert gap == pytest.approx(np.hypot(0.5, 10.0))  # the last: the top at -10 cm, 10 cm below the base


def test_the_support_through_above_or_away_from_the_object_is_said_with_the_gap(tmp_path):
    block = _block(tmp_path)
    low, high = AT[2] - SIZE[2] / 2, AT[2] + SIZE[2] / 2  # 48 and 72 cm
    assert _load(block, support=True).obstacles[-1].mesh.bounds[1][2] == pytest.approx(low)
    for top in (True, low - REST_TOLERANCE_CM + 0.5, low - REST_TOLERANCE_CM - 0.1, 0.0, low + 0.5, 70.0, high + 3.0):
        said = [w for w in support_warnings(_load(block, support=top), octarm()) if "block" in w]
        z = low if top is True else top
        if low - REST_TOLERANCE_CM <= z <= low:
            assert said == [], top
        elif z > low and z - 2.0 < high:
            assert said == [
                f"{said[0].split(' cuts')[0]} cuts through block: its top (z = {z:.2f} cm) is "
                f"{z - low:.2f} cm above the object's lowest point (z = {low:.2f} cm); --support without "
                f"a height puts it under the object"
            ], top
        elif z > low:
            assert len(said) == 1 and f"lies above block (its highest point at z = {high:.2f} cm)" in said[0]
        else:
            assert len(said) == 1 and f"is {low - z:.2f} cm below block's lowest point" in said[0], top
            assert "does not rest on it" in said[0]


def test_obstacles_that_overlap_the_object_are_named_with_their_depth(tmp_path):
    block = _block(tmp_path)  # 10 x 10 x 24 cm: a point's depth is its distance to the nearest face
    cases = {
        # name: (centre and extents in the block's frame, the warning's start or None)
        "inside": ((0.0, 0.0, 0.0), (4.0, 4.0, 4.0), "lies inside block (the obstacle's vertices reach 3.00 cm"),
        "crossing": (
            (5.0, 0.0, 0.0),
            (4.0, 4.0, 4.0),
            "crosses the surface of block (the obstacle's vertices reach 2.00 cm",
        ),
        "around": ((0.0, 0.0, 0.0), (20.0, 20.0, 40.0), "encloses block:"),
        # a new user's (2026-12-22): a face 4.5 cm inside a can, every vertex of the obstacle outside it,
        # was said to reach "0.00 cm into it"; the block's corners at x = 5 lie 2 cm inside this one
        "slab": ((5.0, 0.0, 0.0), (4.0, 20.0, 40.0), "the object's vertices reach 2.00 cm into the obstacle"),
        "plate": ((0.0, 0.0, 0.0), (20.0, 20.0, 1.0), "no vertex of either lies 0.01 cm or more inside"),
        "apart": ((9.0, 0.0, 0.0), (4.0, 4.0, 4.0), None),  # x 7 to 11, the block ends at 5
        "touching": ((5.0 + 2.0 + 0.01, 0.0, 0.0), (4.0, 4.0, 4.0), None),
    }
    for name, (centre, extents, start) in cases.items():
        path = _block(tmp_path, extents=extents, name=name, centre=centre)
        said = obstacle_warnings(_load(block, obstacles=(path,)))
        assert said == ([] if start is None else [f"the obstacle {name} {said[0].split(f'{name} ', 1)[1]}"]), name
        if start is not None:
            assert start in said[0], (name, said)
    # an open object (two faces removed): inside it cannot be told, inside its convex hull can
    mesh = trimesh.creation.box(extents=list(SIZE))
    mesh.update_faces(np.arange(len(mesh.faces)) >= 2)
    mesh.export(tmp_path / "open.stl")
    inside = _block(tmp_path, extents=(4.0, 4.0, 4.0), name="inside")
    said = obstacle_warnings(_load(str(tmp_path / "open.stl"), obstacles=(inside,)))
    assert [w.split(":")[0] for w in said] == ["the obstacle inside lies inside the convex hull of open"]
    # the support is not an obstacle here: its own warnings say where it is
    assert obstacle_warnings(_load(block, support=70.0)) == []


def test_a_support_at_the_object_s_bottom_as_written_is_under_it_whatever_the_rounding(tmp_path):
    """A cylinder 68 cm tall placed at z = 30.9 has its bottom at 30.9 - 34 = -3.1000000000000014
    cm in floats: a support with its top at -3.1, where the docs put the table, is under it and
    nothing is said of it cutting through (a new user's trial: "0.00 cm above its lowest point").
    A millimetre higher it cuts through, and is said to."""
    post = tmp_path / "post.toml"
    post.write_text('[object]\nshape = "cylinder"\nradius = 12.0\nheight = 68.0\ntranslation = [20.0, 25.0, 30.9]\n')
    low = float(_load(post, at=None, support=-3.1).mesh.bounds[0][2])
    assert low != -3.1 and abs(low + 3.1) < 1e-12  # the rounding the check must forgive
    assert [w for w in support_warnings(_load(post, at=None, support=-3.1), octarm()) if "cuts through" in w] == []
    (cut,) = [w for w in support_warnings(_load(post, at=None, support=-3.0), octarm()) if "cuts through" in w]
    assert "its top (z = -3.00 cm) is 0.10 cm above the object's lowest point (z = -3.10 cm)" in cut
