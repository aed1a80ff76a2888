"""From objects to grasps: cross-sections, the FCL filter, grasp and batch."""

import json
from pathlib import Path

import numpy as np
import pytest
import trimesh
from scipy.spatial.transform import Rotation

from octgrasp_nlp import check_configuration, grasp, load_problem, solve
from octgrasp_nlp.cli.commands import main
from octgrasp_nlp.core.errors import InputError
from octgrasp_nlp.core.kinematics import backbone_points, circle_from_section
from octgrasp_nlp.core.robot import octarm
from octgrasp_nlp.grasping.pipeline import grasp_object
from octgrasp_nlp.objects.collision import ObjectModel, check_contact, completed
from octgrasp_nlp.objects.crosssections import bounding_circle_of_cut, candidate_circles
from octgrasp_nlp.objects.loading import make_object
from octgrasp_nlp.objects.planes import hemisphere_normals

ROOT = Path(__file__).resolve().parents[1]
ROW1 = load_problem(ROOT / "problems" / "table1-row1.toml")


def _disc():
    """A disc whose mid cross-section, grown by w/2 - delta = 2.5 cm, is Table I row 1's circle."""
    rotvec = Rotation.align_vectors([ROW1.circle.normal], [[0.0, 0.0, 1.0]])[0].as_rotvec()
    return make_object(
        trimesh.creation.cylinder(radius=20.0, height=4.0, sections=96), ROW1.circle.center, rotvec, name="disc"
    )


def test_hemisphere_normals_are_unit_upper_and_start_at_the_pole():
    n = hemisphere_normals(256)
    np.testing.assert_allclose(np.linalg.norm(n, axis=1), 1.0)
    assert np.all(n[:, 2] >= 0) and np.allclose(n[0], [0, 0, 1])
    # evenly spread: no two closer than a fraction of the mean spacing (~0.157 rad for 256)
    cos = np.clip(n @ n.T, -1, 1) - 2 * np.eye(256)
    assert np.arccos(cos.max()) > 0.05


def test_box_cross_sections_are_exact():
    a, b, c = 20.0, 26.0, 30.0
    box = trimesh.creation.box(extents=[a, b, c])
    for normal, want in (
        ([1, 0, 0], np.hypot(b, c) / 2),
        ([0, 1, 0], np.hypot(a, c) / 2),
        ([0, 0, 1], np.hypot(a, b) / 2),
    ):
        centre, radius = bounding_circle_of_cut(box, np.zeros(3), np.array(normal, float))
        assert radius == pytest.approx(want, abs=1e-9)
        np.testing.assert_allclose(centre, 0.0, atol=1e-9)
    # the candidate circle of the pole plane is grown by w/2 - delta = 2.5 cm
    cands, _ = candidate_circles(make_object(box, np.array([30.0, 0.0, 40.0])), octarm(), planes=8, wrap=0.6)
    pole = [cd for cd in cands if abs(cd.plane_normal[2]) > 1 - 1e-12]
    assert pole and pole[0].circle.radius == pytest.approx(np.hypot(a, b) / 2 + 2.5, abs=1e-9)


def test_disc_grasps_wrap_section3_on_the_table1_circle():
    result = grasp_object(_disc(), planes=32, wrap=0.7, top=3, mass=0.0)
    assert result.status == "ok"
    on_table = [
        g
        for g in result.grasps
        if np.allclose(g.circle.center, ROW1.circle.center, atol=1e-6)
        and abs(g.circle.radius - 22.5) < 1e-6
        and abs(abs(g.circle.normal @ ROW1.circle.normal) - 1) < 1e-9
    ]
    assert on_table, "the disc's mid-plane circle is Table I row 1's"
    model = ROW1.model
    for g in result.grasps:
        assert check_configuration(g.config, ROW1.robot, model, g.circle).residual < 1e-6
        sec3 = circle_from_section(g.config, 2)
        np.testing.assert_allclose(sec3.center, g.circle.center, atol=1e-6)
        # independent re-check against the mesh: trimesh proximity on a denser backbone
        pts = backbone_points(g.config, 64).reshape(-1, 3)
        depth = 3.0 + trimesh.proximity.signed_distance(result.object.mesh, pts)
        assert depth.max() <= 0.5 + 0.02


