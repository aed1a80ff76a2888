"""One shape, two ways to write it: the sign rule and the bound measures.

A constant-curvature section written ``(kappa, phi)`` has the same shape as
``(-kappa, phi + pi)``: turning the section's frame by pi about its tangent
flips the side its centre lies on.  The turn also turns its tip frame, so the
next section's phi shifts by pi as well to keep the rest of the arm unchanged.
A shape is inside the arm's ranges when *some* representation of it is.

This module is the one home of that rule: rewriting configurations into a
representation inside the bounds (kappa >= 0 preferred, the form every output
uses), fitting a start point to an NLP's bounds, the curvature a set of
sections can share, the k1 range that covers each section-1 shape once, and
the slack measures (how far inside each range a configuration is).
"""

from __future__ import annotations

import math
from typing import Sequence

import numpy as np

from .kinematics import wrap_to_pi
from .robot import Robot, Section

#: Slack (1/cm) with which a curvature counts as inside its range.
CURVATURE_TOL = 1e-12


def flip(configs: np.ndarray, index: int, rows: np.ndarray | None = None) -> np.ndarray:
    """The same shapes with section ``index`` written as (-kappa, phi + pi).

    Parameters
    ----------
    configs : (N, n, 3) or (n, 3) float
    index : int
        0-based section.
    rows : (N,) bool, optional
        Which configurations to rewrite (all by default).

    Returns
    -------
    array of the input's shape; angles wrapped to [-pi, pi).
    """
    out = np.array(configs, dtype=float)
    view = out.reshape(-1, out.shape[-2], 3)
    mask = np.ones(len(view), dtype=bool) if rows is None else np.asarray(rows, dtype=bool)
    view[mask, index, 0] = -view[mask, index, 0]
    view[mask, index, 2] = wrap_to_pi(view[mask, index, 2] + np.pi)
    if index + 1 < view.shape[1]:
        view[mask, index + 1, 2] = wrap_to_pi(view[mask, index + 1, 2] + np.pi)
    return out


def admits_curvature(section: Section, kappa_abs: float) -> bool:
    """Whether a curvature of magnitude ``kappa_abs`` (1/cm) has some
    representation (+kappa or -kappa) inside the section's range."""
    lo, hi = section.kappa
    tol = CURVATURE_TOL
    return (lo - tol <= kappa_abs <= hi + tol) or (lo - tol <= -kappa_abs <= hi + tol)


def shared_curvature(sections: Sequence[Section], radius: float) -> float | None:
    """The signed curvature (1/cm) that every one of ``sections`` admits for
    an arc of ``radius`` cm: +1/r when all admit it, else -1/r when all admit
    that, else None (the circle is too tight, or too loose, for one of them).
    With a full phi range both signs give the same shapes, so one is enough."""
    for kappa in (1.0 / radius, -1.0 / radius):
        if all(s.kappa[0] - CURVATURE_TOL <= kappa <= s.kappa[1] + CURVATURE_TOL for s in sections):
            return kappa
    return None


def shapes_once_kappa_range(section: Section) -> tuple[float, float]:
    """The curvature range that covers every shape of ``section`` once.

    With a full phi range, (k, phi) and (-k, phi + pi) are one shape, so
    k >= 0 suffices: [0, max(k_hi, -k_lo)] (for the OctArm's section 1
    [0, 0.0228]; mapping [-0.0189, 0.0228] would count every family with
    |k1| <= 0.0189 twice).  Otherwise the range as it is.
    """
    k_lo, k_hi = section.kappa
    if section.full_turn and k_lo <= 0 <= k_hi:
        return 0.0, max(k_hi, -k_lo)
    return k_lo, k_hi


