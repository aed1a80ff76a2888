"""Friction cones and the primitive wrenches of a contact set.

The arm pushes on the object at contact points, along the object's inward
normal, with Coulomb friction: each contact's cone is discretised as a
pyramid of :data:`EDGES` unit-normal-force edges (GraspIt!'s point contact,
``src/contact/pointContact.cpp`` ``setUpFrictionEdges``), its first edge
along the contact sequence (so that the metrics turn with the object), and
each edge gives a wrench ``[f, (r x f) / L]`` about the centre of mass with
the characteristic length L of :func:`characteristic_length` (GraspIt's
``maxRadius``, ``src/body.cpp``).  The hull and the linear program over
these wrenches are :mod:`wrenchspace`; the figures of a grasp :mod:`quality`.
"""

from __future__ import annotations

import math

import numpy as np

EDGES = 8
"""Friction-pyramid edges per contact (GraspIt's point contact)."""

_UNIT_TOL = 1e-6  # normals must be unit to this, or the caller passed something else
_PARALLEL_SIN = 1e-6  # a sequence direction this close to the normal gives no tangent


def as_points(name: str, value, rows: int | None = None) -> np.ndarray:
    array = np.asarray(value, dtype=float)
    if array.ndim != 2 or array.shape[1] != 3:
        raise ValueError(f"{name} must be an (M, 3) array, got shape {array.shape}")
    if rows is not None and array.shape[0] != rows:
        raise ValueError(f"{name} must have one row per contact ({rows}), got {array.shape[0]}")
    if not np.all(np.isfinite(array)):
        raise ValueError(f"{name} must be finite")
    return array


def as_vector(name: str, value) -> np.ndarray:
    array = np.asarray(value, dtype=float).reshape(-1)
    if array.shape != (3,):
        raise ValueError(f"{name} must be a 3-vector, got {np.shape(value)}")
    if not np.all(np.isfinite(array)):
        raise ValueError(f"{name} must be finite")
    return array


def as_unit_normals(normals, rows: int | None = None) -> np.ndarray:
    array = as_points("normals", normals, rows)
    norms = np.linalg.norm(array, axis=1)
    if array.size and np.max(np.abs(norms - 1.0)) > _UNIT_TOL:
        raise ValueError(f"normals must be unit vectors, got lengths from {norms.min():.6g} to {norms.max():.6g}")
    # Exactly unit, so that every primitive's normal force is exactly 1.
    return array / norms[:, None] if array.size else array


def as_friction(mu) -> float:
    value = float(mu)
    if not (math.isfinite(value) and value >= 0):
        raise ValueError(f"friction coefficient mu must be a finite number >= 0, got {mu}")
    return value


def as_edges(edges) -> int:
    if isinstance(edges, bool) or int(edges) != edges or edges < 3:
        raise ValueError(f"edges must be an integer >= 3 (a pyramid round the normal), got {edges}")
    return int(edges)


def _helper_tangents(normals: np.ndarray) -> np.ndarray:
    """A unit tangent per normal from the world axis least aligned with it.

    Fixed to the world frame, so metrics built on it turn with the pyramid
    when the object turns; only used where nothing better is known.
    """
    axes = np.eye(3)[np.argmin(np.abs(normals), axis=1)]
    tangents = np.cross(normals, axes)
    return tangents / np.linalg.norm(tangents, axis=1, keepdims=True)


