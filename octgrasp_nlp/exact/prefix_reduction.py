"""The co-spherical reduction behind a fixed prefix, for n-section arms.

For a well-determined model whose first on-circle section is j >= 2, fix
sections 1 .. j-2 (the *prefix*) and the curvature and phi of section j-1:
the object circle, seen from the prefix's tip frame, is then a Model-1
problem of the 3-section arm made of sections j-1, j and the first on-circle
one (:mod:`cospherical`), solved exactly and completely; the other on-circle
sections continue the circle at the paper's lengths.  Pinned at a full
prefix (:attr:`models.GraspModel.prefix_variables`) this is the exact method
for such arms; at sampled prefixes it seeds the NLP.
"""

from __future__ import annotations

import numpy as np

from ..core.circle import ObjectCircle
from ..core.kinematics import frames_from_config
from ..core.models import GraspModel, on_circle_curvature, on_circle_lengths
from ..core.representation import flip, in_bounds_representation
from ..core.robot import Robot
from ..core.sobol import sobol_unit
from .cospherical import solve_pins
from .resolutions import PIN_S1_SAMPLES

#: Prefixes sampled for exact seeds on arms without a family map.
PREFIX_SAMPLES = 64


def _local_circle(circle: ObjectCircle, prefix: np.ndarray) -> ObjectCircle | None:
    """The circle in the prefix's tip frame (None past floating point)."""
    if len(prefix):
        frames = frames_from_config(np.asarray(prefix, dtype=float))
        origin, frame = frames.points[-1], frames.tip_frames[-1]
    else:
        origin, frame = np.zeros(3), np.eye(3)
    local_center, local_normal = frame.T @ (circle.center - origin), frame.T @ circle.normal
    if not (np.all(np.isfinite(local_center)) and np.all(np.isfinite(local_normal))):
        return None  # a prefix beyond floating point (absurd lengths)
    return ObjectCircle(local_center, local_normal, circle.radius)


def solve_after_prefix(
    robot: Robot,
    model: GraspModel,
    circle: ObjectCircle,
    prefix: np.ndarray,
    kappa: float,
    phi: float,
    s_samples: int = PIN_S1_SAMPLES,
) -> np.ndarray:
    """Every configuration behind a fixed prefix.

    Parameters
    ----------
    model : GraspModel
        Well-determined, not the special situation, first on-circle section j >= 2.
    prefix : (j - 2, 3) float
        Rows of the sections before the two free ones (may be empty).
    kappa, phi : float
        Curvature (1/cm) and phi (rad) of section j - 1 (0-based j - 2).
    s_samples : int
        Samples bracketing the roots in that section's length.

    Returns
    -------
    (M, n, 3) float
        Every configuration at this pin, in representations inside the bounds.
    """
    j = model.first_on_circle
    if model.over_determined or model.special or j < 2 or len(prefix) != j - 2:
        raise ValueError("solve_after_prefix needs a well-determined model and a prefix of j - 2 sections")
    none = np.zeros((0, robot.n_sections, 3))
    kappa_on = on_circle_curvature(robot, model, circle.radius)
    local = _local_circle(circle, prefix)
    if kappa_on is None or local is None:
        return none
    sub = Robot(robot.sections[j - 2 : j + 1], robot.width, robot.delta, robot.name)
    found, _, _ = solve_pins(sub, local, np.array([kappa]), np.array([phi]), s_samples)
    if len(found) == 0:
        return none
    out = np.zeros((len(found), robot.n_sections, 3))
    out[:, : j - 2] = prefix
    out[:, j - 2 : j + 1] = found
    # The sub-arm wrote its on-circle section with its own sign: rewrite it
    # with kappa_on's, which every on-circle section shares.
    out = flip(out, j, np.sign(found[:, 2, 0]) * np.sign(kappa_on) < 0)
    lengths = on_circle_lengths(robot, model, circle.radius)
    for k, i in enumerate(model.on_circle):
        out[:, i, 1] = lengths[k]
        if k > 0:
            out[:, i] = [kappa_on, lengths[k], 0.0]
    return in_bounds_representation(out, robot)


def prefix_seeds(
    robot: Robot,
    model: GraspModel,
    circle: ObjectCircle,
    bounds: tuple[np.ndarray, np.ndarray],
    pins: dict[int, float],
    seed: int,
) -> list[np.ndarray]:
    """Exact configurations behind sampled prefixes.

    The prefix variables are drawn from a Sobol sequence inside their bounds
    (pinned ones kept); at each draw every root of the reduced problem is
    solved exactly.  When the pins fix all of them, that single draw is solved.

    Parameters
    ----------
    bounds : (lbx, ubx), each (3n,) float
    pins : dict
        Flat index to value.

    Returns
    -------
    list of (n, 3) float
    """
    j = model.first_on_circle
    free_idx = list(model.prefix_variables)
    lbx, ubx = bounds
    if all(i in pins for i in free_idx):
        draws = np.array([[pins[i] for i in free_idx]])
    else:
        lo, hi = lbx[free_idx], ubx[free_idx]
        draws = lo + sobol_unit(len(free_idx), PREFIX_SAMPLES, seed + 1) * (hi - lo)
    out: list[np.ndarray] = []
    for draw in draws:
        out += list(solve_after_prefix(robot, model, circle, draw[:-2].reshape(j - 2, 3), draw[-2], draw[-1]))
    return out
