"""Every method on one problem, side by side: :func:`compare`.

Families are compared on one reference: for Model 1 of a 3-section arm, the
exact method's fine (k1, phi1) map (:func:`familymap.family_map`); a method's
solution belongs to the map family of its nearest map node (within
:data:`families.LINK_CM` of section end points).  A solution near no map node
opens a family of its own (so the exact map is not trusted blindly either).
For the other problems, solutions of all methods whose shapes lie within
``LINK_CM`` are one family.  ``missed`` lists, per method, the families of
the union it found no solution in.
"""

from __future__ import annotations

import numpy as np

from ..core.errors import UnsupportedMethod
from ..core.models import COSPHERICAL, structure
from ..core.options import METHODS
from ..core.problem import Problem
from ..exact.families import LINK_CM, nearest_shape, shape_points
from ..exact.familymap import FamilyMap, family_map
from ..runtime.serial import serialised
from .results import Comparison, Result
from .solver import solve


class _UnionFamilies:
    """Family ids of the union: the map's families first, then one id per
    distinct shape found off the map (or, without a map, per distinct shape)."""

    def __init__(self, fmap: FamilyMap | None) -> None:
        self.fmap = fmap
        self.first_extra = fmap.n_families if fmap is not None else 0
        self.extra: list[np.ndarray] = []  # (m, 3) end points of shapes off the map

    def family(self, config: np.ndarray) -> int:
        fam = self.fmap.family_of(config) if self.fmap is not None else None
        if fam is not None:
            return fam
        points = shape_points(config[None])[0]
        known = nearest_shape(np.array(self.extra), points, LINK_CM) if self.extra else None
        if known is None:
            self.extra.append(points)
            known = len(self.extra) - 1
        return self.first_extra + known


@serialised
def compare(
    problem: Problem, methods: tuple[str, ...] = METHODS, seed: int = 0, starts: int | None = None
) -> Comparison:
    """Run every method on ``problem`` in this process and relate their families.

    Parameters
    ----------
    problem : Problem
    methods : tuple of str
    seed, starts : int
        For the NLP's Sobol starts (None: the default, :meth:`options.SolveOptions.sobol_starts`).
    """
    results: dict[str, Result | str] = {}
    for method in methods:
        try:
            results[method] = solve(problem, method=method, seed=seed, starts=starts)
        except UnsupportedMethod as exc:
            results[method] = str(exc)
    comparison = Comparison(problem, results)
    fmap = None
    if structure(problem.robot, problem.model) == COSPHERICAL:
        fmap = family_map(problem.robot, problem.circle)
        comparison.map_nodes, comparison.map_labels = fmap.nodes.configs, fmap.labels
    union = _UnionFamilies(fmap)
    for name, res in results.items():
        if isinstance(res, Result):
            comparison.found[name] = sorted({union.family(s.config) for s in res.solutions})
    # Number the union 0.. (map families no method found are not counted).
    used = sorted(set().union(*comparison.found.values())) if comparison.found else []
    renumber = {f: i for i, f in enumerate(used)}
    comparison.found = {m: [renumber[f] for f in ids] for m, ids in comparison.found.items()}
    comparison.union = len(used)
    return comparison
