"""Minimum enclosing circles: GEOS's circle checked, Welzl's fallback, both against brute force.

The reference is independent of the module: every pair's diameter circle and
every triple's circumcircle of the points, the smallest one that contains them
all. Every returned circle must contain every point, and its radius must match
the reference to 1e-9 relative.
"""

import dataclasses
import functools
import itertools
import logging
import math
from pathlib import Path

import numpy as np
import pytest
import shapely
import trimesh

from octgrasp_nlp.core.circle import ObjectCircle
from octgrasp_nlp.objects import mincircle
from octgrasp_nlp.objects.crosssections import PlaneCuts, bounding_circle_of_cut, circle_of_points, cut_points
from octgrasp_nlp.objects.mincircle import enclosing_radius_error, minimum_enclosing_circle
from octgrasp_nlp.objects.planes import hemisphere_normals

COUNTEREXAMPLE = Path(__file__).parent / "data" / "mec-counterexample.csv"


@functools.lru_cache(maxsize=None)
def _triples(n: int) -> np.ndarray:
    return np.array(list(itertools.combinations(range(n), 3)), dtype=np.intp).reshape(-1, 3)


def brute_force_radius(points: np.ndarray) -> float:
    """Minimum enclosing radius, cm, over all diameter circles and circumcircles (O(N^4))."""
    pts = np.unique(np.asarray(points, dtype=float), axis=0)
    n = len(pts)
    if n == 1:
        return 0.0
    i, j = np.triu_indices(n, 1)
    centres = [(pts[i] + pts[j]) / 2]
    radii = [np.linalg.norm(pts[i] - pts[j], axis=1) / 2]
    if n >= 3:
        t = _triples(n)
        a, b, c = pts[t[:, 0]], pts[t[:, 1]] - pts[t[:, 0]], pts[t[:, 2]] - pts[t[:, 0]]
        det = 2 * (b[:, 0] * c[:, 1] - b[:, 1] * c[:, 0])
        ok = det != 0
        a, b, c, det = a[ok], b[ok], c[ok], det[ok]
        b2, c2 = (b * b).sum(axis=1), (c * c).sum(axis=1)
        offset = np.stack([c[:, 1] * b2 - b[:, 1] * c2, b[:, 0] * c2 - c[:, 0] * b2], axis=-1) / det[:, None]
        centres.append(a + offset)
        radii.append(np.linalg.norm(offset, axis=1))
    centre, radius = np.concatenate(centres), np.concatenate(radii)
    # No circle smaller than half the set's diameter can contain it: skip those.
    floor = 1e-13 * (1 + np.abs(pts).max())
    keep = radius >= radius[: len(i)].max() * (1 - 1e-9) - floor
    centre, radius = centre[keep], radius[keep]
    order = np.argsort(radius)
    for start in range(0, len(order), 1024):
        rows = order[start : start + 1024]
        far = np.linalg.norm(pts[None] - centre[rows, None], axis=-1).max(axis=1)
        # A tolerance wider than the rounding of circumcentres of nearly cocircular points.
        fits = far <= radius[rows] * (1 + 1e-10) + floor
        if fits.any():
            return float(far[np.argmax(fits)])
    raise AssertionError("no candidate circle contains every point")


def assert_minimum(points: np.ndarray, circle: mincircle.EnclosingCircle) -> None:
    """Every point inside (to rounding), radius equal to the brute-force one to 1e-9."""
    scale = 1 + np.abs(points).max()
    far = np.linalg.norm(points - circle.centre, axis=1).max()
    assert far <= circle.radius * (1 + 1e-12) + 1e-15 * scale, (far, circle)
    assert circle.radius == pytest.approx(brute_force_radius(points), rel=1e-9, abs=1e-13 * scale)


