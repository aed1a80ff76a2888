"""Warm re-solves of a :class:`nlp.GraspNLP` by Newton steps on its KKT conditions.

When the object circle moves a little, the nearest grasp of a family moves a
little too, and the bounds active at the old answer (k1 at its upper bound,
often) stay active.  Then a few Newton steps on the KKT system of the NLP,
over the variables that are neither fixed nor at an active bound,

    [ H_FF  J_F^T ] [dx_F]     [ grad_F L ]
    [ J_F     0   ] [dlam] = - [ g - g_0  ]

(H the Hessian of the Lagrangian L = f + lam^T g, J the Jacobian of the
constraints), converge quadratically from the old answer: about 0.2 ms
against about 1.2 ms for an IPOPT call.  The active set is corrected on the
way (a variable that crosses a bound is held there; a held one whose bound
multiplier has the wrong sign is released), and the end point must be a
strict local minimum (reduced Hessian positive definite).  Anything else
(inequality constraints, a singular system, a long step, no convergence)
returns None, and the caller uses IPOPT.  The answer is re-checked by the
caller like any other (:func:`models.check_configuration`).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import casadi as ca
import numpy as np

from ..core.models import GraspModel
from ..core.robot import Robot
from .nlp import GraspNLP, cached_nlp

#: Converged when the Lagrangian's gradient and the constraints are below these.
GRADIENT_TOL = 1e-10
CONSTRAINT_TOL = 1e-10  # cm (the constraints' unit)
#: A held variable is released when its bound multiplier has the wrong sign beyond this.
RELEASE_TOL = 1e-9
#: A variable within this fraction of its range from a bound is at it.
AT_BOUND = 1e-7
#: A step longer than this fraction of any range is not a warm re-solve.
MAX_STEP = 0.2
MAX_ITERATIONS = 12
#: A step below this fraction of every range ends the iteration (the next
#: residual would be its square).
TINY_STEP = 1e-9


@dataclass(frozen=True)
class NewtonResult:
    """A converged warm re-solve.

    Attributes
    ----------
    x : (3n,) float
    lam : (m,) float
        The constraints' multipliers (a warm start for the next re-solve).
    iterations : int
        Python-side Newton steps (-1: the compiled rootfinder's, not counted).
    """

    x: np.ndarray
    lam: np.ndarray
    iterations: int


class KKTNewton:
    """Newton re-solves of one NLP (built once from its CasADi oracle).

    Parameters
    ----------
    nlp : GraspNLP
    """

    def __init__(self, nlp: GraspNLP) -> None:
        oracle = nlp.oracle()
        x = ca.SX.sym("x", oracle.size1_in(0))
        p = ca.SX.sym("p", oracle.size1_in(1))
        lam = ca.SX.sym("lam", oracle.size1_out(1))
        f, g = oracle(x, p)
        grad_f, jac = ca.gradient(f, x), ca.densify(ca.jacobian(g, x))
        hess = ca.densify(ca.hessian(f + ca.dot(lam, g), x)[0])
        # One dense output vector per call: one conversion to numpy, sliced.
        self._first = ca.Function("first", [x, p], [ca.vertcat(grad_f, ca.vec(jac))])
        self._eval = ca.Function("kkt", [x, p, lam], [ca.vertcat(grad_f, g, ca.vec(jac), ca.vec(hess))])
        self.n, self.m = x.shape[0], g.shape[0]
        self.lbg, self.ubg = nlp.constraint_bounds()
        self.equalities = bool(np.all(self.lbg == self.ubg))
        self._oracle = oracle
        self._roots: dict[bytes, ca.Function] = {}  # active set -> CasADi Newton rootfinder

    def _root(self, free: np.ndarray) -> ca.Function:
        """The KKT system over the free variables as a CasADi Newton
        rootfinder (all its iterations in compiled code), built once per
        active set: unknowns [x_free, lam], parameters [x, p]."""
        key = free.tobytes()
        if key not in self._roots:
            index = np.nonzero(free)[0]
            k = len(index)
            z = ca.SX.sym("z", k + self.m)
            whole = ca.SX.sym("x", self.n)
            p = ca.SX.sym("p", self._oracle.size1_in(1))
            pick = {int(i): j for j, i in enumerate(index)}
            x = ca.vertcat(*[z[pick[i]] if i in pick else whole[i] for i in range(self.n)])
            f, g = self._oracle(x, p)
            residual = ca.gradient(f + ca.dot(z[k:], g), z) - ca.vertcat(ca.DM.zeros(k), ca.DM(self.lbg))
            kkt = ca.Function("kkt_free", [z, ca.vertcat(whole, p)], [residual])
            options = {"abstol": 1e-12, "abstolStep": 1e-14, "max_iter": MAX_ITERATIONS, "error_on_fail": False}
            self._roots[key] = ca.rootfinder("newton_kkt", "newton", kkt, options)
        return self._roots[key]

    def _fast(
        self, x: np.ndarray, lam: np.ndarray, params: np.ndarray, free: np.ndarray, lbx: np.ndarray, ubx: np.ndarray
    ) -> NewtonResult | None:
        """The compiled rootfinder over the start's active set, accepted
        only when it stays inside the bounds, converges, leaves every held
        bound pulling the right way and ends at a strict minimum; else None
        (the active-set iteration of :meth:`solve` takes over)."""
        root = self._root(free)
        z = np.array(root(np.concatenate([x[free], lam]), np.concatenate([x, params]))).ravel()
        if not root.stats().get("success", False) or not np.all(np.isfinite(z)):
            return None
        k = int(free.sum())
        x = x.copy()
        x[free], lam = z[:k], z[k:]
        if np.any(x < lbx) or np.any(x > ubx):
            return None
        grad_f, g, jac, hess = self._evaluate(x, params, lam)
        grad = grad_f + jac.T @ lam
        if np.max(np.abs(g - self.lbg)) > CONSTRAINT_TOL or np.max(np.abs(grad[free]), initial=0) > GRADIENT_TOL:
            return None
        held = ~free & (ubx - lbx > 1e-15)
        at_lo = held & (x - lbx <= ubx - x)
        if np.any((at_lo & (grad < -RELEASE_TOL)) | (held & ~at_lo & (grad > RELEASE_TOL))):
            return None
        if not self._strict_minimum(jac[:, free], hess[np.ix_(free, free)]):
            return None
        return NewtonResult(x, lam, -1)

    def solve(
        self,
        x0: np.ndarray,
        params: np.ndarray,
        lbx: np.ndarray,
        ubx: np.ndarray,
        lam0: np.ndarray | None = None,
        fast: bool = True,
    ) -> NewtonResult | None:
        """A KKT point near ``x0`` ((3n,) float) with these parameters and
        bounds, or None (the module docstring says when).

        Parameters
        ----------
        lam0 : (m,) float, optional
            The constraints' multipliers at ``x0`` (a previous result's);
            least squares at ``x0`` by default.
        fast : bool
            Try the compiled rootfinder over the start's active set first
            (:meth:`_fast`: quick near a KKT point, from farther it mostly fails).
        """
        if not self.equalities:
            return None
        x = np.clip(np.array(x0, dtype=float), lbx, ubx)
        scale = np.maximum(ubx - lbx, 1e-12)
        fixed = ubx - lbx <= 1e-15
        held_lo = ~fixed & (x - lbx <= AT_BOUND * scale)
        held_hi = ~fixed & (ubx - x <= AT_BOUND * scale)
        lam = self._least_squares_multipliers(x, params, ~(fixed | held_lo | held_hi)) if lam0 is None else lam0
        found = self._fast(x, lam, params, ~(fixed | held_lo | held_hi), lbx, ubx) if fast else None
        if found is not None:
            return found
        for iteration in range(MAX_ITERATIONS):
            free = ~(fixed | held_lo | held_hi)
            grad_f, g, jac, hess = self._evaluate(x, params, lam)
            grad = grad_f + jac.T @ lam
            if np.max(np.abs(g - self.lbg)) <= CONSTRAINT_TOL and np.max(np.abs(grad[free]), initial=0) <= GRADIENT_TOL:
                # a held variable whose bound pulls the wrong way is released
                wrong = (held_lo & (grad < -RELEASE_TOL)) | (held_hi & (grad > RELEASE_TOL))
                if not wrong.any():
                    strict = self._strict_minimum(jac[:, free], hess[np.ix_(free, free)])
                    return NewtonResult(x, lam, iteration) if strict else None
                held_lo &= ~wrong
                held_hi &= ~wrong
                continue
            step = self._step(grad, g - self.lbg, jac, hess, free)
            if step is None or np.any(np.abs(step[0]) > MAX_STEP * scale[free]):
                return None
            x[free] += step[0]
            lam = lam + step[1]
            crossed = free & ((x < lbx) | (x > ubx))
            held_lo |= free & (x < lbx)
            held_hi |= free & (x > ubx)
            x = np.clip(x, lbx, ubx)
            if not crossed.any() and np.max(np.abs(step[0]) / scale[free], initial=0.0) < TINY_STEP:
                # Quadratic convergence: the residual after a step this small
                # is below rounding; the bound signs and the curvature are
                # those just evaluated.
                wrong = (held_lo & (grad < -RELEASE_TOL)) | (held_hi & (grad > RELEASE_TOL))
                if not wrong.any() and np.max(np.abs(g - self.lbg)) <= 1e3 * CONSTRAINT_TOL:
                    strict = self._strict_minimum(jac[:, free], hess[np.ix_(free, free)])
                    return NewtonResult(x, lam, iteration + 1) if strict else None
        return None

    def _least_squares_multipliers(self, x: np.ndarray, params: np.ndarray, free: np.ndarray) -> np.ndarray:
        """(m,) float: the multipliers that best cancel the objective's
        gradient over the free variables at ``x``."""
        out = self._first(x, params).full().ravel()
        grad_f, jac = out[: self.n], out[self.n :].reshape(self.n, self.m).T
        return np.linalg.lstsq(jac[:, free].T, -grad_f[free], rcond=None)[0]

    def _evaluate(
        self, x: np.ndarray, params: np.ndarray, lam: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """grad f (n,), g (m,), J (m, n) and the Lagrangian's Hessian (n, n)."""
        n, m = self.n, self.m
        out = self._eval(x, params, lam).full().ravel()
        jac = out[n + m : n + m + n * m].reshape(n, m).T  # CasADi vectorises column-major
        return out[:n], out[n : n + m], jac, out[n + m + n * m :].reshape(n, n).T

    @staticmethod
    def _step(
        grad: np.ndarray, g: np.ndarray, jac: np.ndarray, hess: np.ndarray, free: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray] | None:
        """The Newton step over the free variables (None if singular)."""
        m, k = len(g), int(free.sum())
        kkt = np.zeros((k + m, k + m))
        kkt[:k, :k] = hess[np.ix_(free, free)]
        kkt[:k, k:] = jac[:, free].T
        kkt[k:, :k] = jac[:, free]
        try:
            sol = np.linalg.solve(kkt, -np.concatenate([grad[free], g]))
        except np.linalg.LinAlgError:
            return None
        if not np.all(np.isfinite(sol)):
            return None
        return sol[:k], sol[k:]

    @staticmethod
    def _strict_minimum(jac: np.ndarray, hess: np.ndarray) -> bool:
        """Whether the Hessian is positive definite on the constraints' null space."""
        if jac.shape[1] == 0:
            return True
        _u, sing, vt = np.linalg.svd(jac)
        rank = int(np.sum(sing > 1e-10 * max(sing.max(initial=0.0), 1.0)))
        null = vt[rank:].T
        if null.shape[1] == 0:
            return True
        return bool(np.linalg.eigvalsh(null.T @ hess @ null).min() > 0)


@lru_cache(maxsize=32)
def near_newton(robot: Robot, model: GraspModel) -> KKTNewton:
    """The Newton re-solver of the ``near`` NLP of (robot, model), built on
    first use (about 30 ms) and then shared."""
    return KKTNewton(cached_nlp(robot, model, "near"))