def in_bounds_representation(configs: np.ndarray, robot: Robot, tol: float = 1e-9) -> np.ndarray:
    """Rewrite each section as (kappa, phi) or (-kappa, phi + pi), whichever
    lies inside its ranges (kappa >= 0 preferred); NaN rows where neither does.

    Flipping section i also shifts phi_{i+1} by pi (:func:`flip`), so
    sections are settled base first.

    Parameters
    ----------
    configs : (N, n, 3) float

    Returns
    -------
    (N, n, 3) float
    """
    out = np.array(configs, dtype=float)
    lo, hi = robot.lower, robot.upper
    if len(out) == 1:  # the planner's per-track calls: the same rule in scalars, a tenth of the time
        out[0] = _one_in_bounds(out[0].tolist(), lo.tolist(), hi.tolist(), tol)
        return out
    kappa, phi = out[..., 0], out[..., 2]
    as_written = (kappa >= 0) & (kappa >= lo[:, 0] - tol) & (kappa <= hi[:, 0] + tol)
    if np.all(as_written & (phi >= lo[:, 2] - tol) & (phi <= hi[:, 2] + tol)):
        # every section inside as written, kappa >= 0: no wrap, no flip, only the lengths to test
        out[np.any((out[..., 1] < lo[:, 1] - tol) | (out[..., 1] > hi[:, 1] + tol), axis=1)] = np.nan
        return out
    bad = np.zeros(len(out), dtype=bool)
    for i in range(robot.n_sections):
        # an angle outside its range may still be inside once wrapped (-pi - 0.004 is pi - 0.004)
        outside = (out[:, i, 2] < lo[i, 2] - tol) | (out[:, i, 2] > hi[i, 2] + tol)
        out[outside, i, 2] = wrap_to_pi(out[outside, i, 2])
        kappa, s, phi = out[:, i, 0], out[:, i, 1], out[:, i, 2]

        def ok(k: np.ndarray, p: np.ndarray, i: int = i) -> np.ndarray:
            return (k >= lo[i, 0] - tol) & (k <= hi[i, 0] + tol) & (p >= lo[i, 2] - tol) & (p <= hi[i, 2] + tol)

        keep_ok = ok(kappa, phi)
        flip_ok = ok(-kappa, wrap_to_pi(phi + np.pi))
        prefer_flip = flip_ok & ((kappa < 0) | ~keep_ok)
        bad |= ~(keep_ok | flip_ok) | (s < lo[i, 1] - tol) | (s > hi[i, 1] + tol)
        out = flip(out, i, prefer_flip)
    out[bad] = np.nan
    return out


def without_reading(configs: np.ndarray, robot: Robot, tol: float = 1e-9) -> np.ndarray:
    """The configurations :func:`in_bounds_representation` (same ``tol``) writes as NaN
    whatever their angles: some section's length outside its range, or its curvature outside
    it both as written and flipped.  A caller may leave such rows' angles unset.

    Parameters
    ----------
    configs : (N, n, 3) float

    Returns
    -------
    (N,) bool
    """
    lo, hi = robot.lower, robot.upper
    kappa, s = configs[..., 0], configs[..., 1]
    as_written = (kappa >= lo[:, 0] - tol) & (kappa <= hi[:, 0] + tol)
    flipped = (-kappa >= lo[:, 0] - tol) & (-kappa <= hi[:, 0] + tol)
    out = ~(as_written | flipped) | (s < lo[:, 1] - tol) | (s > hi[:, 1] + tol)
    return np.any(out, axis=-1)


def _wrap(angle: float) -> float:
    """:func:`kinematics.wrap_to_pi` of a float (Python's float % is numpy's: the same bits)."""
    return (angle + math.pi) % (2 * math.pi) - math.pi


