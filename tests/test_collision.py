"""The exact penetration check against independent references: libigl's batched distances
against FCL's point queries, the reused capsule against fresh ones, and bounded_touch's verdicts,
also where a distance sits on a threshold, against the rule without bounds."""

import math

import fcl
import numpy as np
import pytest
import trimesh

from octgrasp_nlp.objects import collision
from octgrasp_nlp.objects.collision import (
    BOUND_MARGIN_CM,
    ObjectModel,
    _Chord,
    _quaternion_to,
    ball_clearance,
    tube_capsules,
)


def open_samples(length: np.ndarray, lower: np.ndarray, radius: float | np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """What lower bounds on a tube's sample distances leave open: the rule of
    :meth:`ObjectModel.bounded_touch` (compiled in ``tube_kernel.open_plan``), in numpy passes.

    Parameters
    ----------
    length : (..., m - 1) float
        The chords' lengths, cm.
    lower : (..., m) float
        Lower bounds on the samples' distances (:meth:`ObjectModel.distance_floor`), cm.
    radius : float or (...) float
        The tube's radius, cm (one per polyline).

    Returns
    -------
    unsure : (..., m - 1) bool
        The chords whose ends' bounds do not prove them clear by the Lipschitz test.
    open : (..., m) bool
        The samples whose bounds do not clear the radius, and the ends of the unsure chords.
    """
    radius = np.asarray(radius, dtype=float)[..., None]
    unsure = (lower[..., :-1] + lower[..., 1:] - length) / 2 < radius
    is_open = lower < radius
    is_open[..., :-1] |= unsure
    is_open[..., 1:] |= unsure
    return unsure, is_open


def _torus() -> trimesh.Trimesh:
    return trimesh.creation.torus(major_radius=14.0, minor_radius=4.0, major_sections=32, minor_sections=12)


def _near_points(mesh: trimesh.Trimesh, count: int, spread: float, seed: int) -> np.ndarray:
    """Points within about ``spread`` cm of the surface, on both sides ((count, 3) cm)."""
    rng = np.random.default_rng(seed)
    surface, _ = trimesh.sample.sample_surface(mesh, count, seed=seed)
    return surface + rng.normal(scale=spread, size=(count, 3))


def _fcl_distances(model: ObjectModel, points: np.ndarray) -> np.ndarray:
    """FCL's distances of points ((k, 3) cm) to the object: a sphere of 1e-9 cm against its BVH
    (the way the check measured them before libigl), cm."""
    probe, request = fcl.CollisionObject(fcl.Sphere(1e-9), fcl.Transform()), fcl.DistanceRequest()
    out = []
    for point in points:
        probe.setTranslation(point)
        out.append(max(fcl.distance(model.object, probe, request, fcl.DistanceResult()) + 1e-9, 0.0))
    return np.array(out)


def test_libigls_batched_distances_are_fcls_far_within_the_margin():
    """distances (one libigl batch) against FCL's point queries on a torus and a box, inside and
    outside: equal to 1e-11 cm (FCL's own error), a 1e-5 of BOUND_MARGIN_CM, the margin the floors
    and certificates keep; the nearest points on the surface (at their distance from the points);
    an empty batch empty."""
    for mesh in (_torus(), trimesh.creation.box(extents=(10.0, 6.0, 4.0))):
        model = ObjectModel(mesh)
        points = _near_points(mesh, 600, 3.0, seed=1)
        distance, nearest = model.distances(points)
        assert np.max(np.abs(distance - _fcl_distances(model, points))) < 1e-11 < BOUND_MARGIN_CM * 1e-5
        np.testing.assert_allclose(np.linalg.norm(points - nearest, axis=1), distance, atol=1e-12)
        assert np.max(np.abs(trimesh.proximity.closest_point(mesh, nearest)[1])) < 1e-9
    assert model.distances(np.zeros((0, 3)))[0].shape == (0,)


def _fresh(start: np.ndarray, end: np.ndarray, radius: float) -> fcl.CollisionObject:
    """A new FCL capsule object from start to end, built as main built one per chord (its
    length and direction in Python floats, the same quaternion)."""
    x, y, z = (float(c) for c in end - start)
    length = math.sqrt(x * x + y * y + z * z)
    quaternion = np.array(_quaternion_to(x / length, y / length, z / length))
    return fcl.CollisionObject(fcl.Capsule(radius, length), fcl.Transform(quaternion, 0.5 * (start + end)))


def test_the_reused_capsule_is_a_fresh_one():
    """_Chord placed on random chords near a torus (radii and lengths changing every time,
    straight up and down among them) has a new capsule's rotation and middle to the bit and
    FCL's verdict of a new capsule (and of tube_capsules', rotated by Rodrigues' formula)
    on every chord, both verdicts among them."""
    mesh = _torus()
    model = ObjectModel(mesh)
    rng = np.random.default_rng(3)
    starts = _near_points(mesh, 1500, 3.0, seed=2)
    directions = rng.normal(size=(1500, 3))
    directions[:10] = [0.0, 0.0, 1.0]
    directions[10:20] = [0.0, 0.0, -1.0]
    ends = starts + directions / np.linalg.norm(directions, axis=1, keepdims=True) * rng.uniform(0.1, 4.0, (1500, 1))
    radii = rng.uniform(0.2, 3.0, 1500)
    chord, request = _Chord(), fcl.CollisionRequest()
    verdicts = []
    for start, end, radius in zip(starts, ends, radii):
        assert chord.place(start.tolist(), end.tolist(), float(radius))
        fresh = _fresh(start, end, float(radius))
        (rodrigues,) = tube_capsules(start[None], end[None], float(radius))
        np.testing.assert_array_equal(chord.object.getRotation(), fresh.getRotation())
        np.testing.assert_array_equal(chord.object.getTranslation(), fresh.getTranslation())
        reused = fcl.collide(model.object, chord.object, request, fcl.CollisionResult()) > 0
        assert reused == (fcl.collide(model.object, fresh, request, fcl.CollisionResult()) > 0)
        assert reused == (fcl.collide(model.object, rodrigues, request, fcl.CollisionResult()) > 0)
        verdicts.append(reused)
    assert 0.2 < np.mean(verdicts) < 0.8
    assert not chord.place([1.0, 2.0, 3.0], [1.0, 2.0, 3.0], 1.0)  # zero length: no capsule


def _verdict_without_bounds(model: ObjectModel, points: np.ndarray, radius: float) -> bool:
    """The rule bounded_touch keeps, with every sample measured: a sample nearer than the radius,
    or a chord the ends' distances leave unsure whose (fresh) FCL capsule touches."""
    length = np.linalg.norm(np.diff(points, axis=0), axis=-1)
    distance, _ = model.distances(points)
    if np.any(distance < radius):
        return True
    request = fcl.CollisionRequest()
    for j in np.flatnonzero((distance[:-1] + distance[1:] - length) / 2 < radius):
        if fcl.collide(model.object, _fresh(points[j], points[j + 1], radius), request, fcl.CollisionResult()):
            return True
    return False


def test_bounded_touch_gives_the_verdict_without_bounds_also_on_its_thresholds():
    """Tubes whose radius is the nearest sample's distance to the bit, or one ulp either side (or
    a chord's least Lipschitz bound), get the verdict of every sample measured and every unsure
    chord's capsule tested (the floors only skip what cannot decide it); a clear tube has every
    open sample measured, with its nearest point, and nothing else."""
    mesh = _torus()
    model = ObjectModel(mesh)
    rng = np.random.default_rng(4)
    verdicts = []
    for k in range(60):
        start = _near_points(mesh, 1, 4.0, seed=10 + k)[0]
        direction = rng.normal(size=3)
        steps = np.arange(17)[:, None] * rng.uniform(0.3, 2.0)
        points = start + steps * direction / np.linalg.norm(direction) + steps**2 * rng.normal(size=3) * 0.02
        exact, closest = model.distances(points)
        length = np.linalg.norm(np.diff(points, axis=0), axis=-1)
        # the nearest sample's distance, or the least Lipschitz bound of a chord (below it)
        on = float(np.min(exact)) if k % 2 else float(np.min((exact[:-1] + exact[1:] - length) / 2))
        lower = model.distance_floor(points)
        for radius in (np.nextafter(on, -np.inf), on, np.nextafter(on, np.inf)):
            if radius <= 0:
                continue
            distance, nearest = np.full(len(points), np.nan), np.full((len(points), 3), np.nan)
            touches = model.bounded_touch(points, radius, lower, distance, nearest)
            assert touches == _verdict_without_bounds(model, points, radius)
            assert touches == model.first_touch(points, radius)[2]
            measured = ~np.isnan(distance)
            np.testing.assert_array_equal(distance[measured], exact[measured])
            np.testing.assert_array_equal(nearest[measured], closest[measured])
            if not touches:
                np.testing.assert_array_equal(measured, open_samples(length, lower, radius)[1])
            verdicts.append(touches)
    assert 0.1 < np.mean(verdicts) < 0.9


def _floor_by_axes(model: ObjectModel, points: np.ndarray) -> np.ndarray:
    """distance_floor read cell by cell, with a test per axis for the points beyond the grid."""
    origin, cell, floor, box = model._floor_grid
    outside = np.maximum(np.maximum(box[0] - points, points - box[1]), 0.0)
    beyond = np.sqrt(np.einsum("...i,...i->...", outside, outside))
    index = np.floor((points - origin) / cell).astype(int)
    inside = np.all((index >= 0) & (index < floor.shape), axis=-1)
    np.clip(index, 0, np.array(floor.shape) - 1, out=index)
    grid = np.where(inside, floor[index[..., 0], index[..., 1], index[..., 2]], -np.inf)
    return np.maximum(beyond, grid) - BOUND_MARGIN_CM


def test_the_padded_floor_grid_reads_as_the_grid_and_bounds_the_distances_from_below():
    """Points in the grid, beyond it on every side and far away: the padded grid's one flat
    lookup gives, to the bit, the cell-by-cell reading; every floor is below the exact distance;
    one point gives a scalar."""
    mesh = _torus()
    model = ObjectModel(mesh)
    lo, hi = mesh.bounds
    rng = np.random.default_rng(5)
    points = lo - 12.0 + rng.random((40, 3, 17, 3)) * (hi - lo + 24.0)
    points[:2] += 100.0  # far away
    floor = model.distance_floor(points)
    assert floor.tobytes() == _floor_by_axes(model, points).tobytes()
    origin, _, grid, _ = model._floor_grid
    beyond = np.any((points < origin) | (points >= origin + np.array(grid.shape) * model._floor_grid[1]), axis=-1)
    assert 0.2 < np.mean(beyond) < 0.8  # both kinds of points
    assert np.all(floor.reshape(-1) < model.distances(points.reshape(-1, 3))[0])
    assert model.distance_floor(points[0, 0, 0]).shape == ()
    assert np.isnan(model.distance_floor(np.array([[np.nan, 0.0, 0.0], [0.0, 0.0, 0.0]]))[0])  # no such point


def _segment_distance(model: ObjectModel, start: np.ndarray, end: np.ndarray) -> float:
    """FCL's distance from a segment to the object (a capsule of radius 1e-9 cm around it), cm;
    0 where it reaches the surface."""
    chord = end - start
    length = float(np.linalg.norm(chord))
    rotation = np.array(_quaternion_to(*(chord / length).tolist()))
    capsule = fcl.CollisionObject(fcl.Capsule(1e-9, length), fcl.Transform(rotation, 0.5 * (start + end)))
    return max(fcl.distance(model.object, capsule, fcl.DistanceRequest(), fcl.DistanceResult()), 0.0)


def test_the_ball_bound_is_a_lower_bound_and_exact_over_a_plane():
    # closed form: a chord of length L parallel to a plane at height d is d from it; its ends'
    # balls meet d^2 - L^2 / 4 under the chord's middle
    d, length = np.array([3.0, 2.5, 4.0]), np.array([1.7, 1.0, 0.4])
    assert np.allclose(ball_clearance(d, d, length), np.sqrt(d**2 - length**2 / 4), rtol=0, atol=1e-14)
    assert ball_clearance(np.array([5.0]), np.array([1.0]), np.array([3.0]))[0] == 2.0  # one ball holds the other
    assert ball_clearance(np.array([1.0]), np.array([1.0]), np.array([2.5]))[0] == -0.25  # a gap: (da + db - L) / 2
    assert ball_clearance(np.array([2.0]), np.array([3.0]), np.array([0.0]))[0] == 2.0  # no length: its end
    # on two meshes, 600 chords of 0.2-3 cm within a few cm of the surface, outside it: never above
    # FCL's distance from the chord, and above the Lipschitz bound (d_a + d_b - L) / 2
    for mesh in (_torus(), trimesh.creation.box(extents=(20.0, 8.0, 30.0))):
        model = ObjectModel(mesh)
        rng = np.random.default_rng(3)
        start = _near_points(mesh, 300, 3.0, seed=4)
        start = start[~mesh.contains(start)]
        end = start + rng.normal(size=start.shape) * rng.uniform(0.2, 3.0, size=(len(start), 1)) / np.sqrt(3)
        da, db = model.distances(start)[0], model.distances(end)[0]
        length = np.linalg.norm(end - start, axis=-1)
        bound = ball_clearance(da, db, length)
        truth = np.array([_segment_distance(model, a, b) for a, b in zip(start, end)])
        assert np.all(bound <= truth + 1e-9), np.max(bound - truth)
        assert np.all(bound >= (da + db - length) / 2 - 1e-12)
        assert np.mean(bound > (da + db - length) / 2 + 0.05) > 0.3  # and often much above it


@pytest.mark.parametrize("quarters", [True, False])
def test_the_chords_verdict_is_fcls_and_fcl_tests_few(quarters, monkeypatch):
    # chords over a box's edge, their ends clear of a radius and their middles from sinking to
    # clear (the case the check meets: a tube between samples over a ridge): the verdict of
    # _chords_touch is FCL's capsule test's on every chord, with FCL asked about few of them
    mesh = trimesh.creation.box(extents=(20.0, 20.0, 20.0))
    model = ObjectModel(mesh)
    # a 12-face box: measured at the quarters only when the threshold is lowered
    monkeypatch.setattr(collision, "QUARTER_FACES", 0 if quarters else 10**9)
    rng = np.random.default_rng(8)
    radius, count = 2.4, 400
    across = rng.uniform(1.45, 2.0, size=count)  # the middle's offset from the edge x = y = 10, along x and y
    half = rng.uniform(0.8, 1.3, size=(count, 1))
    middle = np.stack([10.0 + across, 10.0 + across, rng.uniform(-8.0, 8.0, size=count)], axis=-1)
    along = np.array([1.0, -1.0, 0.0]) / math.sqrt(2.0) + rng.normal(scale=0.1, size=(count, 3))
    along /= np.linalg.norm(along, axis=-1, keepdims=True)
    start, end = middle - half * along, middle + half * along
    asked = []
    real = model._chord_touches
    model._chord_touches = lambda a, b, r: asked.append(1) or real(a, b, r)
    verdicts, references = [], []
    for a, b in zip(start, end):
        points = np.stack([a, b])
        d = model.distances(points)[0]
        if d.min() < radius or (d.sum() - np.linalg.norm(b - a)) / 2 >= radius:
            continue  # settled by the samples or the Lipschitz test: never reaches _chords_touch
        verdicts.append(model._chords_touch(points, [0], d, radius))
        references.append(real(a.tolist(), b.tolist(), radius))
    assert len(references) > 150 and 0.2 < np.mean(references) < 0.8  # both verdicts among them
    assert verdicts == references
    assert len(asked) < (0.2 if quarters else 0.8) * len(references)


def test_the_compiled_tube_bookkeeping_is_the_numpy_passes():
    """tube_kernel against the numpy passes it replaced, on polylines near a torus with floors a
    random amount below the distances: the same lengths and samples to the bit, and the same
    open chords in the same order (the Lipschitz bound's stable order, the ball bound's test)."""
    from octgrasp_nlp.objects.tube_kernel import open_chords, open_plan

    model = ObjectModel(_torus())
    rng = np.random.default_rng(4)
    chords_seen = 0
    for trial in range(300):
        start = _near_points(model.mesh, 1, 4.0, trial)[0]
        points = start + np.cumsum(rng.normal(scale=0.8, size=(17, 3)), axis=0)
        radius = float(rng.uniform(1.0, 3.0))
        exact = model.distances(points)[0]
        lower = exact - rng.uniform(0.0, 2.5, len(points))
        length = np.linalg.norm(np.diff(points, axis=0), axis=-1)
        unsure, is_open = open_samples(length, lower, radius)
        got_length, got_unsure, samples = open_plan(points, lower, radius)
        assert got_length.tobytes() == length.tobytes() and np.array_equal(got_unsure, unsure)
        assert np.array_equal(samples, np.flatnonzero(is_open))
        measured = exact[samples]
        estimated = np.full(len(points), np.nan)
        estimated[samples] = measured
        chords = np.flatnonzero(unsure)
        clear = (estimated[chords] + estimated[chords + 1] - length[chords]) / 2
        order = np.argsort(clear, kind="stable")
        listed = chords[order][clear[order] < radius]
        ball = ball_clearance(estimated[listed], estimated[listed + 1], length[listed])
        want = listed[ball < radius + BOUND_MARGIN_CM]
        got, ends = open_chords(length, unsure, samples, measured, radius, BOUND_MARGIN_CM)
        assert got.tolist() == want.tolist()
        assert np.array_equal(ends, estimated, equal_nan=True)
        chords_seen += len(want)
    assert chords_seen > 50  # open chords to compare
