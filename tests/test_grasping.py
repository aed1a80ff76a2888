"""The grasp search: complete, deterministic, collision inside the search, planes that fit, quality ranking."""

import copy
import dataclasses
import json
import warnings

import numpy as np
import pytest
import trimesh
from scipy.spatial.transform import Rotation

from helpers import TABLE1, table1_problem
from octgrasp_nlp import ObjectCircle, grasp_object, octarm, suitable_models
from octgrasp_nlp.cli.commands import main
from octgrasp_nlp.core.kinematics import backbone_points, circle_from_section
from octgrasp_nlp.exact.familymap import family_map
from octgrasp_nlp.exact.resolutions import SEARCH_RESOLUTION
from octgrasp_nlp.grasping import pipeline as grasping
from octgrasp_nlp.grasping import search
from octgrasp_nlp.grasping.grasps import rank_key
from octgrasp_nlp.grasping.ranking import distinct, serial_evaluations, serial_hulls, top_grasps
from octgrasp_nlp.grasping.search import SearchSettings, SearchTarget, search_circle
from octgrasp_nlp.objects import mincircle
from octgrasp_nlp.objects.collision import ObjectModel, check_contact
from octgrasp_nlp.objects.crosssections import Candidate, candidate_circles
from octgrasp_nlp.objects.loading import make_object
from octgrasp_nlp.objects.planes import principal_axes

ROW1 = table1_problem(1)


def _posed(mesh, axis, centre):
    """``mesh`` (axis along z) turned so that its axis is ``axis`` and moved to ``centre``."""
    rotvec = Rotation.align_vectors([axis], [[0.0, 0.0, 1.0]])[0].as_rotvec()
    return mesh, np.asarray(centre, float), rotvec


def _disc_on(circle, tilt=(0.0, 0.0, 0.0), name="disc"):
    """A 4 cm thick disc whose mid-plane cut, grown by 2.5 cm, is ``circle``, its axis turned by ``tilt``."""
    axis = Rotation.from_rotvec(tilt).apply(circle.normal)
    rotvec = Rotation.align_vectors([axis], [[0.0, 0.0, 1.0]])[0].as_rotvec()
    mesh = trimesh.creation.cylinder(radius=circle.radius - 2.5, height=4.0, sections=128)
    return make_object(mesh, circle.center, rotvec, name=name)


def test_workers_change_only_the_wall_time(tmp_path):
    one, two = tmp_path / "one.json", tmp_path / "two.json"
    mug = "problems/objects/mug.toml"
    assert main(["grasp", mug, "--planes", "24", "--no-timing", "--json", str(one), "--workers", "1"]) == 0
    assert main(["grasp", mug, "--planes", "24", "--no-timing", "--json", str(two), "--workers", "2"]) == 0
    assert one.read_bytes() == two.read_bytes()
    assert json.loads(one.read_text())["grasps"]


def test_top_k_is_the_first_k_of_the_same_ranking():
    disc = _disc_on(ROW1.circle)
    few, many = grasp_object(disc, planes=12, top=2, mass=0.0), grasp_object(disc, planes=12, top=8, mass=0.0)
    assert len(many.grasps) > 2
    assert [g.to_dict() for g in few.grasps] == [g.to_dict() for g in many.grasps[:2]]
    keys = [rank_key(g) for g in many.grasps]
    assert keys == sorted(keys)  # ranked by epsilon, then load margin, wrap, contact
    eps = [g.quality.epsilon for g in many.grasps]
    assert eps == sorted(eps, reverse=True)


def test_a_cut_short_search_is_partial_with_counts():
    disc = _disc_on(ROW1.circle)
    full = grasp_object(disc, planes=12, mass=0.0)
    cut = grasp_object(disc, planes=12, max_solves=2)
    assert full.status == "ok" and full.stats["not_searched"] == 0
    assert cut.status == "partial" and cut.stats["searched"] == 2
    assert cut.stats["not_searched"] == full.stats["screened"] - 2 > 0
    assert cut.reason == f"max_solves = 2: 2 of the {full.stats['screened']} screened pair(s) searched"
    timed = grasp_object(disc, planes=12, time_limit=1e-3)
    assert timed.status == "partial" and timed.reason == (
        f"the time limit of 0.001 s ran out: {timed.report.planes} of {full.report.planes} plane(s) cut into "
        f"{timed.stats['pairs']} "
        f"(circle, model) pair(s), {timed.stats['screened']} through the screen, {timed.stats['searched']} searched"
    )
    assert timed.report.planes < full.report.planes  # it ran out while cutting


