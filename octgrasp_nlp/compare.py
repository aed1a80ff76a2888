"""Every method on one problem, side by side.

Families are compared on one reference: for Model 1 of a 3-section arm, the
exact method's fine (k1, phi1) map (:func:`familymap.adaptive_map`); a method's
solution belongs to the map family of its nearest map node (within
``LINK_CM`` of section end points).  A solution near no map node opens a
family of its own (so the exact map is not trusted blindly either).  For the
other problems, solutions of all methods whose shapes lie within
``LINK_CM`` are one family.  ``missed`` lists, per method, the families of
the union it found no solution in.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .families import shape_features
from .problem import Problem
from .solve import LINK_CM, METHODS, Result, _map, _uses_map, solve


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
        return json.dumps(self.to_dict(timing), indent=2)

    def plot(self, path: str) -> Any:
        """Write the families map PNG (see :func:`plot.plot_family_map`)."""
        from .plot import plot_family_map

        return plot_family_map(self, path)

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
                f"{_ids(self.found.get(name, []))}  {_ids(self.missed.get(name, []))}"
            )
        return "\n".join(lines)


def _ids(ids: list[int]) -> str:
    return "{" + ",".join(str(i) for i in ids) + "}"


def compare(problem: Problem, methods: tuple[str, ...] = METHODS, seed: int = 0, starts: int = 16) -> Comparison:
    """Run every method on ``problem`` in this process and relate their families.

    Parameters
    ----------
    problem : Problem
    methods : tuple of str
    seed, starts : int
        For the NLP's Sobol starts.
    """
    results: dict[str, Result | str] = {}
    for method in methods:
        try:
            results[method] = solve(problem, method=method, seed=seed, starts=starts)
        except NotImplementedError as exc:
            results[method] = str(exc)
        except ValueError as exc:  # the method does not handle this model
            results[method] = str(exc)
    comparison = Comparison(problem, results)
    solved = {m: r for m, r in results.items() if isinstance(r, Result)}
    if _uses_map(problem):
        sol, labels = _map(problem, {}, None)
        comparison.map_nodes, comparison.map_labels = sol.configs, labels
        ref_feats = shape_features(sol.configs).reshape(len(sol.configs), -1, 3)
        next_id = int(labels.max()) + 1 if len(labels) else 0
        extra: list[np.ndarray] = []  # shapes of families off the map
        for name, res in solved.items():
            ids = set()
            for s in res.solutions:
                feats = shape_features(s.config[None]).reshape(-1, 3)
                fam = None
                if len(ref_feats):
                    d = np.max(np.linalg.norm(ref_feats - feats, axis=-1), axis=-1)
                    if d.min() <= LINK_CM:
                        fam = int(labels[int(np.argmin(d))])
                if fam is None:
                    for k, shape in enumerate(extra):
                        if np.max(np.linalg.norm(shape - feats, axis=-1)) <= LINK_CM:
                            fam = next_id + k
                    if fam is None:
                        extra.append(feats)
                        fam = next_id + len(extra) - 1
                ids.add(fam)
            comparison.found[name] = sorted(ids)
        used = sorted(set().union(*comparison.found.values())) if comparison.found else []
        # Number the union 0.. (map families no method found are not counted).
        renumber = {f: i for i, f in enumerate(used)}
        comparison.found = {m: [renumber[f] for f in ids] for m, ids in comparison.found.items()}
        comparison.union = len(used)
        return comparison
    shapes: list[np.ndarray] = []
    for name, res in solved.items():
        ids = set()
        for s in res.solutions:
            feats = shape_features(s.config[None]).reshape(-1, 3)
            match = [k for k, shape in enumerate(shapes) if np.max(np.linalg.norm(shape - feats, axis=-1)) <= LINK_CM]
            if match:
                ids.add(match[0])
            else:
                shapes.append(feats)
                ids.add(len(shapes) - 1)
        comparison.found[name] = sorted(ids)
    comparison.union = len(shapes)
    return comparison
