"""The world around the object: obstacles, a support, scene files (issue 23).

Every verdict is checked against a signed distance of this file's own: the analytic distance
of dense tube samples to a box (or trimesh's signed distance for other meshes).
"""

from __future__ import annotations

import dataclasses
import json
import warnings
from pathlib import Path

import numpy as np
import pytest
import trimesh

from octgrasp_nlp.cli.commands import main
from octgrasp_nlp.core.errors import InputError
from octgrasp_nlp.core.kinematics import backbone_points
from octgrasp_nlp.core.robot import octarm
from octgrasp_nlp.grasping.pipeline import grasp_object
from octgrasp_nlp.motion.approach import plan_approach
from octgrasp_nlp.objects.loading import load_object
from octgrasp_nlp.objects.obstacles import ObstacleModel
from octgrasp_nlp.objects.pose import Pose
from octgrasp_nlp.objects.world import Obstacle, World, check_clearance, check_support

ROOT = Path(__file__).resolve().parents[1]
DISC = ROOT / "problems" / "objects" / "disc.toml"
WIDTH = 6.0  # the OctArm's default width, cm


def box_sdf(points: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """Signed distance of points ((..., 3), cm) to an axis-aligned box, negative inside (analytic)."""
    q = np.abs(points - (lo + hi) / 2) - (hi - lo) / 2
    return np.linalg.norm(np.maximum(q, 0.0), axis=-1) + np.minimum(np.max(q, axis=-1), 0.0)


def tube_gap(config: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> float:
    """The tube's (radius w/2) least distance to the box, cm, from 256 samples a section
    (spacing under 0.25 cm): negative when it crosses the box."""
    return float(np.min(box_sdf(backbone_points(np.asarray(config), 256), lo, hi))) - WIDTH / 2


def box(centre, size) -> trimesh.Trimesh:
    mesh = trimesh.creation.box(extents=[size] * 3 if np.isscalar(size) else size)
    mesh.apply_translation(centre)
    return mesh


@pytest.fixture(scope="module")
def disc():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return load_object(DISC)


@pytest.fixture(scope="module")
def free_run(disc):
    return grasp_object(disc, planes=8, top=1000)


def with_obstacles(obj, *meshes, clearance=0.0):
    named = tuple(Obstacle(f"box{k + 1}", m) for k, m in enumerate(meshes))
    return dataclasses.replace(obj, obstacles=named, clearance=clearance)


def test_a_box_beside_the_object_removes_exactly_the_grasps_that_cross_it(disc, free_run):
    side = box([26.3, 14.9, 46.3], 4.0)
    lo, hi = side.bounds
    assert np.min(box_sdf(disc.mesh.vertices, lo, hi)) > 5.0  # beside the object, not touching it
    crossing = {g.config.tobytes() for g in free_run.grasps if tube_gap(g.config, lo, hi) < 0}
    assert 0 < len(crossing) < len(free_run.grasps)
    boxed = grasp_object(with_obstacles(disc, side), planes=8, top=1000)
    kept = {g.config.tobytes() for g in boxed.grasps}
    assert not crossing & kept  # every grasp that crosses the box is gone
    for g in boxed.grasps:  # every grasp left clears it, by the clearance it reports
        assert tube_gap(g.config, lo, hi) >= -1e-6
        assert g.obstacle_clearance == pytest.approx(tube_gap(g.config, lo, hi), abs=0.05)
    # a family whose grasp clears the box keeps a grasp, as good (the box may stop the search at
    # another free member, in more contact); one that crossed it may find a member that does not
    replaced = {(g.plane, g.model.number, g.family): g for g in boxed.grasps}
    for g in free_run.grasps:
        if tube_gap(g.config, lo, hi) >= 0:
            assert replaced[(g.plane, g.model.number, g.family)].contact_length >= g.contact_length - 1e-9
    assert len(boxed.grasps) < len(free_run.grasps)
    assert boxed.to_dict()["obstacles"] == ["box1"]
    assert boxed.to_dict()["stats"]["blocked_members"]["box1"] > 0
    assert "obstacles" not in free_run.to_dict() and "obstacle_clearance_cm" not in free_run.to_dict()["grasps"][0]


def test_the_rule_blocks_exactly_the_tubes_that_cross_a_box():
    """Seeded configurations of the whole range: blocked iff the dense tube samples come
    within the clearance of the box (the chords' sagitta, at most 0.02 cm, is the only slack)."""
    from octgrasp_nlp.core.robot import octarm

    robot = octarm()
    rng = np.random.default_rng(7)
    lows = np.array([[s.kappa[0], s.length[0], -np.pi] for s in robot.sections])
    highs = np.array([[s.kappa[1], s.length[1], np.pi] for s in robot.sections])
    lo, hi = np.array([5.0, -20.0, 30.0]), np.array([25.0, 20.0, 45.0])
    for clearance in (0.0, 2.0):
        model = ObstacleModel([Obstacle("box1", box((lo + hi) / 2, hi - lo))], clearance)
        verdicts = []
        for _ in range(300):
            config = rng.uniform(lows, highs)
            gap = tube_gap(config, lo, hi) - clearance
            blocked = model.blocker(backbone_points(config, 32), config, robot.width) is not None
            if abs(gap) > 0.03:
                assert blocked == (gap < 0), (config, gap)
                verdicts.append(blocked)
        assert 30 < sum(verdicts) < len(verdicts) - 30  # both verdicts are tested, many times


def hollow_box(lo, hi, wall) -> trimesh.Trimesh:
    """A closed crate: six walls ``wall`` cm thick around the box from ``lo`` to ``hi``."""
    lo, hi = np.asarray(lo, float), np.asarray(hi, float)
    walls = []
    for axis in range(3):
        for end, sign in ((lo, -1), (hi, 1)):
            size = hi - lo + 2 * wall
            size[axis] = wall
            centre = (lo + hi) / 2
            centre[axis] = end[axis] + sign * wall / 2
            walls.append(box(centre, size))
    return trimesh.util.concatenate(walls)


def test_a_closed_box_around_the_object_gives_infeasible_with_the_obstacles_named(disc):
    lo, hi = disc.mesh.bounds
    crate = hollow_box(lo - 8.0, hi + 8.0, 2.0)
    result = grasp_object(with_obstacles(disc, crate), planes=8)
    assert result.status == "infeasible" and result.grasps == []
    assert "box1" in result.reason, result.reason
    solid = box((lo + hi) / 2, hi - lo + 16.0)  # a block the object is cast in: every wrap crosses it
    cast = grasp_object(with_obstacles(disc, solid), planes=8)
    assert cast.status == "infeasible"
    assert cast.reason.startswith(f"every wrap of the {cast.stats['screened']} circles crosses box1"), cast.reason
    assert cast.stats["walled_pairs"] == cast.stats["screened"] and cast.stats["searched"] == 0


def _slot(grasp, width_cm):
    """Two boxes on either side of the grasp's section-2 tube at its middle, ``width_cm`` apart
    (the slot's axis along the backbone there), and the slot's centre."""
    points = backbone_points(grasp.config, 32)
    centre, ahead = points[1, 16], points[1, 17] - points[1, 15]
    ahead /= np.linalg.norm(ahead)
    across = np.cross(ahead, [0.0, 0.0, 1.0])
    across /= np.linalg.norm(across)
    frame = np.column_stack([ahead, across, np.cross(ahead, across)])
    walls = []
    for sign in (-1, 1):
        wall = trimesh.creation.box(extents=[4.0, 6.0, 30.0])
        transform = np.eye(4)
        transform[:3, :3] = frame
        transform[:3, 3] = centre + sign * (width_cm / 2 + 3.0) * across
        walls.append(wall.apply_transform(transform))
    return walls, centre


def test_a_gap_wider_than_the_arm_lets_a_grasp_through_and_a_narrower_one_does_not(disc, free_run):
    best = free_run.grasps[0]
    for width, through in ((WIDTH + 1.0, True), (WIDTH - 1.0, False)):
        walls, centre = _slot(best, width)
        result = grasp_object(with_obstacles(disc, *walls), planes=8, top=1000)
        passing = [g for g in result.grasps if best.config.tobytes() == g.config.tobytes()]
        assert bool(passing) == through, width
        for g in result.grasps:  # none crosses a wall, by trimesh's signed distance of dense samples
            dense = backbone_points(g.config, 256).reshape(-1, 3)
            for wall in walls:
                assert np.max(trimesh.proximity.signed_distance(wall, dense)) <= -WIDTH / 2 + 1e-6


def test_the_approach_around_an_obstacle_is_free_and_refused_when_the_only_way_is_through_it(free_run):
    best = free_run.grasps[0]
    model, first = free_run.object.mesh, best.model.first_on_circle
    plain = plan_approach(model, free_run.robot, best.config, first)
    straight = plain.plans[0]
    assert straight.name == "straight" and straight.free
    # a box on the straight plan's way, clear of its start and of the grasp
    middle = backbone_points(straight.configs[len(straight.configs) // 2], 32)[1, 16]
    block = box(middle, 3.0)
    ends = [backbone_points(c, 256).reshape(-1, 3) for c in (straight.configs[0], straight.configs[-1])]
    assert all(np.min(box_sdf(e, *block.bounds)) > WIDTH / 2 + 0.5 for e in ends)
    world = ObstacleModel([Obstacle("box1", block)])
    around = plan_approach(model, free_run.robot, best.config, first, world=world)
    assert not around.plans[0].free and around.plans[0].collision.obstacle == "box1"
    assert around.chosen is not None and around.chosen.name != "straight"
    for config in around.path:  # every sample of the path clears the box (dense samples, analytic SDF)
        assert tube_gap(config, *block.bounds) >= -1e-6
    assert around.to_dict()["plans"][0]["first_collision"]["obstacle"] == "box1"
    # a box over the straight start: every way to the grasp begins inside it
    start = backbone_points(straight.configs[0], 32)[0, 16]
    walled = ObstacleModel([Obstacle("box1", box(start, 4.0))])
    refused = plan_approach(model, free_run.robot, best.config, first, world=walled)
    assert refused.chosen is None
    assert refused.plans[-1].note == "the start crosses box1"


def test_obstacle_files_are_placed_with_the_object_by_the_same_pose(tmp_path):
    """In the object's frame and units: --units, --scale, --rotate and --at move both alike."""
    mug = ROOT / "problems" / "objects" / "mug.stl"
    near = box([0.0, 0.0, -60.0], [200.0, 200.0, 20.0])  # in mm, under the mug's own frame's origin
    path = tmp_path / "tray.stl"
    near.export(path)
    pose = Pose(units="mm", scale=2.0, rotation=(0.0, 0.0, 0.4), at=(50.0, 30.0, 55.0))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        alone = load_object(mug, pose=pose)
        obj = load_object(mug, pose=pose, world=World(obstacles=(str(path),)))
    np.testing.assert_array_equal(obj.mesh.vertices, alone.mesh.vertices)  # the world does not move the object
    (tray,) = obj.obstacles
    assert tray.name == "tray"
    # independently: mm -> cm and the scale (a factor of 0.2), the rotation about z, then the shift
    # that puts the mug's centre of mass (so scaled and turned) at the point given
    rotation = trimesh.transformations.rotation_matrix(0.4, [0, 0, 1])[:3, :3]
    raw = trimesh.load(mug)
    scaled = trimesh.Trimesh(raw.vertices * 0.2, raw.faces)
    shift = np.array([50.0, 30.0, 55.0]) - rotation @ scaled.center_mass
    expected = np.asarray(trimesh.load(path).vertices) * 0.2 @ rotation.T + shift
    np.testing.assert_allclose(tray.mesh.vertices, expected, atol=1e-6)


def test_obstacle_tables_scene_targets_and_the_support(tmp_path):
    toml = tmp_path / "disc.toml"
    toml.write_text(
        DISC.read_text()
        + '\n[[obstacle]]\nname = "post"\nshape = "box"\nextents = [4.0, 4.0, 10.0]\ntranslation = [30.0, 0.0, 0.0]\n'
    )
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        obj = load_object(toml, world=World(support=True))
    post, support = obj.obstacles
    assert (post.name, support.name) == ("post", "support")
    # the post's centre, in the object's frame at (30, 0, 0), placed by the object's transform
    np.testing.assert_allclose(post.mesh.bounds.mean(axis=0), obj.transform[:3, :3] @ [30.0, 0, 0] + obj.point)
    lo, hi = obj.mesh.bounds
    slo, shi = support.mesh.bounds
    assert shi[2] == pytest.approx(lo[2]) and shi[2] - slo[2] == pytest.approx(2.0)  # top touches, 2 cm thick
    np.testing.assert_allclose(shi[:2] - slo[:2], 3 * (hi[:2] - lo[:2]))
    np.testing.assert_allclose((shi[:2] + slo[:2]) / 2, (hi[:2] + lo[:2]) / 2)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        high = load_object(toml, world=World(support=10.0))
    assert high.obstacles[1].mesh.bounds[1][2] == pytest.approx(10.0)
    # a scene file: the target grasped, the rest obstacles under their names
    scene = trimesh.Scene()
    scene.add_geometry(trimesh.creation.cylinder(radius=20.0, height=4.0), node_name="disc", geom_name="disc")
    scene.add_geometry(box([0.0, 40.0, 0.0], 5.0), node_name="box1", geom_name="box1")
    for suffix in ("glb", "obj"):
        path = tmp_path / f"scene.{suffix}"
        scene.export(path)
        got = load_object(path, at=(45.0, 37.5, 60.0), world=World(target="disc"))
        assert got.name == "disc" and [o.name for o in got.obstacles] == ["box1"]
        np.testing.assert_allclose(got.obstacles[0].mesh.bounds.mean(axis=0), [45.0, 77.5, 60.0], atol=1e-6)
        with pytest.raises(InputError, match="no geometry named 'mug' .it has: "):
            load_object(path, world=World(target="mug"))
    with pytest.raises(InputError, match="scene file"):
        load_object(toml, world=World(target="disc"))
    # a one-mesh file's geometry is named by its stem, as the object and obstacle files are (not "post.stl")
    trimesh.creation.cylinder(radius=12.0, height=40.0).export(tmp_path / "post.stl")
    post = load_object(tmp_path / "post.stl", at=(30.0, 37.5, 60.0), world=World(target="post"))
    assert post.name == "post" and post.obstacles == () and len(post.mesh.faces) > 0
    with pytest.raises(InputError, match=r"has no geometry named 'post.stl' \(it has: post\)"):
        load_object(tmp_path / "post.stl", world=World(target="post.stl"))


def test_an_obstacle_named_support_does_not_take_the_slabs_name_or_its_warnings(tmp_path):
    """A [[obstacle]] named "support" took the support's warnings, and the slab was renamed
    support-2 (a new user's, 2026-12-22): the slab keeps its name, the obstacle is renamed."""
    from octgrasp_nlp.objects.worldcheck import support_warnings

    path = tmp_path / "disc.toml"
    post = 'name = "support"\nshape = "box"\nextents = [4.0, 4.0, 10.0]\ntranslation = [30.0, 0.0, 0.0]\n'
    path.write_text(DISC.read_text() + "\n[[obstacle]]\n" + post)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        obj = load_object(path, world=World(support=True))
        alone = load_object(path)
    post, slab = obj.obstacles
    assert (post.name, slab.name) == ("support-2", "support")
    assert slab.mesh.bounds[1][2] == pytest.approx(obj.mesh.bounds[0][2])  # the slab is under the disc
    said = support_warnings(obj, octarm())
    assert len(said) == 1 and "z 45.3 to 47.3 cm" in said[0]  # the slab's, not the post's
    assert [o.name for o in alone.obstacles] == ["support"] and support_warnings(alone, octarm()) == []


def test_support_warnings_say_when_the_slab_holds_the_base_or_cuts_the_straight_pose(capsys):
    from octgrasp_nlp.core.robot import octarm
    from octgrasp_nlp.objects.worldcheck import support_warnings

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        above = load_object(DISC, world=World(support=True))  # under the disc, which is above the base
        base = load_object(DISC, world=World(support=0.5))  # its top 0.5 cm above the base
        beside = load_object(DISC, at=(90.0, 0.0, 40.0), world=World(support=True))
    (cut,) = support_warnings(above, octarm())
    assert "cuts the arm's straight pose" in cut and "z 45.3 to 47.3 cm" in cut
    held, away = support_warnings(base, octarm())  # and the disc, at z 45.3 and up, does not rest on it
    assert "holds the arm's base: the origin is inside it" in held and "does not rest on it" in away
    assert support_warnings(beside, octarm()) == []  # 3 x 35 cm wide around x = 90: the base is beside it
    result = grasp_object(base, planes=4)
    assert result.status == "infeasible" and result.reason.startswith("the arm's base lies in the support")


def _grasp_json(args, capsys):
    # weightless (--mass 0): what is tested here is the world's geometry, not whether the disc's weight is held
    assert main(["grasp", *args, "--planes", "8", "--mass", "0", "--no-timing", "--json", "-"]) == 0
    return capsys.readouterr().out


def test_the_command_line_carries_the_world_and_workers_do_not_change_it(tmp_path, capsys):
    lo, hi = np.array([24.3, 12.9, 44.3]), np.array([28.3, 16.9, 48.3])
    # the box beside the disc, given in the disc's own frame (the file places it with the object)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        transform = load_object(DISC).transform
    local = box((lo + hi) / 2, hi - lo).apply_transform(np.linalg.inv(transform))
    local.export(tmp_path / "box1.stl")
    args = [str(DISC), "--obstacle", str(tmp_path / "box1.stl"), "--clearance", "0.5"]
    one = _grasp_json(args + ["--workers", "1"], capsys)
    two = _grasp_json(args + ["--workers", "2"], capsys)
    assert one == two
    data = json.loads(one)
    assert data["obstacles"] == ["box1"] and data["status"] == "ok"
    for g in data["grasps"]:  # the clearance asked for is kept
        assert g["obstacle_clearance_cm"] >= 0.5 - 1e-6
        assert tube_gap(np.array(g["config"]), lo, hi) >= 0.5 - 1e-6
    for bad, said in (
        (["--obstacle", str(tmp_path / "none.stl")], "none.stl"),
        (["--clearance", "-1"], "clearance must be"),
        (["--target", "disc"], "scene file"),
    ):
        assert main(["grasp", str(DISC), "--planes", "4", *bad]) == 2
        err = capsys.readouterr().err
        assert err.startswith("error: ") and err.count("\n") == 1 and said in err, err


def test_batches_carry_obstacles_with_the_same_records_in_process_and_on_dask(tmp_path):
    """A manifest line's obstacles (relative to the manifest), the run's support and clearance
    in the header; the same record bytes from a Dask LocalCluster."""
    from octgrasp_nlp.batch.runner import grasp_batch

    distributed = pytest.importorskip("dask.distributed")
    from octgrasp_nlp.batch.cluster import local_cluster

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        transform = load_object(DISC).transform
    box([26.3, 14.9, 46.3], 4.0).apply_transform(np.linalg.inv(transform)).export(tmp_path / "box1.stl")
    (tmp_path / "disc.toml").write_text(DISC.read_text())
    jobs = [
        {"mesh": "disc.toml", "planes": 4},
        {"mesh": "disc.toml", "planes": 4, "obstacles": ["box1.stl"], "clearance": 0.5},
    ]
    path = tmp_path / "jobs.jsonl"
    path.write_text("".join(json.dumps(job) + "\n" for job in jobs))
    here = tmp_path / "here.jsonl"
    grasp_batch(path, here, timing=False, world=World(clearance=0.25))
    header, *records = [json.loads(line) for line in here.read_text().splitlines()]
    assert header["options"]["clearance"] == 0.25 and "obstacles" not in header["options"]
    plain, boxed = records
    assert "obstacles" not in plain and boxed["obstacles"] == ["box1"]
    assert boxed["job"]["obstacles"] == [str(tmp_path / "box1.stl")]
    assert all(g["obstacle_clearance_cm"] >= 0.5 - 1e-6 for g in boxed["grasps"])
    with local_cluster(2) as cluster, distributed.Client(cluster) as client:
        there = tmp_path / "there.jsonl"
        grasp_batch(path, there, timing=False, world=World(clearance=0.25), scheduler=client)
    assert sorted(there.read_text().splitlines()) == sorted(here.read_text().splitlines())


def test_one_pose_value_carries_the_placement_everywhere():
    pose = Pose(units="mm", scale=2, translation=[1, 2, 3])
    assert pose.scale == 2.0 and pose.translation == (1.0, 2.0, 3.0)
    moved = pose.over({"at": [4.0, 5.0, 6.0], "planes": 8})  # a job's at replaces the run's translation
    assert (moved.translation, moved.at, moved.units) == (None, (4.0, 5.0, 6.0), "mm")
    assert list(Pose().header()) == ["translation", "rotation", "grasp_point", "units", "at"]  # version 1's
    assert Pose(scale=0.5).header()["scale"] == 0.5
    for bad, said in (
        (dict(translation=(0, 0, 0), at=(0, 0, 0)), "not both"),
        (dict(units="km"), "unknown units"),
        (dict(rotation=(0, float("nan"), 0)), "rotation vector .rad. must be finite"),
        (dict(scale=-1), "scale must be"),
    ):
        with pytest.raises(InputError, match=said):
            Pose(**bad)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        by_keywords = load_object(DISC, at=np.array([40.0, 30.0, 50.0]), units="cm")
        by_value = load_object(DISC, pose=Pose(units="cm", at=(40.0, 30.0, 50.0)))
    np.testing.assert_array_equal(by_keywords.mesh.vertices, by_value.mesh.vertices)


def test_pictures_and_scenes_draw_the_obstacles_in_grey(disc, tmp_path):
    from octgrasp_nlp.viz.scene import OBSTACLE_COLOUR

    side = box([26.3, 14.9, 46.3], 4.0)
    result = grasp_object(with_obstacles(disc, side), planes=4, top=1)
    scene = trimesh.load(result.scene(tmp_path / "g.glb"), force="scene")
    (node,) = [name for name in scene.geometry if name.startswith("obstacle")]
    assert node == "obstacle-box1"
    np.testing.assert_allclose(scene.geometry[node].bounds, side.bounds, atol=1e-4)
    colour = scene.geometry[node].visual.material.baseColorFactor
    assert list(colour[:3]) == list(OBSTACLE_COLOUR[:3])
    figure = result.figure()
    labels = [c.get_label() for ax in figure.axes for c in ax.collections]
    assert "obstacles" in labels and "object" in labels


def test_csv_cells_of_the_world_are_parsed_or_named_in_one_line():
    assert check_clearance("1.5") == 1.5 and check_support("2") == 2.0 and check_support(" TRUE ") is True
    with pytest.raises(InputError, match=r"^clearance must be a number of cm, got 'a'$"):
        check_clearance("a")
    with pytest.raises(InputError, match=r"^support must be true or a height in cm, got 'high'$"):
        check_support("high")
    with pytest.raises(InputError, match=r"^clearance must be a number of cm in \[0, 1e\+06\], got -1.0$"):
        check_clearance("-1")
    # beyond the coordinate bound: the bound named (it said ">= 0" and "finite" of 2e6, a new user's)
    with pytest.raises(InputError, match=r"^clearance must be a number of cm in \[0, 1e\+06\], got 2000000.0$"):
        check_clearance(2e6)
    bound = r"^support must be true or a height in cm in \[-1e\+06, 1e\+06\], got 2000000.0$"
    with pytest.raises(InputError, match=bound):
        check_support(2e6)


def test_a_missing_mesh_says_which_option_or_key_named_it(tmp_path, capsys):
    """A new user's trial (2026-12-21): "no such file: nosuch.stl" alone, for an --obstacle or a
    TOML's file key, left them to guess which input named it."""
    (tmp_path / "obj.toml").write_text('[object]\nshape = "mesh"\nfile = "nosuch.stl"\n')
    (tmp_path / "walled.toml").write_text(
        '[object]\nshape = "sphere"\nradius = 10.0\n\n[[obstacle]]\nfile = "nosuch.stl"\n'
    )
    missing = str(tmp_path / "nosuch.stl")
    cases = [
        ([str(DISC), "--obstacle", missing], f"--obstacle: no such file: {missing}"),
        ([str(tmp_path / "obj.toml")], f"{tmp_path / 'obj.toml'}: [object] file: no such file: {missing}"),
        ([str(tmp_path / "walled.toml")], f"{tmp_path / 'walled.toml'}: [[obstacle]] 1 file: no such file: {missing}"),
    ]
    for args, message in cases:
        assert main(["grasp", *args, "--planes", "4"]) == 2
        assert capsys.readouterr().err == f"error: {message}\n"


def test_a_support_spanning_the_base_exactly_w_over_2_below_it_is_said_to_hold_the_base(tmp_path):
    """A slab under the base whose top is exactly w/2 below it: the base section's first capsule
    touches it, so every configuration is blocked; the warning and the answer say so (they said
    nothing, and the search reported every member crossing it).  A tenth of a cm lower, the post
    standing on it is grasped and no member is blocked."""
    post = tmp_path / "post.toml"
    post.write_text(
        '[object]\nshape = "cylinder"\nradius = 12.0\nheight = 66.0\n'
        "translation = [20.0, 25.0, 30.0]\ngrasp_point = [20.0, 25.0, 50.0]\n"
    )
    from octgrasp_nlp.objects.worldcheck import support_warnings

    half = octarm().width / 2
    touching = load_object(post, world=World(support=-half))
    said = support_warnings(touching, octarm())
    assert any(f"is {half:.2f} cm from the arm's base at the origin, not more than w/2" in w for w in said), said
    result = grasp_object(touching, planes=8, top=1, mass=0.5, workers=1)
    assert result.status == "infeasible" and result.reason.startswith("the arm's base lies in the support")
    below = load_object(post, world=World(support=-half - 0.1))
    assert support_warnings(below, octarm()) == []
    clear = grasp_object(below, planes=8, top=1, mass=0.5, workers=1)
    assert clear.status == "ok" and sum(clear.stats.get("blocked_members", {}).values()) == 0
    assert min(g.obstacle_clearance for g in clear.grasps) >= 0.1 - 1e-9
    # a clearance of 0.5 cm reaches the slab 0.1 cm beyond w/2: blocked by the clearance, not by the slab
    kept = load_object(post, world=World(support=-half - 0.1, clearance=0.5))
    (said,) = support_warnings(kept, octarm())
    assert said.endswith(f"not more than w/2 + clearance = {half + 0.5:g} cm: every configuration comes nearer it than "
                         "the clearance")  # fmt: skip
    result = grasp_object(kept, planes=8, top=1, mass=0.5, workers=1)
    assert result.status == "infeasible" and result.reason == (
        f"the arm's base is within w/2 + clearance = {half + 0.5:g} cm of the support: every configuration comes "
        "nearer it than the clearance"
    )


def test_a_scene_of_several_meshes_given_without_a_target_is_said_merged(tmp_path):
    """A GLB holding a duck and a table, given without --target, is grasped as one object: a
    warning names its meshes and the option that grasps one (it was merged without a word); with
    --target the one is grasped, the other an obstacle, and nothing is said of a merge."""
    scene = trimesh.Scene()
    scene.add_geometry(trimesh.creation.box((10.0, 10.0, 10.0)), node_name="duck", geom_name="duck")
    table = trimesh.creation.box((100.0, 100.0, 5.0))
    table.apply_translation([0.0, 0.0, -10.0])
    scene.add_geometry(table, node_name="table", geom_name="table")
    path = tmp_path / "scene.glb"
    scene.export(path)
    with pytest.warns(UserWarning, match="holds 2 meshes"):
        merged = load_object(path, at=(30.0, 37.5, 60.0))
    note = "scene.glb holds 2 meshes (duck, table), grasped as one object: --target NAME grasps one of them"
    assert any(w.startswith(note) for w in merged.warnings)
    assert len(merged.mesh.faces) == 24
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        one = load_object(path, at=(30.0, 37.5, 60.0), world=World(target="duck"))
    assert not any("grasped as one object" in w for w in one.warnings)
    assert len(one.mesh.faces) == 12 and [o.name for o in one.obstacles] == ["table"]


def _obj_of(parts: dict[str, trimesh.Trimesh]) -> str:
    """An OBJ of named objects (``o NAME``), vertices numbered across the file."""
    lines, offset = [], 1
    for name, mesh in parts.items():
        lines.append(f"o {name}")
        lines += [f"v {x:.6f} {y:.6f} {z:.6f}" for x, y, z in mesh.vertices]
        lines += [f"f {a + offset} {b + offset} {c + offset}" for a, b, c in mesh.faces]
        offset += len(mesh.vertices)
    return "\n".join(lines) + "\n"


def test_an_obj_of_objects_apart_is_said_merged_and_one_of_pieces_is_not(tmp_path):
    """An OBJ holding a can and a wall (``o can``, ``o wall``: a new user's, 2026-12-22) loaded as one
    mesh without a word, where the same scene as a GLB is said merged.  An OBJ of touching pieces
    (a convex decomposition, as pybullet_data's VHACD teddy) is one body and nothing is said."""
    can = trimesh.creation.cylinder(radius=12.0, height=30.0, sections=24)
    wall = trimesh.creation.box((2.0, 40.0, 40.0))
    wall.apply_translation([30.0, 0.0, 0.0])
    apart = tmp_path / "two.obj"
    apart.write_text(_obj_of({"can": can, "wall": wall}))
    with pytest.warns(UserWarning, match="holds 2 meshes"):
        merged = load_object(apart, at=(30.0, 37.5, 60.0))
    note = "two.obj holds 2 meshes (can, wall), grasped as one object: --target NAME grasps one of them"
    assert any(w.startswith(note) for w in merged.warnings)
    assert len(merged.mesh.faces) == len(can.faces) + len(wall.faces)  # the mesh trimesh loads, as before
    one = load_object(apart, at=(30.0, 37.5, 60.0), world=World(target="can"))
    assert [o.name for o in one.obstacles] == ["wall"] and len(one.mesh.faces) == len(can.faces)
    low, high = trimesh.creation.box((10.0, 10.0, 5.0)), trimesh.creation.box((10.0, 10.0, 5.0))
    low.apply_translation([0.0, 0.0, -2.5])
    high.apply_translation([0.0, 0.0, 2.5])
    pieces = tmp_path / "pieces.obj"
    pieces.write_text(_obj_of({"convex_0": low, "convex_1": high}))
    with warnings.catch_warnings(record=True) as caught:  # their shared face leaves it open: that is said
        warnings.simplefilter("always")
        body = load_object(pieces, at=(30.0, 37.5, 60.0))
    assert not any("grasped as one object" in str(w.message) for w in caught)
    assert not any("grasped as one object" in w for w in body.warnings)


def test_grasp_takes_the_world_for_a_path_and_a_mesh(tmp_path):
    """``grasp("can.stl", world=World(...))`` was an unknown keyword (a new user's, 2026-12-22): a
    path and a mesh take it now, and give what load_object's and make_object's object gives."""
    from octgrasp_nlp import grasp
    from octgrasp_nlp.objects.loading import make_object

    wall = tmp_path / "wall.stl"
    box([0.0, 30.0, 0.0], 4.0).export(wall)  # beside the disc, in its frame
    world = World(obstacles=(str(wall),), support=True, clearance=0.5)
    settings = {"planes": 4, "top": 2, "mass": 0, "workers": 1}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        by_path = grasp(DISC, world=world, **settings)
        loaded = load_object(DISC, world=world)
        disc = trimesh.creation.cylinder(radius=20.0, height=4.0, sections=96)
        by_mesh = grasp(disc, at=(30.0, 37.5, 60.0), world=world, **settings)
        made = make_object(disc, at=(30.0, 37.5, 60.0), world=world)
    assert [o.name for o in by_path.object.obstacles] == ["wall", "support"] and by_path.object.clearance == 0.5
    assert by_path.to_json(timing=False) == grasp_object(loaded, **settings).to_json(timing=False)
    assert [o.name for o in by_mesh.object.obstacles] == ["wall", "support"]
    assert by_mesh.to_json(timing=False) == grasp_object(made, **settings).to_json(timing=False)
    with pytest.raises(InputError, match="names a geometry of a scene file: a mesh has none"):
        make_object(disc, world=World(target="disc"))
    with pytest.raises(TypeError, match=r"not a trimesh.Scene: export it \(scene.export\('scene.glb'\)\)"):
        grasp(trimesh.Scene(disc), **settings)


def test_a_scene_target_may_name_a_geometry_placed_by_one_node(tmp_path):
    """``--target can`` of a GLB whose node is named otherwise said "no geometry named 'can' (it
    has: ...)" (a new user's, 2026-12-22): a geometry placed by one node is that node's part; one
    placed by several asks for the node."""
    can = trimesh.creation.cylinder(radius=12.0, height=30.0)
    one = trimesh.Scene()
    one.add_geometry(can, node_name="shelf_item_1", geom_name="can")
    one.add_geometry(box([40.0, 0.0, 0.0], 4.0), node_name="wall", geom_name="wall")
    one.export(tmp_path / "one.glb")
    by_geometry = load_object(tmp_path / "one.glb", at=(30.0, 37.5, 60.0), world=World(target="can"))
    by_node = load_object(tmp_path / "one.glb", at=(30.0, 37.5, 60.0), world=World(target="shelf_item_1"))
    np.testing.assert_array_equal(by_geometry.mesh.vertices, by_node.mesh.vertices)
    assert [o.name for o in by_geometry.obstacles] == ["wall"]
    shared = trimesh.Scene()
    shared.add_geometry(can, node_name="a", geom_name="can")
    shared.graph.update(frame_to="b", frame_from=shared.graph.base_frame, geometry="can",
                        matrix=trimesh.transformations.translation_matrix([60.0, 0.0, 0.0]))  # fmt: skip
    shared.export(tmp_path / "shared.glb")
    with pytest.raises(InputError, match=r"the geometry 'can' is placed by 2 nodes \(a, b\): name one of them"):
        load_object(tmp_path / "shared.glb", world=World(target="can"))
    assert [o.name for o in load_object(tmp_path / "shared.glb", world=World(target="b")).obstacles] == ["a"]


def test_a_support_under_an_object_whose_weight_is_not_down_z_is_said_not_to_hold_it():
    """``--support`` with ``--gravity 0 0 1`` put the slab under the lowest z, the side away from the
    weight, without a word (a new user's, 2026-12-22): a warning says the object does not rest on it."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        obj = load_object(DISC, world=World(support=True))
    said = {g: grasp_object(obj, planes=2, top=1, mass=0.2, gravity=g, workers=1).object.warnings
            for g in ((0.0, 0.0, -1.0), (0.0, 0.0, 1.0), (0.0, -0.2, -1.0))}  # fmt: skip
    tilted = [w for w in said[(0.0, 0.0, 1.0)] if "is not -z" in w]
    assert tilted == [
        "the support is a horizontal slab under disc's lowest z, but gravity (0, 0, 1) is not -z: the object does "
        "not rest on it, and the slab is an obstacle only"
    ]
    assert not any("is not -z" in w for w in said[(0.0, 0.0, -1.0)])
    assert any("gravity (0, -0.196, -0.981) is not -z" in w for w in said[(0.0, -0.2, -1.0)])  # 11 degrees off
    alone = grasp_object(load_object(DISC), planes=2, top=1, mass=0.2, gravity=(0.0, 0.0, 1.0), workers=1)
    assert not any("is not -z" in w for w in alone.object.warnings)  # no support: nothing to say