def test_infeasible_says_which_stage_eliminated_everything():
    small = make_object(trimesh.creation.icosphere(radius=6.0), np.array([40.0, 30.0, 60.0]), name="small")
    result = grasp_object(small, planes=16)
    assert result.status == "infeasible"
    assert result.reason.startswith("every cut's bounding circle is 6.0-6.0 cm")
    assert "Model 1 12.4-24.3 cm" in result.reason
    far = make_object(trimesh.creation.box(extents=[30, 30, 30]), np.array([500.0, 0.0, 0.0]), name="far")
    assert "out of reach" in grasp_object(far, planes=8).reason
    # A block between the base and Table I's disc: every configuration drives sections 1-2 through it.
    block = trimesh.creation.box(extents=[40, 40, 20])
    block.apply_translation([20, 17, 25])
    walled = make_object(trimesh.util.concatenate([_disc_on(ROW1.circle).mesh, block]), grasp_point=ROW1.circle.center)
    result = grasp_object(walled, planes=8)
    assert result.status == "infeasible" and result.stats["free_members"] == 0 < result.stats["searched"]
    assert result.reason.endswith(
        "all penetrate the object deeper than delta = 0.5 cm, most often with sections 1 and 2"
    )
    tried = result.stats["configurations_tried"]
    assert result.reason.startswith(f"{tried} configurations on {result.stats['searched']} circle(s)")
    assert result.table().splitlines()[0].endswith(result.reason)


def test_a_family_is_searched_beyond_its_interior_member():
    """An obstacle on the interior member of a family of Table I row 1's circle:
    that member penetrates, another member of the same family is free."""
    circle = ROW1.circle
    disc = _disc_on(circle)
    fmap = family_map(ROW1.robot, circle, resolution=SEARCH_RESOLUTION)
    node, family = fmap.representatives(1)[0]
    interior = fmap.nodes.configs[node]
    # a bead on section 2's middle: 57 of the family's 64 members touch it, 7 pass by
    ball = trimesh.creation.icosphere(subdivisions=3, radius=0.5)
    ball.apply_translation(backbone_points(interior, 16)[1, 8])
    mesh = trimesh.util.concatenate([disc.mesh, ball])
    model = ObjectModel(mesh)
    assert not check_contact(model, interior, 6.0, 0.5, 2).accepted
    candidate = Candidate(circle.normal, circle.radius - 2.5, circle, (1,), 1.0, 0)
    found = search_circle(SearchTarget.of(octarm(), model), candidate, 1, SearchSettings())
    same_family = [g for g in found.grasps if fmap.family_of(g.config) == family]
    assert same_family, "the family still has penetration-free members"
    for g in same_family:
        report = check_contact(model, g.config, 6.0, 0.5, 2)
        assert report.accepted and np.max(report.penetration) <= 0.5 + 1e-9
        assert g.quality.contact_points == len(report.contact_points)


@pytest.mark.parametrize("tilt", [(0.1, 0.05, 0.0), (-0.2, 0.1, 0.1), (-0.4, 0.3, 0.2)])
def test_a_tilted_disc_is_cut_at_its_natural_cross_section(tilt):
    """Planes normal to the principal axes: the disc's mid-plane is among the
    cuts whatever its pose (9 degrees from the nearest spiral plane at
    worst), and the best grasp wraps its rim (tilts whose rim circle the
    arm can reach: some tilts put it beyond every configuration)."""
    circle = ObjectCircle(ROW1.circle.center, ROW1.circle.normal, 22.5)
    disc = _disc_on(circle, tilt)
    axis = Rotation.from_rotvec(tilt).apply(circle.normal)
    axes = principal_axes(disc.mesh, disc.point)
    assert max(abs(axes @ axis)) == pytest.approx(1.0, abs=1e-9)
    cands, _ = candidate_circles(disc, octarm(), planes=16)
    natural = [c for c in cands if abs(abs(c.plane_normal @ axis) - 1) < 1e-9]
    assert natural and natural[0].bounding_radius == pytest.approx(20.0, rel=1e-3)
    result = grasp_object(disc, planes=16, top=5, mass=0.0)
    assert result.status == "ok"
    best = result.grasps[0]  # on the rim: its plane within 2 degrees of the mid-plane (a refined one may edge it)
    assert abs(best.circle.normal @ axis) > np.cos(np.radians(2)) and best.circle.radius == pytest.approx(
        22.5, rel=1e-3
    )
    assert best.quality.force_closure
    assert any(abs(abs(g.circle.normal @ axis) - 1) < 1e-9 for g in result.grasps)  # the mid-plane cut itself