def test_object_beyond_reach_is_infeasible():
    far = make_object(trimesh.creation.box(extents=[20, 20, 20]), np.array([500.0, 0.0, 0.0]))
    result = grasp_object(far, planes=16)
    assert result.status == "infeasible" and result.report.out_of_reach == result.report.planes >= 16


def _config_and_sphere(press_cm):
    """A Table I row 1 grasp and a sphere touching section 2 at its middle,
    the tube pressing ``press_cm`` into it."""
    config = solve(ROW1).solutions[0].config
    mid = backbone_points(config, 16)[1, 8]
    centre_dir = mid - ROW1.circle.center
    centre_dir /= np.linalg.norm(centre_dir)
    # put the sphere beside the backbone, perpendicular to nothing in particular but away from section 3
    tangent = backbone_points(config, 16)[1, 9] - backbone_points(config, 16)[1, 7]
    side = np.cross(tangent, ROW1.circle.normal)
    side /= np.linalg.norm(side)
    radius = 5.0
    centre = mid + side * (radius + 3.0 - press_cm)
    sphere = trimesh.creation.icosphere(subdivisions=5, radius=radius)
    sphere.apply_translation(centre)
    return config, sphere


def test_fcl_filter_rejects_a_configuration_through_the_object():
    config, sphere = _config_and_sphere(press_cm=2.0)
    report = check_contact(ObjectModel(sphere), config, 6.0, 0.5, 2)
    assert not report.accepted
    assert report.penetration[1] == pytest.approx(2.0, abs=0.05)


def test_fcl_filter_keeps_a_touch_within_delta():
    config, sphere = _config_and_sphere(press_cm=0.25)
    report = check_contact(ObjectModel(sphere), config, 6.0, 0.5, 2)
    assert report.accepted
    assert 0.15 < report.penetration[1] < 0.5
    assert report.contact_length > 0


def test_clearance_in_collision_is_a_depth_not_fcls_minus_one():
    config, sphere = _config_and_sphere(press_cm=1.5)
    report = check_contact(ObjectModel(sphere), config, 6.0, 0.5, 2)
    # FCL's own distance query would say -1 for any overlap with a BVH
    assert report.clearance == pytest.approx(-1.5, abs=0.05)
    assert report.penetration[1] == pytest.approx(1.5, abs=0.05) and not report.accepted


def test_grasp_cli_json_and_plot(tmp_path, capsys):
    obj = tmp_path / "disc.toml"
    axis = ROW1.circle.normal
    rotvec = Rotation.align_vectors([axis], [[0.0, 0.0, 1.0]])[0].as_rotvec()
    obj.write_text(
        '[object]\nshape = "cylinder"\nradius = 20.0\nheight = 4.0\nmass = 0.4\n'
        f"translation = {ROW1.circle.center.tolist()}\nrotation = {rotvec.tolist()}\n"
    )
    png = tmp_path / "grasp.png"
    assert (
        main(["grasp", str(obj), "--planes", "16", "--wrap", "0.7", "--top", "2", "--json", "-", "--plot", str(png)])
        == 0
    )
    data = json.loads(capsys.readouterr().out)
    assert data["status"] == "ok" and data["width"] == 6.0 and data["delta"] == 0.5
    assert data["mass_kg"] == 0.4 and data["mass_source"] == "given"  # the file's mass
    assert 1 <= len(data["grasps"]) <= 2
    for g in data["grasps"]:
        assert set(g) >= {"model", "circle", "config", "clearance"}
    assert png.read_bytes()[:4] == b"\x89PNG"


def _write(tmp_path, name, data):
    path = tmp_path / name
    path.write_bytes(data)
    return str(path)


