"""A safe approach to a grasp: a path in configuration space checked against the object.

From a start configuration (by default the straight arm: every kappa 0, the
grasp's lengths and phis, so that the arm only bends on its way) up to three
plans are tried, in this order, until one is free:

1. ``straight``: the straight line in configuration space (kappa and s
   linear, each phi along the shorter way round);
2. ``reach-then-wrap`` (:func:`reach_then_wrap`): the sections before the
   circle take their final shape while the wrapping sections stay straight,
   then the wrapping sections curl onto the circle: a straight section
   tangent to the circle at the junction lies outside it, and curling in the
   circle's plane with a curvature growing to 1/r keeps it outside until it
   lies on it;
3. ``searched`` (:mod:`pathsearch`), when neither is free: RRT-Connect in
   configuration space with this module's penetration rule as its edge
   check, then shortcuts; seeded, so the same inputs give the same path.

The fixed plans do not move the junction onto the circle from outside:
where the sections before the circle pass the object's surface on their
way, both are refused (on the bottle, mug and box examples the first arm
width of section 3 sinks 0.56-0.73 cm during the reach, against delta =
0.5 cm), and the searched plan finds a way round (0.4-2.6 s there).

**Resolution.** Each plan is sampled so that between consecutive samples no
backbone point moves more than :data:`RESOLUTION_CM` (1 cm), measured at
:data:`collision.SAMPLES_PER_SECTION` points per section
(:func:`configpath.sample_segment`).  **Penetration** at a sample is the grasp filter's rule
(:func:`collision.check_contact`): a section penetrates when it sinks into
the object deeper than the compliance delta: one FCL collision query with
capsules of radius ``w/2 - delta`` less the chords' sagitta (less
:data:`pathcheck.TOUCH_CM`, so that the grasp itself, whose wrap presses by exactly
delta, does not count).  A plan is *free* when no sample penetrates; its
*clearance* is the smallest distance, over its samples, of the tube (radius
w/2) of the sections before the circle to the object, the last arm width
before the junction left out (the grasp's own clearance, extended along the
path; from trimesh's signed distances of the backbone points).  A refused
plan reports its first penetrating sample.  With a world's obstacles
(``world``, :mod:`objects.obstacles`), a sample is refused too when the whole
tube (radius w/2, no delta) comes within the clearance of one; its collision
then names the obstacle.
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import trimesh

from ..core.circle import ObjectCircle
from ..core.errors import InputError
from ..core.metric import canonical_form
from ..core.models import GraspModel
from ..core.robot import Robot
from ..core.stats import Stats
from ..objects.collision import ObjectModel
from ..objects.obstacles import ObstacleModel, obstacle_model
from ..runtime.serial import serialised
from ..viz.plot import plot_approach
from .configpath import backbones, chain_samples, reach_then_wrap, sample_segment
from .pathcheck import TOUCH_CM, ApproachPlan, Collision, check_plan, edge_check, first_penetration
from .pathsearch import search_path

__all__ = [
    "RESOLUTION_CM",
    "TOUCH_CM",
    "Approach",
    "ApproachPlan",
    "Collision",
    "approach_for_grasp_result",
    "approach_for_result",
    "check_start",
    "disc_obstacle",
    "plan_approach",
    "searched_plan",
    "straight_start",
]

#: Largest move (cm) of any backbone point between consecutive samples.
RESOLUTION_CM = 1.0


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
class Approach:
    """The plans tried for one grasp, in order, and the one chosen.

    Attributes
    ----------
    plans : tuple of ApproachPlan
        ``straight`` first, then ``reach-then-wrap`` when the first is not
        free, then ``searched`` when neither is.
    start : (n, 3) float
    resolution_cm : float
    mesh : trimesh.Trimesh
        The object checked against (for pictures).
    world : ObstacleModel or None
        The obstacles checked against (for pictures).
    """

    plans: tuple[ApproachPlan, ...]
    start: np.ndarray
    resolution_cm: float = RESOLUTION_CM
    mesh: Any = field(default=None, repr=False, compare=False)
    world: Any = field(default=None, repr=False, compare=False)

    def plot(self, path: str | Path, circle: ObjectCircle | None = None, title: str = "approach") -> Path:
        """Write a PNG of the object and the chosen path as ghosted frames
        (when none is free, the last plan tried that has a path, its first
        penetrating sample in red): :func:`plot.plot_approach`."""
        plan = self.chosen or [p for p in self.plans if p.collision is not None][-1]
        hit = None if plan.collision is None else plan.collision.sample
        name = f"{title}: {plan.name}, " + ("free" if plan.free else f"penetrates at sample {hit}")
        world = [] if self.world is None else [o.mesh for o in self.world.obstacles]
        return plot_approach(self.mesh, circle, plan.configs, name, path, hit, obstacles=world)

    @property
    def free(self) -> bool:
        """Whether some plan is free (the JSON's ``free``)."""
        return self.chosen is not None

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


@serialised
def plan_approach(
    obj: ObjectModel | trimesh.Trimesh,
    robot: Robot,
    grasp_config: np.ndarray,
    first_on_circle: int | GraspModel,
    start: Any = None,
    resolution_cm: float = RESOLUTION_CM,
    seed: int = 0,
    world: ObstacleModel | None = None,
) -> Approach:
    """A path from ``start`` to the grasp that does not push through the object, nor come
    within the clearance of an obstacle.

    Parameters
    ----------
    obj : GraspObject, ObjectModel or trimesh.Trimesh
        The object, cm, base frame (a :class:`loading.GraspObject`, as ``load_object`` and a
        grasp result's ``object`` give it, brings its obstacles too, unless ``world`` is given).
    robot : Robot
    grasp_config : (n, 3) or (3n,) float
        The grasp (a verified configuration), inside the arm's ranges.
    first_on_circle : int or GraspModel
        Index of the first section on the object circle
        (:attr:`models.GraspModel.first_on_circle`), or the model.
    start : (n, 3) or (3n,) array-like, optional
        Inside the arm's ranges (:func:`check_start`); by default
        :func:`straight_start`: every kappa 0, the grasp's lengths and phis.
    resolution_cm : float
        Largest move of a backbone point between samples, cm.
    seed : int
        Seed of the searched plan's draws (:mod:`pathsearch`).
    world : ObstacleModel, optional
        The obstacles (:mod:`objects.obstacles`): the whole tube keeps clear of them.

    Returns
    -------
    Approach
        ``straight`` tried first; ``reach-then-wrap`` when it penetrates;
        ``searched`` when both do.
    """
    if not isinstance(obj, (ObjectModel, trimesh.Trimesh)):
        if not isinstance(getattr(obj, "mesh", None), trimesh.Trimesh):
            raise InputError(f"obj must be a GraspObject, an ObjectModel or a trimesh mesh, not {type(obj).__name__}")
        # a GraspObject: its mesh, and the obstacles of its world
        world = obstacle_model(obj.obstacles, obj.clearance) if world is None else world
        obj = obj.mesh
    grasp, first_on_circle = check_grasp(grasp_config, robot, first_on_circle)
    model = obj if isinstance(obj, ObjectModel) else ObjectModel(obj)
    begin = straight_start(grasp) if start is None else check_start(start, robot)
    if not (math.isfinite(resolution_cm) and resolution_cm > 0):
        raise InputError(f"resolution must be a positive number of cm, got {resolution_cm!r}")
    straight = sample_segment(begin, grasp, resolution_cm)
    plans = [check_plan(model, robot, "straight", straight, first_on_circle, world)]
    if not plans[0].free:
        wrap = chain_samples(reach_then_wrap(begin, grasp, first_on_circle), resolution_cm)
        plans.append(check_plan(model, robot, "reach-then-wrap", wrap, first_on_circle, world))
    if not plans[-1].free:
        plans.append(searched_plan(model, robot, begin, grasp, first_on_circle, resolution_cm, seed, world))
    return Approach(tuple(plans), begin, resolution_cm, model.mesh, world)


def searched_plan(
    obj: ObjectModel,
    robot: Robot,
    begin: np.ndarray,
    grasp: np.ndarray,
    first_on_circle: int,
    resolution_cm: float,
    seed: int = 0,
    world: ObstacleModel | None = None,
) -> ApproachPlan:
    """The ``searched`` plan: :func:`pathsearch.search_path` (RRT-Connect,
    then shortcuts) with this module's penetration rule at ``resolution_cm``
    as its edge check; the path found is checked again whole
    (:func:`check_plan`).  Without one, a refused plan of the start and the
    grasp, its ``note`` saying why."""
    ends = np.array([begin, grasp])
    for k, name in ((0, "the start"), (1, "the grasp")):
        hit = first_penetration(obj, robot, ends[k : k + 1], backbones(ends[k : k + 1]), world)
        if hit is not None:
            what = "penetrates the object" if hit.obstacle is None else f"crosses {hit.obstacle}"
            return ApproachPlan("searched", ends, False, math.nan, None, f"{name} {what}")

    found = search_path(robot, begin, grasp, edge_check(obj, robot, resolution_cm, world), seed)
    if found.waypoints is None:
        why = f"no free path found in {found.edges_checked} edge checks ({found.tree_nodes} tree nodes)"
        return ApproachPlan("searched", ends, False, math.nan, None, why)
    plan = check_plan(obj, robot, "searched", chain_samples(found.waypoints, resolution_cm), first_on_circle, world)
    note = f"{len(found.waypoints)} waypoints after {found.edges_checked} edge checks"
    return ApproachPlan(plan.name, plan.configs, plan.free, plan.clearance_cm, plan.collision, note)


def check_start(start: Any, robot: Robot, what: str = "start") -> np.ndarray:
    """A start configuration ((n, 3) or 3n numbers) inside the arm's ranges,
    written canonically like the grasps (kappa >= 0 where the range allows);
    an InputError otherwise (naming it ``what``)."""
    if not isinstance(robot, Robot):
        raise InputError(
            f"robot must be a Robot (load_robot reads a robot file; octarm() is the OctArm), not {robot!r}"
        )
    n = robot.n_sections
    try:
        flat = np.asarray(start, dtype=float).reshape(-1)
    except (TypeError, ValueError):
        raise InputError(f"{what} must be {3 * n} numbers (kappa, s, phi per section)") from None
    if flat.size != 3 * n or not np.all(np.isfinite(flat)):
        raise InputError(f"{what} needs {3 * n} finite numbers (kappa, s, phi for each of {n} sections)")
    canon = canonical_form(flat.reshape(n, 3), robot)[0]
    if not np.all(np.isfinite(canon)):
        raise InputError(f"{what} is outside the arm's ranges")
    return canon


def check_grasp(config: Any, robot: Robot, first_on_circle: Any) -> tuple[np.ndarray, int]:
    """The grasp of an approach as an (n, 3) array, as given, and the index of its first section on
    the circle: the grasp inside the arm's ranges (as :func:`check_start` asks of a start; a path to
    a shape the arm cannot take is no path), ``first_on_circle`` an int in [0, n - 1] or the
    :class:`models.GraspModel` whose it is; an InputError otherwise."""
    check_start(config, robot, "the grasp")
    n = robot.n_sections
    first = getattr(first_on_circle, "first_on_circle", first_on_circle)
    if isinstance(first, bool) or not isinstance(first, numbers.Integral) or not 0 <= int(first) < n:
        raise InputError(f"first_on_circle must be a section index in [0, {n - 1}] (or a GraspModel), got {first!r}")
    return np.asarray(config, dtype=float).reshape(n, 3), int(first)


def _into_stats(
    stats: Stats,
    mesh: Any,
    robot: Robot,
    config: np.ndarray | None,
    first_on_circle: int,
    start: str | None,
    world: ObstacleModel | None = None,
    **extra: Any,
) -> Approach | None:
    """Plan the approach to ``config`` (None: no grasp) and put it, with
    ``extra``, into ``stats["approach"]``; ``start`` as the command line gives it."""
    from ..core.reference import read_reference  # deferred: the NLP stack; the approach needs none of it

    if config is None:
        stats["approach"] = {"free": False, "plan": None, "reason": "no grasp to approach"}
        return None
    begin = None if start is None else read_reference(start, "start")
    approach = plan_approach(mesh, robot, config, first_on_circle, begin, world=world)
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
    from ..objects.loading import load_object  # deferred: trimesh's loaders, only for a file

    config = result.solutions[0].config if result.solutions else None
    mesh = load_object(obj).mesh if obj and config is not None else disc_obstacle(problem.circle, problem.robot)
    first = problem.model.first_on_circle
    return _into_stats(result.stats, mesh, problem.robot, config, first, start, object=obj or "disc")


def approach_for_grasp_result(result: Any, start: str | None = None, index: int = 0) -> Approach | None:
    """The approach to a grasp result's grasp ``index`` (0: the best), against the object's own
    mesh and its world's obstacles, put into its ``stats["approach"]`` (with ``grasp``: the index);
    ``start`` as in :func:`approach_for_result`.  None without a grasp; an index past the last
    grasp is an InputError."""
    chosen = result.grasps[result.grasp_index(index)] if result.grasps else None
    config, first = (None, 0) if chosen is None else (chosen.config, chosen.model.first_on_circle)
    world = obstacle_model(result.object.obstacles, result.object.clearance)
    return _into_stats(result.stats, result.object.mesh, result.robot, config, first, start, world, grasp=index)
