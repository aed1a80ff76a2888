"""The compiled forward kinematics behind :func:`kinematics.frames_from_config` and
:func:`kinematics.backbone_points`.

The search computes frames and backbones thousands of times an object, for batches of one to
a few hundred configurations: as stacked numpy passes (some forty a section) their own
overhead was most of the cost.  These loops run :func:`kinematics.chain`'s recursion
configuration by configuration with the same operations on the same operands (the identity's
and the rotations' constant entries included, the products summed in the same order, sinc as
np.sinc computes it), so the same floats; tests/test_kinematics.py checks them to the bit
against :func:`kinematics.chain`.  numba compiles them on first use and caches them on disk.
"""

from __future__ import annotations

import numpy as np

from .jit import compiled

#: np.sinc's stand-in for a zero argument
SINC_EPS = float(np.finfo(float).eps)


@compiled
def sinc(x: float) -> float:
    """sin(x)/x as np.sinc(x / pi) computes it (pi times its argument, eps for a zero)."""
    y = np.pi * (x / np.pi)
    if y == 0.0:
        y = SINC_EPS
    return np.sin(y) / y


@compiled
def _offset(kappa: float, s: float) -> tuple[float, float, float]:
    """:func:`kinematics.section_offset` of numbers: the tip in the section's frame, cm."""
    bend = kappa * s
    half = sinc(bend / 2.0)
    return -(bend * s / 2.0) * half * half, 0.0 * s, s * sinc(bend)


@compiled
def _product(a: np.ndarray, b: np.ndarray, out: np.ndarray) -> None:
    """``out = a b`` of 3x3 matrices, each entry ``a_i0 b_0j + a_i1 b_1j + a_i2 b_2j``."""
    for i in range(3):
        for j in range(3):
            out[i, j] = a[i, 0] * b[0, j] + a[i, 1] * b[1, j] + a[i, 2] * b[2, j]


@compiled
def chain_frames(config: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Frames of K configurations of n sections.

    Parameters
    ----------
    config : (K, n, 3) float
        Rows ``(kappa [1/cm], s [cm], phi [rad])``, base section first.

    Returns
    -------
    points : (K, n + 1, 3) float
        cm.
    section_frames : (K, n, 3, 3) float
    tip_frames : (K, n + 1, 3, 3) float
    """
    count, n = config.shape[0], config.shape[1]
    points = np.empty((count, n + 1, 3))
    sections = np.empty((count, n, 3, 3))
    tips = np.empty((count, n + 1, 3, 3))
    turn = np.zeros((3, 3))  # Rz(phi)
    bend = np.zeros((3, 3))  # Ry(-k s)
    turn[2, 2] = bend[1, 1] = 1.0
    for k in range(count):
        points[k, 0] = 0.0 * config[k, 0, 0]
        tips[k, 0] = 0.0
        tips[k, 0, 0, 0] = tips[k, 0, 1, 1] = tips[k, 0, 2, 2] = 1.0
        for i in range(n):
            kappa, s, phi = config[k, i, 0], config[k, i, 1], config[k, i, 2]
            cos_phi, sin_phi = np.cos(phi), np.sin(phi)
            turn[0, 0], turn[0, 1], turn[1, 0], turn[1, 1] = cos_phi, -sin_phi, sin_phi, cos_phi
            angle = kappa * s
            cos_bend, sin_bend = np.cos(angle), np.sin(angle)
            bend[0, 0], bend[0, 2], bend[2, 0], bend[2, 2] = cos_bend, -sin_bend, sin_bend, cos_bend
            frame = sections[k, i]
            _product(tips[k, i], turn, frame)
            o0, o1, o2 = _offset(kappa, s)
            for a in range(3):
                points[k, i + 1, a] = points[k, i, a] + (frame[a, 0] * o0 + frame[a, 1] * o1 + frame[a, 2] * o2)
            _product(frame, bend, tips[k, i + 1])
    return points, sections, tips


@compiled
def backbones(config: np.ndarray, points: np.ndarray, sections: np.ndarray, fractions: np.ndarray) -> np.ndarray:
    """Points along the sections' central axes.

    Parameters
    ----------
    config : (K, n, 3) float
    points, sections : (K, n + 1, 3), (K, n, 3, 3) float
        The configurations' end points (cm) and section frames (:func:`chain_frames`).
    fractions : (m,) float
        Where along each section, from its base (0) to its tip (1).

    Returns
    -------
    (K, n, m, 3) float
        cm.
    """
    count, n, m = config.shape[0], config.shape[1], len(fractions)
    out = np.empty((count, n, m, 3))
    for k in range(count):
        for i in range(n):
            kappa, s = config[k, i, 0], config[k, i, 1]
            frame = sections[k, i]
            for f in range(m):
                l0, l1, l2 = _offset(kappa, fractions[f] * s)
                for a in range(3):
                    turned = frame[a, 0] * l0 + frame[a, 1] * l1 + frame[a, 2] * l2
                    out[k, i, f, a] = points[k, i, a] + (turned + 0.0)
    return out
