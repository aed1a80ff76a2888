"""From an object to ranked grasps (the paper's whole pipeline).

1. candidate object circles from cross-sections (:mod:`crosssections`);
2. a fast screen per (circle, model) (:mod:`screening`);
3. circles are ranked by the wrap angle their model can give (on-circle arc
   length over the radius, capped at one turn), and solved in that order with
   the chosen method and objective until ``top`` grasps survive the filter
   (at most ``max_solves`` solves);
4. every configuration is filtered by FCL (:mod:`collision`): rejected when a
   section sinks into the object deeper than delta; the survivors carry their
   clearance and contact length.
"""

from __future__ import annotations

import json
import math
import time
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import trimesh

from .circle import ObjectCircle
from .collision import ObjectModel, check_contact
from .crosssections import Candidate, CutReport, candidate_circles
from .models import GraspModel, on_circle_lengths, supported_methods
from .objects import GraspObject, load_object, make_object
from .options import GraspOptions
from .plot import plot_grasp
from .problem import Problem
from .processes import die_with_parent
from .results import finite_or_none, without_timing
from .robot import Robot, octarm
from .screening import screened_pairs
from .solver import solve


@dataclass
class Grasp:
    """One verified grasp of an object.

    Attributes
    ----------
    model : GraspModel
    circle : ObjectCircle
    config : (n, 3) float
    residual : float
        Model conditions, cm (numpy re-check).
    wrap_angle : float
        On-circle arc length over the circle's radius, rad.
    clearance, contact_length : float
        cm (see :class:`collision.ContactReport`); the clearance is NaN (null
        in JSON) when no section precedes the circle (Model 3 of the OctArm).
    penetration : (n,) float
        Depth of each section into the object, cm.
    plane_normal : (3,) float
    """

    model: GraspModel
    circle: ObjectCircle
    config: np.ndarray
    residual: float
    wrap_angle: float
    clearance: float
    contact_length: float
    penetration: np.ndarray
    plane_normal: np.ndarray

    def to_dict(self) -> dict[str, Any]:
        return {
            "model": self.model.number,
            "circle": self.circle.to_dict(),
            "config": [[float(v) for v in row] for row in self.config],
            "residual": self.residual,
            "wrap_angle_rad": self.wrap_angle,
            "clearance": finite_or_none(self.clearance),  # null: no section before the circle to measure
            "contact_length_cm": self.contact_length,
            "penetration_cm": [float(p) for p in self.penetration],
            "plane_normal": [float(v) for v in self.plane_normal],
        }