def test_a_tall_cylinder_posed_at_a_tilt_is_grasped_round_its_axis():
    axis = Rotation.from_rotvec([0.5, -0.3, 0.0]).apply([0.0, 0.0, 1.0])
    rotvec = Rotation.align_vectors([axis], [[0.0, 0.0, 1.0]])[0].as_rotvec()
    tall = make_object(
        trimesh.creation.cylinder(radius=11.0, height=60.0, sections=96), np.array([40, 35, 60.0]), rotvec
    )
    result = grasp_object(tall, planes=16, top=3, mass=0.0)
    assert result.status == "ok"
    best = result.grasps[0]
    assert abs(abs(best.circle.normal @ axis) - 1) < 1e-6 and best.circle.radius == pytest.approx(13.5, rel=1e-3)
    assert best.quality.force_closure


def test_grasps_are_verified_and_penetration_free():
    result = grasp_object(_disc_on(ROW1.circle), planes=8, top=4)
    model = ObjectModel(result.object.mesh)
    for g in result.grasps:
        report = check_contact(model, g.config, 6.0, 0.5, g.model.first_on_circle)
        assert report.accepted and g.residual < 1e-6
        c = circle_from_section(g.config, 2)
        np.testing.assert_allclose(c.center, g.circle.center, atol=1e-6)
        # independent of FCL: trimesh's signed distance of a dense backbone
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            depth = 3.0 + trimesh.proximity.signed_distance(
                result.object.mesh, backbone_points(g.config, 64).reshape(-1, 3)
            )
        assert depth.max() <= 0.5 + 0.02


def test_wrap_is_at_least_by_default_and_the_papers_reading_on_request():
    arm = octarm()
    # Table I row 1: section 3 (53.5 cm) wraps 0.757 pi of the 22.5 cm circle
    assert 1 in suitable_models(22.5, arm, wrap=0.3) and 1 in suitable_models(22.5, arm, wrap=0.75)
    assert 1 not in suitable_models(22.5, arm, wrap=0.76)
    # the paper's two-sided reading: a small a suits nothing, as the issue found
    assert 1 not in suitable_models(22.5, arm, wrap=0.3, rule="paper")
    assert 1 in suitable_models(22.5, arm, wrap=0.7, rule="paper")
    # the default a = 0.7 suits Table I's circles
    for row, model in ((1, 1), (2, 1), (3, 2)):
        assert model in suitable_models(TABLE1[row]["circle"]["radius"], arm)
    for a in (0.3, 0.5):
        assert grasp_object(_disc_on(ROW1.circle), planes=8, wrap=a, mass=0.0).status == "ok"
    assert grasp_object(_disc_on(ROW1.circle), planes=8, wrap=1.0, wrap_rule="paper").status == "infeasible"


