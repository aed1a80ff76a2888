"""The arm against the object: penetration, clearance, contact (libigl's distances, FCL's capsules).

The arm's body is a tube of radius ``w/2`` around its backbone, modelled as
a chain of capsules between backbone samples; a chord cuts inside its arc by
the sagitta ``L^2 |kappa| / 8`` (0.016 cm for 32 steps of 53.5 cm at
0.0444 1/cm), which is taken off the capsule radius so that a tube pressing
exactly delta into the object is not rejected for the chords' sake.  The
object is an FCL BVH of its mesh (for the capsules) and a libigl AABB tree
of it (for the distances of points).

A grasp is rejected when some section sinks into the object deeper than
``delta`` (the tight wrap may press by delta, no more; paper Section VI):
when a capsule shrunk to ``w/2 - delta`` touches the object's surface.  The
chain starts at the base and ends on the object circle, both outside the
object (the circle lies in its cut's plane beyond the cut's bounding
circle), so a tube that enters the object crosses its surface: unsigned
distances decide, and no inside/outside test is needed.

The test is exact and cheap: the exact distances from the backbone samples
to the mesh (libigl's point-to-triangle distances, :meth:`ObjectModel.distances`,
in one batch: a few microseconds a point near the surface and some 15 a call, on a
few thousand faces; FCL took about 15 a point) settle most capsules
at once: one sample nearer than the shrunk radius means a collision; a capsule
whose two end distances ``d_a, d_b`` leave ``(d_a + d_b - L) / 2`` (the
distance function is 1-Lipschitz along the chord of length L) at least the
shrunk radius is clear; of the capsules in between, those the balls of radii
``d_a``, ``d_b`` about the ends (no surface point inside either) prove clear
are clear (:func:`ball_clearance`); on a large mesh the rest are measured at
their quarters, a point nearer than the radius proving a touch and the
quarters' balls proving most of them clear; and FCL's collision query confirms
what is left (:meth:`ObjectModel._chords_touch`: 4 % of the chords the
Lipschitz test left open on the pybullet soccer ball, with FCL's verdict on
all of them).  A k-d tree of surface samples gives upper bounds on the distances of
many configurations at once (a sample nearer than the shrunk radius proves a
collision), to discard members of a family before any exact query.  A voxel
grid gives lower bounds (:meth:`ObjectModel.distance_floor`, a lookup a
sample): the search's check (:meth:`ObjectModel.bounded_touch`) measures only
the samples and tests only the capsules they leave open, and of a member it
accepts, only the samples that may be in contact; the member a family keeps
is measured in full afterwards (:func:`completed`).  The chords' capsules are
one FCL capsule placed anew for each (:class:`_Chord`), not a new FCL object a
chord.

Until issue 24 the samples' distances were FCL's too (a sphere of 1e-9 cm
against the BVH, about fifteen microseconds a query, to about 1e-12 cm);
libigl's are exact to rounding: on every benchmark object and problem file
the verdicts, grasps and counts stayed those FCL's distances gave, the
geometric figures moved by at most 1e-14 cm and the quality figures computed
from them by at most 2e-5 (docs/benchmarks.md).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property, lru_cache

import fcl
import igl
import numpy as np
import trimesh
from scipy import ndimage
from scipy.spatial import cKDTree

from ..core.kinematics import backbone_points
from .floor_lookup import floor_lookup
from .tube_kernel import ball_bounds, open_chords, open_plan

SAMPLES_PER_SECTION = 32
#: Surface samples of the k-d tree behind the bounds (uniform by area,
#: seeded): about one per ``SURFACE_SPACING_CM`` squared, within these counts.
SURFACE_SPACING_CM = 0.5
SURFACE_SAMPLES = (2_000, 60_000)
#: The voxel grid of distance floors (:meth:`ObjectModel.distance_floor`): its cells (cm,
#: larger where the grid would have more than ``FLOOR_CELLS``) and how far (cm) it reaches
#: beyond the object's bounding box (the box's own distance bounds it beyond).
FLOOR_CELL_CM = 1.0
FLOOR_CELLS = 100_000
FLOOR_MARGIN_CM = 8.0
#: How far (cm) the distance floors are kept below the distances they bound, and a
#: certificate's bound below a threshold (:mod:`grasping.certificates`): far above the
#: rounding of the distances (about 1e-14 cm) and of FCL's capsule tests.
BOUND_MARGIN_CM = 1e-6


def _rotations_to(directions: np.ndarray) -> np.ndarray:
    """Rotations taking z onto each unit direction ((k, 3) -> (k, 3, 3)):
    Rodrigues' formula about ``z x d``, and the half turn about x for -z."""
    d = np.asarray(directions, dtype=float).reshape(-1, 3)
    v = np.stack([-d[:, 1], d[:, 0], np.zeros(len(d))], axis=-1)  # z x d
    c = d[:, 2]
    vx = np.zeros((len(d), 3, 3))
    vx[:, 0, 1], vx[:, 0, 2], vx[:, 1, 0] = -v[:, 2], v[:, 1], v[:, 2]
    vx[:, 1, 2], vx[:, 2, 0], vx[:, 2, 1] = -v[:, 0], -v[:, 1], v[:, 0]
    with np.errstate(divide="ignore", invalid="ignore"):
        out = np.eye(3) + vx + (vx @ vx) / (1.0 + c)[:, None, None]
    straight = np.linalg.norm(v, axis=-1) < 1e-12
    out[straight] = np.where((c[straight] > 0)[:, None, None], np.eye(3), np.diag([1.0, -1.0, -1.0]))
    return out