def _one_in_bounds(config: list, lo: list, hi: list, tol: float) -> list:
    """:func:`in_bounds_representation` of one configuration ((n, 3) nested
    lists, the ranges likewise), step for step in floats."""
    out = [list(row) for row in config]
    for i, (k_lo, s_lo, p_lo) in enumerate(lo):
        k_hi, s_hi, p_hi = hi[i]
        if out[i][2] < p_lo - tol or out[i][2] > p_hi + tol:
            out[i][2] = _wrap(out[i][2])
        kappa, s, phi = out[i]
        turned = _wrap(phi + math.pi)
        keep_ok = k_lo - tol <= kappa <= k_hi + tol and p_lo - tol <= phi <= p_hi + tol
        flip_ok = k_lo - tol <= -kappa <= k_hi + tol and p_lo - tol <= turned <= p_hi + tol
        if not (keep_ok or flip_ok) or s < s_lo - tol or s > s_hi + tol:
            return [[math.nan] * 3 for _ in out]
        if flip_ok and (kappa < 0 or not keep_ok):
            out[i][0], out[i][2] = -kappa, turned
            if i + 1 < len(out):
                out[i + 1][2] = _wrap(out[i + 1][2] + math.pi)
    return out


def canonical(configs: np.ndarray, robot: Robot) -> np.ndarray:
    """Configurations in the output form: inside the bounds with kappa >= 0
    where the ranges allow it, every phi wrapped to [-pi, pi).

    Parameters
    ----------
    configs : (N, n, 3) or (n, 3) float

    Returns
    -------
    (N, n, 3) float
        NaN rows for configurations with no representation inside the bounds.
    """
    out = in_bounds_representation(np.asarray(configs).reshape(-1, robot.n_sections, 3), robot)
    out[..., 2] = np.where(np.isfinite(out[..., 2]), wrap_to_pi(out[..., 2]), out[..., 2])
    return out


def fit_to_bounds(config: np.ndarray, lower: np.ndarray, upper: np.ndarray, tol: float = 1e-9) -> np.ndarray:
    """Rewrite sections of a start point as (-kappa, phi + pi) where only that
    form meets the bounds on kappa and phi (a pin k1 < 0, say), so that
    clipping the start to the bounds does not move it off its shape.

    Parameters
    ----------
    config : (n, 3) or (3n,) float
    lower, upper : (3n,) float
        An NLP's variable bounds.

    Returns
    -------
    (n, 3) float
    """
    lo, hi = (np.asarray(b).reshape(-1, 3) for b in (lower, upper))
    out = np.array(config, dtype=float).reshape(-1, 3)
    for i in range(out.shape[0]):
        flipped = flip(out, i)

        def inside(c: np.ndarray, i: int = i) -> bool:
            return bool(np.all(c[i, [0, 2]] >= lo[i, [0, 2]] - tol) and np.all(c[i, [0, 2]] <= hi[i, [0, 2]] + tol))

        if not inside(out) and inside(flipped):
            out = flipped
    return out


def section_slack(section: Section, kappa: np.ndarray, s: np.ndarray) -> np.ndarray:
    """How far one section is inside its ranges, as fractions of each range.

    A curvature counts as inside when kappa or (for a full phi range) -kappa
    is.  Negative values are violations.

    Parameters
    ----------
    kappa, s : (...) float
        1/cm and cm.

    Returns
    -------
    (..., 3) float
        Curvature slack, ``s - s_min``, ``s_max - s``.
    """
    k_lo, k_hi = section.kappa
    k_width = max(k_hi - k_lo, 1e-12)
    k_slack = np.minimum(kappa - k_lo, k_hi - kappa)
    if section.full_turn:
        k_slack = np.maximum(k_slack, np.minimum(-kappa - k_lo, k_hi + kappa))
    s_width = max(section.length[1] - section.length[0], 1e-12)
    return np.stack([k_slack / k_width, (s - section.length[0]) / s_width, (section.length[1] - s) / s_width], axis=-1)


def bound_slack(configs: np.ndarray, robot: Robot) -> np.ndarray:
    """:func:`section_slack` of every section of configurations.

    Parameters
    ----------
    configs : (N, n, 3) float

    Returns
    -------
    (N, 3 n) float
    """
    return np.concatenate(
        [section_slack(sec, configs[:, i, 0], configs[:, i, 1]) for i, sec in enumerate(robot.sections)], axis=-1
    )