def test_the_pooled_screen_and_refinement_give_the_serial_answers_and_a_short_screen_means_stopped():
    """The screen runs in the search's pool with two workers: the verdicts,
    in order, are the serial ones; verdicts that end before the pairs do
    (the time limit passed while a chunk ran) make the screen partial."""
    from octgrasp_nlp.core.options import GraspOptions
    from octgrasp_nlp.grasping.pipeline import _Workers
    from octgrasp_nlp.grasping.screening import screen_all, screened_pairs

    robot = octarm()
    mug = make_object(trimesh.load("problems/objects/mug.stl"), np.array([40.0, 30.0, 60.0]), name="mug")
    candidates, _ = candidate_circles(mug, robot, 24, 0.7, "at-least")
    pairs = [(c, m) for c in candidates for m in c.models]
    assert len(pairs) >= 8
    workers = _Workers(2, robot, mug, SearchSettings("nlp", "max-wrap", 0, 0, 0.5, (0.0, 0.0, -1.0)))
    options = GraspOptions(planes=24)
    full = screened_pairs(mug, robot, candidates, options)
    try:
        assert list(workers.screen(pairs)) == list(screen_all(robot, pairs))
        # the refined planes too: computed in the pool, numbered and deduplicated here
        pooled = screened_pairs(mug, robot, candidates, options, verdicts=workers.screen, refiner=workers.refine)

        def described(screened):
            return [(c.plane, m, c.fit, json.dumps(c.circle.to_dict())) for c, m in screened[0]], screened[1:]

        assert full[2] > 0 and described(pooled) == described(full)
    finally:
        workers.close()
    short = screened_pairs(mug, robot, candidates, options, verdicts=lambda p: iter(list(screen_all(robot, p))[:3]))
    assert full[3] is False and short[3] is True
    assert short[0] == [pair for pair in full[0][: len(short[0])]] and len(short[0]) <= 3


def _found_grasps(monkeypatch, obj, **settings):
    """Every grasp a search of ``obj`` found, as the ranking received them (before any hull)."""
    captured = []
    original = grasping.top_grasps

    def capture(found, top, *ways):
        if not captured:
            captured.append(copy.deepcopy(found))
        return original(found, top, *ways)

    monkeypatch.setattr(grasping, "top_grasps", capture)
    grasp_object(obj, **settings)
    return captured[0]


