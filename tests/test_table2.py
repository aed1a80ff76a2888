"""The paper's Table II, reproduced by pinned solves (design.md section 2)."""

import numpy as np
import pytest

from helpers import FIG14_CONFIG, TABLE2_MODEL1, mapped, table1_problem
from octgrasp_nlp import frames_from_config, solve


@pytest.mark.parametrize("row, config", TABLE2_MODEL1)
def test_pinned_solve_recovers_table2_row(row, config):
    want = mapped(config)
    result = solve(table1_problem(row), pin_k1=want[0, 0], pin_phi1=want[0, 2])
    assert result.status == "ok"
    want_points = frames_from_config(want).points
    gaps = []
    for sol in result.solutions:
        got_points = frames_from_config(sol.config).points
        gaps.append(
            max(
                abs(sol.config[0, 1] - want[0, 1]),
                abs(sol.config[1, 1] - want[1, 1]),
                *np.linalg.norm(got_points[1:3] - want_points[1:3], axis=-1),
            )
        )
        assert sol.check.residual < 1e-6
    best = int(np.argmin(gaps))
    sol = result.solutions[best]
    assert abs(sol.config[0, 1] - want[0, 1]) < 0.5
    assert abs(sol.config[1, 1] - want[1, 1]) < 0.5
    ends = np.linalg.norm(frames_from_config(sol.config).points[1:3] - want_points[1:3], axis=-1)
    assert np.all(ends < 1.0)


def test_model2_fig14_least_violation():
    want = mapped(FIG14_CONFIG)
    result = solve(table1_problem(3))
    assert result.status == "ok"
    assert len(result.solutions) == 1
    sol = result.solutions[0]
    assert abs(sol.config[0, 0] - want[0, 0]) < 0.002
    assert abs(sol.config[0, 1] - want[0, 1]) < 1.0
    assert abs(np.angle(np.exp(1j * (sol.config[0, 2] - want[0, 2])))) < 0.06
    # Over-determined: about 0.0105 rad of tangency are left (design.md section 2),
    # 0.32 cm on the 30.83 cm circle, accepted within delta = 0.5 cm.
    assert sol.check.tangency == pytest.approx(0.0105, abs=0.0005)
    assert 0.2 < sol.check.deviation <= 0.5