def tube_capsules(starts: np.ndarray, ends: np.ndarray, radius: float) -> list[fcl.CollisionObject]:
    """FCL capsules of ``radius`` cm from ``starts`` to ``ends`` ((k, 3) cm each),
    zero-length segments left out."""
    chords = ends - starts
    length = np.linalg.norm(chords, axis=-1)
    keep = np.nonzero(length >= 1e-9)[0]
    rotations = _rotations_to(chords[keep] / length[keep, None])
    middles = 0.5 * (starts[keep] + ends[keep])
    return [
        fcl.CollisionObject(fcl.Capsule(radius, float(length[i])), fcl.Transform(rotation, middle))
        for i, rotation, middle in zip(keep, rotations, middles)
    ]


class _Chord:
    """One reusable FCL capsule, placed on a chord per query: in the state a new
    ``CollisionObject(Capsule(radius, length), Transform(q, middle))`` has (its radius and
    length set, its local box recomputed, the rotation of the quaternion ``q`` taking z onto
    the chord, any such rotation since the capsule is round), without a new geometry,
    transform and object per chord (a fifth of their cost).  Not for concurrent use (one per
    :class:`ObjectModel`; the search's workers are processes)."""

    def __init__(self) -> None:
        self.capsule = fcl.Capsule(1.0, 1.0)
        self.transform = fcl.Transform()
        self.object = fcl.CollisionObject(self.capsule, self.transform)

    def place(self, start: list[float], end: list[float], radius: float) -> bool:
        """Put the capsule of ``radius`` cm from ``start`` to ``end`` ((3,) cm, Python floats:
        the same IEEE differences and middles as numpy's); False for a zero-length one."""
        x, y, z = end[0] - start[0], end[1] - start[1], end[2] - start[2]
        length = math.sqrt(x * x + y * y + z * z)
        if length < 1e-9:
            return False
        middle = (0.5 * (start[0] + end[0]), 0.5 * (start[1] + end[1]), 0.5 * (start[2] + end[2]))
        self.set((x / length, y / length, z / length), length, middle, radius)
        return True

    def set(self, direction: tuple[float, float, float], length: float, middle: object, radius: float) -> None:
        """Put the capsule of ``radius`` and ``length`` (cm) along the unit ``direction`` about
        ``middle`` ((3,) cm), its length as the caller measured it."""
        self.capsule.radius, self.capsule.lz = radius, length
        self.capsule.computeLocalAABB()
        self.transform.setQuatRotation(_quaternion_to(*direction))
        self.transform.setTranslation(np.array(middle))
        self.object.setTransform(self.transform)


def ball_clearance(start_distance: np.ndarray, end_distance: np.ndarray, length: np.ndarray) -> np.ndarray:
    """Lower bounds on the distance from chords to the surface, cm, from their ends' exact
    distances ``d_a``, ``d_b`` and lengths ``L`` ((k,) float each, cm).

    No surface point lies inside the open balls ``B(a, d_a)`` and ``B(b, d_b)``, so a chord is
    at least as far from the surface as from the outside of their union.  Where the spheres
    meet (``|d_a - d_b| < L < d_a + d_b``) the union's boundary nearest to any point of the
    chord is the circle where they cross, at ``h = (L^2 + d_a^2 - d_b^2) / (2 L)`` along the
    chord from ``a`` and of radius ``rho = sqrt(d_a^2 - h^2)``: the bound is ``rho`` where
    ``0 <= h <= L``, else the nearer end's distance.  Where one ball holds the other it is
    ``max(d_a, d_b) - L``; where they leave a gap, the Lipschitz bound (at most 0).  For
    ``d_a = d_b = d`` it is ``sqrt(d^2 - L^2 / 4)``, about ``d - L^2 / (8 d)``, against the
    Lipschitz bound's ``d - L / 2``: a chord of 1.7 cm at 2.5 cm grazing the object by 0.15 cm
    is proved clear.  A chord of no length is its end's distance.
    """
    da, db, length = np.broadcast_arrays(*(np.asarray(v, dtype=float) for v in (start_distance, end_distance, length)))
    flat = [np.ascontiguousarray(v).reshape(-1) for v in (da, db, length)]
    return ball_bounds(*flat).reshape(da.shape)  # compiled (tube_kernel.ball_bound), chord by chord


