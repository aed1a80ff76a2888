"""The arm's tube against the obstacles of the world (FCL, a BVH per obstacle).

The rule (:mod:`world`): the arm's whole tube, radius ``w/2``, keeps at least the clearance
``c`` from every obstacle; no compliance delta is allowed into an obstacle.  A configuration is
checked as the chain of capsules between its backbone samples, each of radius
``w/2 + c + sagitta`` (the chord lies inside its arc by the sagitta, so the capsules cover the
true tube): a capsule that touches an obstacle's surface blocks it.  The arm's base is outside
every obstacle (:meth:`ObstacleModel.base_blocker` says when it is not) and the backbone is one
connected curve from it, so a tube that enters an obstacle crosses its surface there: surface
contact decides, as for the object.  An obstacle's axis-aligned box is the broad phase: the
capsules farther from it than their radius and half length are never queried.

A sampled point (the object circle's, for the screen) is blocked when it lies inside an obstacle
(:meth:`trimesh.Trimesh.contains`) or nearer its surface than the tube's radius (FCL distance).
"""

from __future__ import annotations

import math
from typing import Sequence

import fcl
import numpy as np
import trimesh

from .collision import sagitta, tube_capsules
from .world import Obstacle


def box_distance(points: np.ndarray, bounds: np.ndarray) -> np.ndarray:
    """Distance of points ((..., 3), cm) to an axis-aligned box ((2, 3):
    lower and upper corners), 0 inside: a lower bound of their distance to
    whatever the box holds."""
    outside = np.maximum(bounds[0] - points, 0.0) + np.maximum(points - bounds[1], 0.0)
    return np.linalg.norm(outside, axis=-1)


def bvh(mesh: object) -> fcl.CollisionObject:
    """An FCL collision object of a mesh's triangles (cm), at the identity."""
    model = fcl.BVHModel()
    vertices, faces = np.asarray(mesh.vertices, dtype=float), np.asarray(mesh.faces, dtype=np.int32)
    model.beginModel(len(vertices), len(faces))
    model.addSubModel(vertices, faces)
    model.endModel()
    return fcl.CollisionObject(model, fcl.Transform())


class ObstacleModel:
    """Obstacles ready for repeated tube queries.

    Parameters
    ----------
    obstacles : sequence of Obstacle
        cm, base frame.
    clearance : float
        cm kept from every obstacle besides the tube's radius.
    """

    def __init__(self, obstacles: Sequence[Obstacle], clearance: float = 0.0) -> None:
        self.obstacles = tuple(obstacles)
        self.names = [o.name for o in self.obstacles]
        self.support_names = {o.name for o in self.obstacles if o.support}  # said as "the support"
        self.clearance = float(clearance)
        self._objects = [bvh(o.mesh) for o in self.obstacles]
        self.bounds = np.array([o.mesh.bounds for o in self.obstacles]).reshape(-1, 2, 3)
        self._probe = fcl.CollisionObject(fcl.Sphere(1e-9), fcl.Transform())

    def __bool__(self) -> bool:
        return bool(self.obstacles)

    def radius(self, width: float) -> float:
        """The tube's radius with the clearance, cm."""
        return width / 2 + self.clearance

    def blocker(self, backbone: np.ndarray, config: np.ndarray, width: float) -> tuple[int, int] | None:
        """The first obstacle the configuration's tube comes within the clearance of, and the
        section (both indices, 0-based), else None.

        Parameters
        ----------
        backbone : (n, m, 3) float
            Its backbone samples per section, cm.
        config : (n, 3) float
        width : float
            The arm's diameter, cm.
        """
        radii = self.radius(width) + sagitta(config, backbone.shape[1] - 1)  # (n,): capsules covering the arcs
        starts, ends = backbone[:, :-1], backbone[:, 1:]  # (n, m - 1, 3)
        reach = radii[:, None] + np.linalg.norm(ends - starts, axis=-1) / 2
        middles = (starts + ends) / 2
        request = fcl.CollisionRequest()
        for k, obstacle in enumerate(self._objects):
            gap = box_distance(middles, self.bounds[k]) - reach  # the broad phase, (n, m - 1)
            # the capsules nearest the box first: a blocked tube is found after a query or two
            for flat in np.argsort(gap, axis=None, kind="stable"):
                i, j = np.unravel_index(flat, gap.shape)
                if gap[i, j] > 0:
                    break
                capsule = tube_capsules(starts[i, j : j + 1], ends[i, j : j + 1], float(radii[i]))
                if capsule and fcl.collide(obstacle, capsule[0], request, fcl.CollisionResult()):
                    return k, int(i)
        return None

    def depth(self, index: int, points: np.ndarray, radius: float) -> float:
        """How deep a tube of ``radius`` (cm) around the points ((m, 3), cm) sinks into obstacle
        ``index``: ``max(radius + signed distance)``, cm (trimesh's, positive inside)."""
        mesh = self.obstacles[index].mesh
        return float(np.max(radius + trimesh.proximity.signed_distance(mesh, np.asarray(points, dtype=float))))

    def clearance_cm(self, backbone: np.ndarray, width: float) -> float:
        """The distance of the tube (radius ``w/2``, capsules on the backbone's chords) to the
        nearest obstacle, cm (the clearance a grasp keeps; inf without obstacles)."""
        starts, ends = backbone[:, :-1].reshape(-1, 3), backbone[:, 1:].reshape(-1, 3)
        capsules = tube_capsules(starts, ends, width / 2)
        request = fcl.DistanceRequest()
        best = math.inf
        for obstacle in self._objects:
            for capsule in capsules:
                best = min(best, float(fcl.distance(obstacle, capsule, request, fcl.DistanceResult())))
        return best

    def blocked_points(self, points: np.ndarray, radius: float) -> np.ndarray:
        """Which obstacle blocks each point ((M, 3), cm): inside it or no farther from its surface
        than ``radius`` cm (a ball that touches it blocks, as a capsule that touches it does in
        :meth:`blocker`); -1 where none does (the first obstacle in order where several do)."""
        points = np.asarray(points, dtype=float).reshape(-1, 3)
        which = np.full(len(points), -1)
        request = fcl.DistanceRequest()
        for k, (obstacle, item) in enumerate(zip(self._objects, self.obstacles)):
            near = np.nonzero((which < 0) & (box_distance(points, self.bounds[k]) <= radius))[0]
            if len(near) == 0:
                continue
            inside = item.mesh.contains(points[near]) if item.mesh.is_watertight else np.zeros(len(near), bool)
            for j, enclosed in zip(near, inside):
                self._probe.setTranslation(points[j])
                if enclosed or fcl.distance(obstacle, self._probe, request, fcl.DistanceResult()) <= radius:
                    which[j] = k
        return which

    def base_blocker(self, width: float) -> int | None:
        """The obstacle that holds the arm's base (the origin inside it, or no farther from it than
        the tube's radius: the base section's first capsule touches it), else None: then every
        configuration is blocked."""
        which = int(self.blocked_points(np.zeros((1, 3)), self.radius(width))[0])
        return None if which < 0 else which


def obstacle_model(obstacles: Sequence[Obstacle], clearance: float) -> ObstacleModel | None:
    """The model of a world's obstacles, None when there are none."""
    return ObstacleModel(obstacles, clearance) if obstacles else None
