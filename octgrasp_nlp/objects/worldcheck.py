"""Is the world where the caller meant it?  Warnings, with numbers, on the support and the obstacles.

Run with the placement checks (:func:`placement.placement_warnings`) and reported in the result's
``warnings``; none refuses the problem, since each may be meant (a block half sunk in a table, a
shelf under a hanging object), and the search handles every one of them (an obstacle is never
entered by the arm, whatever it overlaps):

- the **support** (:func:`world.support_slab`)

  - holds the arm's base: the origin nearer the slab than the tube's radius ``w/2`` plus the
    clearance (every configuration's base section then starts in it: the search's
    :meth:`obstacles.ObstacleModel.base_blocker` answers infeasible);
  - cuts the arm's straight pose (from the base along z0, as long as it reaches);
  - cuts through the object (its top above the object's lowest point, and its bottom below the
    highest): by how much, cm;
  - lies wholly above the object, or more than :data:`REST_TOLERANCE_CM` below its lowest
    point: the object does not rest on it;
  - is horizontal while the weight does not point down -z (within :data:`SUPPORT_GRAVITY_DEG`):
    the object does not rest on it either (:func:`support_gravity_warning`, with the options'
    gravity);

- an **obstacle** (not the support: its own checks above) that **overlaps the object**: their
  surfaces cross (FCL's collision of the two meshes' BVHs), or, where the mesh is closed, one
  lies inside the other (a vertex of one inside the other: surfaces that do not cross leave it
  wholly inside); for an object that is not closed, where inside cannot be told, the obstacle
  inside its convex hull.  The warning says how deep the obstacle's vertices reach into the object when
  the object is closed (the largest signed distance of its vertices, trimesh's).
"""

from __future__ import annotations

import math
from typing import Any

import fcl
import numpy as np
import trimesh

from ..core.robot import Robot
from .loading import GraspObject
from .obstacles import box_distance, bvh
from .world import SUPPORT_THICKNESS_CM, Obstacle

#: cm: a support whose top is farther than this below the object's lowest point does not hold it
#: (a warning says so).  A fixed length, not the arm's delta or the clearance: whether the object
#: rests on the table does not depend on the arm; 1 cm forgives a slab placed from rounded numbers.
REST_TOLERANCE_CM = 1.0
#: cm: how far above the object's lowest point a support's top may lie and still count as under it,
#: for the rounding of a pose's sums (a bottom at 30.9 - 34 cm is 1.4e-15 cm above -3.1 cm).
ROUNDING_CM = 1e-9
#: Degrees: gravity farther than this from -z leaves a support's object not resting on it (said).
SUPPORT_GRAVITY_DEG = 1.0
#: Depths below this (cm) are said as none: they print as 0.00.
SAID_DEPTH_CM = 0.005
#: Most obstacle vertices whose depth in the object is measured (evenly picked beyond it): the
#: depth is then a lower bound, said as "at least".
DEPTH_VERTICES = 2000


def _box(lo: np.ndarray, hi: np.ndarray) -> str:
    return f"x {lo[0]:.1f} to {hi[0]:.1f}, y {lo[1]:.1f} to {hi[1]:.1f}, z {lo[2]:.1f} to {hi[2]:.1f} cm"


def _base_and_pose(lo: np.ndarray, hi: np.ndarray, where: str, robot: Robot, clearance: float) -> str | None:
    """The support's warning on the arm: it holds the base, or cuts the straight pose; None if neither."""
    radius = robot.width / 2 + clearance
    gap = float(box_distance(np.zeros(3), np.stack([lo, hi])))  # the origin to the slab, 0 inside
    if gap <= radius:  # at exactly the radius the base section's first capsule touches it: blocked too
        kept = f"w/2 + clearance = {radius:g} cm" if clearance else f"w/2 = {radius:g} cm"
        near = f"is {gap:.2f} cm from the arm's base at the origin, not more than {kept}"
        if gap == 0:
            said = "holds the arm's base: the origin is inside it, so every configuration crosses it"
        elif gap <= robot.width / 2:
            said = f"{near}: the base section starts in it, so every configuration crosses it"
        else:  # only the clearance reaches it
            said = f"{near}: every configuration comes nearer it than the clearance"
        return f"the support ({where}) {said}"
    side = float(np.linalg.norm(np.maximum(lo[:2], 0.0) + np.maximum(-hi[:2], 0.0)))  # base axis to the slab
    if side < robot.width / 2 and lo[2] - robot.width / 2 < robot.reach and hi[2] + robot.width / 2 > 0.0:
        return (
            f"the support ({where}) cuts the arm's straight pose (along z0 from the base, {robot.reach:.1f} cm "
            f"long): the arm must reach around it"
        )
    return None


def _rest(top: float, obj: GraspObject, where: str) -> str | None:
    """The support's warning on the object: it cuts through it, lies above it, or is too far below; None if
    the object rests on it."""
    low, high = (float(v) for v in obj.mesh.bounds[:, 2])
    if top - SUPPORT_THICKNESS_CM >= high:
        return f"the support ({where}) lies above {obj.name} (its highest point at z = {high:.2f} cm): it holds nothing"
    if top > low + ROUNDING_CM:  # a top at the lowest point as written (30.9 - 34 = -3.1000000000000014) rests
        return (
            f"the support ({where}) cuts through {obj.name}: its top (z = {top:.2f} cm) is {top - low:.2f} cm above "
            f"the object's lowest point (z = {low:.2f} cm); --support without a height puts it under the object"
        )
    if low - top > REST_TOLERANCE_CM:
        return (
            f"the support ({where}) is {low - top:.2f} cm below {obj.name}'s lowest point (z = {low:.2f} cm), more "
            f"than {REST_TOLERANCE_CM:g} cm: the object does not rest on it; --support without a height puts it under "
            f"the object"
        )
    return None


