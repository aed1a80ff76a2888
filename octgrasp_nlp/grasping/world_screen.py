"""The screen of the world: circles whose every wrap crosses an obstacle, and why nothing was found.

Every member of a (circle, model) pair wraps the circle with its on-circle sections over an arc
of the most they can wrap (:func:`search.wrapped_angle`: each at its longest, capped at one
turn), wherever on the circle it starts.  The circle is sampled every
:data:`CIRCLE_STEP_CM` at most; a sample is blocked when the tube around it (radius
``w/2 + clearance``) reaches an obstacle (:meth:`obstacles.ObstacleModel.blocked_points`).  An
arc that misses every blocked sample lies inside one gap between consecutive blocked samples,
so when every gap is shorter than the wrap, every wrap crosses an obstacle and the pair is
dropped before any member is computed (the drop is sound: only the samples are tested, and a
blocked sample is truly blocked).
"""

from __future__ import annotations

import math
from collections import Counter
from dataclasses import dataclass, field
from typing import Sequence

import numpy as np

from ..core.models import GraspModel
from ..core.robot import Robot
from ..objects.crosssections import Candidate
from ..objects.obstacles import ObstacleModel
from .search import CircleSearch, wrapped_angle
from .stats import WorldStats

#: Largest spacing of the samples of a circle tested against the obstacles, cm.
CIRCLE_STEP_CM = 0.5


def circle_points(candidate: Candidate) -> np.ndarray:
    """Samples of the object circle, evenly spaced by at most :data:`CIRCLE_STEP_CM`, (K, 3) cm."""
    circle = candidate.circle
    count = max(72, math.ceil(2 * math.pi * circle.radius / CIRCLE_STEP_CM))
    n = np.asarray(circle.normal, dtype=float)
    u = np.cross(n, np.eye(3)[int(np.argmin(np.abs(n)))])
    u /= np.linalg.norm(u)
    v = np.cross(n, u)
    angles = 2 * math.pi * np.arange(count) / count
    return circle.center + circle.radius * (np.outer(np.cos(angles), u) + np.outer(np.sin(angles), v))


def wrap_blockers(blocked: np.ndarray, wrap_rad: float) -> bool:
    """Whether every arc of ``wrap_rad`` on the sampled circle covers a blocked sample
    (``blocked``: (K,) bool, samples evenly spaced): every gap between blocked samples is
    shorter than the wrap."""
    hits = np.nonzero(blocked)[0]
    if len(hits) == 0:
        return False
    step = 2 * math.pi / len(blocked)
    gaps = np.diff(np.append(hits, hits[0] + len(blocked))) * step
    return bool(np.max(gaps) < wrap_rad - 1e-9)


@dataclass
class Walled:
    """The pairs the world's screen dropped.

    Attributes
    ----------
    pairs : int
        (circle, model) pairs whose every wrap crosses an obstacle.
    by : Counter
        Obstacle name -> the dropped pairs whose circle it blocks somewhere.
    """

    pairs: int = 0
    by: Counter = field(default_factory=Counter)


def drop_walled(
    pairs: list[tuple[Candidate, int]], robot: Robot, world: ObstacleModel | None
) -> tuple[list[tuple[Candidate, int]], Walled]:
    """The pairs with a wrap free of the obstacles, and what was dropped (:class:`Walled`)."""
    walled = Walled()
    if world is None:
        return pairs, walled
    base = world.base_blocker(robot.width)
    if base is not None:  # every configuration starts in it
        return [], Walled(len(pairs), Counter({world.names[base]: len(pairs)}))
    kept = []
    blocked: dict[int, np.ndarray] = {}
    for candidate, number in pairs:
        key = id(candidate)
        if key not in blocked:
            blocked[key] = world.blocked_points(circle_points(candidate), world.radius(robot.width))
        which = blocked[key]
        angle = wrapped_angle(robot, GraspModel(number, robot.n_sections), candidate.circle.radius)
        if wrap_blockers(which >= 0, angle):
            walled.by.update(world.names[k] for k in sorted(set(which[which >= 0].tolist())))
            walled.pairs += 1
        else:
            kept.append((candidate, number))
    return kept, walled


def _names(names: Sequence[str], world: ObstacleModel) -> str:
    said = ["the support" if n in world.support_names else n for n in names]
    return said[0] if len(said) == 1 else f"{', '.join(said[:-1])} or {said[-1]}"


def world_reason(
    world: ObstacleModel | None, robot: Robot, screened: int, walled: Walled, searches: list[CircleSearch]
) -> str | None:
    """Why nothing was found when the obstacles decided it, in words with numbers (None when
    they did not: the object's own reason holds)."""
    if world is None:
        return None
    base = world.base_blocker(robot.width)
    if base is not None:
        name = _names([world.names[base]], world)
        if world.clearance > 0 and world.blocked_points(np.zeros((1, 3)), robot.width / 2)[0] < 0:
            # only the clearance reaches it: the base is not in it
            return (
                f"the arm's base is within w/2 + clearance = {world.radius(robot.width):g} cm of {name}: every "
                "configuration comes nearer it than the clearance"
            )
        return f"the arm's base lies in {name}: every configuration crosses it"
    if screened and walled.pairs == screened:
        names = [n for n in world.names if walled.by.get(n)]
        return f"every wrap of the {walled.pairs} circles crosses {_names(names, world)}"
    blocked = Counter[str]()
    for s in searches:
        blocked.update(s.blocked)
    if blocked and not any(s.free for s in searches):
        tried, sunk = sum(s.tried for s in searches), sum(s.discarded + sum(s.penetrating.values()) for s in searches)
        counts = ", ".join(f"{n}: {blocked[n]}" for n in world.names if blocked.get(n))
        rest = f"; the others penetrate the object deeper than delta = {robot.delta:g} cm" if sunk else ""
        return (
            f"of {tried} configurations on {len(searches)} circle(s), {sum(blocked.values())} cross "
            f"{_names([n for n in world.names if blocked.get(n)], world)} ({counts}){rest}"
        )
    return None


def world_stats(world: ObstacleModel | None, walled: Walled, searches: list[CircleSearch]) -> WorldStats | None:
    """The world's counts for the result's ``stats`` (None without obstacles): pairs dropped by
    the screen, and per obstacle the members it blocked."""
    if world is None:
        return None
    blocked = Counter[str]()
    for s in searches:
        blocked.update(s.blocked)
    return WorldStats(walled.pairs, {n: blocked.get(n, 0) for n in world.names})