@dataclass
class GraspResult:
    """Grasps of one object, ranked, and what the scan counted."""

    status: str
    object: GraspObject
    robot: Robot
    grasps: list[Grasp]
    report: CutReport
    stats: dict[str, Any] = field(default_factory=dict)
    seconds: float = 0.0

    def to_dict(self, timing: bool = True) -> dict[str, Any]:
        out = {
            "status": self.status,
            "object": self.object.name,
            "width": self.robot.width,
            "delta": self.robot.delta,
            "point": [float(v) for v in self.object.point],
            "point_source": self.object.point_source,
            "warnings": self.object.warnings,
            "seconds": round(self.seconds, 4),
            "planes": self.report.planes,
            "empty_cuts": self.report.empty,
            "out_of_reach": self.report.out_of_reach,
            "unsuitable": self.report.unsuitable,
            "suitable_per_model": {str(k): v for k, v in sorted(self.report.suitable.items())},
            "stats": self.stats,
            "grasps": [g.to_dict() for g in self.grasps],
        }
        return out if timing else without_timing(out)

    def to_json(self, timing: bool = True) -> str:
        return json.dumps(self.to_dict(timing), indent=2, allow_nan=False)

    def plot(self, path: str | Path, index: int = 0) -> Path:
        """Write a 3-D PNG of grasp ``index`` (0 = best; see :func:`plot.plot_grasp`)."""
        if not self.grasps:
            return plot_grasp(self.object.mesh, None, None, f"{self.object.name}: no grasp", path)
        index = min(index, len(self.grasps) - 1)
        grasp = self.grasps[index]
        title = (
            f"{self.object.name}: grasp {index} of {len(self.grasps)}, model {grasp.model.number}, "
            f"clearance {grasp.clearance:.2f} cm"
        )
        return plot_grasp(self.object.mesh, grasp.circle, grasp.config, title, path)

    def table(self) -> str:
        r = self.report
        head = (
            f"{self.object.name}: {self.status}, {len(self.grasps)} grasp(s); {r.planes} planes, "
            f"{r.empty} empty, {r.out_of_reach} out of reach, suitable per model "
            f"{dict(sorted(r.suitable.items()))}; {self.stats.get('solved', 0)} circles solved, "
            f"{self.stats.get('rejected_by_fcl', 0)} configurations rejected by FCL; {self.seconds:.2f} s"
        )
        lines = [head]
        if self.grasps:
            lines.append(
                f"{'#':>3} {'model':>5} {'radius':>7} {'wrap_rad':>8} {'clear_cm':>8} {'contact_cm':>10}  config"
            )
        for i, g in enumerate(self.grasps):
            cfg = " / ".join(f"{k:.4f},{s:.1f},{p:+.2f}" for k, s, p in g.config)
            lines.append(
                f"{i:>3} {g.model.number:>5} {g.circle.radius:>7.2f} {g.wrap_angle:>8.3f} "
                f"{g.clearance:>8.2f} {g.contact_length:>10.1f}  {cfg}"
            )
        return "\n".join(lines)


def _wrap_angle(robot: Robot, model: GraspModel, radius: float, config: np.ndarray | None = None) -> float:
    """On-circle arc length over the radius (capped at one turn), rad: of a
    configuration, or the most the model's sections can give."""
    on = list(model.on_circle)
    length = sum(config[i, 1] for i in on) if config is not None else sum(on_circle_lengths(robot, model, radius))
    return min(length, 2 * math.pi * radius) / radius


def _solve_candidate(args: tuple) -> list[tuple[np.ndarray, float]]:
    """Solve one (circle, model); returns (config, residual) pairs (in a worker)."""
    robot, candidate, model_number, method, objective, starts, seed = args
    model = GraspModel(model_number, robot.n_sections)
    problem = Problem(robot, model, candidate.circle, name="circle")
    # the chosen method where it handles the circle's model, else the NLP
    method = method if method in supported_methods(robot, model) else "nlp"
    result = solve(problem, method=method, objective=objective, starts=starts, seed=seed)
    return [(s.config, s.check.residual) for s in result.solutions]


def _solve_all(
    jobs: list[tuple], options: GraspOptions, started: float
) -> tuple[list[list[tuple[np.ndarray, float]]], bool]:
    """Solve the queued (circle, model) jobs: in a pool, or one after the
    other until enough candidates for the ranking or out of time.
    Returns the outcomes (in job order) and whether the time limit stopped it."""
    if options.workers > 1 and len(jobs) > 1:
        with ProcessPoolExecutor(max_workers=options.workers, initializer=die_with_parent) as pool:
            return list(pool.map(_solve_candidate, jobs)), False
    outcomes: list[list[tuple[np.ndarray, float]]] = []
    for job in jobs:
        if options.time_limit is not None and time.perf_counter() - started > options.time_limit:
            return outcomes, True
        outcomes.append(_solve_candidate(job))
        if sum(len(o) for o in outcomes) >= 3 * options.top and len(outcomes) >= options.top:
            break  # enough candidates for the ranking
    return outcomes, False