def support_warnings(obj: GraspObject, robot: Robot) -> list[str]:
    """Warnings on the support (the module docstring), with the numbers: on the arm, then on the object."""
    found = []
    for slab in (o for o in obj.obstacles if o.support):
        lo, hi = slab.mesh.bounds
        where = _box(lo, hi)
        found += [w for w in (_base_and_pose(lo, hi, where, robot, obj.clearance), _rest(hi[2], obj, where)) if w]
    return found


def support_gravity_warning(obj: GraspObject, gravity: Any) -> str | None:
    """A warning when the object has a support and the weight does not point down -z: the slab is
    horizontal, under the object's lowest z, so the object does not rest on it (None otherwise)."""
    if not any(o.support for o in obj.obstacles):
        return None
    down = np.asarray(gravity, dtype=float)
    down = down / np.linalg.norm(down)
    if down[2] <= -math.cos(math.radians(SUPPORT_GRAVITY_DEG)):
        return None
    said = ", ".join(f"{v:g}" for v in np.round(down, 3) + 0.0)  # + 0.0: no "-0"
    return (
        f"the support is a horizontal slab under {obj.name}'s lowest z, but gravity ({said}) is not -z: the object "
        "does not rest on it, and the slab is an obstacle only"
    )


def _depth(mesh: trimesh.Trimesh, obstacle: trimesh.Trimesh) -> tuple[float, bool]:
    """How deep the obstacle's vertices reach into the closed ``mesh``, cm (0 when none is inside), and
    whether every vertex was measured (else the depth is a lower bound)."""
    vertices = np.asarray(obstacle.vertices, dtype=float)
    vertices = vertices[box_distance(vertices, mesh.bounds) == 0.0]  # only those in its box can be inside
    step = max(1, -(-len(vertices) // DEPTH_VERTICES))
    if len(vertices) == 0:
        return 0.0, True
    depth = float(np.max(trimesh.proximity.signed_distance(mesh, vertices[::step])))
    return max(depth, 0.0), step == 1


def overlap(mesh: trimesh.Trimesh, obstacle: Obstacle, model: fcl.CollisionObject) -> tuple[str, str] | None:
    """How the obstacle overlaps the object's ``mesh`` (its BVH ``model``; their boxes meet), in words: a
    verb ("crosses the surface of") and how deep ("" when not told); None when it does not (or, for a mesh
    that is not closed, when their surfaces do not cross and the obstacle is outside its convex hull)."""
    other = obstacle.mesh
    crossing = fcl.collide(model, bvh(other), fcl.CollisionRequest(), fcl.CollisionResult()) > 0
    closed = mesh if mesh.is_watertight else mesh.convex_hull  # inside an open mesh cannot be told: its hull's
    inside = not crossing and bool(closed.contains(other.vertices[:1])[0])
    around = not crossing and other.is_watertight and bool(other.contains(mesh.vertices[:1])[0])
    if not (crossing or inside or around):
        return None
    said = "encloses" if around else "crosses the surface of" if crossing else "lies inside"
    if not mesh.is_watertight:
        return said + (" the convex hull of" if inside and not around else ""), ""
    if around:
        return said, ""
    depth, every = _depth(mesh, other)
    if crossing and depth < SAID_DEPTH_CM and every:  # no vertex of it inside: a face may still cut deep
        into, all_measured = _depth(other, mesh) if other.is_watertight else (0.0, True)
        if into >= SAID_DEPTH_CM:
            return said, (
                f" (no vertex of the obstacle lies inside it; the object's vertices reach "
                f"{'' if all_measured else 'at least '}{into:.2f} cm into the obstacle)"
            )
        return said, (
            f" (their surfaces cross, but no vertex of either lies {SAID_DEPTH_CM * 2:g} cm or more inside the other: "
            "their faces may cut deeper, or only touch)"
        )
    return said, f" (the obstacle's vertices reach {'' if every else 'at least '}{depth:.2f} cm into it)"


def obstacle_warnings(obj: GraspObject) -> list[str]:
    """A warning for each obstacle (the support aside) that overlaps the object (the module docstring)."""
    found = []
    model = None
    lo, hi = obj.mesh.bounds
    for obstacle in (o for o in obj.obstacles if not o.support):
        if np.any(obstacle.mesh.bounds[0] > hi) or np.any(obstacle.mesh.bounds[1] < lo):
            continue  # their boxes are apart: the object's BVH is built only when some box meets it
        model = bvh(obj.mesh) if model is None else model
        said = overlap(obj.mesh, obstacle, model)
        if said:
            found.append(
                f"the obstacle {obstacle.name} {said[0]} {obj.name}{said[1]}: the arm keeps out of the obstacle, so it "
                f"grasps only what is outside it; check its placement (it is placed with the object)"
            )
    return found
