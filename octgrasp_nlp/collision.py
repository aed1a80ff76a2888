"""The arm against the object: penetration, clearance, contact (FCL).

The arm's body is a tube of radius ``w/2`` around its backbone, modelled as
a chain of capsules between backbone samples; a chord cuts inside its arc by
the sagitta ``L^2 |kappa| / 8`` (0.016 cm for 32 steps of 53.5 cm at
0.0444 1/cm), which is taken off the capsule radius so that a tube pressing
exactly delta into the object is not rejected for the chords' sake.  The
object is an FCL BVH of its mesh.

A grasp is rejected when some section sinks into the object deeper than
``delta`` (the tight wrap may press by delta, no more; paper Section VI).
That test is one FCL collision query with capsules shrunk to ``w/2 -
delta``: they touch the object exactly when the full tube sinks deeper than
delta.  FCL's distance query is only used where it is reliable: between
separated shapes (in collision FCL returns -1 for a BVH, not a depth).  The
depth itself, when needed, comes from signed distances of the backbone
samples to the mesh (trimesh: exact for a watertight mesh).
"""

from __future__ import annotations

from dataclasses import dataclass

import fcl
import numpy as np
import trimesh

from .kinematics import backbone_points

SAMPLES_PER_SECTION = 32


def _rotation_to(direction: np.ndarray) -> np.ndarray:
    """A rotation taking z onto ``direction`` (unit)."""
    z = np.array([0.0, 0.0, 1.0])
    v = np.cross(z, direction)
    c = float(z @ direction)
    if np.linalg.norm(v) < 1e-12:
        return np.eye(3) if c > 0 else np.diag([1.0, -1.0, -1.0])
    vx = np.array([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]])
    return np.eye(3) + vx + vx @ vx / (1.0 + c)


class ObjectModel:
    """A mesh ready for repeated queries: FCL BVH plus trimesh proximity.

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

    def capsules(self, points: np.ndarray, radius: float) -> list[fcl.CollisionObject]:
        """FCL capsules between consecutive points ((m, 3), cm)."""
        out = []
        for a, b in zip(points[:-1], points[1:]):
            length = float(np.linalg.norm(b - a))
            if length < 1e-9:
                continue
            out.append(
                fcl.CollisionObject(
                    fcl.Capsule(radius, length), fcl.Transform(_rotation_to((b - a) / length), 0.5 * (a + b))
                )
            )
        return out

    def collides(self, points: np.ndarray, radius: float) -> bool:
        """Whether a tube of ``radius`` around the polyline touches the object."""
        request = fcl.CollisionRequest()
        for capsule in self.capsules(points, radius):
            if fcl.collide(self.object, capsule, request, fcl.CollisionResult()):
                return True
        return False

    def distance(self, points: np.ndarray, radius: float) -> float:
        """Smallest distance (cm) from a tube around the polyline to the
        object; negative (a depth from signed distances) when they overlap."""
        request = fcl.DistanceRequest()
        best = np.inf
        for capsule in self.capsules(points, radius):
            d = fcl.distance(self.object, capsule, request, fcl.DistanceResult())
            if d < 0:
                return -self.depth(points, radius)
            best = min(best, d)
        return float(best)

    def signed_distance(self, points: np.ndarray) -> np.ndarray:
        """Signed distance of points to the surface, cm, positive inside
        (trimesh's convention)."""
        return trimesh.proximity.signed_distance(self.mesh, np.asarray(points, dtype=float))

    def depth(self, points: np.ndarray, radius: float) -> float:
        """How deep a tube of ``radius`` around the points sinks into the
        object: ``max(radius + signed distance)`` over the points, cm (<= 0:
        clear)."""
        return float(np.max(radius + self.signed_distance(points)))


@dataclass(frozen=True)
class ContactReport:
    """The arm against the object, per configuration.

    Attributes
    ----------
    penetration : (n,) float
        Depth of each section's tube into the object, cm (<= 0: clear).
    clearance : float
        Smallest distance of the tube of the sections before the circle (1-2
        for the OctArm's Model 1) to the object, cm, the last arm width
        before the junction left out (it meets the circle there); negative
        when they press into it.
    contact_length : float
        Backbone length whose tube surface is within ``delta`` of the
        object's surface (pressing or almost touching), cm.
    accepted : bool
        No section deeper than ``delta``.
    """

    penetration: np.ndarray
    clearance: float
    contact_length: float
    accepted: bool


def check_contact(
    model: ObjectModel,
    config: np.ndarray,
    width: float,
    delta: float,
    first_on_circle: int,
    per_section: int = SAMPLES_PER_SECTION,
) -> ContactReport:
    """Penetration filter and contact figures for one configuration.

    Parameters
    ----------
    config : (n, 3) float
    first_on_circle : int
        Index of the first section on the object circle (sections before it
        give the clearance).
    """
    backbone = backbone_points(config, per_section)
    radius = width / 2
    # One FCL query per section with the shrunken tube decides acceptance.
    sagitta = (config[:, 1] / per_section) ** 2 * np.abs(config[:, 0]) / 8
    deep = [model.collides(section, radius - delta - sag) for section, sag in zip(backbone, sagitta)]
    signed = model.signed_distance(backbone.reshape(-1, 3)).reshape(backbone.shape[:2])
    penetration = np.max(radius + signed, axis=1)
    # Clearance of the sections before the circle, leaving out the last
    # arm width of the one that ends on it (it meets the circle there).
    before = [backbone[i] for i in range(first_on_circle)]
    if before:
        keep = int(np.floor(per_section * max(0.0, 1 - width / config[first_on_circle - 1, 1])))
        before[-1] = before[-1][: keep + 1]
    clearance = min((model.distance(section, radius) for section in before if len(section) > 1), default=float("nan"))
    # contact: tube surface within delta of the object's surface
    near = np.abs(radius + signed) <= delta
    steps = np.linalg.norm(np.diff(backbone, axis=1), axis=-1)
    contact = float(np.sum(steps * (near[:, 1:] | near[:, :-1])))
    return ContactReport(penetration, float(clearance), contact, not any(deep))
