"""A safe approach to a grasp: a path in configuration space checked against the object.

From a start configuration (by default the straight arm: every kappa 0, the
grasp's lengths and phis, so that the arm only bends on its way) two plans
are tried, in this order:

1. ``straight``: the straight line in configuration space (kappa and s
   linear, each phi along the shorter way round);
2. ``reach-then-wrap`` (:func:`reach_then_wrap`): the sections before the
   circle take their final shape while the wrapping sections stay straight,
   then the wrapping sections curl onto the circle: a straight section
   tangent to the circle at the junction lies outside it, and curling in the
   circle's plane with a curvature growing to 1/r keeps it outside until it
   lies on it.

Neither moves the junction onto the circle from outside: where the sections
before the circle pass the object's surface on their way, both are refused
(on the bottle, mug and box examples the first arm width of section 3 sinks
0.56-0.73 cm during the reach, against delta = 0.5 cm).

**Resolution.** Each plan is sampled so that between consecutive samples no
backbone point moves more than :data:`RESOLUTION_CM` (1 cm), measured at
:data:`collision.SAMPLES_PER_SECTION` points per section
(:func:`configpath.sample_segment`).  **Penetration** at a sample is the grasp filter's rule
(:func:`collision.check_contact`): a section penetrates when it sinks into
the object deeper than the compliance delta: one FCL collision query with
capsules of radius ``w/2 - delta`` less the chords' sagitta (less
:data:`TOUCH_CM`, so that the grasp itself, whose wrap presses by exactly
delta, does not count).  A plan is *free* when no sample penetrates; its
*clearance* is the smallest distance, over its samples, of the tube (radius
w/2) of the sections before the circle to the object, the last arm width
before the junction left out (the grasp's own clearance, extended along the
path; from trimesh's signed distances of the backbone points).  A refused
plan reports its first penetrating sample.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import trimesh

from .circle import ObjectCircle
from .collision import ObjectModel
from .configpath import backbones, reach_then_wrap, sample_segment
from .errors import InputError
from .metric import canonical_form
from .plot import plot_approach
from .robot import Robot

#: Largest move (cm) of any backbone point between consecutive samples.
RESOLUTION_CM = 1.0
#: Slack (cm) by which the penetration test's capsules are shrunk further:
#: the grasp's wrap touches the shrunken tube exactly.
TOUCH_CM = 0.05


def straight_start(grasp: np.ndarray) -> np.ndarray:
    """The default start: the straight arm with the grasp's lengths and phis
    ((n, 3) float in, (n, 3) out)."""
    start = np.array(grasp, dtype=float)
    start[:, 0] = 0.0
    return start


def disc_obstacle(circle: ObjectCircle, robot: Robot, thickness: float | None = None) -> trimesh.Trimesh:
    """The object a bare circle stands for: the cross-section's disc, a
    cylinder of radius ``r - (w/2 - delta)`` about the circle's normal,
    ``thickness`` cm thick (one arm width by default), cm, base frame."""
    radius = circle.radius - (robot.width / 2 - robot.delta)
    if radius <= 0:
        raise InputError(f"the circle (r = {circle.radius} cm) is no wider than the arm's grown margin")
    z = circle.normal
    x = np.cross(z, np.eye(3)[int(np.argmin(np.abs(z)))])
    x /= np.linalg.norm(x)
    transform = np.eye(4)
    transform[:3, :3] = np.column_stack([x, np.cross(z, x), z])
    transform[:3, 3] = circle.center
    height = robot.width if thickness is None else thickness
    return trimesh.creation.cylinder(radius=radius, height=height, sections=96, transform=transform)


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
        (more than delta).
    config : (n, 3) float
    """

    sample: int
    section: int
    depth_cm: float
    config: np.ndarray

    def to_dict(self) -> dict[str, Any]:
        return {
            "sample": self.sample,
            "section": self.section,
            "depth_cm": self.depth_cm,
            "config": [[float(v) for v in row] for row in self.config],
        }


@dataclass(frozen=True)
class ApproachPlan:
    """One plan, checked.

    Attributes
    ----------
    name : str
        ``"straight"`` or ``"reach-then-wrap"``.
    configs : (M, n, 3) float
        The samples, start first, grasp last.
    free : bool
        No sample penetrates the object (the module docstring).
    clearance_cm : float
        Smallest distance of the tube of the sections before the circle to
        the object along the path, cm (NaN without such sections).
    collision : Collision or None
        The first penetrating sample.
    """

    name: str
    configs: np.ndarray
    free: bool
    clearance_cm: float
    collision: Collision | None

    def to_dict(self) -> dict[str, Any]:
        return {
            "name": self.name,
            "free": self.free,
            "samples": int(len(self.configs)),
            "clearance_cm": None if math.isnan(self.clearance_cm) else self.clearance_cm,
            "first_collision": None if self.collision is None else self.collision.to_dict(),
        }


