"""Conic programs: linear objectives over equalities, inequalities and second-order cones (Clarabel).

The holding analysis (:mod:`holding`) asks small second-order cone programs
(SOCPs) of every grasp: the least squeeze that holds a weight within exact
Coulomb cones, and the largest weight the arm's limits allow.  They are
written here in Clarabel's standard form,

    minimise c.x  subject to  A x + s = b,  s in K,

K a product of the zero cone (equalities), the non-negative orthant
(inequalities) and second-order cones ``{(u, v) : u >= |v|}``, and handed to
Clarabel directly (an interior-point solver in Rust, cvxpy's default for
SOCPs).  cvxpy would build the same standard form from a modelling
expression, but its canonicalisation costs about 0.6-1 s a problem here, a
hundred times the solve (``benchmarks/bench_hold.py``), for problems whose
structure is fixed: the tests compare these programs with cvxpy's
formulation of the same physics.  Clarabel is deterministic: the same
program gives the same bits in any process.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import clarabel
import numpy as np
import scipy.sparse as sp

#: Clarabel's statuses taken as an answer (AlmostSolved: the reduced accuracy of its
#: tolerances' "almost" values, 1e-4 relative, still far below the figures' rounding).
SOLVED = ("Solved", "AlmostSolved")
INFEASIBLE = ("PrimalInfeasible", "AlmostPrimalInfeasible")
UNBOUNDED = ("DualInfeasible", "AlmostDualInfeasible")
#: Clarabel's settings tried in turn, (iterative refinement, equilibration), until one gives a
#: status above.  Refinement of the KKT solves halves the speed of these programs and moves
#: their answers by about 1e-10 relative, so it is the second try.  Equilibration (Ruiz
#: scaling of the data) makes some small programs stop with NumericalError or
#: InsufficientProgress that solve without it (Clarabel.rs issue 217, open in 2026; seen on a
#: payload program of pybullet's random_urdfs/198: NumericalError at iteration 10, solved in
#: 13 without equilibration, 2.5017 N): the last try.
ATTEMPTS = ((False, True), (True, True), (True, False))


@dataclass(frozen=True)
class ConicSolution:
    """What a conic program gave.

    Attributes
    ----------
    status : str
        ``"solved"``, ``"infeasible"`` (no point satisfies the constraints),
        ``"unbounded"`` (the objective decreases without bound) or
        ``"failed"`` (the solver stopped without an answer: iterations,
        numerics).
    x : (n,) float
        The solution; NaN unless solved.
    value : float
        ``c.x`` at it; NaN unless solved.
    z : (rows,) float
        The dual variables of the constraints, in the order they were added (Clarabel's
        sign: ``A^T z + c = 0`` at the optimum); when infeasible, Clarabel's certificate of
        it (``A^T z = 0``, ``b.z < 0``, z in the dual cones; its caller checks it before
        relying on it); NaN otherwise.
    """

    status: str
    x: np.ndarray
    value: float
    z: np.ndarray


class ConicProgram:
    """A conic program over ``n`` variables, built block by block from sparse triplets.

    Each block is given as ``(rows, columns, values)`` of its matrix, rows counted from 0
    within the block (array_like of equal lengths), and its right-hand side.

    Parameters
    ----------
    n : int
        Number of variables.
    """

    def __init__(self, n: int) -> None:
        self.n = n
        self._rows: list[np.ndarray] = []
        self._cols: list[np.ndarray] = []
        self._vals: list[np.ndarray] = []
        self._rhs: list[np.ndarray] = []
        self._cones: list = []
        self._count = 0

    def _add(self, rows, cols, vals, rhs, sign: float) -> None:
        rhs = np.asarray(rhs, dtype=float).ravel()
        self._rows.append(np.asarray(rows, dtype=np.int64).ravel() + self._count)
        self._cols.append(np.asarray(cols, dtype=np.int64).ravel())
        self._vals.append(sign * np.asarray(vals, dtype=float).ravel())
        self._rhs.append(rhs)
        self._count += len(rhs)

    def equal(self, rows, cols, vals, b) -> None:
        """``A x = b``, A of the triplets ((r,) b)."""
        self._add(rows, cols, vals, b, 1.0)
        self._cones.append(clarabel.ZeroConeT(len(np.ravel(b))))

    def at_most(self, rows, cols, vals, b) -> None:
        """``A x <= b``."""
        self._add(rows, cols, vals, b, 1.0)
        self._cones.append(clarabel.NonnegativeConeT(len(np.ravel(b))))

    def cones(self, rows, cols, vals, g, size: int) -> None:
        """Second-order cones of ``size`` rows each on ``e = F x + g`` (F of the triplets):
        for every block of ``size`` rows, ``e[0] >= |e[1:]|``."""
        count = len(np.ravel(g))
        if count % size:
            raise ValueError(f"cone rows ({count}) are not a multiple of the cone size {size}")
        self._add(rows, cols, vals, g, -1.0)  # s = g - (-F) x = e
        self._cones.extend(clarabel.SecondOrderConeT(size) for _ in range(count // size))

    def solve(self, cost) -> ConicSolution:
        """Minimise ``cost . x`` (Clarabel, quiet: :func:`solve_standard`)."""
        rows, cols, vals = (np.concatenate(part) for part in (self._rows, self._cols, self._vals))
        a = triplets_csc(rows, cols, vals, (self._count, self.n))
        return solve_standard(a, np.concatenate(self._rhs), self._cones, cost)


def solve_standard(a: sp.csc_matrix, b: np.ndarray, cones: list, cost) -> ConicSolution:
    """Minimise ``cost . x`` subject to ``b - A x`` in ``cones`` (Clarabel's standard form, its
    cone objects in row order), with Clarabel's settings of :data:`ATTEMPTS` in turn.

    Parameters
    ----------
    a : (m, n) sparse CSC float
    b : (m,) float
    cones : list of Clarabel cones (``ZeroConeT``, ``NonnegativeConeT``, ``SecondOrderConeT``)
    cost : (n,) float
    """
    m, n = a.shape
    cost = np.asarray(cost, dtype=float)
    for refine, equilibrate in ATTEMPTS:
        settings = clarabel.DefaultSettings()
        settings.verbose, settings.iterative_refinement_enable = False, refine
        settings.equilibrate_enable = equilibrate
        solution = clarabel.DefaultSolver(_no_quadratic(n), cost, a, b, cones, settings).solve()
        status = str(solution.status)
        if status in SOLVED + INFEASIBLE + UNBOUNDED:
            break
    if status in SOLVED:
        x = np.asarray(solution.x, dtype=float)
        return ConicSolution("solved", x, float(np.dot(cost, x)), np.asarray(solution.z, dtype=float))
    kind = "infeasible" if status in INFEASIBLE else "unbounded" if status in UNBOUNDED else "failed"
    z = np.asarray(solution.z, dtype=float) if kind == "infeasible" else np.full(m, np.nan)
    return ConicSolution(kind, np.full(n, np.nan), float("nan"), z)


def triplets_csc(rows: np.ndarray, cols: np.ndarray, vals: np.ndarray, shape: tuple[int, int]) -> sp.csc_matrix:
    """``scipy.sparse.csc_matrix((vals, (rows, cols)), shape)``, built directly: the entries
    sorted by column, then row, and repeated ones summed, as scipy's conversion gives them
    (the same matrix, the same bits where no entry repeats), in half its time for these small
    programs, where that conversion's checks cost more than the solve."""
    order = np.lexsort((rows, cols))
    rows, cols, vals = rows[order], cols[order], vals[order]
    if len(rows) > 1:
        key = cols * shape[0] + rows
        first = np.concatenate([[True], key[1:] != key[:-1]])
        if not first.all():
            vals = np.add.reduceat(vals, np.flatnonzero(first))
            rows, cols = rows[first], cols[first]
    indptr = np.zeros(shape[1] + 1, dtype=np.int64)
    np.cumsum(np.bincount(cols, minlength=shape[1]), out=indptr[1:])
    return sp.csc_matrix((vals, rows, indptr), shape=shape)


@lru_cache(maxsize=64)
def _no_quadratic(n: int) -> sp.csc_matrix:
    """The zero (n, n) quadratic term of a linear program (Clarabel copies it: shared)."""
    return sp.csc_matrix((n, n))