def test_the_lazy_ranking_is_the_full_ranking_with_fewer_hulls(monkeypatch):
    """top_grasps gives, for any top, the first distinct grasps of the full
    ranking (every hull computed, every hold evaluated), to the last field,
    while computing only some of the hulls and evaluating only some holds
    (the bottle of water weighs 81 N: no grasp holds, the safety factors rank)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        bottle = grasping.load_object("problems/objects/bottle.toml")
    found = _found_grasps(monkeypatch, bottle, planes=48)
    assert len(found) > 20 and not any(g.hulled for g in found)
    full = distinct(sorted(copy.deepcopy(found), key=rank_key))
    for top in (1, 2, 5, 12, len(found)):
        counted = []

        def counting(sets, counted=counted):
            counted.extend(sets)
            return serial_hulls(sets)

        evaluated = []

        def evaluating(holds, evaluated=evaluated):
            evaluated.extend(holds)
            return serial_evaluations(holds)

        lazy = top_grasps(copy.deepcopy(found), top, counting, evaluating)
        assert [g.to_dict() for g in lazy] == [g.to_dict() for g in full[:top]]
        if top <= 5:
            assert len(counted) < len(found) - 5, (top, len(counted), len(found))
            assert len(evaluated) < len(found) - 5, (top, len(evaluated), len(found))
    # Any valid bounds give the same answer: loosen them at random (their order no longer epsilon's).
    epsilon = [g.quality.epsilon for g in copy.deepcopy(found)]
    rng = np.random.default_rng(1)
    for _ in range(5):
        loose = [
            dataclasses.replace(g, parts=dataclasses.replace(g.parts, epsilon_bound=e + rng.uniform(0, 0.2)))
            for g, e in zip(copy.deepcopy(found), epsilon)
        ]
        for top in (1, 3, 8):
            assert [g.to_dict() for g in top_grasps(loose, top)] == [g.to_dict() for g in full[:top]]


# -- issue 20: failed certificates, touchless wraps, qhull failures ------------------------------


def test_a_failed_circle_certificate_never_aborts_a_grasp_and_is_recorded(monkeypatch):
    """With every minimality certificate failing (RTOL < 0), the query still
    answers, on the same circles (each still encloses its cut), and says how
    many circles were not proved minimal, for one worker and two alike."""
    disc = _disc_on(ROW1.circle)
    settings = dict(planes=4, max_solves=1)
    proved = grasp_object(disc, **settings)
    assert proved.stats["uncertified_circles"] == 0 and proved.to_dict()["warnings"] == []
    monkeypatch.setattr(mincircle, "RTOL", -1.0)
    answers = [grasp_object(disc, workers=w, **settings) for w in (1, 2)]
    assert answers[0].to_json(timing=False) == answers[1].to_json(timing=False)
    result = answers[0]
    cuts = result.report.planes - result.report.empty
    assert result.stats["uncertified_circles"] == cuts + result.stats["refined"] > cuts
    (note,) = result.to_dict()["warnings"]
    assert note.startswith(f"{cuts + result.stats['refined']} object circle(s) could not be proved minimal")
    assert result.status == proved.status and len(result.grasps) == len(proved.grasps) > 0
    for got, want in zip(result.grasps, proved.grasps):
        assert got.circle.radius == pytest.approx(want.circle.radius, rel=1e-12)
        np.testing.assert_allclose(got.config, want.config, atol=1e-9)


def _tray(width: float, height: float, flare: float, wall: float = 1.0) -> trimesh.Trimesh:
    """An open tray: a square floor ``width`` cm wide, four walls ``height`` cm tall leaning out by ``flare`` rad."""
    floor = trimesh.creation.box([width, width, wall])
    floor.apply_translation([0, 0, wall / 2])
    parts = [floor]
    for k in range(4):
        side = trimesh.creation.box([wall, width, height])
        side.apply_transform(trimesh.transformations.rotation_matrix(flare, [0, 1, 0]))
        side.apply_translation([width / 2 - wall / 2 + np.sin(flare) * height / 2, 0, height / 2])
        side.apply_transform(trimesh.transformations.rotation_matrix(k * np.pi / 2, [0, 0, 1]))
        parts.append(side)
    return trimesh.util.concatenate(parts)


def test_a_wrap_that_touches_nothing_is_not_a_grasp():
    # Before: this tray's fourth grasp had contact_points 0, contact_length_cm 0 and capstan_ratio 0
    # (section 3's arc misses the rim points that make the cut's circle).
    tray = make_object(_tray(34.0, 4.0, 0.5), at=np.array([45.0, 37.5, 60.0]), name="tray")
    result = grasp_object(tray, friction=0.3, top=10, planes=8, mass=0.0)
    assert result.status == "ok" and result.grasps
    assert result.stats["touchless_dropped"] >= 1
    model = ObjectModel(tray.mesh)
    for grasp in result.grasps:
        assert grasp.quality.contact_points > 0 and grasp.quality.contact_length_cm > 0
        again = check_contact(model, grasp.config, 6.0, 0.5, grasp.model.first_on_circle)  # every sample measured
        assert len(again.contact_points) > 0 and np.max(again.penetration) >= -0.5


def test_a_family_whose_members_touch_nothing_gives_no_grasp():
    # The arm on Table I row 1's circle, around a disc 5 cm smaller than the one that circle fits:
    # the on-circle section floats 5 cm off the rim, free and touching nothing.
    circle = ROW1.circle
    small = _disc_on(ObjectCircle(circle.center, circle.normal, circle.radius - 5.0))
    model = ObjectModel(small.mesh)
    candidate = Candidate(circle.normal, circle.radius - 2.5, circle, (1,), 1.0, 0)
    found = search_circle(SearchTarget.of(octarm(), model), candidate, 1, SearchSettings())
    assert found.free > 0 and found.touchless > 0
    assert all(g.quality.contact_points > 0 for g in found.grasps)
    assert found.touchless + len(found.grasps) <= found.families


def test_infeasible_names_touchless_wraps(monkeypatch):
    """Every free member made touchless (its contacts stripped): no grasp, and
    the reason says the free configurations touch nothing, with the counts."""
    real = search.check_contact

    def no_contact(*args, **kwargs):
        report = real(*args, **kwargs)
        return dataclasses.replace(
            report, contact_length=0.0, contact_points=np.zeros((0, 3)), contact_normals=np.zeros((0, 3))
        )

    monkeypatch.setattr(search, "check_contact", no_contact)
    result = grasp_object(_disc_on(ROW1.circle), planes=2, max_solves=None)
    assert result.status == "infeasible" and result.grasps == []
    stats = result.stats
    assert stats["free_members"] > 0 and stats["touchless_dropped"] > 0 and stats["grasps_found"] == 0
    assert result.reason.startswith(
        f"the {stats['free_members']} penetration-free configurations found ({stats['touchless_dropped']} families on "
    )
    assert result.reason.endswith(
        "touch nothing: no part of the arm comes within delta = 0.5 cm of the object "
        "(their arcs miss the points that make the cuts' circles)"
    )


def test_a_hull_qhull_cannot_compute_is_null_and_ranks_last(monkeypatch):
    """Hulls that fail (qhull) give epsilon, volume and force_closure null, not
    0; the lazy ranking still equals the full one, with those grasps after
    every grasp whose epsilon was computed, 0 included."""
    found = _found_grasps(monkeypatch, _disc_on(ROW1.circle, (0.1, 0.05, 0.0)), planes=12, mass=0.0)
    assert len(found) >= 6
    failing_sets = {g.parts.wrenches.tobytes() for g in found[::2]}  # qhull fails on every other grasp's hull

    def hulls(sets):
        return [(None, None) if s.tobytes() in failing_sets else serial_hulls([s])[0] for s in sets]

    everything = copy.deepcopy(found)
    for g in everything:
        g.set_hull(hulls([g.parts.wrenches])[0])
    full = distinct(sorted(everything, key=rank_key))
    epsilons = [g.quality.epsilon for g in full]
    known = [e for e in epsilons if e is not None]
    assert None in epsilons and known
    assert epsilons == sorted(known, reverse=True) + [None] * (len(epsilons) - len(known))
    for top in (1, 3, len(found)):
        lazy = top_grasps(copy.deepcopy(found), top, hulls)
        assert [g.to_dict() for g in lazy] == [g.to_dict() for g in full[:top]]
    unknown = next(g for g in full if g.quality.epsilon is None)
    quality = unknown.to_dict()["quality"]
    assert quality["epsilon"] is None and quality["volume"] is None
    assert quality["force_closure"] is None
    json.dumps(unknown.to_dict(), allow_nan=False)


def _screen_of_every_sample(target, configs):
    """The k-d screen's sinks and orders with every sample queried (the reference)."""
    robot = target.robot
    points = backbone_points(configs, search.SCREEN_SAMPLES)
    bound = target.object_model.distance_bounds(points)
    shrunk = search.shrunk_radii(configs, robot.width, robot.delta)[..., None]
    sinks = np.any(bound < shrunk, axis=2)
    keep = ~np.any(sinks, axis=1)
    margin = np.min(bound - shrunk, axis=(1, 2))
    contact = np.sum(np.abs(bound - robot.width / 2) <= robot.delta, axis=(1, 2))
    index = np.arange(len(configs))
    safest, tightest = np.lexsort((index, -margin)), np.lexsort((index, -margin, -contact))
    return sinks, safest[keep[safest]], tightest[keep[tightest]]