@dataclass(frozen=True)
class Approach:
    """The plans tried for one grasp, in order, and the one chosen.

    Attributes
    ----------
    plans : tuple of ApproachPlan
        ``straight`` first, then ``reach-then-wrap`` when the first is not free.
    start : (n, 3) float
    resolution_cm : float
    mesh : trimesh.Trimesh
        The object checked against (for pictures).
    """

    plans: tuple[ApproachPlan, ...]
    start: np.ndarray
    resolution_cm: float = RESOLUTION_CM
    mesh: Any = field(default=None, repr=False, compare=False)

    def plot(self, path: str | Path, circle: ObjectCircle | None = None, title: str = "approach") -> Path:
        """Write a PNG of the object and the chosen path as ghosted frames
        (the last plan tried, its first penetrating sample in red, when none
        is free): :func:`plot.plot_approach`."""
        plan = self.chosen or self.plans[-1]
        hit = None if plan.collision is None else plan.collision.sample
        name = f"{title}: {plan.name}, " + ("free" if plan.free else f"penetrates at sample {hit}")
        return plot_approach(self.mesh, circle, plan.configs, name, path, hit)

    @property
    def chosen(self) -> ApproachPlan | None:
        """The first free plan, or None."""
        return next((p for p in self.plans if p.free), None)

    @property
    def path(self) -> np.ndarray | None:
        """(M, n, 3) float: the chosen plan's configurations, or None."""
        chosen = self.chosen
        return None if chosen is None else chosen.configs

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready: ``free``, ``plan`` (the chosen one's name), ``path``
        (its configurations), ``clearance_cm``, ``resolution_cm``, ``start``
        and every plan tried (``plans``: name, free, samples, clearance_cm,
        first_collision)."""
        chosen = self.chosen
        return {
            "free": chosen is not None,
            "plan": None if chosen is None else chosen.name,
            "clearance_cm": None if chosen is None else chosen.to_dict()["clearance_cm"],
            "resolution_cm": self.resolution_cm,
            "start": [[float(v) for v in row] for row in self.start],
            "path": None if chosen is None else [[[float(v) for v in row] for row in c] for c in chosen.configs],
            "plans": [p.to_dict() for p in self.plans],
        }


def box_distance(points: np.ndarray, bounds: np.ndarray) -> np.ndarray:
    """Distance of points ((..., 3), cm) to an axis-aligned box ((2, 3):
    lower and upper corners), 0 inside: a lower bound of their distance to
    whatever the box holds."""
    outside = np.maximum(bounds[0] - points, 0.0) + np.maximum(points - bounds[1], 0.0)
    return np.linalg.norm(outside, axis=-1)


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


def first_penetration(obj: ObjectModel, robot: Robot, configs: np.ndarray, points: np.ndarray) -> Collision | None:
    """The first sample and section of ``configs`` ((M, n, 3); their
    backbones ``points`` (M, n, P + 1, 3)) that sink deeper than delta: FCL
    queries with capsules of radius w/2 - delta - sagitta - TOUCH_CM, for the
    sections that come near enough to the object's box to touch it."""
    per = points.shape[2] - 1
    sagitta = (configs[:, :, 1] / per) ** 2 * np.abs(configs[:, :, 0]) / 8  # (M, n)
    radius = robot.width / 2 - robot.delta - TOUCH_CM - sagitta
    half_chord = configs[:, :, 1] / per / 2
    near = np.min(box_distance(points, obj.mesh.bounds), axis=-1) <= radius + half_chord  # (M, n)
    for m, i in zip(*np.nonzero(near)):
        if obj.collides(points[m, i], radius[m, i]):
            return Collision(int(m), int(i) + 1, obj.depth(points[m, i], robot.width / 2), configs[m])
    return None


def check_plan(obj: ObjectModel, robot: Robot, name: str, configs: np.ndarray, first_on_circle: int) -> ApproachPlan:
    """Check sampled configurations ((M, n, 3)) against the object (the
    module docstring's penetration rule and clearance)."""
    points = backbones(configs)  # (M, n, P + 1, 3)
    collision = first_penetration(obj, robot, configs, points)
    clearance = math.nan
    if first_on_circle > 0:
        per = points.shape[2] - 1
        keep = [points[:, i] for i in range(first_on_circle)]
        # the last arm width before the junction meets the circle there
        last = float(np.max(configs[:, first_on_circle - 1, 1]))
        keep[-1] = keep[-1][:, : int(np.floor(per * max(0.0, 1 - robot.width / last))) + 1]
        clearance = nearest_distance(obj, np.concatenate(keep, axis=1).reshape(-1, 3)) - robot.width / 2
    return ApproachPlan(name, configs, collision is None, clearance, collision)


def plan_approach(
    obj: ObjectModel | trimesh.Trimesh,
    robot: Robot,
    grasp_config: np.ndarray,
    first_on_circle: int,
    start: Any = None,
    resolution_cm: float = RESOLUTION_CM,
) -> Approach:
    """A path from ``start`` to the grasp that does not push through the object.

    Parameters
    ----------
    obj : ObjectModel or trimesh.Trimesh
        The object, cm, base frame.
    robot : Robot
    grasp_config : (n, 3) float
        The grasp (a verified configuration).
    first_on_circle : int
        Index of the first section on the object circle
        (:attr:`models.GraspModel.first_on_circle`).
    start : (n, 3) or (3n,) array-like, optional
        Inside the arm's ranges (:func:`check_start`); by default
        :func:`straight_start`: every kappa 0, the grasp's lengths and phis.
    resolution_cm : float
        Largest move of a backbone point between samples, cm.

    Returns
    -------
    Approach
        ``straight`` tried first; ``reach-then-wrap`` when it penetrates.
    """
    model = obj if isinstance(obj, ObjectModel) else ObjectModel(obj)
    grasp = np.asarray(grasp_config, dtype=float)
    begin = straight_start(grasp) if start is None else check_start(start, robot)
    if not (math.isfinite(resolution_cm) and resolution_cm > 0):
        raise InputError(f"resolution must be a positive number of cm, got {resolution_cm!r}")
    plans = [check_plan(model, robot, "straight", sample_segment(begin, grasp, resolution_cm), first_on_circle)]
    if not plans[0].free:
        path = [begin[None]]
        for a, b in zip(*(lambda w: (w[:-1], w[1:]))(reach_then_wrap(begin, grasp, first_on_circle))):
            if np.any(np.abs(b - a) > 0):
                path.append(sample_segment(a, b, resolution_cm)[1:])
        plans.append(check_plan(model, robot, "reach-then-wrap", np.concatenate(path), first_on_circle))
    return Approach(tuple(plans), begin, resolution_cm, model.mesh)


def check_start(start: Any, robot: Robot) -> np.ndarray:
    """A start configuration ((n, 3) or 3n numbers) inside the arm's ranges,
    written canonically like the grasps (kappa >= 0 where the range allows);
    an InputError otherwise."""
    n = robot.n_sections
    try:
        flat = np.asarray(start, dtype=float).reshape(-1)
    except (TypeError, ValueError):
        raise InputError(f"start must be {3 * n} numbers (kappa, s, phi per section)") from None
    if flat.size != 3 * n or not np.all(np.isfinite(flat)):
        raise InputError(f"start needs {3 * n} finite numbers (kappa, s, phi for each of {n} sections)")
    canon = canonical_form(flat.reshape(n, 3), robot)[0]
    if not np.all(np.isfinite(canon)):
        raise InputError("start is outside the arm's ranges")
    return canon


def _into_stats(
    stats: dict[str, Any],
    mesh: Any,
    robot: Robot,
    config: np.ndarray | None,
    first_on_circle: int,
    start: str | None,
    **extra: Any,
) -> Approach | None:
    """Plan the approach to ``config`` (None: no grasp) and put it, with
    ``extra``, into ``stats["approach"]``; ``start`` as the command line gives it."""
    from .reference import read_reference  # deferred: the NLP stack; the approach needs none of it

    if config is None:
        stats["approach"] = {"free": False, "plan": None, "reason": "no grasp to approach"}
        return None
    begin = None if start is None else read_reference(start)
    approach = plan_approach(mesh, robot, config, first_on_circle, begin)
    stats["approach"] = dict(approach.to_dict(), **extra)
    return approach


def approach_for_result(problem: Any, result: Any, obj: str | None = None, start: str | None = None) -> Approach | None:
    """The approach to a solve result's first grasp, put into its
    ``stats["approach"]`` (with ``object``: the file, or ``"disc"``).

    Parameters
    ----------
    problem : Problem
    result : Result
    obj : str, optional
        A mesh or ``[object]`` TOML file (:func:`objects.load_object`);
        default :func:`disc_obstacle` of the problem's circle.
    start : str, optional
        ``K1,S1,PHI1,...`` or a JSON/TOML file with a ``config`` array.

    Returns
    -------
    Approach or None
        None when the result has no grasp (``stats["approach"]`` says so).
    """
    from .objects import load_object  # deferred: trimesh's loaders, only for a file

    config = result.solutions[0].config if result.solutions else None
    mesh = load_object(obj).mesh if obj and config is not None else disc_obstacle(problem.circle, problem.robot)
    first = problem.model.first_on_circle
    return _into_stats(result.stats, mesh, problem.robot, config, first, start, object=obj or "disc")


def approach_for_grasp_result(result: Any, start: str | None = None) -> Approach | None:
    """The approach to a grasp result's best grasp, against the object's own
    mesh, put into its ``stats["approach"]`` (with ``grasp``: 0, the index);
    ``start`` as in :func:`approach_for_result`.  None without a grasp."""
    best = result.grasps[0] if result.grasps else None
    config, first = (None, 0) if best is None else (best.config, best.model.first_on_circle)
    return _into_stats(result.stats, result.object.mesh, result.robot, config, first, start, grasp=0)
