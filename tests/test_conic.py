"""The conic programs' solver: a program Clarabel's defaults fail on is still solved, and to the
value a second solver (SCS, through cvxpy) gives."""

from __future__ import annotations

from pathlib import Path

import clarabel
import numpy as np
import pytest
import scipy.sparse as sp

from octgrasp_nlp.grasping.conic import ATTEMPTS, solve_standard

DATA = Path(__file__).parent / "data" / "payload-198.npz"


def _payload_198():
    """The payload program of a grasp of pybullet's random_urdfs/198 (the data set's job 198):
    382 rows, 46 variables (5 contacts' forces, the weight, 6 internal-wrench unknowns at each of
    6 backbone samples); its cones as kinds (0 zero, 1 nonnegative, 2 second-order) and sizes."""
    data = np.load(DATA)
    a = sp.csc_matrix((data["data"], data["indices"], data["indptr"]), shape=tuple(data["shape"]))
    make = (clarabel.ZeroConeT, clarabel.NonnegativeConeT, clarabel.SecondOrderConeT)
    cones = [make[kind](int(size)) for kind, size in zip(data["cone_kinds"], data["cone_dims"])]
    return a, data["b"], cones, data["cost"], list(zip(data["cone_kinds"], data["cone_dims"]))


def _scs_value(a, b, cost, kinds) -> float:
    """The same program by cvxpy and SCS, an independent solver (first-order, its own scaling)."""
    cp = pytest.importorskip("cvxpy")
    x = cp.Variable(a.shape[1])
    slack = b - a @ x
    constraints, row = [], 0
    for kind, size in kinds:
        part = slack[row : row + size]
        if kind == 0:
            constraints.append(part == 0)
        elif kind == 1:
            constraints.append(part >= 0)
        else:
            constraints.append(cp.SOC(part[0], part[1:]))
        row += size
    assert row == a.shape[0]
    problem = cp.Problem(cp.Minimize(cost @ x), constraints)
    problem.solve(solver="SCS", eps_abs=1e-9, eps_rel=1e-9, max_iters=200_000)
    assert problem.status == "optimal"
    return float(problem.value)


def test_a_program_clarabels_equilibration_fails_on_is_solved_to_scs_value():
    a, b, cones, cost, kinds = _payload_198()
    answer = solve_standard(a, b, cones, cost)
    assert answer.status == "solved"
    # the payload is minus the optimum: 2.5017 N, where this grasp's record said 0 N before
    assert -answer.value == pytest.approx(2.50169, abs=1e-5)
    assert answer.value == pytest.approx(_scs_value(a, b, cost, kinds), rel=1e-6)
    # the answer satisfies the program: b - A x in the cones, to the solver's tolerance
    slack, row = b - a @ answer.x, 0
    for kind, size in kinds:
        part = slack[row : row + size]
        if kind == 0:
            assert np.max(np.abs(part)) <= 1e-7
        elif kind == 1:
            assert part.min() >= -1e-7
        else:
            assert part[0] >= np.linalg.norm(part[1:]) - 1e-7
        row += size


def test_each_setting_is_tried_only_when_the_ones_before_failed(monkeypatch):
    assert ATTEMPTS[0] == (False, True) and ATTEMPTS[-1] == (True, False)
    tried = []
    real = clarabel.DefaultSolver

    class Counting:
        def __init__(self, *args):
            tried.append((args[-1].iterative_refinement_enable, args[-1].equilibrate_enable))
            self.solver = real(*args)

        def solve(self):
            return self.solver.solve()

    monkeypatch.setattr(clarabel, "DefaultSolver", Counting)
    a, b, cones, cost, _ = _payload_198()
    assert solve_standard(a, b, cones, cost).status == "solved"
    # in order, each after the one before failed: with clarabel 0.11.1 all three (the defaults
    # stop with NumericalError, with refinement too; without equilibration it solves)
    assert tried == list(ATTEMPTS[: len(tried)])
    tried.clear()
    # min x subject to x >= 1: the first settings solve it, and are the only ones tried
    easy = solve_standard(sp.csc_matrix(np.array([[-1.0]])), np.array([-1.0]), [clarabel.NonnegativeConeT(1)], [1.0])
    assert easy.status == "solved" and easy.x[0] == pytest.approx(1.0, abs=1e-7) and tried == [ATTEMPTS[0]]
