"""Forward kinematics of a chain of constant-curvature sections.

One set of formulas serves numpy (vectorised over any leading shape) and
CasADi symbols, so that the NLP and the independent numpy re-check cannot
drift apart.  Vectors are written as 3-tuples of components and rotations as
3x3 nested tuples; every component is either a numpy array (broadcast) or a
CasADi expression, and only ``+``, ``*``, ``sin``, ``cos`` and ``sinc`` are
used on them.  :func:`frames_from_config` runs the same recursion compiled
(:mod:`fk_kernel`: the same products summed in the same order, the same floats
as :func:`chain` on the components, tests/test_kinematics.py checks it to the
bit), for the per-call cost of the search's small batches.

Conventions (docs/conventions.md):

- base frame: ``p0 = 0``, ``R0 = I``; ``z0`` is the arm's initial tangent;
- section i: ``R_i = R_tip(i-1) Rz(phi_i)``;
- tip ``p_i = p_{i-1} + R_i [(cos(k s) - 1)/k, 0, sin(k s)/k]``,
  ``R_tip(i) = R_i Ry(-k_i s_i)``;
- circle centre ``c_i = p_{i-1} + R_i [-1/k_i, 0, 0]``, plane normal ``y_i``.

The tip offset is written as ``(-(k s^2 / 2) sinc(k s / 2)^2, 0, s sinc(k s))``
so that it and its derivatives are exact through ``k = 0``.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from typing import Any

import casadi as ca
import numpy as np

from .fk_kernel import SINC_EPS, backbones, chain_frames

_SINC_SERIES_BELOW = 1e-3  # |x| below which the Taylor series of sin(x)/x is used


def _is_symbolic(*values: Any) -> bool:
    return any(isinstance(v, (ca.SX, ca.MX, ca.DM)) for v in values)


def _sin(x: Any) -> Any:
    return ca.sin(x) if _is_symbolic(x) else np.sin(x)


def _cos(x: Any) -> Any:
    return ca.cos(x) if _is_symbolic(x) else np.cos(x)


def sinc(x: Any) -> Any:
    """sin(x)/x, exact (value and derivatives) at and near 0.

    For CasADi the quotient branch is fed a denominator kept away from zero,
    so that neither branch of ``if_else`` produces NaN in a derivative.
    """
    if _is_symbolic(x):
        small = ca.fabs(x) < _SINC_SERIES_BELOW
        x_safe = ca.if_else(small, 1.0, x)
        x2 = x * x
        return ca.if_else(small, 1.0 - x2 / 6.0 + x2 * x2 / 120.0, ca.sin(x_safe) / x_safe)
    # np.sinc(x / pi) step for step (pi times its argument, machine epsilon for a zero, sin over
    # that): the same floats without its per-call overhead (the search's arrays are small)
    y = np.pi * (np.asarray(x) / np.pi)
    y = np.where(y, y, SINC_EPS)
    return np.sin(y) / y


def _matmul(a: tuple, b: tuple) -> tuple:
    return tuple(tuple(a[i][0] * b[0][j] + a[i][1] * b[1][j] + a[i][2] * b[2][j] for j in range(3)) for i in range(3))


def _matvec(a: tuple, v: tuple) -> tuple:
    return tuple(a[i][0] * v[0] + a[i][1] * v[1] + a[i][2] * v[2] for i in range(3))


def _rot_z(phi: Any) -> tuple:
    c, s = _cos(phi), _sin(phi)
    return ((c, -s, 0.0), (s, c, 0.0), (0.0, 0.0, 1.0))


def _rot_y_neg(theta: Any) -> tuple:
    """Ry(-theta)."""
    c, s = _cos(theta), _sin(theta)
    return ((c, 0.0, -s), (0.0, 1.0, 0.0), (s, 0.0, c))


def section_offset(kappa: Any, s: Any) -> tuple:
    """Tip of a section in its own frame.

    Returns the 3-tuple ``((cos(k s) - 1)/k, 0, sin(k s)/k)`` in cm, written
    with sinc so that it is exact at ``kappa = 0`` (a straight segment along z).
    """
    if not _is_symbolic(kappa, s):  # k s once for numpy: the same floats, a third of the products
        bend = kappa * s
        half = sinc(bend / 2.0)
        return (-(bend * s / 2.0) * half * half, 0.0 * s, s * sinc(bend))
    half = sinc(kappa * s / 2.0)
    return (-(kappa * s * s / 2.0) * half * half, 0.0 * s, s * sinc(kappa * s))


def chain(kappas: list, lengths: list, phis: list) -> tuple[list, list, list]:
    """The core recursion, backend-agnostic.

    Parameters
    ----------
    kappas, lengths, phis : list of n scalars or arrays (numpy) or expressions (CasADi)

    Returns
    -------
    points : list of n + 1 3-tuples
        ``p_0 .. p_n`` in cm.
    section_frames : list of n 3x3 nested tuples
        ``R_i`` (after the phi turn, at the section's base).
    tip_frames : list of n + 1 3x3 nested tuples
        ``R_tip(0) = I .. R_tip(n)``.
    """
    eye = ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0))
    points = [(0.0 * kappas[0], 0.0 * kappas[0], 0.0 * kappas[0])]
    tip_frames: list = [eye]
    section_frames: list = []
    for kappa, s, phi in zip(kappas, lengths, phis):
        frame = _matmul(tip_frames[-1], _rot_z(phi))
        offset = _matvec(frame, section_offset(kappa, s))
        points.append(tuple(points[-1][i] + offset[i] for i in range(3)))
        section_frames.append(frame)
        tip_frames.append(_matmul(frame, _rot_y_neg(kappa * s)))
    return points, section_frames, tip_frames


@dataclass(frozen=True)
class Frames:
    """Frames of a configuration, numpy arrays with a leading batch shape ``B``.

    Attributes
    ----------
    points : (B..., n + 1, 3) float
        Section end points ``p_0 .. p_n`` in cm.
    section_frames : (B..., n, 3, 3) float
        ``R_i``: columns are ``x_i, y_i, z_i`` at the base of section i.
    tip_frames : (B..., n + 1, 3, 3) float
        ``R_tip(i)``; ``tip_frames[..., i, :, 2]`` is the tangent at ``p_i``.
    """

    points: np.ndarray
    section_frames: np.ndarray
    tip_frames: np.ndarray

    @property
    def tangents(self) -> np.ndarray:
        """(B..., n + 1, 3) float: unit tangents at ``p_0 .. p_n``."""
        return self.tip_frames[..., :, 2]

    def take(self, index: np.ndarray | list[int]) -> Frames:
        """The frames of configurations ``index`` of a (K,) batch: the same floats as
        :func:`frames_from_config` of those configurations (its operations are per
        configuration)."""
        return Frames(self.points[index], self.section_frames[index], self.tip_frames[index])


def _as_array3(vec: tuple, shape: tuple) -> np.ndarray:
    """A 3-tuple of components (arrays of ``shape`` or scalars) as (shape..., 3)."""
    return _as_arrays(list(vec), shape).reshape(shape + (3,))


def _as_arrays(components: list, shape: tuple) -> np.ndarray:
    """Components (arrays of ``shape`` or scalars) stacked on a last axis, in
    one broadcast: the per-component broadcasts cost more than the
    kinematics itself for a single configuration."""
    stacked = np.empty(shape + (len(components),))
    for k, c in enumerate(components):
        stacked[..., k] = c
    return stacked


def frames_from_config(config: np.ndarray) -> Frames:
    """Forward kinematics with numpy: :func:`chain`'s recursion (the same floats), computed
    configuration by configuration in one compiled loop (:func:`fk_kernel.chain_frames`).

    Parameters
    ----------
    config : (B..., n, 3) float
        Rows ``(kappa [1/cm], s [cm], phi [rad])``, base section first.

    Returns
    -------
    Frames
    """
    config = np.asarray(config, dtype=float)
    if config.ndim < 2 or config.shape[-1] != 3:
        raise ValueError(f"config must have shape (..., n, 3), got {config.shape}")
    shape = config.shape[:-2]
    n = config.shape[-2]
    points, section_frames, tip_frames = chain_frames(np.ascontiguousarray(config.reshape(-1, n, 3)))
    return Frames(
        points=points.reshape(shape + (n + 1, 3)),
        section_frames=section_frames.reshape(shape + (n, 3, 3)),
        tip_frames=tip_frames.reshape(shape + (n + 1, 3, 3)),
    )


def casadi_chain(x: Any, n: int) -> tuple[list, list, list]:
    """Forward kinematics of a CasADi vector ``x = [k1, s1, phi1, k2, ...]``.

    Returns the lists of :func:`chain` with points as (3, 1) CasADi column
    vectors and frames as (3, 3) CasADi matrices.
    """
    points, section_frames, tip_frames = chain(
        [x[3 * i] for i in range(n)], [x[3 * i + 1] for i in range(n)], [x[3 * i + 2] for i in range(n)]
    )
    vec = [ca.vertcat(*p) for p in points]
    mat = [ca.vertcat(*[ca.horzcat(*row) for row in m]) for m in section_frames]
    tips = [ca.vertcat(*[ca.horzcat(*row) for row in m]) for m in tip_frames]
    return vec, mat, tips


def backbone_points(config: np.ndarray, per_section: int = 16, frames: Frames | None = None) -> np.ndarray:
    """Points along the central axis, for plotting and collision.

    Parameters
    ----------
    config : (B..., n, 3) float
        One configuration or a batch of them.
    per_section : int
        Samples per section, its base excluded and its tip included.
    frames : Frames, optional
        :func:`frames_from_config` of ``config``, when the caller has it.

    Returns
    -------
    points : (B..., n, per_section + 1, 3) float
        Row i holds section i from its base ``p_{i-1}`` to its tip ``p_i`` in cm.
    """
    config = np.asarray(config, dtype=float)
    frames = frames_from_config(config) if frames is None else frames
    shape, n = config.shape[:-2], config.shape[-2]
    flat = np.ascontiguousarray(config.reshape(-1, n, 3))
    points = np.ascontiguousarray(frames.points.reshape(-1, n + 1, 3))
    sections = np.ascontiguousarray(frames.section_frames.reshape(-1, n, 3, 3))
    # section_offset at the fractions, turned by the section's frame (R_i0 l_0 + R_i1 l_1 + R_i2 l_2
    # in that order, plus 0.0 for the zeros' signs, as the einsum it once was): the same floats
    samples = backbones(flat, points, sections, _fractions(per_section))
    return samples.reshape(shape + (n, per_section + 1, 3))


@lru_cache(maxsize=8)
def _fractions(per_section: int) -> np.ndarray:
    """``linspace(0, 1, per_section + 1)``, read-only, built once a sample count."""
    fractions = np.linspace(0.0, 1.0, per_section + 1)
    fractions.setflags(write=False)
    return fractions


def backbone_at(
    config: np.ndarray, section: np.ndarray, arc: np.ndarray, frames: Frames | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """Points and unit tangents of the central axis at given arc lengths.

    Parameters
    ----------
    config : (n, 3) float
        One configuration.
    section : (k,) int
        The section (0-based) of each point.
    arc : (k,) float
        Arc length from that section's base, cm (in [0, s_i]).
    frames : Frames, optional
        :func:`frames_from_config` of ``config``, when the caller has it.

    Returns
    -------
    points : (k, 3) float
        cm.
    tangents : (k, 3) float
        ``R_i (-sin(kappa s), 0, cos(kappa s))``.
    """
    config = np.asarray(config, dtype=float)
    frames = frames_from_config(config) if frames is None else frames
    section, arc = np.asarray(section, dtype=int), np.asarray(arc, dtype=float)
    kappa = config[section, 0]
    local = _as_array3(section_offset(kappa, arc), arc.shape)
    rotation = frames.section_frames[section]
    points = frames.points[section] + np.einsum("kij,kj->ki", rotation, local)
    bend = kappa * arc
    direction = np.stack([-np.sin(bend), np.zeros_like(bend), np.cos(bend)], axis=-1)
    return points, np.einsum("kij,kj->ki", rotation, direction)


@dataclass(frozen=True)
class SectionCircle:
    """The circle a section's central axis curves along.

    Attributes
    ----------
    center : (B..., 3) float
        Centre in cm; NaN where the section is straight.
    normal : (B..., 3) float
        Unit plane normal ``y_i``.
    radius : (B...) float
        ``1/|kappa_i|`` in cm; inf where straight.
    """

    center: np.ndarray
    normal: np.ndarray
    radius: np.ndarray


def circle_from_section(config: np.ndarray, index: int, frames: Frames | None = None) -> SectionCircle:
    """Circle of section ``index`` (0-based) of configurations ``config``.

    Parameters
    ----------
    config : (B..., n, 3) float
    index : int
    frames : Frames, optional
        Reuse already computed frames.
    """
    config = np.asarray(config, dtype=float)
    frames = frames_from_config(config) if frames is None else frames
    kappa = config[..., index, 0]
    base = frames.points[..., index, :]
    x_axis = frames.section_frames[..., index, :, 0]
    with np.errstate(divide="ignore", invalid="ignore"):
        radius_signed = np.where(kappa != 0, 1.0 / np.where(kappa != 0, kappa, 1.0), np.nan)
        center = base - radius_signed[..., None] * x_axis
        radius = np.where(kappa != 0, np.abs(radius_signed), np.inf)
    return SectionCircle(center=center, normal=frames.section_frames[..., index, :, 1], radius=radius)


def cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``np.cross`` of 3-vectors on the last axis (broadcast), without its
    axis handling: the same products and differences, the same bits, in a
    third of the time for the small arrays of the hot paths.

    Parameters
    ----------
    a, b : (..., 3) float

    Returns
    -------
    (..., 3) float
    """
    a, b = np.asarray(a), np.asarray(b)
    a0, a1, a2 = a[..., 0], a[..., 1], a[..., 2]
    b0, b1, b2 = b[..., 0], b[..., 1], b[..., 2]
    first = np.asarray(a1 * b2 - a2 * b1)  # the three components share the broadcast shape
    out = np.empty(first.shape + (3,), dtype=first.dtype)  # filled, not stacked: a third of the calls
    out[..., 0], out[..., 1], out[..., 2] = first, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0
    return out


def wrap_to_pi(angle: Any) -> Any:
    """Wrap radians to [-pi, pi)."""
    return (np.asarray(angle) + np.pi) % (2 * np.pi) - np.pi