#: Where along a chord :meth:`ObjectModel._chords_touch` measures it (fractions of its length):
#: four pieces, each a quarter of the chord's length, so a sixteenth of its ball bound's loss.
CHORD_FRACTIONS = (0.25, 0.5, 0.75)
#: Meshes of at least this many faces have their open chords measured at
#: :data:`CHORD_FRACTIONS` before FCL tests them.  A capsule test's cost grows with the faces
#: near the chord (about 40 us on the torus's 2,048, 100 on the soccer ball's 9,048), a batch of
#: libigl distances' much less: measured in user-space instructions of a search, the quarters
#: took 20 % off the soccer ball (45.86 -> 36.76e9, the balls alone before) and added 0.1-0.8 % on
#: meshes of 384-4,212 faces (2026-12-21).
QUARTER_FACES = 5_000


def _quaternion_to(x: float, y: float, z: float) -> tuple[float, float, float, float]:
    """A unit quaternion (w, x, y, z) rotating z onto the unit direction ``(x, y, z)``:
    ``(1 + z.d, z x d)`` normalised, the half turn about x for d = -z."""
    w = 1.0 + z
    norm = math.sqrt(w * w + x * x + y * y)
    return (w / norm, -y / norm, x / norm, 0.0) if norm > 1e-12 else (0.0, 1.0, 0.0, 0.0)