@pytest.mark.parametrize(
    "name, data",
    [
        ("empty.stl", b""),
        ("garbage.stl", b"\x00\x01 this is not a mesh \xff" * 3),
        (
            "cloud.ply",
            b"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
            b"property float z\nend_header\n0 0 0\n1 0 0\n0 1 0\n",
        ),
    ],
)
def test_bad_objects_exit_2(tmp_path, capsys, name, data):
    assert main(["grasp", _write(tmp_path, name, data), "--planes", "4"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: ") and err.count("\n") == 1, err


def test_grasp_point_outside_the_mesh_is_an_error(tmp_path, capsys):
    stl = tmp_path / "box.stl"
    trimesh.creation.box(extents=[10, 10, 10]).export(stl)
    assert main(["grasp", str(stl), "--grasp-point", "50", "0", "0"]) == 2
    assert "outside the object's bounds [-5.0, -5.0, -5.0] .. [5.0, 5.0, 5.0] (cm, in the base frame)" in (
        capsys.readouterr().err
    )
    # with --at the point is the object's own (a new user gave the base-frame point where at puts it)
    assert main(["grasp", str(stl), "--grasp-point", "30", "37.5", "60", "--at", "30", "37.5", "60"]) == 2
    assert capsys.readouterr().err.endswith(
        "(cm, in the object's own frame, rotated but not yet moved: at = [30.0, 37.5, 60.0] puts that point there)\n"
    )


def test_non_watertight_mesh_works_with_a_warning():
    mesh = trimesh.creation.box(extents=[20, 20, 20])
    mesh.update_faces(np.arange(len(mesh.faces) - 1))  # open it
    with pytest.warns(UserWarning, match="not watertight") as said:
        obj = make_object(mesh, np.array([30.0, 0.0, 40.0]))
    assert obj.point_source == "centroid"
    # the warning points at the user's line, here, not inside the package; through grasp too
    assert [w.filename for w in said] == [__file__]
    with pytest.warns(UserWarning, match="not watertight") as said:
        grasp(mesh, at=[30.0, 0.0, 40.0], planes=2)
    assert [w.filename for w in said] == [__file__]
    result = grasp_object(obj, planes=8)
    assert result.status in ("ok", "infeasible")


def test_batch_is_resumable(tmp_path, capsys):
    folder = tmp_path / "objs"
    folder.mkdir()
    far = trimesh.creation.box(extents=[20, 20, 20])
    far.apply_translation([500, 0, 0])
    far.export(folder / "far.stl")
    (folder / "bad.stl").write_bytes(b"")
    out = tmp_path / "out.jsonl"
    assert main(["batch", str(folder), "--out", str(out), "--planes", "4"]) == 0
    lines = out.read_text().splitlines()
    assert len(lines) == 3 and json.loads(lines[0])["format"] == "octgrasp-batch"  # a header, then the records
    records = {Path(json.loads(line)["file"]).name: json.loads(line) for line in lines[1:]}
    assert records["far.stl"]["status"] == "infeasible" and records["bad.stl"]["status"] == "error"
    assert main(["batch", str(folder), "--out", str(out), "--planes", "4"]) == 0
    assert len(out.read_text().splitlines()) == 3  # nothing redone


def test_model2_plane_refinement_finds_an_exact_model2_circle():
    """A disc tilted by 0.06 rad off Table I row 3's plane: its own mid-plane
    circle misses Model 2 by 0.049 (the paper's circle by 0.0105); tilting
    the cutting plane recovers a circle that admits Model 2 (measure ~ 0)."""
    row3 = load_problem(ROOT / "problems" / "table1-row3.toml")
    axis = Rotation.from_rotvec([0.06, 0, 0]).apply(row3.circle.normal)
    rotvec = Rotation.align_vectors([axis], [[0.0, 0.0, 1.0]])[0].as_rotvec()
    disc = make_object(
        trimesh.creation.cylinder(radius=30.83 - 2.5, height=3.0, sections=128),
        row3.circle.center,
        rotvec,
        name="disc3",
    )
    from octgrasp_nlp.core.models import GraspModel
    from octgrasp_nlp.exact.model2 import model2_measure

    pole = candidate_circles(disc, octarm(), planes=16)[0][0]
    assert model2_measure(pole.circle) > 0.04
    result = grasp_object(disc, planes=16)
    assert result.stats["refined"] >= 1
    model2 = [g for g in result.grasps if g.model.number == 2]
    assert model2
    for g in model2:
        assert model2_measure(g.circle) < 1e-4
        assert check_configuration(g.config, octarm(), GraspModel(2, 3), g.circle).accepted


def test_paths_and_faceless_meshes_are_rejected():
    from octgrasp_nlp.objects.loading import _as_mesh

    path = trimesh.load_path(np.array([[[0, 0, 0], [1, 0, 0]], [[1, 0, 0], [1, 1, 0]]], dtype=float))
    with pytest.raises(InputError, match="path"):
        _as_mesh(path, "p")
    with pytest.raises(InputError, match="no faces"):
        _as_mesh(trimesh.Trimesh(vertices=np.eye(3), faces=np.zeros((0, 3), int)), "m")


def test_workers_give_the_same_best_grasp():
    one = grasp_object(_disc(), planes=16, wrap=0.7, top=2, workers=1, mass=0.4)
    two = grasp_object(_disc(), planes=16, wrap=0.7, top=2, workers=2, mass=0.4)
    assert one.status == two.status == "ok"
    np.testing.assert_allclose(one.grasps[0].config, two.grasps[0].config, atol=1e-8)


def _edged_box_and_polylines(count=300, seed=3):
    """A box (sharp edges: tubes sink between samples there) and random
    33-point arcs around it, some clear, some through it, many grazing."""
    box = trimesh.creation.box(extents=(10.0, 14.0, 8.0))
    rng = np.random.default_rng(seed)
    lines = []
    for _ in range(count):
        start = rng.uniform(-12, 12, 3)
        direction = rng.normal(size=3)
        bend = rng.normal(size=3) * 0.02
        steps = np.arange(33)[:, None] * rng.uniform(0.5, 4.0)  # coarse ones sink between samples
        lines.append(start + steps * direction / np.linalg.norm(direction) + steps**2 * bend)
    return box, lines


def test_the_lazy_tube_test_agrees_with_the_complete_one():
    """first_touch (capsules in estimated order, queries on need) gives
    tube_touches's verdict on every polyline, and, where the tube is clear,
    the same distances; the verdict holds with any ordering estimate."""
    box, lines = _edged_box_and_polylines()
    model = ObjectModel(box)
    rng = np.random.default_rng(0)
    verdicts = []
    for points in lines:
        radius = rng.uniform(0.3, 2.0)
        distance, _ = model.distances(points)
        expected = model.tube_touches(points, distance, radius)
        for estimate in (None, rng.uniform(0, 10, len(points))):
            lazy, _, touches = model.first_touch(points, radius, estimate)
            assert touches == expected
            if not touches:
                np.testing.assert_array_equal(lazy, distance)
        verdicts.append((expected, expected and np.all(distance >= radius)))
    touching, between = np.mean(verdicts, axis=0)
    assert 0.2 < touching < 0.8 and between > 0.02  # both verdicts, and touches between samples


def test_distance_floors_bound_the_exact_distances_from_below():
    """The voxel grid's floors lie below FCL's distances everywhere (near the
    surface, far from it, beyond the grid), within a few cells near it."""
    box, lines = _edged_box_and_polylines(count=60)
    model = ObjectModel(box)
    points = np.concatenate(lines + [np.random.default_rng(1).uniform(-60, 60, (200, 3))])
    floor = model.distance_floor(points)
    distance, _ = model.distances(points)
    assert np.all(floor <= distance)
    # outside the box and near it, within the cells' play: a point's and a vertex's offsets
    # from their cells' centres (sqrt(3)/2 each) and the vertices' spacing (0.6) twice over
    outside = np.any(np.abs(points) > np.array([5.0, 7.0, 4.0]), axis=1)
    near = outside & (distance < 6.0)
    assert np.any(near) and np.max(distance[near] - floor[near]) <= (2 * np.sqrt(3) + 1.2) * model._floor_grid[1]


def test_the_bounded_tube_test_agrees_with_the_complete_one():
    """bounded_touch (queries only where the floors leave the verdict open)
    gives tube_touches's verdict on every polyline, and the distances it
    measures are FCL's."""
    box, lines = _edged_box_and_polylines()
    model = ObjectModel(box)
    rng = np.random.default_rng(0)
    measured = []
    for points in lines:
        radius = rng.uniform(0.3, 2.0)
        distance, _ = model.distances(points)
        expected = model.tube_touches(points, distance, radius)
        lazy, nearest = np.full(len(points), np.nan), np.full((len(points), 3), np.nan)
        assert model.bounded_touch(points, radius, model.distance_floor(points), lazy, nearest) == expected
        known = ~np.isnan(lazy)
        np.testing.assert_array_equal(lazy[known], distance[known])
        measured.append(known.mean())
    assert np.mean(measured) < 0.9  # the floors spare queries


def test_a_partial_report_completes_to_the_full_one():
    """check_contact with floors: the same verdict, sunk section and contact
    as the full check (its contact samples measured), and completed() gives
    the full check's report, every figure the same."""
    model = ObjectModel(trimesh.creation.icosphere(subdivisions=3, radius=10.0).apply_translation([25.0, 0.0, 55.0]))
    rng = np.random.default_rng(2)
    verdicts, touching = [], 0
    for _ in range(40):
        config = np.stack([rng.uniform(0, 0.04, 3), rng.uniform(20, 45, 3), rng.uniform(-np.pi, np.pi, 3)], axis=1)
        backbone = backbone_points(config, 32)
        full = check_contact(model, config, 6.0, 0.5, 2, complete=False, backbone=backbone)
        part = check_contact(model, config, 6.0, 0.5, 2, complete=False, backbone=backbone,
                             floor=model.distance_floor(backbone))  # fmt: skip
        assert (part.accepted, part.sunk) == (full.accepted, full.sunk)
        verdicts.append(full.accepted)
        if not full.accepted:
            continue
        assert part.partial and part.contact_length == full.contact_length
        touching += len(full.contact_points) > 0
        np.testing.assert_array_equal(part.contact_points, full.contact_points)
        done = completed(model, part, backbone, config, 6.0, 0.5, 2)
        assert not done.partial and done.clearance == full.clearance and done.contact_length == full.contact_length
        for name in ("penetration", "contact_points", "contact_normals", "distance"):
            np.testing.assert_array_equal(getattr(done, name), getattr(full, name))
    assert 0 < np.mean(verdicts) < 1 and touching > 0


def test_a_tube_that_sinks_only_between_samples_is_caught():
    """Two samples either side of a box's edge, both outside the tube's
    radius: only the capsule between them touches."""
    box = trimesh.creation.box(extents=(10.0, 10.0, 10.0))
    points = np.array([[5.0 + 1.2, 0.0, 3.0], [5.0, 0.0, 5.0 + 1.2]])  # round the edge x = z = 5
    model = ObjectModel(box)
    distance, _ = model.distances(points)
    assert np.all(distance > 1.0)
    assert model.first_touch(points, 1.0)[2] and model.tube_touches(points, distance, 1.0)
    assert not model.first_touch(points, 0.3)[2]


def test_the_search_check_names_the_section_that_sinks():
    config, sphere = _config_and_sphere(press_cm=2.0)
    fast = check_contact(ObjectModel(sphere), config, 6.0, 0.5, 2, complete=False)
    full = check_contact(ObjectModel(sphere), config, 6.0, 0.5, 2)
    assert not fast.accepted and fast.sunk == full.sunk == 1  # section 2 presses the sphere
    config, sphere = _config_and_sphere(press_cm=0.25)
    clear = check_contact(ObjectModel(sphere), config, 6.0, 0.5, 2, complete=False)
    assert clear.accepted and clear.sunk is None


def test_the_cut_hull_area_is_qhull_s_and_the_closed_forms():
    """plane_fit's compiled hull area (monotone chain): a square with interior, repeated and
    collinear points is 4, a regular 96-gon's is its closed form, and on random clouds (rounded
    so that points repeat and fall on lines) it is qhull's to 1e-12; no area for a line or < 3 points."""
    from scipy.spatial import ConvexHull

    from octgrasp_nlp.objects.hull_area import convex_hull_area
    from octgrasp_nlp.objects.planes import plane_fit

    square = np.array([[0, 0], [2, 0], [2, 2], [0, 2], [1, 1], [1, 0], [2, 2], [0.5, 1.5], [0, 1]], dtype=float)
    assert convex_hull_area(square) == pytest.approx(4.0, rel=1e-15)
    angles = np.linspace(0, 2 * np.pi, 96, endpoint=False)
    polygon = np.c_[np.cos(angles), np.sin(angles)] * 13.0
    assert convex_hull_area(polygon) == pytest.approx(0.5 * 96 * 13.0**2 * np.sin(2 * np.pi / 96), rel=1e-13)
    assert plane_fit(polygon, 13.0) == pytest.approx(96 * np.sin(2 * np.pi / 96) / (2 * np.pi), rel=1e-13)
    assert convex_hull_area(np.array([[0.0, 0.0], [1.0, 1.0], [3.0, 3.0], [2.0, 2.0]])) == 0.0
    assert convex_hull_area(np.array([[0.0, 0.0], [1.0, 1.0]])) == 0.0
    rng = np.random.default_rng(7)
    for trial in range(300):
        cloud = rng.normal(size=(int(rng.integers(3, 80)), 2)) * 10
        cloud = np.round(cloud, 0) if trial % 2 else cloud
        assert convex_hull_area(cloud) == pytest.approx(ConvexHull(cloud).volume, rel=1e-12, abs=1e-12)
