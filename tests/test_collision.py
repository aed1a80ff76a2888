"""The exact penetration check's fast paths against FCL: libigl's batched distances, the
reused capsule, and bounded_touch's verdicts where libigl's distances sit on a threshold."""

import math

import fcl
import numpy as np
import trimesh

from octgrasp_nlp.objects.collision import (
    BOUND_MARGIN_CM,
    ObjectModel,
    _Chord,
    _quaternion_to,
    open_samples,
    tube_capsules,
)


def _torus() -> trimesh.Trimesh:
    return trimesh.creation.torus(major_radius=14.0, minor_radius=4.0, major_sections=32, minor_sections=12)


def _near_points(mesh: trimesh.Trimesh, count: int, spread: float, seed: int) -> np.ndarray:
    """Points within about ``spread`` cm of the surface, on both sides ((count, 3) cm)."""
    rng = np.random.default_rng(seed)
    surface, _ = trimesh.sample.sample_surface(mesh, count, seed=seed)
    return surface + rng.normal(scale=spread, size=(count, 3))


def test_libigls_batched_distances_are_fcls_far_within_the_margin():
    """near_distances (one libigl batch) against FCL's point queries (distances) on a torus
    and a box, inside and outside: equal to 1e-12 cm, a millionth of BOUND_MARGIN_CM, the
    margin the verdicts keep from them; shapes kept, an empty batch empty."""
    for mesh in (_torus(), trimesh.creation.box(extents=(10.0, 6.0, 4.0))):
        model = ObjectModel(mesh)
        points = _near_points(mesh, 600, 3.0, seed=1)
        exact, _ = model.distances(points)
        near = model.near_distances(points.reshape(20, 30, 3))
        assert near.shape == (20, 30)
        assert np.max(np.abs(near.ravel() - exact)) < 1e-12 < BOUND_MARGIN_CM * 1e-5
    assert model.near_distances(np.zeros((0, 3))).shape == (0,)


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


def _lazy_fcl_verdict(model: ObjectModel, points: np.ndarray, radius: float, lower: np.ndarray) -> bool:
    """bounded_touch's verdict from FCL alone (main's way): any open sample nearer than the
    radius, or any chord the ends' exact distances leave unsure whose capsule touches."""
    length = np.linalg.norm(np.diff(points, axis=0), axis=-1)
    unsure, is_open = open_samples(length, lower, radius)
    distance, _ = model.distances(points)
    if np.any(distance[is_open] < radius):
        return True
    request = fcl.CollisionRequest()
    for j in np.flatnonzero(unsure & ((distance[:-1] + distance[1:] - length) / 2 < radius)):
        if fcl.collide(model.object, _fresh(points[j], points[j + 1], radius), request, fcl.CollisionResult()):
            return True
    return False


def test_bounded_touch_keeps_fcls_verdict_on_its_thresholds():
    """Tubes whose radius is the nearest sample's FCL distance to the bit, or one ulp either
    side (or a chord's least Lipschitz bound: where libigl's distances cannot decide), get the verdict
    FCL's distances and capsules give; an accepted tube has every open sample measured by
    FCL, with FCL's nearest points, and nothing else."""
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
            assert touches == _lazy_fcl_verdict(model, points, radius, lower)
            measured = ~np.isnan(distance)
            np.testing.assert_array_equal(distance[measured], exact[measured])
            np.testing.assert_array_equal(nearest[measured], closest[measured])
            if not touches:
                np.testing.assert_array_equal(measured, open_samples(length, lower, radius)[1])
            verdicts.append(touches)
    assert 0.1 < np.mean(verdicts) < 0.9