def test_the_screen_queries_only_the_samples_that_matter_and_gives_every_samples_figures():
    """The k-d screen skips the samples whose distance floors clear the radius plus delta, unless
    one may hold a member's least bound: its sinks and both orders are, to the bit, those of
    every sample queried, on a disc the members wrap (most samples near) and on a box far from
    them (no sample near: every member's margin from its far samples)."""
    circle = ROW1.circle
    configs = np.array([c for c in family_map(ROW1.robot, circle, resolution=SEARCH_RESOLUTION).nodes.configs[:60]])
    far_box = make_object(trimesh.creation.box((4.0, 4.0, 4.0)), circle.center + 40.0 * circle.normal, name="box")
    for obj in (_disc_on(circle), far_box):
        target = SearchTarget.of(ROW1.robot, ObjectModel(obj.mesh))
        got = search._screen(target, configs)
        sinks, safest, tightest = _screen_of_every_sample(target, configs)
        assert np.array_equal(got.sinks, sinks)
        assert got.safest.tolist() == safest.tolist() and got.tightest.tolist() == tightest.tolist()
    near = target.object_model.distance_floor(backbone_points(configs, search.SCREEN_SAMPLES))
    assert np.all(near > ROW1.robot.width / 2 + ROW1.robot.delta)  # the box's case: no sample near
    assert len(safest) == len(configs)
