"""Model 2 of a 3-section arm: sections 2 and 3 on the object circle.

The model is over-determined (docs/circles.md, "What the methods do"):
section 1 must leave the base along z0 and arrive tangent to the circle, two
conditions on the one unknown left, the junction's place on the circle.  So a
generic circle has no exact solution; :func:`model2_measure` says how far it
is from one, and both the exact construction here and the paper's sweep
(:mod:`sweep`) pick junction points p1 on the circle and build the rest with
:func:`config_through_junction`, leaving the caller's check to accept the
tangency miss within the compliance delta.
"""

from __future__ import annotations

import numpy as np

from ..core.circle import ObjectCircle
from ..core.kinematics import frames_from_config, wrap_to_pi
from ..core.models import MODEL2, GraspModel, on_circle_curvature, on_circle_lengths, structure
from ..core.representation import in_bounds_representation
from ..core.robot import Robot
from .cospherical import tangent_points


def section1_through(p1: np.ndarray) -> np.ndarray:
    """Section 1 as the arc from the base, tangent to z0, through p1.

    Parameters
    ----------
    p1 : (M, 3) float

    Returns
    -------
    (M, 3) float
        (kappa1 >= 0, s1, phi1) rows.
    """
    rho = np.hypot(p1[:, 0], p1[:, 1])
    dist2 = np.einsum("ni,ni->n", p1, p1)
    kappa = 2.0 * rho / dist2
    turned = 2.0 * np.arctan2(rho, p1[:, 2])
    with np.errstate(invalid="ignore", divide="ignore"):
        s = np.where(kappa > 0, turned / np.where(kappa > 0, kappa, 1.0), p1[:, 2])
    phi = np.arctan2(-p1[:, 1], -p1[:, 0])  # a positive curvature bends towards -x1
    return np.stack([kappa, s, phi], axis=-1)


def phi_into_plane(configs: np.ndarray, index: int, circle: ObjectCircle, kappa: float) -> np.ndarray:
    """phi of section ``index`` that turns its plane as far into the object
    circle's plane as its base tangent allows: its x-axis along
    ``+-(n x t)`` (so ``x . n = 0``), on the side that puts its centre
    towards the circle's centre.

    Returns
    -------
    (N,) float, rad
    """
    frames = frames_from_config(configs)
    base = frames.points[:, index]
    tip = frames.tip_frames[:, index]
    x_axis = np.cross(circle.normal, tip[:, :, 2])
    x_axis = x_axis / np.linalg.norm(x_axis, axis=-1, keepdims=True)
    side = np.sign(kappa * np.einsum("ni,ni->n", x_axis, base - circle.center))
    x_axis = x_axis * np.where(side == 0, 1.0, side)[:, None]
    return wrap_to_pi(
        np.arctan2(np.einsum("ni,ni->n", x_axis, tip[:, :, 1]), np.einsum("ni,ni->n", x_axis, tip[:, :, 0]))
    )


def config_through_junction(robot: Robot, circle: ObjectCircle, p1: np.ndarray) -> np.ndarray:
    """Model-2 configurations whose junction with the circle is at ``p1``.

    Section 1 is the arc from the base along z0 through p1; section 2 takes
    the circle's curvature and the paper's length, turned into C's plane as
    far as its base tangent allows; section 3 continues it.

    Parameters
    ----------
    p1 : (M, 3) float
        Junction points on the circle, cm.

    Returns
    -------
    (K, 3, 3) float
        The configurations with a representation inside the bounds (K <= M),
        in the order of ``p1``; none when no curvature fits the circle.
    """
    model = GraspModel(2, 3)
    kappa2 = on_circle_curvature(robot, model, circle.radius)
    if kappa2 is None or len(p1) == 0:
        return np.zeros((0, 3, 3))
    lengths = on_circle_lengths(robot, model, circle.radius)
    configs = np.zeros((len(p1), 3, 3))
    configs[:, 0] = section1_through(p1)
    configs[:, 1] = [kappa2, lengths[0], 0.0]
    configs[:, 2] = [kappa2, lengths[1], 0.0]
    configs[:, 1, 2] = phi_into_plane(configs, 1, circle, kappa2)
    configs = in_bounds_representation(configs, robot)
    return configs[np.all(np.isfinite(configs), axis=(-2, -1))]


def model2_measure(circle: ObjectCircle) -> float:
    """How far a circle is from admitting an exact Model-2 solution.

    With S0 the sphere through the object circle and the base p0 = 0, a
    solution needs z0 tangent to S0; this returns ``z0 . (p0 - q0) / |p0 - q0|``
    (the sine of the tangency miss; 0 for a circle that admits one).
    A circle whose plane contains p0 gives the plane itself: the measure is
    then ``z0 . n`` (z0 must lie in the plane).
    """
    d = circle.center  # c - p0
    a = float(d @ circle.normal)
    if abs(a) < 1e-12:
        return float(abs(circle.normal[2]))
    h = (circle.radius**2 - float(d @ d)) / (2 * a)
    q0 = circle.center + h * circle.normal
    return float(abs(-q0[2]) / np.linalg.norm(q0))


def model2_candidates(robot: Robot, circle: ObjectCircle) -> np.ndarray:
    """Model-2 configurations by the co-spherical construction.

    The line p0 + lambda z0 meets C's plane at X; the tangent lines from X
    touch C at the candidate junctions p1 (as for section 2 in Model 1).
    Exact when :func:`model2_measure` is 0; otherwise the arc misses
    tangency at p1 by about that much, and the caller's check decides
    (within the compliance delta) whether to accept it.

    Returns
    -------
    (M, 3, 3) float
        M <= 2 in-bounds configurations; none for an arm this does not cover.
    """
    if structure(robot, GraspModel(2, robot.n_sections)) != MODEL2:
        return np.zeros((0, robot.n_sections, 3))
    tips, valid = tangent_points(np.zeros(3), np.array([0.0, 0.0, 1.0]), circle)
    if not valid:
        return np.zeros((0, 3, 3))
    return config_through_junction(robot, circle, tips)