def _areas(vertices: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """Areas (cm^2) of the faces ((F, 3) int), computed here, not through
    trimesh's caches (which would keep two (F, 3, 3) arrays alive with the mesh)."""
    a = vertices[faces[:, 0]]
    return 0.5 * np.linalg.norm(np.cross(vertices[faces[:, 1]] - a, vertices[faces[:, 2]] - a), axis=-1)


def _fine_vertices(vertices: np.ndarray, faces: np.ndarray, edge: float) -> np.ndarray:
    """The vertices of the faces ((F, 3) int) bisected at their longest edge until no edge is
    longer than ``edge`` (cm): (V, 3) float, cm, the mesh's own vertices first."""
    out = [vertices]
    for k in range(0, len(faces), 200_000):  # chunks: a big mesh's faces are small already
        tri = vertices[faces[k : k + 200_000]]  # (f, 3, 3)
        while len(tri):
            sides = np.linalg.norm(tri[:, [1, 2, 0]] - tri, axis=-1)  # side j from corner j to j + 1
            long = np.max(sides, axis=1) > edge
            tri, longest = tri[long], np.argmax(sides[long], axis=1)
            rows = np.arange(len(tri))
            a, b, c = (tri[rows, (longest + j) % 3] for j in range(3))
            middle = 0.5 * (a + b)
            out.append(middle)
            tri = np.concatenate([np.stack([a, middle, c], axis=1), np.stack([middle, b, c], axis=1)])
    return np.concatenate(out)


class ObjectModel:
    """A mesh ready for repeated queries: an FCL BVH, a libigl AABB tree and surface samples.

    Parameters
    ----------
    mesh : trimesh.Trimesh
        cm, base frame.
    """

    def __init__(self, mesh: trimesh.Trimesh) -> None:
        self.mesh = mesh
        bvh = fcl.BVHModel()
        bvh.beginModel(len(mesh.vertices), len(mesh.faces))
        bvh.addSubModel(np.asarray(mesh.vertices, dtype=float), np.asarray(mesh.faces, dtype=np.int32))
        bvh.endModel()
        self.object = fcl.CollisionObject(bvh, fcl.Transform())
        self._request = fcl.DistanceRequest(enable_nearest_points=True)
        self._chord = _Chord()
        self._segment = _Chord()
        self._collide_request = fcl.CollisionRequest()

    @cached_property
    def _tree(self) -> cKDTree:
        vertices, faces = np.asarray(self.mesh.vertices), np.asarray(self.mesh.faces)
        areas = np.concatenate([_areas(vertices, faces[k : k + 200_000]) for k in range(0, len(faces), 200_000)])
        if not areas.sum() > 0:  # a degenerate mesh (every face flat): its vertices are its surface
            return cKDTree(vertices)
        lo, hi = SURFACE_SAMPLES
        count = int(np.clip(areas.sum() / SURFACE_SPACING_CM**2, lo, hi))
        rng = np.random.default_rng(0)
        chosen = faces[rng.choice(len(faces), size=count, p=areas / areas.sum())]
        u, v = rng.random((2, count, 1))
        flip = (u + v) > 1  # fold the unit square onto the triangle
        u, v = np.where(flip, 1 - u, u), np.where(flip, 1 - v, v)
        a = vertices[chosen[:, 0]]
        samples = a + u * (vertices[chosen[:, 1]] - a) + v * (vertices[chosen[:, 2]] - a)
        # a small mesh's vertices too (its corners: tighter bounds); a large one's samples suffice
        return cKDTree(samples if len(vertices) > count else np.concatenate([samples, vertices]))

    @cached_property
    def _floor_grid(self) -> tuple[np.ndarray, float, np.ndarray, np.ndarray]:
        """The voxel grid behind :meth:`distance_floor`: its origin ((3,) cm), its cell size
        (cm), each cell's lower bound on the distance to the surface (cm, (nx, ny, nz)), and
        the mesh's bounding box ((2, 3) cm)."""
        vertices, faces = np.asarray(self.mesh.vertices, dtype=float), np.asarray(self.mesh.faces)
        lo, hi = vertices.min(axis=0) - FLOOR_MARGIN_CM, vertices.max(axis=0) + FLOOR_MARGIN_CM
        cell = max(FLOOR_CELL_CM, float(np.prod(hi - lo) / FLOOR_CELLS) ** (1 / 3))
        shape = np.ceil((hi - lo) / cell).astype(int) + 1
        occupied = np.ones(shape, dtype=bool)  # the transform measures to the False cells
        fine = _fine_vertices(vertices, faces, cell)
        occupied[tuple(np.floor((fine - lo) / cell).astype(int).T)] = False
        centres = ndimage.distance_transform_edt(occupied, sampling=cell)
        # A point of a cell is within sqrt(3)/2 cells of its centre, a vertex as near to its
        # cell's, and a surface point within 0.6 of a cell of a vertex (a triangle's farthest
        # point from its corners is at most its longest side over sqrt(3)).
        box = np.stack([vertices.min(axis=0), vertices.max(axis=0)])
        return lo, cell, centres - (math.sqrt(3) + 0.6) * cell, box

    def distance_floor(self, points: np.ndarray) -> np.ndarray:
        """Lower bounds on the distances of points to the surface, cm ((...) float for
        ``points`` (..., 3) cm): a voxel grid's (a cell or so below the distance near the
        object) and the bounding box's beyond it; vectorised, a lookup a point."""
        points = np.asarray(points, dtype=float)
        origin, cell, _, box = self._floor_grid
        # the grid padded by a layer of -inf cells, where every point beyond it is clipped to
        padded, strides = self._padded_floor
        flat = np.ascontiguousarray(points.reshape(-1, 3))
        shape = np.array(padded.shape, dtype=np.intp)
        floors = floor_lookup(flat, origin, cell, padded.ravel(), shape, strides, box, BOUND_MARGIN_CM)
        return floors.reshape(points.shape[:-1])

    @cached_property
    def _padded_floor(self) -> tuple[np.ndarray, np.ndarray]:
        """The floor grid of :attr:`_floor_grid` padded by one cell of -inf on every side
        ((nx + 2, ny + 2, nz + 2) float, cm) and its strides in cells ((3,) int)."""
        floor = self._floor_grid[2]
        padded = np.pad(floor, 1, constant_values=-np.inf)
        return padded, np.array([padded.shape[1] * padded.shape[2], padded.shape[2], 1], dtype=np.intp)

    def distances(self, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Exact distances of points to the surface and the surface points nearest to them
        (libigl's point-to-triangle distances, in one batch: a few microseconds a point, and
        some 15 a call whatever the batch).

        Parameters
        ----------
        points : (..., 3) float, cm
            k points in all.

        Returns
        -------
        distance : (k,) float, cm (unsigned)
        nearest : (k, 3) float, cm
        """
        flat = np.ascontiguousarray(np.asarray(points, dtype=float).reshape(-1, 3))
        if len(flat) == 0:
            return np.zeros(0), np.zeros((0, 3))
        tree, vertices, faces = self._igl_tree
        squared, _, closest = tree.squared_distance(vertices, faces, flat)
        return np.sqrt(squared).reshape(-1), np.asarray(closest, dtype=float).reshape(-1, 3)

    def first_touch(
        self, points: np.ndarray, radius: float, estimate: np.ndarray | None = None
    ) -> tuple[np.ndarray, np.ndarray, bool]:
        """:meth:`tube_touches` with the capsules tested least clear first.

        Every sample is measured (one batch, :meth:`distances`); a sample nearer than
        ``radius`` touches, and otherwise the capsules the Lipschitz test leaves unsure are
        tested in the order of their clearance estimated from their ends' distances (or from
        ``estimate``), the first that FCL finds touching ending it: most members that sink
        between samples, at an edge of the object, are so found at the first capsule.

        Parameters
        ----------
        points : (m, 3) float
            The polyline, cm.
        radius : float
            The tube's radius, cm.
        estimate : (m,) float, optional
            Estimated distances of the points (cm), only to order the capsules; default
            their exact distances.

        Returns
        -------
        distance : (m,) float
            cm.
        nearest : (m, 3) float
        touches : bool
        """
        points = np.asarray(points, dtype=float).reshape(-1, 3)
        distance, nearest = self.distances(points)
        if np.any(distance < radius):
            return distance, nearest, True
        length = np.linalg.norm(np.diff(points, axis=0), axis=-1)
        clear = (distance[:-1] + distance[1:] - length) / 2
        guess = distance if estimate is None else estimate
        order = np.argsort(guess[:-1] + guess[1:] - length, kind="stable")
        chords = order[clear[order] < radius].tolist()
        return distance, nearest, self._chords_touch(points, chords, distance, float(radius))

    def _chords_touch(self, points: np.ndarray, chords: list[int], distance: np.ndarray, radius: float) -> bool:
        """Whether the capsule of ``radius`` cm around some of these chords (indices ``j``: from
        ``points[j]`` to ``points[j + 1]``, (m, 3) cm) touches the object, their ends' exact
        ``distance`` ((m,) cm, each at least ``radius``) given; FCL only to confirm.

        A chord whose :func:`ball_clearance` clears ``radius`` by :data:`BOUND_MARGIN_CM` is
        clear.  On a mesh of :data:`QUARTER_FACES` or more, the rest are measured at
        :data:`CHORD_FRACTIONS` of their length (:meth:`distances`; the midpoints in one batch,
        then the quarter points of the chords they leave open in another): a point nearer than
        ``radius`` by the margin touches, and a chord whose pieces' ball bounds all clear it is
        clear.  FCL tests what is left, in the order given (the least clear first),
        the first that touches ending it.  On the pybullet soccer ball that leaves FCL 4 % of
        the 36,468 chords the Lipschitz test left open (each about 100 microseconds on its 9,048
        faces), with FCL's verdict on every one.
        """
        if not chords:
            return False
        at = np.asarray(chords)
        start, end = points[at], points[at + 1]
        length = np.linalg.norm(end - start, axis=-1)
        open_ = ball_clearance(distance[at], distance[at + 1], length) < radius + BOUND_MARGIN_CM
        return bool(open_.any()) and self._open_chords_touch(points, at[open_], distance, radius)

    def _open_chords_touch(self, points: np.ndarray, at: np.ndarray, distance: np.ndarray, radius: float) -> bool:
        """:meth:`_chords_touch` of the chords ``at`` ((k,) int) its ball bounds leave open: their
        quarters measured on a large mesh, then FCL, in order."""
        if len(self.mesh.faces) >= QUARTER_FACES:  # a capsule test costs more than 3 distances
            unsettled = self._unsettled_quarters(at, points[at], points[at + 1], distance, radius)
            if unsettled is None:
                return True
            at = unsettled
        for j in at.tolist():
            if self._chord_touches(points[j].tolist(), points[j + 1].tolist(), radius):
                return True
        return False

    def _unsettled_quarters(
        self, at: np.ndarray, start: np.ndarray, end: np.ndarray, distance: np.ndarray, radius: float
    ) -> np.ndarray | None:
        """The chords ``at`` (from ``start`` to ``end``) that their points at :data:`CHORD_FRACTIONS`
        leave open (:meth:`_chords_touch`), or None when one of those points proves a touch.

        The midpoints are measured first and the quarter points only of the chords whose two
        halves' ball bounds leave them open: on the pybullet soccer ball the midpoints settle 82 %
        of the 30,946 chords measured, so 42,000 distances where all three points took 93,000.
        The verdict is the same as with every point measured: a chord its halves' bounds prove
        clear has no point nearer than the radius (FCL, or its quarters, would find it clear)."""
        fractions = np.array(CHORD_FRACTIONS)[None, :, None]
        chain = np.concatenate(
            [start[:, None], start[:, None] + fractions * (end - start)[:, None], end[:, None]], axis=1
        )
        reach = np.full(chain.shape[:2], np.nan)  # (k, 5): the chain's points' distances, as measured
        reach[:, 0], reach[:, -1] = distance[at], distance[at + 1]
        rows = np.arange(len(at))  # the chords still open
        known = [0, len(CHORD_FRACTIONS) + 1]  # the chain's columns measured: its ends
        middle = len(CHORD_FRACTIONS) // 2 + 1
        for columns in ([middle], [c for c in range(1, known[1]) if c != middle]):
            near, _ = self.distances(chain[rows][:, columns])
            if near.min() < radius - BOUND_MARGIN_CM:  # a point of a chord that near: its capsule touches
                return None
            reach[np.ix_(rows, columns)] = near.reshape(len(rows), -1)
            known = sorted(known + columns)
            ends, measured = chain[rows][:, known], reach[rows][:, known]
            pieces = np.linalg.norm(np.diff(ends, axis=1), axis=-1)
            rows = rows[
                ball_clearance(measured[:, :-1], measured[:, 1:], pieces).min(axis=1) < radius + BOUND_MARGIN_CM
            ]
            if len(rows) == 0:
                break
        return at[rows]

    def _chord_touches(self, start: list[float], end: list[float], radius: float) -> bool:
        """Whether the capsule of ``radius`` cm from ``start`` to ``end`` ((3,) cm) touches
        the object (FCL; False for a zero-length one)."""
        chord = self._chord
        if not chord.place(start, end, radius):
            return False
        return fcl.collide(self.object, chord.object, self._collide_request, fcl.CollisionResult()) > 0

    def bounded_touch(
        self,
        points: np.ndarray,
        radius: float,
        lower: np.ndarray,
        distance: np.ndarray,
        nearest: np.ndarray,
    ) -> bool:
        """:meth:`first_touch`'s verdict, measuring only what lower bounds leave open.

        A sample whose lower bound clears ``radius`` does not touch, and a capsule whose
        ends' lower bounds clear it by the Lipschitz test of :meth:`tube_touches` is clear;
        the rest (:func:`tube_kernel.open_plan`) are measured in one batch (:meth:`distances`): an
        open sample nearer than ``radius`` touches, and otherwise the open capsules the
        measured ends leave unsure are tested by FCL, the least clear first.

        Parameters
        ----------
        points : (m, 3) float
            The polyline, cm.
        radius : float
            The tube's radius, cm.
        lower : (m,) float
            Lower bounds on the points' distances (:meth:`distance_floor`), cm.
        distance, nearest : (m,) float, (m, 3) float
            The open samples' distances and nearest surface points, filled in place when
            the tube is clear; NaN marks the rest.

        Returns
        -------
        bool
        """
        radius = float(radius)
        # the open samples, and after their distances the open chords: compiled (tube_kernel)
        length, unsure, samples = open_plan(np.ascontiguousarray(points, dtype=float), lower, radius)
        measured, closest = self.distances(points[samples])
        if len(measured) and measured.min() < radius:
            return True
        # ends: the measured distances, NaN elsewhere (the unsure chords' ends are open samples)
        at, ends = open_chords(length, unsure, samples, measured, radius, BOUND_MARGIN_CM)
        if len(at) and self._open_chords_touch(points, at, ends, radius):
            return True
        distance[samples], nearest[samples] = measured, closest
        return False

    @cached_property
    def _igl_tree(self) -> tuple[igl.AABB, np.ndarray, np.ndarray]:
        """libigl's AABB tree of the mesh and the vertices ((V, 3) float) and faces ((F, 3)
        int64) it was built of (each query takes them again)."""
        vertices = np.ascontiguousarray(self.mesh.vertices, dtype=float)
        faces = np.ascontiguousarray(self.mesh.faces, dtype=np.int64)
        tree = igl.AABB()
        tree.init(vertices, faces)
        return tree, vertices, faces

    def distance_bounds(self, points: np.ndarray) -> np.ndarray:
        """Upper bounds on the distances of points to the surface (to the
        nearest surface sample), cm; ``points`` (..., 3), vectorised."""
        points = np.asarray(points, dtype=float)
        # An approximate nearest sample (within twice the nearest's distance)
        # is still a sample on the surface: its distance is as valid a bound,
        # and the query is much cheaper.
        bound, _ = self._tree.query(points.reshape(-1, 3), eps=1.0)
        return bound.reshape(points.shape[:-1])

    def signed_distance(self, points: np.ndarray) -> np.ndarray:
        """Signed distance of points ((..., 3), cm) to the surface, cm,
        positive inside (trimesh's convention); exact, so slower than
        :meth:`distances` (the approach planner's clearance and depth)."""
        points = np.asarray(points, dtype=float)
        flat = trimesh.proximity.signed_distance(self.mesh, points.reshape(-1, 3))
        return np.asarray(flat).reshape(points.shape[:-1])

    def depth(self, points: np.ndarray, radius: float) -> float:
        """How deep a tube of ``radius`` (cm) around the points ((m, 3), cm)
        sinks into the object: ``max(radius + signed distance)``, cm (<= 0:
        clear)."""
        return float(np.max(radius + self.signed_distance(points)))

    def capsules(self, points: np.ndarray, radius: float) -> list[fcl.CollisionObject]:
        """FCL capsules between consecutive points ((m, 3), cm)."""
        points = np.asarray(points, dtype=float)
        return tube_capsules(points[:-1], points[1:], radius)

    def collides(self, points: np.ndarray, radius: float) -> bool:
        """Whether a tube of ``radius`` around the polyline ((m, 3), cm) touches the object."""
        request = fcl.CollisionRequest()
        return any(fcl.collide(self.object, c, request, fcl.CollisionResult()) for c in self.capsules(points, radius))

    def tube_touches(self, points: np.ndarray, distance: np.ndarray, radius: float) -> bool:
        """:meth:`collides`, settled from the samples' exact distances where they suffice.

        Parameters
        ----------
        points : (m, 3) float
            The polyline, cm.
        distance : (m,) float
            Its points' distances to the surface (:meth:`distances`), cm.
        radius : float
            The tube's radius, cm.
        """
        if np.any(distance < radius):
            return True
        length = np.linalg.norm(np.diff(points, axis=0), axis=-1)
        unsure = np.nonzero((distance[:-1] + distance[1:] - length) / 2 < radius)[0]
        if len(unsure) == 0:
            return False
        request = fcl.CollisionRequest()  # the unsure capsules only
        capsules = tube_capsules(points[unsure], points[unsure + 1], radius)
        return any(fcl.collide(self.object, c, request, fcl.CollisionResult()) for c in capsules)

    def segment_nearest(self, start: np.ndarray, end: np.ndarray) -> np.ndarray | None:
        """The point of the segment from ``start`` to ``end`` ((3,) cm) nearest to the surface, (3,)
        cm, from FCL's distance of a capsule of radius ~0 around it; None when the segment reaches
        the surface (FCL gives no nearest points then) or has no length."""
        start, end = np.asarray(start, dtype=float), np.asarray(end, dtype=float)
        chord = end - start
        length = math.sqrt(float(chord.dot(chord)))  # np.linalg.norm's root of the dot, to the bit
        if length < 1e-9:
            return None
        # one capsule placed per query, as the tube's chords are (its length np.linalg.norm's, not place()'s sum)
        self._segment.set(tuple((chord / length).tolist()), length, 0.5 * (start + end), 1e-9)
        result = fcl.DistanceResult()
        if fcl.distance(self.object, self._segment.object, self._request, result) <= 0:
            return None
        return np.array(result.nearest_points[1], dtype=float)


@dataclass(frozen=True)
class ContactReport:
    """The arm against the object, per configuration.

    Attributes
    ----------
    penetration : (n,) float
        Depth of each section's tube into the object at its backbone samples,
        cm (<= 0: clear).
    clearance : float
        Smallest distance of the tube of the sections before the circle (1-2
        for the OctArm's Model 1) to the object at their samples, cm, the last
        arm width before the junction left out (it meets the circle there);
        negative when they press into it; NaN when no section precedes the circle.
    contact_length : float
        Backbone length whose tube surface is within ``delta`` of the
        object's surface (pressing or almost touching), cm.
    accepted : bool
        No section deeper than ``delta``.
    contact_points : (k, 3) float
        The object's surface points nearest to the backbone samples in contact, cm.
    contact_normals : (k, 3) float
        Unit outward normals of the object there (towards the arm's axis).
    sunk : int or None
        The section (0-based) found sinking deeper than delta, the on-circle
        ones checked first; None when accepted.
    distance : (n, per_section + 1) float or None
        The exact distances of the backbone samples (:func:`kinematics.backbone_points`)
        to the object's surface, cm (NaN where not measured); None when not kept.
    partial : bool
        Measured only where bounds left the verdict or the contact open
        (:func:`check_contact` with ``floor``): ``penetration`` and ``clearance``
        are then not known (NaN), and :func:`completed` gives the full report.
    nearest : (n, per_section + 1, 3) float or None
        A partial report's nearest surface points of the measured samples (NaN elsewhere).
    """

    penetration: np.ndarray
    clearance: float
    contact_length: float
    accepted: bool
    contact_points: np.ndarray
    contact_normals: np.ndarray
    sunk: int | None = None
    distance: np.ndarray | None = None
    partial: bool = False
    nearest: np.ndarray | None = None


def sagitta(config: np.ndarray, per_section: int = SAMPLES_PER_SECTION) -> np.ndarray:
    """How far each section's chords (``per_section`` of them) cut inside its
    arc, cm: (..., n) float for configurations (..., n, 3)."""
    return (config[..., 1] / per_section) ** 2 * np.abs(config[..., 0]) / 8


def shrunk_radii(config: np.ndarray, width: float, delta: float, per_section: int = SAMPLES_PER_SECTION) -> np.ndarray:
    """The exact check's tube radii, cm: (..., n) float for configurations (..., n, 3) of an arm
    ``width`` cm wide with compliance ``delta`` cm, its chords ``per_section`` a section
    (:func:`check_contact`: the radius less delta and the chords' sagitta).  The k-d screen and
    the certificates prove rejections against these same radii."""
    return width / 2 - delta - sagitta(config, per_section)


@lru_cache(maxsize=None)
def section_order(n: int, first_on_circle: int) -> tuple[int, ...]:
    """The order in which the exact check tests an arm's ``n`` sections: the on-circle ones
    first (:func:`_tubes`), then those before the circle; it reports the first that touches."""
    return tuple(range(first_on_circle, n)) + tuple(range(first_on_circle))


def _tubes(
    model: ObjectModel,
    backbone: np.ndarray,
    shrunk: np.ndarray,
    first_on_circle: int,
    complete: bool,
    estimate: np.ndarray | None = None,
    floor: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray, int | None]:
    """Exact sample distances and the first section whose shrunk tube
    touches the object, section by section: the on-circle ones first (a wrap
    that presses exactly delta into the object is decided there, and a cut
    whose circle the object bulges over fails every member there), stopping
    at the first that touches unless ``complete``; with ``floor`` (lower
    bounds on the distances, (n, m), cm) only the samples it leaves open are
    measured (:meth:`ObjectModel.bounded_touch`).

    Returns
    -------
    distance : (n, m) float
        cm; NaN where not measured.
    nearest : (n, m, 3) float
    sunk : int or None
        The first touching section found (0-based), None if none touches.
    """
    n, m = backbone.shape[:2]
    distance, nearest = np.full((n, m), np.nan), np.full((n, m, 3), np.nan)
    sunk = None
    for i in section_order(n, first_on_circle):
        if complete:
            distance[i], nearest[i] = model.distances(backbone[i])
            touches = model.tube_touches(backbone[i], distance[i], shrunk[i])
        elif floor is not None:
            touches = model.bounded_touch(backbone[i], shrunk[i], floor[i], distance[i], nearest[i])
        else:
            guess = None if estimate is None else estimate[i]
            distance[i], nearest[i], touches = model.first_touch(backbone[i], shrunk[i], guess)
        if touches and sunk is None:
            sunk = i
        if sunk is not None and not complete:
            break
    return distance, nearest, sunk


def check_contact(
    model: ObjectModel,
    config: np.ndarray,
    width: float,
    delta: float,
    first_on_circle: int,
    per_section: int = SAMPLES_PER_SECTION,
    complete: bool = True,
    backbone: np.ndarray | None = None,
    estimate: np.ndarray | None = None,
    floor: np.ndarray | None = None,
) -> ContactReport:
    """Penetration filter and contact figures for one configuration.

    Parameters
    ----------
    config : (n, 3) float
    width, delta : float
        The arm's diameter and compliance, cm.
    first_on_circle : int
        Index of the first section on the object circle (sections before it
        give the clearance).
    complete : bool
        False: stop at the first sample that proves the configuration sinks
        deeper than delta (the search's fast rejection); the report's
        figures are then NaN where not measured.
    backbone : (n, per_section + 1, 3) float, optional
        The configuration's :func:`kinematics.backbone_points`, when the
        caller has them (computed for many configurations at once).
    estimate : (n, per_section + 1) float, optional
        Estimated distances of the backbone samples (cm), when the caller
        has them: they only order the fast rejection's queries.
    floor : (n, per_section + 1) float, optional
        Lower bounds on the samples' distances (cm,
        :meth:`ObjectModel.distance_floor`), with ``complete`` False: only
        the samples they leave open are measured, for the verdict and for the
        contact (the samples that may lie within delta of the tube's surface).
        The report's verdict, sunk section, contact length, points and normals
        are then exact and the rest NaN where not measured (``partial``);
        :func:`completed` measures the rest.
    """
    backbone = backbone_points(config, per_section) if backbone is None else backbone  # (n, m, 3)
    radius = width / 2
    # One shrunk tube per section decides acceptance.
    shrunk = shrunk_radii(config, width, delta, per_section)
    floor = None if complete else floor
    distance, nearest, sunk = _tubes(model, backbone, shrunk, first_on_circle, complete, estimate, floor)
    if floor is not None and sunk is None:  # the samples that may be in contact, measured
        band = np.isnan(distance) & (floor <= radius + delta)
        if np.any(band):
            distance[band], nearest[band] = model.distances(backbone[band])
    return _report(
        config, backbone, distance, nearest, sunk, width, delta, first_on_circle, complete, floor is not None
    )


def completed(model: ObjectModel, report: ContactReport, backbone: np.ndarray, config: np.ndarray, width: float,
              delta: float, first_on_circle: int) -> ContactReport:  # fmt: skip
    """An accepted ``partial`` report (:func:`check_contact` with a floor) with every sample
    measured: the report the check without bounds gives (the same distances, at the same
    ``backbone`` points (n, m, 3)); any other report as it is."""
    if not report.partial or not report.accepted:
        return report
    distance, nearest = report.distance.copy(), report.nearest.copy()
    missing = np.isnan(distance)
    if np.any(missing):
        distance[missing], nearest[missing] = model.distances(backbone[missing])
    return _report(config, backbone, distance, nearest, None, width, delta, first_on_circle, False, False)


def _report(
    config: np.ndarray,
    backbone: np.ndarray,
    distance: np.ndarray,
    nearest: np.ndarray,
    sunk: int | None,
    width: float,
    delta: float,
    first_on_circle: int,
    complete: bool,
    partial: bool,
) -> ContactReport:
    """The :class:`ContactReport` of measured samples (see :func:`check_contact`)."""
    per_section = backbone.shape[1] - 1
    radius = width / 2
    deep = sunk is not None
    with np.errstate(invalid="ignore"):
        penetration = radius - np.min(distance, axis=1)
    if deep and not complete:
        empty = np.zeros((0, 3))
        return ContactReport(penetration, float("nan"), float("nan"), False, empty, empty, sunk)
    # Clearance of the sections before the circle, leaving out the last
    # arm width of the one that ends on it (it meets the circle there).
    before = [distance[i] for i in range(first_on_circle)]
    if before:
        keep = int(np.floor(per_section * max(0.0, 1 - width / config[first_on_circle - 1, 1])))
        before[-1] = before[-1][: keep + 1]
    clearance = min((float(np.min(d)) - radius for d in before if len(d) > 1), default=float("nan"))
    with np.errstate(invalid="ignore"):
        near = np.abs(radius - distance) <= delta  # tube surface within delta of the object's
    steps = np.linalg.norm(np.diff(backbone, axis=1), axis=-1)
    contact = float(np.sum(steps * (near[:, 1:] | near[:, :-1])))
    points = backbone.reshape(-1, 3)[near.reshape(-1)]
    surface = nearest.reshape(-1, 3)[near.reshape(-1)]
    normals = points - surface
    normals /= np.maximum(np.linalg.norm(normals, axis=-1, keepdims=True), 1e-12)
    return ContactReport(
        penetration, clearance, contact, not deep, surface, normals, sunk, distance, partial,
        nearest if partial else None,
    )  # fmt: skip
