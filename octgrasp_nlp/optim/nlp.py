"""Grasping as a nonlinear program, solved by IPOPT through CasADi.

The NLP has all 3n configuration variables.  The OctArm ranges are its
bounds; the grasping model's circle conditions (:mod:`models`) are its
constraints; the object circle and a reference configuration are its
*parameters*, so one solver is built per (arm, model, objective) and then
called many times with new circles, pins (bounds with lo = hi) and starts.

Objectives (all in consistent units, dimensionless):

- ``feasible``: ``sum(((x - x_ref) / range)^2)``: the start is projected onto
  the solution set; with x_ref = the start, IPOPT finds the nearest grasp.
- ``max-wrap``: minus the on-circle arc length over one full turn, plus a
  small weight on section j-1's mean squared distance to the circle (the
  tie-break "tighter approach": all Model-1 grasps already wrap s3_max).
- ``min-s1``: s1 over its range.
- ``near``: the squared distance to x_ref in the metric of :mod:`metric`
  (canonical representation, phi differences wrapped), written exactly.

For over-determined models the squared tangency mismatch (cm^2 over r^2) is
the objective and the other objective, if any, only breaks ties (weight 1e-6).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from functools import lru_cache
from typing import Any

import casadi as ca
import numpy as np

from ..core.circle import ObjectCircle
from ..core.kinematics import casadi_chain, section_offset
from ..core.metric import squared_distance
from ..core.models import GraspModel, circle_conditions, on_circle_curvature, on_circle_lengths
from ..core.options import OBJECTIVES, check_choice
from ..core.robot import Robot
from ..runtime.interrupts import native_call

#: Quiet IPOPT; tolerances tight enough for 1e-6 cm residuals.  Most starts
#: are exact seeds, many of them at a bound (k1's upper bound): a small
#: initial barrier and bound push keep IPOPT from first pushing them inside
#: (12 -> 4 iterations on Table I row 1, measured).
DEFAULT_IPOPT_OPTIONS = {
    "ipopt.print_level": 0,
    "ipopt.sb": "yes",
    "print_time": 0,
    "ipopt.tol": 1e-10,
    "ipopt.constr_viol_tol": 1e-10,
    "ipopt.max_iter": 200,
    "ipopt.bound_push": 1e-9,
    "ipopt.bound_frac": 1e-9,
    "ipopt.mu_init": 1e-6,
}

_APPROACH_WEIGHT = 1e-2  # max-wrap: weight of the tighter-approach tie-break
_TIE_WEIGHT = 1e-6  # over-determined models: weight of the secondary objective
_APPROACH_FRACTIONS = (0.25, 0.5, 0.75)  # points of section j-1 whose distance to C is penalised


@dataclass
class Outcome:
    """One IPOPT call.

    Attributes
    ----------
    config : (n, 3) float
        The final iterate.
    success : bool
        IPOPT's own verdict (``stats()['success']``).
    status : str
        IPOPT's ``return_status``.
    iterations : int
    seconds : float
        Wall time of the call.
    objective : float
    """

    config: np.ndarray
    success: bool
    status: str
    iterations: int
    seconds: float
    objective: float


@dataclass
class GraspNLP:
    """An NLP for one arm, model and objective, built once.

    Parameters
    ----------
    robot : Robot
    model : GraspModel
    objective : str
        One of :data:`OBJECTIVES`.
    ipopt_options : dict
        Passed through to ``nlpsol`` (merged over the defaults).
    """

    robot: Robot
    model: GraspModel
    objective: str = "feasible"
    ipopt_options: dict = field(default_factory=dict)

    def __post_init__(self) -> None:
        check_choice(self.objective, OBJECTIVES, "objective")
        n = self.robot.n_sections
        model = self.model
        j = model.first_on_circle
        x = ca.SX.sym("x", 3 * n)
        center, normal = ca.SX.sym("c", 3), ca.SX.sym("n", 3)
        u, v = ca.SX.sym("u", 3), ca.SX.sym("v", 3)
        radius, kappa_on = ca.SX.sym("r"), ca.SX.sym("kappa_on")
        x_ref = ca.SX.sym("x_ref", 3 * n)
        params = ca.vertcat(center, normal, u, v, radius, kappa_on, x_ref)
        points, frames, _ = casadi_chain(x, n)
        R = frames[j]
        cond = circle_conditions(points[j], R[:, 0], R[:, 1], R[:, 2], kappa_on, center, normal, u, v, radius)

        g, lbg, ubg = [], [], []

        def add(expr: ca.SX, lo: float, hi: float) -> None:
            g.append(expr)
            lbg.append(lo)
            ubg.append(hi)

        tangency = (cond["tilt"] ** 2 + cond["radial"] ** 2) / radius**2
        if not model.over_determined:
            for e in cond["center"] + [cond["tilt_u"], cond["tilt_v"]]:
                add(e, 0.0, 0.0)
            least = None
        elif model.free_dof >= 3:
            for e in (cond["plane"], cond["radius"], cond["phi"]):
                add(e, 0.0, 0.0)
            add(cond["side"], 0.0, math.inf)
            least = tangency
        else:
            add(cond["side"], 0.0, math.inf)
            least = tangency + (cond["plane"] ** 2 + cond["radius"] ** 2 + cond["phi"] ** 2) / radius**2
        for a, b in model.tied:
            add(x[3 * b] - x[3 * a], 0.0, 0.0)
        on = list(model.on_circle)
        wrap = ca.sum1(ca.vertcat(*[x[3 * i + 1] for i in on]))
        if self.objective == "max-wrap":
            add(wrap / radius, -math.inf, 2 * math.pi)  # at most one full turn (radius is a parameter)

        lower, upper = self.robot.lower.reshape(-1), self.robot.upper.reshape(-1)
        scale = np.maximum(upper - lower, 1e-9)
        if self.objective == "feasible":
            secondary = ca.sumsqr((x - x_ref) / scale)
        elif self.objective == "near":
            secondary = squared_distance(x, x_ref, self.robot)
        elif self.objective == "min-s1":
            secondary = (x[1] - lower[1]) / scale[1] + 1e-8 * ca.sumsqr((x - x_ref) / scale)
        else:
            secondary = -wrap / (2 * math.pi * radius) + 1e-8 * ca.sumsqr((x - x_ref) / scale)
            if j >= 1:
                secondary += _APPROACH_WEIGHT * self._approach(x, points, frames, center, normal, radius, j - 1)
        f = secondary if least is None else least + _TIE_WEIGHT * secondary
        opts: dict[str, Any] = dict(DEFAULT_IPOPT_OPTIONS)
        opts.update(self.ipopt_options)
        self._solver = ca.nlpsol("grasp", "ipopt", {"x": x, "p": params, "f": f, "g": ca.vertcat(*g)}, opts)
        self._lbg = np.array(lbg, dtype=float)
        self._ubg = np.array(ubg, dtype=float)

    @staticmethod
    def _approach(x: ca.SX, points: list, frames: list, center: ca.SX, normal: ca.SX, radius: ca.SX, i: int) -> ca.SX:
        """Mean squared distance (over r^2) of points of section i to the circle."""
        total = ca.SX(0)
        for frac in _APPROACH_FRACTIONS:
            local = section_offset(x[3 * i], frac * x[3 * i + 1])
            point = points[i] + ca.mtimes(frames[i], ca.vertcat(*local))
            rel = point - center
            h = ca.dot(rel, normal)
            rho2 = ca.sumsqr(rel - h * normal)
            # (rho - r)^2 written without a square root: (rho^2 - r^2)^2 / (rho + r)^2 ~ /(2r)^2
            total += (h**2 + ((rho2 - radius**2) / (2 * radius)) ** 2) / radius**2
        return total / len(_APPROACH_FRACTIONS)

    def bounds(
        self, circle: ObjectCircle, pins: dict[int, float] | None = None
    ) -> tuple[np.ndarray, np.ndarray] | None:
        """Variable bounds for a circle: the robot's ranges, the on-circle
        sections' curvature fixed to +-1/r and their phi to 0 (after the
        first), their lengths fixed by the paper's rule unless the objective
        is max-wrap, tied sections' phi fixed to 0, and pins.

        Parameters
        ----------
        pins : dict, optional
            Flat variable index (0 = k1, 2 = phi1, ...) to value.

        Returns
        -------
        (lbx, ubx) : (3n,) float each, or None when no curvature of the
        on-circle sections fits the circle.
        """
        kappa_on = on_circle_curvature(self.robot, self.model, circle.radius)
        if kappa_on is None:
            return None
        lbx, ubx = self.robot.lower.reshape(-1).copy(), self.robot.upper.reshape(-1).copy()
        on = list(self.model.on_circle)
        lengths = on_circle_lengths(self.robot, self.model, circle.radius)
        for k, i in enumerate(on):
            lbx[3 * i] = ubx[3 * i] = kappa_on
            if k > 0:
                lbx[3 * i + 2] = ubx[3 * i + 2] = 0.0
            if self.objective != "max-wrap":
                lbx[3 * i + 1] = ubx[3 * i + 1] = lengths[k]
        for _a, b in self.model.tied:
            lbx[3 * b + 2] = ubx[3 * b + 2] = 0.0
        for index, value in (pins or {}).items():
            lbx[index] = ubx[index] = value
        return lbx, ubx

    def oracle(self) -> ca.Function:
        """The NLP as a CasADi function ``(x, p) -> (f, g)`` (for solvers of
        its own, such as :mod:`newton`'s warm re-solves)."""
        return self._solver.oracle()

    def constraint_bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """(lbg, ubg): the bounds of the constraints ``g``, copies."""
        return self._lbg.copy(), self._ubg.copy()

    def parameters(self, circle: ObjectCircle, x_ref: np.ndarray) -> np.ndarray:
        u, v = circle.basis()
        kappa_on = on_circle_curvature(self.robot, self.model, circle.radius)
        return np.concatenate([circle.center, circle.normal, u, v, [circle.radius, kappa_on], np.ravel(x_ref)])

    def solve(
        self,
        circle: ObjectCircle,
        start: np.ndarray,
        bounds: tuple[np.ndarray, np.ndarray],
        x_ref: np.ndarray | None = None,
    ) -> Outcome:
        """One IPOPT call from ``start`` ((n, 3) or (3n,) float)."""
        lbx, ubx = bounds
        x0 = np.clip(np.ravel(start), lbx, ubx)
        ref = x0 if x_ref is None else np.ravel(x_ref)
        started = time.perf_counter()
        with native_call():  # CasADi swallows a Ctrl-C inside IPOPT: raise it here (interrupts)
            sol = self._solver(x0=x0, p=self.parameters(circle, ref), lbx=lbx, ubx=ubx, lbg=self._lbg, ubg=self._ubg)
        seconds = time.perf_counter() - started
        stats = self._solver.stats()
        return Outcome(
            config=np.array(sol["x"]).reshape(self.robot.n_sections, 3),
            success=bool(stats["success"]),
            status=str(stats["return_status"]),
            iterations=int(stats.get("iter_count", -1)),
            seconds=seconds,
            objective=float(sol["f"]),
        )


@lru_cache(maxsize=32)
def cached_nlp(robot: Robot, model: GraspModel, objective: str, max_iterations: int | None = None) -> GraspNLP:
    """The NLP for (robot, model, objective) with the default IPOPT options
    (IPOPT's iterations capped at ``max_iterations`` when given), built on
    first use and then shared: building (~40 ms) costs far more than a warm
    IPOPT call (~1-2 ms)."""
    options = {} if max_iterations is None else {"ipopt.max_iter": int(max_iterations)}
    return GraspNLP(robot, model, objective, options)