def random_sets(rng: np.random.Generator, count: int):
    """Point sets (N from 1 to 60, cm) of several kinds: random, with exact and
    near duplicates, collinear, cocircular, on a grid, far from the origin."""
    for index in range(count):
        n = int(rng.integers(1, 61))
        kind = index % 9
        if kind == 0:
            points = rng.uniform(-20, 20, (n, 2))
        elif kind == 1:
            points = rng.normal(size=(n, 2)) * 7
        elif kind == 2:  # exact duplicates, as segment end points come
            points = rng.uniform(-20, 20, (max(1, n // 3), 2))[rng.integers(0, max(1, n // 3), n)]
        elif kind == 3:  # collinear
            points = rng.uniform(-1, 1, (n, 1)) * 15 * rng.normal(size=2) + rng.normal(size=2)
        elif kind == 4:  # cocircular, random angles (often in less than a half circle)
            angle = rng.uniform(0, 2 * np.pi, n)
            points = 12.5 * np.stack([np.cos(angle), np.sin(angle)], axis=-1) + rng.normal(size=2)
        elif kind == 5:  # a regular polygon: every point on the circle
            angle = 2 * np.pi * np.arange(n) / n
            points = 9 * np.stack([np.cos(angle), np.sin(angle)], axis=-1)
        elif kind == 6:  # integer grid: many ties
            points = rng.integers(-3, 4, (n, 2)).astype(float)
        elif kind == 7:  # near duplicates (1e-15 cm apart), which GEOS mishandles
            points = rng.uniform(-20, 20, (n // 2 + 1, 2))
            points = np.concatenate([points, points + rng.normal(size=points.shape) * 1e-15])
        else:  # a micrometre-sized set 10 m from the origin
            points = rng.uniform(-1, 1, (n, 2)) * 1e-4 + 1e3
        yield points


def cylinder_cuts(sections: int) -> list[np.ndarray]:
    """Cuts of a cylinder (radius 18.68 cm, height 40 cm) by 256 planes through its
    centre, as ``crosssections.bounding_circle_of_cut`` makes them: segment end
    points (each shared point twice) in the plane's basis, cm."""
    mesh = trimesh.creation.cylinder(radius=18.68, height=40.0, sections=sections)
    cuts = []
    for normal in hemisphere_normals(256):
        segments = trimesh.intersections.mesh_plane(mesh, plane_normal=normal, plane_origin=np.zeros(3))
        u, v = ObjectCircle(np.zeros(3), normal, 1.0).basis()
        rel = segments.reshape(-1, 3)
        cuts.append(np.stack([rel @ u, rel @ v], axis=-1))
    return cuts


def geos_alone_is_wrong(points: np.ndarray) -> bool:
    """Whether shapely's own circle (as crosssections used it) leaves a point outside."""
    multi = shapely.MultiPoint(points)
    radius = shapely.minimum_bounding_radius(multi)
    xmin, ymin, xmax, ymax = shapely.minimum_bounding_circle(multi).bounds
    dist = np.linalg.norm(points - [(xmin + xmax) / 2, (ymin + ymax) / 2], axis=1)
    return bool(np.any(dist > radius * (1 + 1e-9) + 1e-12))


def test_counterexample_csv_gives_the_exact_circle(caplog):
    points = np.loadtxt(COUNTEREXAMPLE, delimiter=",", skiprows=1)
    assert points.shape == (84, 2)
    with caplog.at_level(logging.INFO, logger="octgrasp_nlp"):
        circle = minimum_enclosing_circle(points)
    assert circle.radius == pytest.approx(18.99695, abs=1e-4)
    np.testing.assert_allclose(circle.centre, [-0.242, 0.788], atol=1e-3)
    assert_minimum(points, circle)
    assert enclosing_radius_error(points, circle.centre, circle.radius) <= 0.0
    if circle.method == "welzl":  # GEOS still wrong here: the fallback says so, with the numbers
        (record,) = [r for r in caplog.records if r.name == "octgrasp_nlp"]
        assert "GEOS minimum bounding circle rejected" in record.getMessage()
        assert f"{circle.radius:.6f} cm" in record.getMessage()
    assert minimum_enclosing_circle(points, use_geos=False).radius == pytest.approx(circle.radius, rel=1e-12)


def test_random_sets_match_brute_force_on_both_paths():
    rng = np.random.default_rng(20240611)
    for points in random_sets(rng, 270):
        for use_geos in (True, False):
            assert_minimum(points, minimum_enclosing_circle(points, use_geos=use_geos))


def test_cylinder_cuts_are_exact_where_geos_alone_is_wrong():
    # 8 sections: 28-36 points a cut, and GEOS alone is wrong on 10 of the 256 cuts
    # (shapely 2.2.0 / GEOS 3.14.1), up to 6.3 cm outside its circle.
    geos_wrong = 0
    for points in cylinder_cuts(sections=8):
        circle = minimum_enclosing_circle(points)
        assert_minimum(points, circle)
        assert minimum_enclosing_circle(points, use_geos=False).radius == pytest.approx(circle.radius, rel=1e-12)
        if geos_alone_is_wrong(points):
            geos_wrong += 1
            assert circle.method == "welzl"
    # Not an assertion on GEOS: where it is right, the test still checks every cut.
    print(f"GEOS alone wrong on {geos_wrong} of 256 cylinder cuts")


@pytest.mark.parametrize("use_geos", [True, False])
def test_degenerate_sets(use_geos):
    one = minimum_enclosing_circle([[3.0, -4.0]], use_geos=use_geos)
    assert one.radius == 0.0 and one.centre.tolist() == [3.0, -4.0]
    same = minimum_enclosing_circle(np.tile([[1.5, 2.5]], (7, 1)), use_geos=use_geos)
    assert same.radius == 0.0 and same.centre.tolist() == [1.5, 2.5]
    two = minimum_enclosing_circle([[0.0, 0.0], [6.0, 8.0], [0.0, 0.0]], use_geos=use_geos)
    assert two.radius == pytest.approx(5.0, rel=1e-15)
    np.testing.assert_allclose(two.centre, [3.0, 4.0], rtol=1e-15)
    line = np.outer(np.linspace(-2.0, 7.0, 25), [0.6, 0.8]) + [1.0, 1.0]
    collinear = minimum_enclosing_circle(np.concatenate([line, line[::3]]), use_geos=use_geos)
    assert collinear.radius == pytest.approx(4.5, rel=1e-12)
    np.testing.assert_allclose(collinear.centre, [1.0 + 2.5 * 0.6, 1.0 + 2.5 * 0.8], rtol=1e-12)
    square = minimum_enclosing_circle([[0.0, 0.0], [2.0, 0.0], [2.0, 2.0], [0.0, 2.0], [1.0, 1.0]], use_geos=use_geos)
    assert square.radius == pytest.approx(np.sqrt(2.0), rel=1e-15)


@pytest.mark.parametrize(
    "fake",
    [
        lambda multi: shapely.Point(0.0, 0.0).buffer(1.0),  # far too small
        lambda multi: shapely.Point(0.5, 0.0).buffer(50.0),  # holds all, not minimal
        lambda multi: shapely.Polygon(),  # empty, as for points 1e-15 apart
    ],
)
def test_a_wrong_geos_circle_is_replaced_and_logged(monkeypatch, caplog, fake):
    points = np.array([[-10.0, 0.0], [10.0, 0.0], [0.0, 3.0], [1.0, -2.0]])
    monkeypatch.setattr(mincircle.shapely, "minimum_bounding_circle", fake)
    with caplog.at_level(logging.INFO, logger="octgrasp_nlp"):
        circle = minimum_enclosing_circle(points)
    assert circle.method == "welzl"
    assert circle.radius == pytest.approx(10.0, rel=1e-15)
    np.testing.assert_allclose(circle.centre, [0.0, 0.0], atol=1e-15)
    assert any("GEOS minimum bounding circle rejected" in r.getMessage() for r in caplog.records)


def test_bad_input_is_a_value_error():
    with pytest.raises(ValueError, match="at least one point"):
        minimum_enclosing_circle(np.zeros((0, 2)))
    with pytest.raises(ValueError, match=r"\(N, 2\)"):
        minimum_enclosing_circle(np.zeros(2))
    with pytest.raises(ValueError, match=r"\(N, 2\)"):
        minimum_enclosing_circle(np.zeros((4, 3)))
    with pytest.raises(ValueError, match="finite"):
        minimum_enclosing_circle([[0.0, 1.0], [np.nan, 2.0]])
    with pytest.raises(ValueError, match="finite"):
        minimum_enclosing_circle([[0.0, 1.0], [np.inf, 2.0]])


def test_result_is_frozen_and_read_only():
    circle = minimum_enclosing_circle([[0.0, 0.0], [2.0, 0.0]])
    with pytest.raises(dataclasses.FrozenInstanceError):
        circle.radius = 2.0  # type: ignore[misc]
    with pytest.raises(ValueError):
        circle.centre[0] = 5.0
    assert isinstance(circle.radius, float)


def test_enclosing_radius_error_is_the_farthest_excess_cm():
    square = np.array([[1.0, 1.0], [-1.0, 1.0], [-1.0, -1.0], [1.0, -1.0]])
    assert enclosing_radius_error(square, np.zeros(2), 1.0) == pytest.approx(np.sqrt(2.0) - 1.0)
    assert enclosing_radius_error(square, np.zeros(2), 2.0) == pytest.approx(np.sqrt(2.0) - 2.0)


def test_enclosing_circle_validates_its_fields():
    with pytest.raises(ValueError, match="2-vector"):
        mincircle.EnclosingCircle(np.zeros(3), 1.0, "welzl")
    with pytest.raises(ValueError, match=">= 0"):
        mincircle.EnclosingCircle(np.zeros(2), -1.0, "welzl")
    with pytest.raises(ValueError, match="method"):
        mincircle.EnclosingCircle(np.zeros(2), 1.0, "exact")  # type: ignore[arg-type]


# -- near-co-circular points (issue 20, item 1) -------------------------------------------------

COCIRCULAR = Path(__file__).parent / "data" / "mec-cocircular-192.csv"


def _ring_tube(points: np.ndarray) -> trimesh.Trimesh:
    """An open tube 4 cm tall (z from -2 to 2) whose vertical edges stand on ``points`` (plane
    coordinates of the cut by z = 0: the basis of normal z is u = y, v = -x)."""
    ring = np.c_[-points[:, 1], points[:, 0]]
    ring = ring[np.argsort(np.arctan2(ring[:, 1], ring[:, 0]))]
    n = len(ring)
    vertices = np.concatenate([np.c_[ring, np.full(n, -2.0)], np.c_[ring, np.full(n, 2.0)]])
    faces = [[i, (i + 1) % n, n + (i + 1) % n] for i in range(n)] + [[i, n + (i + 1) % n, n + i] for i in range(n)]
    return trimesh.Trimesh(vertices, faces, process=False)


@pytest.mark.parametrize("use_geos", [True, False])
def test_the_cocircular_regression_is_certified(use_geos):
    # 192 points of a cut through a tilted 96-sided disc, within 0.017 cm of one circle: the old
    # certificate rejected Welzl's correct circle (RuntimeError) and the grasp query died.
    points = np.loadtxt(COCIRCULAR, delimiter=",")
    circle = minimum_enclosing_circle(points, use_geos=use_geos)
    assert circle.certified
    assert circle.radius == pytest.approx(30.960089970746157, rel=1e-14)  # the figure
    assert circle.lower_bound <= circle.radius <= circle.lower_bound * (1 + 1e-12)
    assert_minimum(points, circle)


def test_the_cocircular_regression_through_a_cut():
    # The same points as the cut of a mesh, through crosssections as the grasp pipeline computes it.
    points = np.loadtxt(COCIRCULAR, delimiter=",")
    found = bounding_circle_of_cut(_ring_tube(points), np.zeros(3), np.array([0.0, 0.0, 1.0]))
    assert found is not None
    assert found[1] == pytest.approx(30.960089970746157, rel=1e-14)
    assert np.linalg.norm(found[0]) < 1e-5


def test_centrally_symmetric_near_cocircular_sets_have_their_closed_form():
    # A set symmetric about c has its minimum circle centred at c (the minimum circle is unique),
    # radius max |q|: a reference independent of the module.  Radial noise from 1e-8 to 1e-2 cm
    # makes the centre ill-conditioned; the old certificate rejected about 1 in 60 of these.
    rng = np.random.default_rng(2011)
    for _ in range(400):
        n = int(rng.integers(2, 150))
        angle = rng.uniform(0, 2 * np.pi, n)
        radius = rng.uniform(1, 50) - np.abs(rng.normal(size=n)) * 10.0 ** rng.integers(-8, -1)
        q = radius[:, None] * np.stack([np.cos(angle), np.sin(angle)], axis=-1)
        centre = rng.normal(size=2) * rng.choice([0.0, 1.0, 50.0])
        points = np.concatenate([centre + q, centre - q])
        circle = minimum_enclosing_circle(points, use_geos=False)
        assert circle.certified
        assert circle.radius == pytest.approx(np.linalg.norm(q, axis=1).max(), rel=1e-12)
        assert enclosing_radius_error(points, circle.centre, circle.radius) <= 0.0


def test_near_cocircular_sets_match_brute_force():
    rng = np.random.default_rng(77)
    for _ in range(120):
        n = int(rng.integers(3, 40))
        angle = rng.uniform(0, 2 * np.pi, n)
        radius = 20.0 - np.abs(rng.normal(size=n)) * 10.0 ** rng.integers(-9, -1)
        points = radius[:, None] * np.stack([np.cos(angle), np.sin(angle)], axis=-1) + rng.normal(size=2)
        for use_geos in (True, False):
            circle = minimum_enclosing_circle(points, use_geos=use_geos)
            assert circle.certified
            assert_minimum(points, circle)


def test_regular_polygons_of_3_to_512_points_at_random_tilts():
    # Every vertex of a regular polygon lies on its circumcircle, which is its minimum circle
    # (the vertices span more than half of it): centre and radius in closed form.
    rng = np.random.default_rng(512)
    for n in range(3, 513):
        normal = rng.normal(size=3)
        normal /= np.linalg.norm(normal)
        u, v = ObjectCircle(np.zeros(3), normal, 1.0).basis()
        radius, turn = rng.uniform(5.0, 40.0), rng.uniform(0, 2 * np.pi)
        angle = turn + 2 * np.pi * np.arange(n) / n
        offset = rng.normal(size=3) * 0.3  # the grasp point need not be the centre
        rel = radius * (np.cos(angle)[:, None] * u + np.sin(angle)[:, None] * v) - offset
        centre, found, _, certified = circle_of_points(offset, normal, rel)
        assert certified, n
        assert found == pytest.approx(radius, rel=1e-12), n
        # the centre in the cut's plane, which passes through the grasp point
        np.testing.assert_allclose(centre, (offset @ normal) * normal, atol=1e-9 * radius)


def test_cylinder_cuts_through_the_centre_of_3_to_512_sections():
    # A plane through the centre of a prism with an even number of sides cuts it in a centrally
    # symmetric set: the minimum circle is centred on the prism's centre, with radius the farthest
    # cut point's distance from it.  Odd prisms: brute force up to 31 sides; above, both paths agree.
    rng = np.random.default_rng(3)
    # every count to 40, then a spread to 512 (all 510 counts take 13 s; the whole grasp on them:
    # python benchmarks/bench_primitives.py --set cylinders)
    for sections in sorted(set(range(3, 41)) | set(range(41, 513, 17)) | {64, 96, 128, 192, 256, 511, 512}):
        mesh = trimesh.creation.cylinder(radius=rng.uniform(10, 32), height=rng.uniform(2, 40), sections=sections)
        rotation = trimesh.transformations.random_rotation_matrix(rng.random(3))
        mesh.apply_transform(rotation)
        # two planes at random, two within 1e-3 rad of the disc's own (the rim cut, nearly co-circular)
        normals = np.concatenate([rng.normal(size=(2, 3)), rotation[:3, 2] + rng.normal(size=(2, 3)) * 1e-3])
        normals /= np.linalg.norm(normals, axis=1, keepdims=True)
        for normal, rel in zip(normals, cut_points(mesh, np.zeros(3), normals)):
            centre, radius, _, certified = circle_of_points(np.zeros(3), normal, rel)
            assert certified, sections
            assert radius >= np.linalg.norm(rel - centre, axis=1).max() * (1 - 1e-12)
            if sections % 2 == 0:
                assert radius == pytest.approx(np.linalg.norm(rel, axis=1).max(), rel=1e-9), sections
                assert np.linalg.norm(centre) <= 1e-6 * radius, sections
                continue
            u, v = ObjectCircle(np.zeros(3), normal, 1.0).basis()
            flat = np.stack([rel @ u, rel @ v], axis=-1)
            if sections <= 31:
                assert radius == pytest.approx(brute_force_radius(flat), rel=1e-9), sections
            else:
                assert radius == pytest.approx(minimum_enclosing_circle(flat).radius, rel=1e-12), sections


def test_plane_cuts_reused_give_each_plane_the_crossings_of_a_fresh_cut():
    # PlaneCuts finds the edges once for many calls (a refined plane is cut dozens of times):
    # each call's crossings equal, to the bit, those of cut_points on that plane alone, and
    # those of one block of planes; and each crossing lies on its plane and on a mesh edge's line.
    mesh = trimesh.creation.icosphere(subdivisions=2, radius=7.0)
    point = np.array([0.5, -0.3, 0.2])
    normals = hemisphere_normals(9)
    cuts = PlaneCuts(mesh, point)
    block = list(cut_points(mesh, point, normals))
    for normal, together in zip(normals, block):
        again = next(cuts(normal[None]))
        alone = next(cut_points(mesh, point, normal[None]))
        assert again.tobytes() == alone.tobytes() and len(again) >= 3
        np.testing.assert_allclose(again, together, rtol=0, atol=1e-12)
        np.testing.assert_allclose(again @ normal, 0.0, atol=1e-12)
        radius = np.linalg.norm(again + point, axis=1)  # chords of the sphere's faces: inside it
        assert np.all(radius <= 7.0 + 1e-12) and np.all(radius >= 6.0)


def test_plane_cuts_cached_edge_ends_give_the_uncached_crossings_to_the_bit():
    # PlaneCuts keeps each edge's start and direction (b - a) for every plane; the crossings
    # must equal, byte for byte, those computed from the vertices on each call (a + t (b - a)
    # with b and a gathered for the crossing edges), for single planes and blocks, and for a
    # plane through vertices (whose points are appended).
    mesh = trimesh.creation.icosphere(subdivisions=2, radius=7.0)
    point = np.array([0.5, -0.3, 0.2])
    rel = np.asarray(mesh.vertices, dtype=float) - point
    normals = np.concatenate([hemisphere_normals(9), [[0.0, 0.0, 1.0]]])
    cuts = PlaneCuts(mesh, point)
    flat = PlaneCuts(mesh, mesh.vertices[0])  # planes through a vertex: on_plane points
    for pc, base in ((cuts, rel), (flat, np.asarray(mesh.vertices, dtype=float) - mesh.vertices[0])):
        edges = pc.edges
        a, b = base[edges[:, 0]], base[edges[:, 1]]
        # heights as the cut takes them: one matrix product per block of planes
        block = list(zip(list(pc(normals)), (base @ normals.T).T))
        single = [(next(pc(n[None])), (base @ n[None].T)[:, 0]) for n in normals]
        for got in (block, single):
            for points, h in got:
                ha, hb = h[edges[:, 0]], h[edges[:, 1]]
                cross = (ha * hb) < 0
                t = ha[cross] / (ha[cross] - hb[cross])
                want = a[cross] + t[:, None] * (b[cross] - a[cross])
                on = base[h == 0]
                want = np.concatenate([want, on]) if len(on) else want
                assert points.tobytes() == want.tobytes()
    assert len(next(flat(np.array([[0.0, 0.0, 1.0]])))) > 0


def test_a_failed_certificate_falls_back_to_an_uncertified_enclosing_circle(monkeypatch, caplog):
    points = np.loadtxt(COCIRCULAR, delimiter=",")
    good = minimum_enclosing_circle(points, use_geos=False)
    monkeypatch.setattr(mincircle, "RTOL", -1.0)  # nothing can be proved any more
    for use_geos in (False, True):
        caplog.clear()
        with caplog.at_level(logging.INFO, logger="octgrasp_nlp"):
            circle = minimum_enclosing_circle(points, use_geos=use_geos)
        assert not circle.certified
        assert circle.radius == pytest.approx(good.radius, rel=1e-14)  # still the right circle
        assert enclosing_radius_error(points, circle.centre, circle.radius) <= 0.0
        assert circle.lower_bound == pytest.approx(good.lower_bound, rel=1e-14)
        (warning,) = [r for r in caplog.records if r.levelno == logging.WARNING]
        assert "192 points not certified" in warning.getMessage()
        assert "used as an enclosing circle" in warning.getMessage()


# -- the compiled loops (mincircle_kernel) against the Python loops they replaced -------------


def _python_small_circle(points):
    """mincircle._small_circle as it was in Python (plain floats, itertools, math.hypot)."""
    pts = [(float(x), float(y)) for x, y in points]
    if len(pts) == 1:
        return points[0].astype(float), 0.0, np.array([0])
    best, best_radius, best_rows = pts[0], float("inf"), (0,)
    for size in (2, 3):
        for rows in itertools.combinations(range(len(pts)), size):
            (ax, ay), (bx, by) = pts[rows[0]], pts[rows[1]]
            if size == 2:
                centre = ((ax + bx) / 2, (ay + by) / 2)
            else:
                cx, cy = pts[rows[2]]
                bx, by, cx, cy = bx - ax, by - ay, cx - ax, cy - ay
                det = 2.0 * (bx * cy - by * cx)
                if det == 0.0:
                    continue
                b2, c2 = bx * bx + by * by, cx * cx + cy * cy
                centre = (ax + (cy * b2 - by * c2) / det, ay + (bx * c2 - cx * b2) / det)
            radius = max(math.hypot(x - centre[0], y - centre[1]) for x, y in pts)
            if radius < best_radius:
                best, best_radius, best_rows = centre, radius, rows
    return np.array(best), best_radius, np.array(best_rows)


def _python_support_radius(points):
    """mincircle._support_radius as it was in Python (math.dist)."""
    pts = [(float(x), float(y)) for x, y in points]
    if len(pts) == 1:
        return 0.0
    if len(pts) == 2:
        return math.dist(pts[0], pts[1]) / 2
    sides = [math.dist(pts[(i + 1) % 3], pts[(i + 2) % 3]) for i in range(3)]
    apex = sides.index(max(sides))
    (ax, ay), (bx, by), (cx, cy) = pts[apex], pts[(apex + 1) % 3], pts[(apex + 2) % 3]
    ux, uy, vx, vy = bx - ax, by - ay, cx - ax, cy - ay
    half = sides[apex] / 2
    if ux * vx + uy * vy <= 0:
        return half
    return max(half, sides[0] * sides[1] * sides[2] / (2 * abs(ux * vy - uy * vx)))


def _python_welzl(points, floor):
    """mincircle._welzl_pivoting as it was: numpy rounds, the Python small circles."""
    support, centre, radius = points[:1], points[0], 0.0
    for _ in range(4 * len(points) + 16):
        dist = np.hypot(points[:, 0] - centre[0], points[:, 1] - centre[1])
        far = int(np.argmax(dist))
        if dist[far] <= radius * (1 + mincircle._PIVOT_RTOL) + floor:
            break
        candidates = np.vstack([points[far : far + 1], support])
        centre, radius, rows = _python_small_circle(candidates)
        support = candidates[rows]
    return centre, radius, support


def _point_sets():
    """Clouds the circles meet: random ones (rounded, so that points repeat and line up), near
    co-circular ones, the regression files and real cuts of a tilted torus and a box."""
    rng = np.random.default_rng(11)
    for trial in range(400):
        cloud = rng.normal(size=(int(rng.integers(1, 60)), 2)) * rng.choice([1e-3, 1.0, 30.0])
        yield np.round(cloud, 1) if trial % 3 == 0 else cloud
    for count in (3, 4, 17, 96, 192):
        angle = rng.uniform(0, 2 * np.pi, count)
        yield 13.0 * np.c_[np.cos(angle), np.sin(angle)] * (1 + rng.normal(scale=1e-12, size=(count, 1)))
    yield np.loadtxt(COUNTEREXAMPLE, delimiter=",", skiprows=1)
    yield np.loadtxt(COCIRCULAR, delimiter=",")
    for mesh in (trimesh.creation.torus(14.0, 4.0, 64, 16), trimesh.creation.box(extents=(20.0, 8.0, 30.0))):
        cuts = PlaneCuts(mesh, np.array([0.3, -0.2, 0.1]))
        for normal, rel in zip(hemisphere_normals(24), cuts(hemisphere_normals(24))):
            if len(rel):
                u = np.cross(normal, [1.0, 0.0, 0.0] if abs(normal[0]) < 0.9 else [0.0, 1.0, 0.0])
                u /= np.linalg.norm(u)
                yield np.stack([rel @ u, rel @ np.cross(normal, u)], axis=-1)


def test_the_compiled_circle_loops_give_the_python_loops_circles_to_the_bit():
    # the same centre, radius and support as the Python loops on every set (so the same cuts'
    # circles, grasps and JSON): CPython's math.hypot reimplemented (it is not the C library's)
    from octgrasp_nlp.objects.mincircle_kernel import python_hypot

    pairs = np.random.default_rng(5).normal(size=(20_000, 2)) * 25
    assert all(python_hypot(a, b) == math.hypot(a, b) for a, b in pairs.tolist())
    assert math.isnan(python_hypot(float("nan"), 1.0)) and python_hypot(float("inf"), float("nan")) == float("inf")
    assert python_hypot(5e-324, -1e-310) == math.hypot(5e-324, -1e-310) and python_hypot(0.0, -0.0) == 0.0
    sets = 0
    for points in _point_sets():
        unique = mincircle._unique_rows(points)
        floor = mincircle._floor(unique)
        new, old = mincircle._welzl_pivoting(unique, floor), _python_welzl(unique, floor)
        assert new[0].tobytes() == np.asarray(old[0], dtype=float).tobytes() and new[1] == old[1]
        assert new[2].tobytes() == np.asarray(old[2], dtype=float).tobytes()
        for size in range(1, min(4, len(unique)) + 1):
            few = unique[:size]
            centre, radius, rows = mincircle._small_circle(few)
            ref = _python_small_circle(few)
            assert (centre.tobytes(), radius, rows.tolist()) == (ref[0].tobytes(), ref[1], ref[2].tolist())
            if size <= 3:
                assert mincircle._support_radius(few) == _python_support_radius(few)
        sets += 1
    assert sets > 430
