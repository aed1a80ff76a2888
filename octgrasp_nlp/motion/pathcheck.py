"""A sampled path against the object: penetration and clearance.

The checks behind :mod:`approach` (whose docstring gives the rule): the
first penetrating sample of a path (:func:`first_penetration`: FCL queries
with shrunk capsules), the clearance of the sections before the circle
along it (:func:`check_plan`), and the edge check of the searched plan
(:func:`edge_check`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Callable

import numpy as np

from ..core.robot import Robot
from ..objects.collision import ObjectModel, sagitta
from ..objects.obstacles import ObstacleModel, box_distance
from .configpath import backbones, sample_segment

#: Slack (cm) by which the penetration test's capsules are shrunk further:
#: the grasp's wrap touches the shrunken tube exactly.
TOUCH_CM = 0.05


@dataclass(frozen=True)
class Collision:
    """The first penetrating sample of a plan.

    Attributes
    ----------
    sample : int
        Its index along the plan's path.
    section : int
        The first penetrating section, 1-based.
    depth_cm : float
        How deep that section's tube (radius w/2) sinks into the object, cm
        (more than delta), or into the obstacle (more than minus the clearance).
    config : (n, 3) float
    obstacle : str or None
        The obstacle it crosses; None: the object (and then left out of the JSON).
    """

    sample: int
    section: int
    depth_cm: float
    config: np.ndarray
    obstacle: str | None = None

    def to_dict(self) -> dict[str, Any]:
        out = {
            "sample": self.sample,
            "section": self.section,
            "depth_cm": self.depth_cm,
            "config": [[float(v) for v in row] for row in self.config],
        }
        return out if self.obstacle is None else dict(out, obstacle=self.obstacle)


@dataclass(frozen=True)
class ApproachPlan:
    """One plan, checked.

    Attributes
    ----------
    name : str
        ``"straight"``, ``"reach-then-wrap"`` or ``"searched"``.
    configs : (M, n, 3) float
        The samples, start first, grasp last.
    free : bool
        No sample penetrates the object (the module docstring).
    clearance_cm : float
        Smallest distance of the tube of the sections before the circle to
        the object along the path, cm (NaN without such sections).
    collision : Collision or None
        The first penetrating sample.
    note : str
        How a searched plan was found, or why it has no path (empty for
        the other plans).
    """

    name: str
    configs: np.ndarray
    free: bool
    clearance_cm: float
    collision: Collision | None
    note: str = ""

    def to_dict(self) -> dict[str, Any]:
        return {
            "name": self.name,
            "free": self.free,
            "samples": int(len(self.configs)),
            "clearance_cm": None if math.isnan(self.clearance_cm) else self.clearance_cm,
            "first_collision": None if self.collision is None else self.collision.to_dict(),
            "note": self.note or None,
        }


def nearest_distance(obj: ObjectModel, points: np.ndarray, batch: int = 256) -> float:
    """The smallest distance (cm) of points ((N, 3)) to the object's surface,
    negative inside: exact (trimesh) for the points in order of their box
    distance (:func:`box_distance`), stopping once that lower bound passes
    the best found."""
    if len(points) == 0:
        return math.inf
    lower = box_distance(points, obj.mesh.bounds)
    order = np.argsort(lower, kind="stable")
    best = math.inf
    for start in range(0, len(order), batch):
        chunk = order[start : start + batch]
        if lower[chunk[0]] >= best:
            break
        best = min(best, float(np.min(-obj.signed_distance(points[chunk]))))
    return best


def shrunk_radius(robot: Robot, configs: np.ndarray, per_section: int) -> np.ndarray:
    """The penetration test's capsule radius per sample and section, cm:
    w/2 - delta - the chords' sagitta - TOUCH_CM ((M, n) for configurations
    (M, n, 3) sampled at ``per_section`` chords)."""
    return robot.width / 2 - robot.delta - TOUCH_CM - sagitta(configs, per_section)


def first_penetration(
    obj: ObjectModel, robot: Robot, configs: np.ndarray, points: np.ndarray, world: ObstacleModel | None = None
) -> Collision | None:
    """The first sample and section of ``configs`` ((M, n, 3); their
    backbones ``points`` (M, n, P + 1, 3)) that sink deeper than delta: FCL
    queries with capsules of radius w/2 - delta - sagitta - TOUCH_CM, for the
    sections that come near enough to the object's box to touch it; or, before it, whose tube
    comes within the clearance of an obstacle (:meth:`obstacles.ObstacleModel.blocker`)."""
    hit = _first_into_object(obj, robot, configs, points)
    before = 0 if world is None else len(configs) if hit is None else hit.sample  # the first of either
    for m in range(before):
        blocked = world.blocker(points[m], configs[m], robot.width)
        if blocked is not None:
            k, i = blocked
            depth = world.depth(k, points[m, i], robot.width / 2)
            return Collision(m, i + 1, depth, configs[m], world.names[k])
    return hit


def _first_into_object(obj: ObjectModel, robot: Robot, configs: np.ndarray, points: np.ndarray) -> Collision | None:
    """:func:`first_penetration` for the object alone."""
    per = points.shape[2] - 1
    radius = shrunk_radius(robot, configs, per)  # (M, n)
    half_chord = configs[:, :, 1] / per / 2
    near = np.min(box_distance(points, obj.mesh.bounds), axis=-1) <= radius + half_chord  # (M, n)
    for m, i in zip(*np.nonzero(near)):
        if obj.collides(points[m, i], radius[m, i]):
            return Collision(int(m), int(i) + 1, obj.depth(points[m, i], robot.width / 2), configs[m])
    return None


def check_plan(
    obj: ObjectModel,
    robot: Robot,
    name: str,
    configs: np.ndarray,
    first_on_circle: int,
    world: ObstacleModel | None = None,
) -> ApproachPlan:
    """Check sampled configurations ((M, n, 3)) against the object (the
    module docstring's penetration rule and clearance) and the world's obstacles."""
    points = backbones(configs)  # (M, n, P + 1, 3)
    collision = first_penetration(obj, robot, configs, points, world)
    clearance = math.nan
    if first_on_circle > 0:
        per = points.shape[2] - 1
        keep = [points[:, i] for i in range(first_on_circle)]
        # the last arm width before the junction meets the circle there
        last = float(np.max(configs[:, first_on_circle - 1, 1]))
        keep[-1] = keep[-1][:, : int(np.floor(per * max(0.0, 1 - robot.width / last))) + 1]
        clearance = nearest_distance(obj, np.concatenate(keep, axis=1).reshape(-1, 3)) - robot.width / 2
    return ApproachPlan(name, configs, collision is None, clearance, collision)


def edge_check(
    obj: ObjectModel, robot: Robot, resolution_cm: float, world: ObstacleModel | None = None
) -> Callable[[np.ndarray, np.ndarray], bool]:
    """``free(a, b)``: whether the straight line from a free configuration
    ``a`` to ``b`` ((n, 3) each) has no penetrating sample at the
    resolution (cm): :func:`first_penetration`, after a vectorised k-d
    query (a surface sample within the shrunk radius of a backbone point
    proves that its capsule touches: the same verdict, sooner)."""

    def free(a: np.ndarray, b: np.ndarray) -> bool:
        samples = sample_segment(a, b, resolution_cm)[1:]  # a: a tree node, already free
        samples = np.concatenate([samples[-1:], samples[:-1]])  # the far end first: most edges fail there
        points = backbones(samples)
        radius = shrunk_radius(robot, samples, points.shape[2] - 1)
        if np.any(obj.distance_bounds(points) < radius[..., None]):
            return False
        return first_penetration(obj, robot, samples, points, world) is None

    return free