def _filtered(
    robot: Robot, model_obj: ObjectModel, queue: list[tuple[Candidate, int]], outcomes: list
) -> tuple[list[Grasp], int]:
    """The penetration filter over every solved configuration: the grasps
    that pass and the count of those rejected."""
    grasps: list[Grasp] = []
    rejected = 0
    for (cand, m), found in zip(queue, outcomes):
        model = GraspModel(m, robot.n_sections)
        for config, residual in found:
            contact = check_contact(model_obj, config, robot.width, robot.delta, model.first_on_circle)
            if not contact.accepted:
                rejected += 1
                continue
            wrap = _wrap_angle(robot, model, cand.circle.radius, config)
            grasps.append(
                Grasp(
                    model,
                    cand.circle,
                    config,
                    residual,
                    wrap,
                    contact.clearance,
                    contact.contact_length,
                    contact.penetration,
                    cand.plane_normal,
                )
            )
    return grasps, rejected


def grasp_object(obj: GraspObject, robot: Robot | None = None, progress: bool = False, **settings: Any) -> GraspResult:
    """Ranked, verified, penetration-free grasps of an object.

    Parameters
    ----------
    obj : GraspObject
    robot : Robot, optional
        The OctArm by default.
    progress : bool
        Show a progress bar (tqdm, on stderr) over the screened circles.
    **settings
        The fields of :class:`options.GraspOptions` (planes, wrap, method,
        objective, top, max_solves, workers, starts, seed, refine, time_limit).

    Returns
    -------
    GraspResult
    """
    options = GraspOptions(**settings)
    started = time.perf_counter()
    robot = octarm() if robot is None else robot
    candidates, report = candidate_circles(obj, robot, options.planes, options.wrap)
    screened, total, refined = screened_pairs(obj, robot, candidates, options.wrap, options.refine, progress)
    screened.sort(key=lambda cm: -_wrap_angle(robot, GraspModel(cm[1], robot.n_sections), cm[0].circle.radius))
    budget = options.max_solves if options.max_solves is not None else 4 * options.top
    queue = screened[:budget]
    jobs = [(robot, c, m, options.method, options.objective, options.starts, options.seed) for c, m in queue]
    outcomes, stopped = _solve_all(jobs, options, started)
    grasps, rejected = _filtered(robot, ObjectModel(obj.mesh), queue, outcomes)
    # Rank: most wrap first, then the tighter approach (smaller clearance >= -delta), then more contact.
    grasps.sort(
        key=lambda g: (
            -round(g.wrap_angle, 6),
            abs(g.clearance) if math.isfinite(g.clearance) else 1e9,
            -g.contact_length,
        )
    )
    stats = {
        "pairs": total,
        "screened_feasible": len(screened),
        "model2_refined": refined,
        "solved": len(outcomes),
        "rejected_by_fcl": rejected,
    }
    status = "partial" if stopped else ("ok" if grasps else "infeasible")
    result = GraspResult(status, obj, robot, grasps[: options.top], report, stats)
    result.seconds = time.perf_counter() - started
    return result


def grasp(target: Any, robot: Robot | None = None, grasp_point: Any = None, **settings: Any) -> GraspResult:
    """Grasps of a mesh: a path (mesh file or TOML ``[object]``), a
    ``trimesh.Trimesh`` in the base frame (cm), or a :class:`objects.GraspObject`.

    ``settings`` go to :func:`grasp_object` (planes, wrap, method, objective,
    top, workers, time_limit ...); a bad one is an InputError.
    """
    point = None if grasp_point is None else np.asarray(grasp_point, dtype=float)
    if isinstance(target, GraspObject):
        obj = target
    elif isinstance(target, trimesh.Trimesh):
        obj = make_object(target, grasp_point=point)
    elif isinstance(target, (str, Path)):
        obj = load_object(target, grasp_point=point)
    else:
        raise TypeError(f"grasp() takes a path, a trimesh.Trimesh or a GraspObject, not {type(target).__name__}")
    return grasp_object(obj, robot=robot, **settings)
