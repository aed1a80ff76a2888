"""What the solvers return: verified solutions, results, comparisons.

These are plain value types with their JSON and table output; they import no
solver, so that pictures (:mod:`plot`), the CLI and scripts can use them
without pulling the solving machinery in.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..core.models import Check
from ..core.problem import Problem
from ..core.stats import Stats
from ..viz.plot import plot_family_map, plot_solutions, plot_violation


def without_timing(data: Any) -> Any:
    """A copy of JSON-ready data without wall times: keys ``seconds`` and
    ``*_ms`` at any depth."""
    if isinstance(data, dict):
        return {k: without_timing(v) for k, v in data.items() if k != "seconds" and not k.endswith("_ms")}
    if isinstance(data, list):
        return [without_timing(v) for v in data]
    return data


def finite_or_none(value: float) -> float | None:
    """``value`` as a float, or None (JSON null) when it is NaN or infinite:
    for fields where a missing measurement is a documented answer.  Every
    JSON of the package is dumped with ``allow_nan=False``, so that any other
    non-finite value fails loudly instead of writing invalid JSON."""
    value = float(value)
    return value if math.isfinite(value) else None


@dataclass
class Solution:
    """A verified grasping configuration.

    Attributes
    ----------
    config : (n, 3) float
        Rows ``(kappa [1/cm], s [cm], phi [rad])``, each section written with
        kappa >= 0 where its range allows.
    family : int
        Family label (0 = largest family).
    check : Check
        The independent re-check (residual and deviation in cm, tangency in rad).
    objective : float
        The NLP's objective value (NaN for methods without one).
    wrap_cm : float
        Arm length on the object circle (the on-circle sections' lengths), cm;
        NaN (null in JSON) when not measured.
    """

    config: np.ndarray
    family: int
    check: Check
    objective: float = math.nan
    wrap_cm: float = math.nan

    def to_dict(self) -> dict[str, Any]:
        return {
            "config": [[float(v) for v in row] for row in self.config],
            "family": int(self.family),
            "residual": self.check.residual,
            "tangency_rad": self.check.tangency,
            "deviation_cm": self.check.deviation,
            "wrap_cm": finite_or_none(self.wrap_cm),
        }


@dataclass
class Result:
    """The answer to a problem.

    Attributes
    ----------
    status : str
        ``"ok"``, ``"infeasible"``, or ``"partial"`` when ``time_limit``
        stopped the search (the solutions found so far are returned).
    problem : Problem
    method, objective : str
    seconds : float
        Wall time of :func:`solver.solve`.
    solutions : list of Solution
    rejected : int
        Configurations a solver produced that failed the re-check.
    stats : Stats
        Method-specific counts (:mod:`solving.stats`: IPOPT calls, successes, median ms ...;
        read like a dict, ``stats["ipopt_calls"]``) and
        ``family_method``: ``"map"`` (families are connected pieces of the
        exact (k1, phi1) map: Model 1 of a 3-section arm), ``"pin"`` (every
        root at a pin is its own family) or ``"distinct"`` (no map: each
        distinct shape is reported on its own; for an over-determined model
        these are the separate least-violation configurations).
    """

    status: str
    problem: Problem
    method: str
    objective: str
    seconds: float
    solutions: list[Solution] = field(default_factory=list)
    rejected: int = 0
    stats: Stats = field(default_factory=Stats)

    @property
    def families(self) -> int:
        return len({s.family for s in self.solutions})

    def to_dict(self, timing: bool = True) -> dict[str, Any]:
        """JSON-ready fields; ``timing=False`` leaves out wall times (``seconds``
        and every ``*_ms`` count), so that equal seeds give equal bytes."""
        out = {
            "status": self.status,
            "model": self.problem.model.number,
            "situation": "special" if self.problem.model.special else "general",
            "method": self.method,
            "objective": self.objective,
            "seconds": round(self.seconds, 6),
            "families": self.families,
            "rejected": self.rejected,
            "circle": self.problem.circle.to_dict(),
            "solutions": [s.to_dict() for s in self.solutions],
            "stats": self.stats.to_dict(),
        }
        return out if timing else without_timing(out)

    def to_json(self, timing: bool = True) -> str:
        return json.dumps(self.to_dict(timing), indent=2, allow_nan=False)

    def __str__(self) -> str:
        return self.table()

    def plot(self, path: str | Path) -> Path:
        """Write a 3-D PNG of the solutions and the object circle."""
        title = f"{self.problem.name}: {self.problem.model.label}, {len(self.solutions)} solution(s)"
        configs = [s.config for s in self.solutions]
        return plot_solutions(self.problem.circle, configs, [s.family for s in self.solutions], title, path)

    def scene(self, path: str | Path, index: int = 0) -> Path:
        """Write solution ``index`` (0 = the first) and the object circle as a 3-D scene,
        ``.glb`` or ``.html`` (:func:`scene.write_scene`; no mesh: a problem has only its
        circle).  No solution: the circle and the arm's base alone."""
        from ..viz.scene import write_scene  # deferred: trimesh, which solving never needs

        config = self.solutions[min(index, len(self.solutions) - 1)].config if self.solutions else None
        return write_scene(path, None, config, self.problem.robot, self.problem.circle, name=self.problem.name)

    def table(self) -> str:
        """A readable table, one row per solution."""
        p = self.problem
        # without a family map each distinct solution is its own "family": say so, not a count of families
        distinct = self.stats.get("family_method") == "distinct"
        found = f"{len(self.solutions)} " + (
            "distinct solution(s) (no family map)" if distinct else f"solution(s) in {self.families} family(ies)"
        )
        head = f"{p.name}: {p.model.label}, {self.method}, objective {self.objective}: {self.status}, {found}, "
        head += f"{self.seconds:.3f} s"
        if not self.solutions:
            return head
        n = p.robot.n_sections
        cols = ["fam"] + [f"{v}{i + 1}" for i in range(n) for v in ("k", "s", "phi")] + ["residual_cm"]
        lines = [head, "  ".join(f"{c:>8}" for c in cols)]
        for s in self.solutions:
            vals = [f"{s.family:>8d}"]
            for row in s.config:
                vals += [f"{row[0]:>8.4f}", f"{row[1]:>8.2f}", f"{row[2]:>8.3f}"]
            vals.append(f"{s.check.residual:>11.2e}")
            lines.append("  ".join(vals))
        return "\n".join(lines)


def family_ids(ids: list[int]) -> str:
    """``{0,2}``: family ids as the comparison tables print them."""
    return "{" + ",".join(str(i) for i in ids) + "}"


@dataclass
class Comparison:
    """Results of every method on one problem.

    Attributes
    ----------
    problem : Problem
    results : dict
        Method name to :class:`Result` (or to the one-line reason the method
        does not apply).
    union : int
        Families found by at least one method.
    found : dict
        Method name to the sorted union family ids it found.
    map_nodes : (N, 3, 3) float or None
        The reference map's solutions (for plots).
    map_labels : (N,) int or None
    """

    problem: Problem
    results: dict[str, Result | str]
    union: int = 0
    found: dict[str, list[int]] = field(default_factory=dict)
    map_nodes: np.ndarray | None = None
    map_labels: np.ndarray | None = None

    @property
    def missed(self) -> dict[str, list[int]]:
        return {m: sorted(set(range(self.union)) - set(ids)) for m, ids in self.found.items()}

    def to_dict(self, timing: bool = True) -> dict[str, Any]:
        methods: dict[str, Any] = {}
        for name, res in self.results.items():
            methods[name] = (
                res.to_dict(timing) if isinstance(res, Result) else {"status": "not-applicable", "reason": res}
            )
        return {
            "model": self.problem.model.number,
            "union_families": self.union,
            "found": self.found,
            "missed": self.missed,
            "methods": methods,
        }

    def to_json(self, timing: bool = True) -> str:
        return json.dumps(self.to_dict(timing), indent=2, allow_nan=False)

    def plot(self, path: str | Path) -> Path:
        """Write a PNG: the families map where there is one (Model 1 of a 3-section arm,
        :func:`plot.plot_family_map`), else each method's configurations with their
        tangency mismatch and deviation (:func:`plot.plot_violation`)."""
        if self.map_nodes is None:
            found = {
                name: [(s.config, s.check.tangency, s.check.deviation) for s in res.solutions]
                for name, res in self.results.items()
                if isinstance(res, Result)
            }
            return plot_violation(self.problem, found, path)
        marks = {
            name: np.array([[s.config[0, 2], s.config[0, 0]] for s in res.solutions])
            for name, res in self.results.items()
            if isinstance(res, Result) and res.solutions
        }
        return plot_family_map(self.problem, self.map_nodes, self.map_labels, marks, path)

    def table(self) -> str:
        lines = [
            f"{self.problem.name}: {self.problem.model.label}, {self.union} family(ies) in the union",
            f"{'method':<7} {'seconds':>8} {'solutions':>9} {'families':>8} {'max_residual_cm':>15}  found  missed",
        ]
        for name, res in self.results.items():
            if not isinstance(res, Result):
                lines.append(f"{name:<7} {'':>8} {'':>9} {'':>8} {'':>15}  not applicable: {res}")
                continue
            worst = max((s.check.residual for s in res.solutions), default=float("nan"))
            lines.append(
                f"{name:<7} {res.seconds:>8.3f} {len(res.solutions):>9d} {res.families:>8d} {worst:>15.2e}  "
                f"{family_ids(self.found.get(name, []))}  {family_ids(self.missed.get(name, []))}"
            )
        return "\n".join(lines)
