"""From an object to ranked grasps (the paper's whole pipeline).

1. candidate object circles from cross-sections (:mod:`crosssections`);
2. a fast screen per (circle, model): for Model 1 of a 3-section arm the
   closed-form :func:`exact.first_solution` (about 1 ms), for Model 2 the
   co-spherical construction; other cases go straight to the solver.
   Model 2 is over-determined (a generic circle has no exact solution), so
   the Model-2 circles nearest to admitting one (smallest
   :func:`exact.model2_measure`) get their cutting plane tilted locally
   (Nelder-Mead on two tilt angles) until the measure is as small as the cut
   allows, and are screened again;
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
from typing import Any

import numpy as np

from . import exact
from .circle import ObjectCircle, suitable_models
from .collision import ObjectModel, check_contact
from .crosssections import Candidate, CutReport, bounding_circle_of_cut, candidate_circles
from .models import GraspModel, check_configuration, on_circle_lengths
from .objects import GraspObject
from .problem import Problem
from .robot import Robot, octarm
from .solve import solve, without_timing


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
        cm (see :class:`collision.ContactReport`).
    penetration : (n,) float
        Depth of each section into the object, cm.
    plane_normal : (3,) float
    """

    model: GraspModel
    circle: Any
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
            "clearance": self.clearance,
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
        return json.dumps(self.to_dict(timing), indent=2)

    def plot(self, path: str, index: int = 0) -> Any:
        """Write a 3-D PNG of grasp ``index`` (see :func:`plot.plot_grasp`)."""
        from .plot import plot_grasp

        return plot_grasp(self, path, index)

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
    on = list(model.on_circle)
    length = sum(config[i, 1] for i in on) if config is not None else sum(on_circle_lengths(robot, model, radius))
    return min(length, 2 * math.pi * radius) / radius


def _screen(robot: Robot, candidate: Candidate, model_number: int) -> bool:
    """Cheap evidence that a (circle, model) pair admits a grasp."""
    model = GraspModel(model_number, robot.n_sections)
    if robot.n_sections == 3 and model_number == 1:
        return exact.first_solution(robot, candidate.circle) is not None
    if robot.n_sections == 3 and model_number == 2:
        return any(
            check_configuration(c, robot, model, candidate.circle).accepted
            for c in exact.model2_candidates(robot, candidate.circle)
        )
    return True


def refine_model2(
    obj: GraspObject, robot: Robot, candidate: Candidate, wrap: float, max_tilt: float = 0.35
) -> Candidate | None:
    """Tilt a cutting plane (about the grasp point) to bring its circle as
    close as it goes to admitting an exact Model-2 solution.

    Returns the refined candidate when its Model-2 construction is then
    accepted (within delta), else None.
    """
    from scipy.optimize import minimize

    u, v = ObjectCircle(np.zeros(3), candidate.plane_normal, 1.0).basis()
    grow = robot.width / 2 - robot.delta

    def circle_at(tilt: np.ndarray) -> ObjectCircle | None:
        if np.linalg.norm(tilt) > max_tilt:
            return None
        normal = candidate.plane_normal + tilt[0] * u + tilt[1] * v
        normal /= np.linalg.norm(normal)
        cut = bounding_circle_of_cut(obj.mesh, obj.point, normal)
        return None if cut is None else ObjectCircle(cut[0], normal, cut[1] + grow)

    def measure(tilt: np.ndarray) -> float:
        circle = circle_at(tilt)
        return 1.0 if circle is None else exact.model2_measure(circle)

    best = minimize(
        measure,
        np.zeros(2),
        method="Nelder-Mead",
        options={"xatol": 1e-4, "fatol": 1e-7, "maxfev": 60, "initial_simplex": [[0, 0], [0.05, 0], [0, 0.05]]},
    )
    circle = circle_at(best.x)
    if circle is None or 2 not in suitable_models(circle.radius, robot, wrap):
        return None
    refined = Candidate(circle.normal, circle.radius - grow, circle, (2,))
    return refined if _screen(robot, refined, 2) else None


def _solve_candidate(args: tuple) -> list[tuple[np.ndarray, float]]:
    """Solve one (circle, model); returns (config, residual) pairs (in a worker)."""
    robot, candidate, model_number, method, objective, starts, seed = args
    problem = Problem(robot, GraspModel(model_number, robot.n_sections), candidate.circle, name="circle")
    try:
        result = solve(problem, method=method, objective=objective, starts=starts, seed=seed)
    except ValueError:  # the method does not handle this model
        result = solve(problem, method="nlp", objective=objective, starts=starts, seed=seed)
    return [(s.config, s.check.residual) for s in result.solutions]


