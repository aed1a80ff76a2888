"""Cutting-plane normals that fit the object.

The planes pass through the object's grasp point.  Their normals are spread
evenly over a hemisphere of the object's own frame (a Fibonacci spiral from
its z axis), and always include the normals to the object's principal axes
of inertia: a disc or a bottle posed at a tilt is then cut perpendicular to
its axis, its natural cross-section, whatever the spiral's spacing (about 9
degrees at 256 planes).  :func:`plane_fit` scores how well a cut's bounding
circle hugs the cut, the measure the continuous refinement around the best
circles (:mod:`screening`) maximises.
"""

from __future__ import annotations

import math

import numpy as np
import trimesh

from .hull_area import convex_hull_area

#: Normals closer than this (rad) to one already in the set are dropped.
SAME_NORMAL_RAD = 1e-6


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


def principal_axes(mesh: trimesh.Trimesh, point: np.ndarray) -> np.ndarray:
    """The object's principal axes of inertia about ``point``, as rows.

    A watertight mesh's solid inertia about its centre of mass (trimesh);
    otherwise the second moment of its surface about ``point`` (area-weighted
    face centroids), which has the same axes for the symmetric shapes that
    matter here (discs, bottles, boxes).

    Returns
    -------
    (3, 3) float
        Unit axes, each with its largest component positive (a stable sign).
    """
    if mesh.is_watertight and mesh.is_volume:
        axes = np.asarray(mesh.principal_inertia_vectors, dtype=float)
    else:
        rel = mesh.triangles_center - point
        second = (rel * mesh.area_faces[:, None]).T @ rel
        axes = np.linalg.eigh(second)[1].T
    signs = np.sign(axes[np.arange(3), np.argmax(np.abs(axes), axis=1)])
    return axes * signs[:, None]


def plane_normals(mesh: trimesh.Trimesh, point: np.ndarray, rotation: np.ndarray, count: int) -> np.ndarray:
    """The cutting planes' unit normals in the base frame: the object's three
    principal axes first, then ``count`` spiral normals of the object's frame
    (``rotation``: object to base) that are not one of them.

    Returns
    -------
    (m, 3) float
        ``count <= m <= count + 3`` unit normals, each in its own line (a
        normal and its negative are one plane).
    """
    axes = principal_axes(mesh, point)
    spiral = hemisphere_normals(count) @ rotation.T
    spiral /= np.linalg.norm(spiral, axis=1, keepdims=True)
    # The spiral's own normals are distinct; drop those that repeat a principal axis.
    repeats = np.any(np.abs(spiral @ axes.T) >= math.cos(SAME_NORMAL_RAD), axis=1)
    return np.concatenate([axes, spiral[~repeats]])


def plane_fit(points: np.ndarray, radius: float) -> float:
    """How well a cut fills its bounding circle: the area of the cut points'
    convex hull over the circle's area, in [0, 1] (1: the cut is the circle,
    as a disc's or a bottle's natural cross-section; near 0: a thin strip,
    whose circle would wrap the arm around air).

    Parameters
    ----------
    points : (N, 2) float
        The cut's points in its plane, cm.
    radius : float
        Its bounding circle's radius, cm.
    """
    if len(points) < 3 or radius <= 0:
        return 0.0
    return float(min(1.0, convex_hull_area(points) / (math.pi * radius * radius)))
