"""Shared test data: the paper's tables and small builders."""

from __future__ import annotations

import numpy as np

from octgrasp_nlp import problem_from_dict
from octgrasp_nlp.kinematics import wrap_angle

TABLE1 = {
    1: {"model": 1, "circle": {"center": [45.0, 37.5, 60.0], "normal": [-0.55, 0.0, 0.83], "radius": 22.5}},
    2: {"model": 1, "circle": {"center": [45.0, 37.5, 60.0], "normal": [-0.84, 0.24, 0.48], "radius": 22.5}},
    3: {"model": 2, "circle": {"center": [6.0, 34.5, 24.75], "normal": [-0.76, 0.013, 0.64], "radius": 30.83}},
}

# Paper, Table II: (Table I row, configuration as printed).
TABLE2_MODEL1 = [
    (1, [[0.0228, 34.0, 0.4], [0.0324, 41.6, -1.85], [0.0443, 53.5, 0.23]]),
    (1, [[0.0228, 37.1, 0.6], [0.0284, 38.2, -2.01], [0.0441, 53.5, 0.20]]),
    (1, [[0.0228, 37.1, 0.6], [0.0143, 41.2, 1.57], [0.0442, 53.5, -0.37]]),
    (1, [[0.0213, 39.1, 0.4], [0.0056, 43.7, 2.16], [0.0443, 53.5, -0.82]]),
    (2, [[0.0228, 39.9, 0.4], [0.0085, 41.7, 0.23], [0.0444, 53.5, 0.77]]),
    (2, [[0.0228, 33.2, 0.2], [0.0373, 43.1, -2.00], [0.0444, 53.5, -0.18]]),
]
FIG14 = [[0.0228, 34.1, 0.4], [0.0324, 41.6, -1.85], [0.0324, 53.5, 0.0]]


def mapped(config: list) -> np.ndarray:
    """A Table II row in this project's conventions: every phi shifted by pi
    (design.md section 2)."""
    out = np.array(config, dtype=float)
    out[:, 2] = wrap_angle(out[:, 2] + np.pi)
    return out


def table1_problem(row: int):
    return problem_from_dict(TABLE1[row], name=f"table1-row{row}")
