"""Candidate object circles from cross-sections (the paper's Section III).

Planes through the object's grasp point (:mod:`planes`) cut the mesh; each
cut's points get their minimum bounding circle, exact and verified
(:mod:`mincircle`: trimesh's ``minimum_nsphere`` is not always minimal,
trimesh issue #358, and GEOS's circle leaves points outside on some cuts),
grown by ``w/2 - delta`` into the object circle; the size conditions with
the wrap coefficient ``a`` (:func:`circle.suitable_models`) say which
grasping models it suits.

A cut's points are where the mesh's edges cross the plane (and its vertices
on the plane): every plane's crossings come from one vectorised pass over
the edges, a few milliseconds for hundreds of planes, with no duplicates
(a face-by-face cut lists every point twice).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Iterator

import numpy as np
import trimesh

from ..core.circle import ObjectCircle, plane_basis, suitable_models
from ..core.options import GraspOptions
from ..core.robot import Robot
from ..runtime.deadline import NEVER, Deadline
from ..runtime.progress import Track, untracked
from .loading import GraspObject
from .mincircle import minimum_enclosing_circle
from .planes import plane_fit, plane_normals

#: Largest (edges x planes) block of signed distances evaluated at once
#: (floats): bounds the memory of a cut through a large mesh (~100 MB).
CUT_BLOCK = 4_000_000


@dataclass(frozen=True)
class Candidate:
    """One cutting plane's object circle.

    Attributes
    ----------
    plane_normal : (3,) float
        Base frame.
    bounding_radius : float
        Radius of the cut's minimum bounding circle, cm.
    circle : ObjectCircle
        Grown by ``w/2 - delta``.
    models : tuple of int
        Models whose size condition holds.
    fit : float
        :func:`planes.plane_fit`: the cut's hull area over its circle's, in [0, 1].
    plane : int
        Index of the plane in the scan (principal axes first; refined planes
        continue the numbering).
    certified : bool
        Whether ``bounding_radius`` is proved minimal
        (:attr:`mincircle.EnclosingCircle.certified`); an uncertified circle
        still contains the cut, and is searched as it is.
    """

    plane_normal: np.ndarray
    bounding_radius: float
    circle: ObjectCircle
    models: tuple[int, ...]
    fit: float = 0.0
    plane: int = 0
    certified: bool = True


@dataclass
class CutReport:
    """Counts of a scan over planes.

    Attributes
    ----------
    planes : int
        Planes cut.
    empty, out_of_reach, unsuitable : int
        Planes skipped for each reason.
    suitable : dict
        Model number to the count of circles that suit it.
    radius_range : (float, float) or None
        Smallest and largest bounding radius of the non-empty cuts, cm.
    distance_range : (float, float) or None
        Smallest and largest distance of their circles' centres from the
        arm's base, cm.
    uncertified : int
        Non-empty cuts whose bounding circle could not be proved minimal
        (:func:`mincircle.minimum_enclosing_circle` logs each; the circle
        still contains the cut and is used as it is).
    """

    planes: int = 0
    empty: int = 0
    out_of_reach: int = 0
    unsuitable: int = 0
    suitable: dict[int, int] = field(default_factory=dict)
    radius_range: tuple[float, float] | None = None
    distance_range: tuple[float, float] | None = None
    uncertified: int = 0


def unique_edges(faces: np.ndarray, vertices: int) -> np.ndarray:
    """The mesh's edges, each once, as (E, 2) int (lower vertex first).

    Computed here rather than read from trimesh's cached ``edges_unique``,
    which would keep four edge arrays (about 300 MB for 2 million faces)
    alive for as long as the mesh."""
    faces = np.asarray(faces, dtype=np.int64)
    pairs = np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]])
    lo, hi = pairs.min(axis=1), pairs.max(axis=1)
    keys = np.unique(lo * vertices + hi)  # one integer per edge: a 1-D unique, fast
    return np.stack([keys // vertices, keys % vertices], axis=-1)


class PlaneCuts:
    """A mesh's crossings with planes through one point, its edges found once (a plane
    refined by tilting is cut dozens of times; finding the edges cost more than a cut).

    Parameters
    ----------
    mesh : trimesh.Trimesh
    point : (3,) float
    """

    def __init__(self, mesh: trimesh.Trimesh, point: np.ndarray) -> None:
        self.rel = np.asarray(mesh.vertices, dtype=float) - point
        self.edges = unique_edges(mesh.faces, len(self.rel))
        # The same for every plane: each edge's ends and its direction (b - a,
        # elementwise, so its selected rows equal b[cross] - a[cross] to the bit).
        self._lo, self._hi = np.ascontiguousarray(self.edges[:, 0]), np.ascontiguousarray(self.edges[:, 1])
        self._start = self.rel[self._lo]
        self._step = self.rel[self._hi] - self._start

    def __call__(self, normals: np.ndarray) -> Iterator[np.ndarray]:
        """:func:`cut_points` of these planes."""
        rel, lo, hi, a, step = self.rel, self._lo, self._hi, self._start, self._step
        block = max(1, CUT_BLOCK // max(len(lo), 1))
        for start in range(0, len(normals), block):
            chunk = normals[start : start + block]
            # (P, V): signed distance of each vertex to each plane, a contiguous row per
            # plane (the product as (V, P), then transposed: the same sums, to the bit)
            height = np.ascontiguousarray((rel @ chunk.T).T)
            for p in range(len(chunk)):
                hp, hq = height[p][lo], height[p][hi]  # (E,): at each edge's two ends
                cross = np.flatnonzero((hp * hq) < 0)
                da = hp[cross]
                t = da / (da - hq[cross])
                points = a[cross] + t[:, None] * step[cross]
                on_plane = rel[height[p] == 0]
                yield np.concatenate([points, on_plane]) if len(on_plane) else points


def cut_points(mesh: trimesh.Trimesh, point: np.ndarray, normals: np.ndarray) -> Iterator[np.ndarray]:
    """Where each plane through ``point`` meets the mesh's edges, plane by
    plane (computed a block of planes at a time; :class:`PlaneCuts` for many calls).

    Parameters
    ----------
    mesh : trimesh.Trimesh
    point : (3,) float
    normals : (P, 3) float
        Unit plane normals.

    Yields
    ------
    (M_p, 3) float
        Each plane's crossing points relative to ``point``, cm (empty where it misses).
    """
    return PlaneCuts(mesh, point)(normals)


def circle_of_points(point: np.ndarray, normal: np.ndarray, rel: np.ndarray) -> tuple[np.ndarray, float, float, bool]:
    """The minimum bounding circle of a cut and how well the cut fills it.

    Parameters
    ----------
    point, normal : (3,) float
        The plane.
    rel : (M, 3) float
        The cut's points relative to ``point`` (M >= 1), cm.

    Returns
    -------
    centre : (3,) float, cm
    radius : float, cm
    fit : float
        :func:`planes.plane_fit`.
    certified : bool
        Whether the radius is proved minimal (else it is the smallest
        enclosing circle found, and the failure is logged).
    """
    u, v = plane_basis(normal)
    flat = np.stack([rel @ u, rel @ v], axis=-1)
    # Welzl's exact circle, verified; GEOS is skipped (but as the fallback of a
    # failed certificate): on cuts it is sometimes wrong and, with thousands
    # of hull points, 50 times slower (mincircle).
    found = minimum_enclosing_circle(flat, use_geos=False)
    centre = point + found.centre[0] * u + found.centre[1] * v
    return centre, found.radius, plane_fit(flat, found.radius), found.certified


def bounding_circle_of_cut(
    mesh: trimesh.Trimesh, point: np.ndarray, normal: np.ndarray
) -> tuple[np.ndarray, float] | None:
    """Minimum bounding circle of one plane's cut through a mesh.

    Returns
    -------
    (centre (3,), radius) in cm, or None when the plane misses the mesh.
    """
    normal = np.asarray(normal, dtype=float) / np.linalg.norm(normal)
    rel = next(cut_points(mesh, point, normal[None]))
    if len(rel) == 0:
        return None
    centre, radius, _, _ = circle_of_points(point, normal, rel)
    return centre, radius


def candidate_circles(
    obj: GraspObject,
    robot: Robot,
    planes: int = GraspOptions.planes,
    wrap: float = GraspOptions.wrap,
    rule: str = GraspOptions.wrap_rule,
    deadline: Deadline = NEVER,
    track: Track = untracked,
) -> tuple[list[Candidate], CutReport]:
    """Object circles of the cuts through the object's grasp point.

    The planes are :func:`planes.plane_normals` (the principal axes' and
    ``planes`` spiral normals).  Circles whose centre lies farther from the
    base than the arm's total length plus their radius are skipped as out of
    reach, those no model suits (:func:`circle.suitable_models`) as unsuitable.
    Once ``deadline.expired()`` the remaining planes are left uncut (``report.planes``
    counts those cut).  ``track`` counts the planes as a stage of a progress
    bar (:data:`progress.Track`).
    """
    normals = plane_normals(obj.mesh, obj.point, obj.rotation, planes)
    report = CutReport(planes=len(normals))
    grow = robot.width / 2 - robot.delta
    out, radii, distances = [], [], []
    cuts = track(zip(normals, cut_points(obj.mesh, obj.point, normals)), "cutting planes", len(normals), "plane")
    for index, (normal, rel) in enumerate(cuts):
        if deadline.expired():
            report.planes = index  # the planes cut before the time limit
            break
        if len(rel) == 0:
            report.empty += 1
            continue
        centre, radius, fit, certified = circle_of_points(obj.point, normal, rel)
        report.uncertified += not certified
        radii.append(radius)
        distances.append(float(np.linalg.norm(centre)))
        circle = ObjectCircle(centre, normal, radius + grow)
        if np.linalg.norm(centre) > robot.reach + circle.radius:
            report.out_of_reach += 1
            continue
        models = tuple(suitable_models(circle.radius, robot, wrap, rule))
        if not models:
            report.unsuitable += 1
            continue
        for m in models:
            report.suitable[m] = report.suitable.get(m, 0) + 1
        out.append(Candidate(normal, radius, circle, models, fit, index, certified))
    if radii:
        report.radius_range = (float(min(radii)), float(max(radii)))
        report.distance_range = (min(distances), max(distances))
    return out, report
