"""The object as the simulation sees it: a rigid cylinder about the grasp's circle.

PyElastica's rod contact knows cylinders (and spheres and planes), not meshes. A grasp wraps the arm
along an object circle, the minimum bounding circle of a cut grown by ``w/2 - delta``
(:mod:`core.circle`), so the object becomes the cylinder of that cut's circle: radius the circle's
less ``w/2 - delta``, axis the circle's normal, as long as the object's extent along that normal.
For a cylinder cut across its axis this is the object itself, which :func:`cylinder_from_grasp`
checks and says; for anything else it is an approximation, and its note says which one.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..core.circle import ObjectCircle
from ..core.errors import InputError
from ..core.robot import Robot

#: The object counts as its grasp's cylinder when every vertex lies within this fraction of the
#: radius of the cylinder's surface and the mesh fills at least ``1 - SAME_SHAPE`` of its volume.
SAME_SHAPE = 0.02


@dataclass(frozen=True)
class ObjectCylinder:
    """A rigid cylinder.

    Attributes
    ----------
    center : (3,) float
        Middle of its axis, cm, base frame.
    axis : (3,) float
        Unit direction of the axis (normalised on construction).
    radius, length : float
        cm, both > 0.
    note : str
        How it stands for the object (exact, or which approximation).
    stands_in : bool
        It approximates an object of another shape (:func:`cylinder_from_grasp`): a simulation
        of it tests the cylinder, not that object.
    """

    center: np.ndarray
    axis: np.ndarray
    radius: float
    length: float
    note: str = "given"
    stands_in: bool = False

    def __post_init__(self) -> None:
        center = np.asarray(self.center, dtype=float).reshape(-1)
        axis = np.asarray(self.axis, dtype=float).reshape(-1)
        if center.shape != (3,) or axis.shape != (3,) or not np.all(np.isfinite(np.r_[center, axis])):
            raise InputError("cylinder center and axis must be finite 3-vectors")
        norm = float(np.linalg.norm(axis))
        if not norm > 1e-9:
            raise InputError("cylinder axis must not be the zero vector")
        for name in ("radius", "length"):
            value = float(getattr(self, name))
            if not (math.isfinite(value) and value > 0):
                raise InputError(f"cylinder {name} must be a positive number of cm, got {getattr(self, name)}")
            object.__setattr__(self, name, value)
        object.__setattr__(self, "center", center)
        object.__setattr__(self, "axis", axis / norm)

    def radial(self, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Distance from the axis and signed height along it, cm, of points (..., 3) cm."""
        rel = np.asarray(points, dtype=float) - self.center
        height = rel @ self.axis
        return np.linalg.norm(rel - height[..., None] * self.axis, axis=-1), height

    def to_dict(self) -> dict:
        return {
            "center": [float(v) for v in self.center],
            "axis": [float(v) for v in self.axis],
            "radius_cm": self.radius,
            "length_cm": self.length,
            "note": self.note,
            "stands_in": self.stands_in,
        }


def cylinder_from_grasp(
    circle: ObjectCircle, vertices: np.ndarray, volume: float | None, robot: Robot
) -> ObjectCylinder:
    """The cylinder that stands for an object grasped along ``circle``.

    Parameters
    ----------
    circle : ObjectCircle
        The grasp's object circle (grown by ``w/2 - delta``).
    vertices : (k, 3) float
        The object mesh's vertices, cm, base frame: its extent along the circle's normal.
    volume : float or None
        The mesh's volume, cm^3 (None when it is not watertight).
    robot : Robot
        For ``w/2 - delta``.

    Returns
    -------
    ObjectCylinder
        Its ``note`` says whether the object is that cylinder (within :data:`SAME_SHAPE`).
    """
    radius = circle.radius - (robot.width / 2 - robot.delta)
    if not radius > 0:
        raise InputError(f"the grasp's circle ({circle.radius:.2f} cm) is no larger than w/2 - delta")
    points = np.asarray(vertices, dtype=float).reshape(-1, 3)
    heights = (points - circle.center) @ circle.normal
    low, high = float(heights.min()), float(heights.max())
    if not high - low > 0:
        raise InputError("the object has no extent along the grasp circle's normal")
    cylinder = ObjectCylinder(circle.center + 0.5 * (low + high) * circle.normal, circle.normal, radius, high - low)
    spread, _ = cylinder.radial(points)
    full = math.pi * radius**2 * (high - low)
    fills = volume is not None and volume >= (1 - SAME_SHAPE) * full
    same = bool(np.all(spread <= radius * (1 + SAME_SHAPE))) and fills
    if same:
        note = f"the object is this cylinder (within {SAME_SHAPE:.0%} of its radius and volume)"
    else:
        fill = "unknown (the mesh is not watertight)" if volume is None else f"{volume / full:.0%}"
        note = (
            f"approximated: the grasp's circle less w/2 - delta ({radius:.2f} cm) as a cylinder along its "
            f"normal over the object's extent ({high - low:.1f} cm); the object fills {fill} of it and reaches "
            f"{float(spread.max()):.1f} cm from its axis"
        )
    return ObjectCylinder(cylinder.center, cylinder.axis, radius, high - low, note, stands_in=not same)
