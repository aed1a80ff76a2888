"""Candidate object circles from cross-sections (the paper's Section III).

Planes through the object's grasp point, with normals spread evenly over a
hemisphere of the object's frame, cut the mesh; each cut's vertices get their
minimum bounding circle, exact and verified (:mod:`mincircle`: trimesh's
``minimum_nsphere`` is not always minimal, trimesh issue #358, and GEOS's
circle leaves points outside on some cuts), grown by ``w/2 - delta`` into
the object circle; the paper's size conditions (1)-(3) with the wrap
coefficient ``a`` say which grasping models it suits.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import trimesh

from .circle import ObjectCircle, suitable_models
from .mincircle import minimum_enclosing_circle
from .objects import GraspObject
from .robot import Robot


def hemisphere_normals(count: int) -> np.ndarray:
    """Unit normals spread evenly over the upper hemisphere (z >= 0).

    A Fibonacci spiral with equal-area steps in z, starting at the pole
    (so that the object's own z axis is always among them).

    Returns
    -------
    (count, 3) float
    """
    i = np.arange(count)
    z = 1.0 - i / count
    rho = np.sqrt(np.clip(1.0 - z * z, 0.0, None))
    theta = i * math.pi * (3.0 - math.sqrt(5.0))
    return np.stack([rho * np.cos(theta), rho * np.sin(theta), z], axis=-1)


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
    """

    plane_normal: np.ndarray
    bounding_radius: float
    circle: ObjectCircle
    models: tuple[int, ...]


@dataclass
class CutReport:
    """Counts of a scan over planes."""

    planes: int = 0
    empty: int = 0
    out_of_reach: int = 0
    unsuitable: int = 0
    suitable: dict[int, int] = field(default_factory=dict)


def bounding_circle_of_cut(
    mesh: trimesh.Trimesh, point: np.ndarray, normal: np.ndarray
) -> tuple[np.ndarray, float] | None:
    """Minimum bounding circle of a plane's cut through a mesh.

    Parameters
    ----------
    point, normal : (3,) float
        The plane.

    Returns
    -------
    (centre (3,), radius) in cm, or None when the plane misses the mesh.
    """
    segments = trimesh.intersections.mesh_plane(mesh, plane_normal=normal, plane_origin=point)
    if len(segments) == 0:
        return None
    circle = ObjectCircle(point, normal, 1.0)
    u, v = circle.basis()
    rel = segments.reshape(-1, 3) - point
    flat = np.stack([rel @ u, rel @ v], axis=-1)
    # Welzl's exact circle, verified; GEOS is skipped: on cuts it is sometimes
    # wrong and, with thousands of hull points, 50 times slower (mincircle).
    found = minimum_enclosing_circle(flat, use_geos=False)
    return point + found.centre[0] * u + found.centre[1] * v, found.radius


def candidate_circles(
    obj: GraspObject, robot: Robot, planes: int = 256, wrap: float = 1.0
) -> tuple[list[Candidate], CutReport]:
    """Object circles of ``planes`` cuts through the object's grasp point.

    Circles whose centre lies farther from the base than the arm's total
    length plus their radius are skipped as out of reach.
    """
    report = CutReport(planes=planes)
    grow = robot.width / 2 - robot.delta
    out = []
    for normal in hemisphere_normals(planes) @ obj.rotation.T:
        cut = bounding_circle_of_cut(obj.mesh, obj.point, normal)
        if cut is None:
            report.empty += 1
            continue
        centre, radius = cut
        circle = ObjectCircle(centre, normal, radius + grow)
        if np.linalg.norm(centre) > robot.reach + circle.radius:
            report.out_of_reach += 1
            continue
        models = tuple(suitable_models(circle.radius, robot, wrap))
        if not models:
            report.unsuitable += 1
            continue
        for m in models:
            report.suitable[m] = report.suitable.get(m, 0) + 1
        out.append(Candidate(normal, radius, circle, models))
    return out, report