def _in_tangent_plane(tangents: np.ndarray, normals: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Tangents projected off the normals and normalised; and which are usable
    (not within ``_PARALLEL_SIN`` of the normal, nor zero)."""
    raw = np.linalg.norm(tangents, axis=1)
    projected = tangents - np.sum(tangents * normals, axis=1, keepdims=True) * normals
    length = np.linalg.norm(projected, axis=1)
    usable = length > _PARALLEL_SIN * raw
    unit = np.where(usable[:, None], projected / np.where(usable, length, 1.0)[:, None], 0.0)
    return unit, usable


def tangents_from_points(points, normals) -> np.ndarray:
    """First friction-edge directions along a contact sequence.

    The direction the sequence runs in at each contact (central differences,
    one-sided at the ends), projected into the contact's tangent plane: along
    a wrapped arm, the backbone's direction.  Where it is undefined (a single
    contact, coincident neighbours, a step along the normal) the world axis
    least aligned with the normal gives it.

    Parameters
    ----------
    points : (M, 3) float
        Contact points, cm, in sequence order (along the arm).
    normals : (M, 3) float
        Outward unit normals of the object there.

    Returns
    -------
    (M, 3) float
        Unit tangents, orthogonal to the normals.
    """
    points = as_points("points", points)
    normals = as_unit_normals(normals, len(points))
    if len(points) == 0:
        return np.zeros((0, 3))
    steps = np.zeros_like(points)
    if len(points) > 1:
        steps[1:-1] = points[2:] - points[:-2]
        steps[0] = points[1] - points[0]
        steps[-1] = points[-1] - points[-2]
    tangents, usable = _in_tangent_plane(steps, normals)
    tangents[~usable] = _helper_tangents(normals[~usable])
    return tangents


def friction_edges(normals, mu: float, edges: int = EDGES, tangents=None) -> np.ndarray:
    """Friction cones as pyramids of contact forces of unit normal force.

    Parameters
    ----------
    normals : (M, 3) float
        Outward unit normals of the object at the contacts.
    mu : float
        Coulomb friction coefficient, >= 0.
    edges : int
        Edges per pyramid, >= 3 (GraspIt: 8).
    tangents : (M, 3) float, optional
        Direction of each pyramid's first edge (projected into the tangent
        plane).  Default: the world axis least aligned with the normal, which
        does not turn with the object; `primitive_wrenches` defaults to the
        contact sequence's direction instead.

    Returns
    -------
    (M, edges, 3) float
        Force ``-n + mu (cos a t1 + sin a t2)``, ``a = 2 pi k / edges``: the
        force the arm applies to the object, normal component 1 (into the
        object), tangential ``mu``.
    """
    normals = as_unit_normals(normals)
    mu = as_friction(mu)
    edges = as_edges(edges)
    if tangents is None:
        t1 = _helper_tangents(normals) if len(normals) else np.zeros((0, 3))
    else:
        t1, usable = _in_tangent_plane(as_points("tangents", tangents, len(normals)), normals)
        if not np.all(usable):
            raise ValueError(f"tangents must not be zero or parallel to the normal (contact {np.argmin(usable)})")
    t2 = np.cross(normals, t1)
    angles = 2.0 * np.pi * np.arange(edges) / edges
    tangential = np.cos(angles)[None, :, None] * t1[:, None, :] + np.sin(angles)[None, :, None] * t2[:, None, :]
    return -normals[:, None, :] + mu * tangential


def characteristic_length(vertices, centre) -> float:
    """GraspIt's torque scale: the largest distance from the centre of mass
    to the object's vertices.

    Parameters
    ----------
    vertices : (N, 3) float
        Object vertices, cm (or contact points, for a lower bound).
    centre : (3,) float
        Centre of mass, cm.

    Returns
    -------
    float
        cm, > 0.
    """
    vertices = as_points("vertices", vertices)
    centre = as_vector("centre", centre)
    if len(vertices) == 0:
        raise ValueError("characteristic_length needs at least one vertex")
    length = float(np.max(np.linalg.norm(vertices - centre, axis=1)))
    if not length > 0:
        raise ValueError("characteristic_length: every vertex is at the centre of mass")
    return length


def primitive_wrenches(
    points, normals, centre, mu: float, length: float, edges: int = EDGES, tangents=None
) -> np.ndarray:
    """The wrenches of the friction pyramids' edges on the object.

    Parameters
    ----------
    points : (M, 3) float
        Contact points on the object's surface, cm, in sequence order.
    normals : (M, 3) float
        Outward unit normals there.
    centre : (3,) float
        Centre of mass, cm: the torques' reference point.
    mu : float
        Friction coefficient, >= 0.
    length : float
        Characteristic length, cm, > 0 (`characteristic_length`).
    edges : int
        Edges per pyramid.
    tangents : (M, 3) float, optional
        First edge directions; default `tangents_from_points`.

    Returns
    -------
    (M, edges, 6) float
        ``[force, torque / length]`` per edge, dimensionless: force of unit
        normal component, torque ``(p - centre) x force`` about the centre of
        mass divided by ``length``.  ``reshape(-1, 6)`` gives the L1 GWS's
        points.
    """
    points = as_points("points", points)
    normals = as_unit_normals(normals, len(points))
    centre = as_vector("centre", centre)
    scale = float(length)
    if not (math.isfinite(scale) and scale > 0):
        raise ValueError(f"characteristic length must be a positive number (cm), got {length}")
    if tangents is None:
        tangents = tangents_from_points(points, normals)
    forces = friction_edges(normals, mu, edges, tangents)
    torques = np.cross((points - centre)[:, None, :], forces) / scale
    return np.concatenate([forces, torques], axis=2)