def grasp(target: Any, robot: Robot | None = None, grasp_point: Any = None, **options: Any) -> GraspResult:
    """Grasps of a mesh: a path (mesh file or TOML ``[object]``), a
    ``trimesh.Trimesh`` in the base frame (cm), or a :class:`objects.GraspObject`.

    ``options`` go to :func:`grasp_object` (planes, wrap, method, objective,
    top, workers, time_limit ...).
    """
    from pathlib import Path

    import trimesh

    from .objects import load_object, make_object

    point = None if grasp_point is None else np.asarray(grasp_point, dtype=float)
    if isinstance(target, GraspObject):
        obj = target
    elif isinstance(target, trimesh.Trimesh):
        obj = make_object(target, grasp_point=point)
    elif isinstance(target, (str, Path)):
        obj = load_object(target, grasp_point=point)
    else:
        raise TypeError(f"grasp() takes a path, a trimesh.Trimesh or a GraspObject, not {type(target).__name__}")
    return grasp_object(obj, robot=robot, **options)


def grasp_object(
    obj: GraspObject,
    robot: Robot | None = None,
    planes: int = 256,
    wrap: float = 1.0,
    method: str = "nlp",
    objective: str = "max-wrap",
    top: int = 5,
    max_solves: int | None = None,
    workers: int = 1,
    starts: int = 4,
    seed: int = 0,
    refine: int = 4,
    progress: bool = False,
    time_limit: float | None = None,
) -> GraspResult:
    """Ranked, verified, penetration-free grasps of an object.

    Parameters
    ----------
    obj : GraspObject
    robot : Robot, optional
        The OctArm by default.
    planes : int
        Cutting planes through the grasp point.
    wrap : float
        The paper's coefficient a in (0, 2].
    method, objective : str
        Passed to :func:`solve.solve`.
    top : int
        Grasps to return.
    max_solves : int, optional
        Largest number of (circle, model) pairs solved (default ``4 * top``).
    workers : int
        Processes for the solves.
    refine : int
        Model-2 circles whose plane is tilted towards an exact solution.
    progress : bool
        Show a progress bar (tqdm, on stderr) over the screened circles.
    time_limit : float, optional
        Seconds after which no further circle is solved; the grasps found so
        far are returned with status ``"partial"``.
    """
    started = time.perf_counter()
    robot = octarm() if robot is None else robot
    candidates, report = candidate_circles(obj, robot, planes, wrap)
    pairs = []
    for cand in candidates:
        for m in cand.models:
            pairs.append((cand, m))
    iterator = pairs
    if progress:
        from tqdm import tqdm

        iterator = tqdm(pairs, desc=f"{obj.name}: screening circles", unit="circle", leave=False)
    screened = [(c, m) for c, m in iterator if _screen(robot, c, m)]
    refined = 0
    if robot.n_sections == 3 and refine > 0:
        passed = {id(c) for c, m in screened if m == 2}
        failed = [c for c, m in pairs if m == 2 and id(c) not in passed]
        failed.sort(key=lambda c: exact.model2_measure(c.circle))
        for cand in failed[:refine]:
            better = refine_model2(obj, robot, cand, wrap)
            if better is not None:
                screened.append((better, 2))
                refined += 1
    screened.sort(key=lambda cm: -_wrap_angle(robot, GraspModel(cm[1], robot.n_sections), cm[0].circle.radius))
    budget = max_solves if max_solves is not None else 4 * top
    model_obj = ObjectModel(obj.mesh)
    grasps: list[Grasp] = []
    rejected = solved = 0
    queue = screened[:budget]
    jobs = [(robot, c, m, method, objective, starts, seed) for c, m in queue]
    stopped = False
    if workers > 1 and len(jobs) > 1:
        with ProcessPoolExecutor(max_workers=workers) as pool:
            outcomes = list(pool.map(_solve_candidate, jobs))
    else:
        outcomes = []
        stopped = False
        for job in jobs:
            if time_limit is not None and time.perf_counter() - started > time_limit:
                stopped = True
                break
            outcomes.append(_solve_candidate(job))
            ok_so_far = sum(1 for o in outcomes for _ in o)
            if ok_so_far >= 3 * top and len(outcomes) >= top:
                break  # enough candidates for the ranking
    for (cand, m), found in zip(queue, outcomes):
        solved += 1
        model = GraspModel(m, robot.n_sections)
        for config, residual in found:
            contact = check_contact(model_obj, config, robot.width, robot.delta, model.first_on_circle)
            if not contact.accepted:
                rejected += 1
                continue
            grasps.append(
                Grasp(
                    model,
                    cand.circle,
                    config,
                    residual,
                    _wrap_angle(robot, model, cand.circle.radius, config),
                    contact.clearance,
                    contact.contact_length,
                    contact.penetration,
                    cand.plane_normal,
                )
            )
    # Rank: most wrap first, then the tighter approach (smaller clearance >= -delta), then more contact.
    grasps.sort(
        key=lambda g: (
            -round(g.wrap_angle, 6),
            abs(g.clearance) if math.isfinite(g.clearance) else 1e9,
            -g.contact_length,
        )
    )
    grasps = grasps[:top]
    stats = {
        "pairs": len(pairs),
        "screened_feasible": len(screened),
        "model2_refined": refined,
        "solved": solved,
        "rejected_by_fcl": rejected,
    }
    status = "partial" if stopped else ("ok" if grasps else "infeasible")
    result = GraspResult(status, obj, robot, grasps, report, stats)
    result.seconds = time.perf_counter() - started
    return result
