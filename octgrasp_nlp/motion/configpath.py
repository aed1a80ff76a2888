"""Paths in configuration space, sampled at a resolution of backbone motion.

A path here is a chain of straight lines in configuration space (kappa and
s linear, each phi along the shorter way round).  :func:`sample_segment`
samples one so that between consecutive samples no point of the backbone
moves more than a given distance (measured at
:data:`collision.SAMPLES_PER_SECTION` points per section: a uniform pass,
then every interval split in proportion to its largest move, repeated until
it holds); :func:`chain_samples` samples a chain of them through
waypoints; :func:`reach_then_wrap` gives the waypoints of the approach plan
of that name (:mod:`approach`).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from ..core.kinematics import frames_from_config, section_offset, wrap_to_pi
from ..objects.collision import SAMPLES_PER_SECTION

#: Subdivision passes at most (each pass can only split intervals).
MAX_PASSES = 8


def backbones(configs: np.ndarray, per_section: int = SAMPLES_PER_SECTION) -> np.ndarray:
    """Backbone points of many configurations at once.

    Parameters
    ----------
    configs : (M, n, 3) float

    Returns
    -------
    (M, n, per_section + 1, 3) float, cm
        As :func:`kinematics.backbone_points` for each configuration.
    """
    configs = np.asarray(configs, dtype=float)
    frames = frames_from_config(configs)
    fractions = np.linspace(0.0, 1.0, per_section + 1)
    out = np.empty(configs.shape[:2] + (per_section + 1, 3))
    for i in range(configs.shape[1]):
        kappa, s = configs[:, i, 0:1], configs[:, i, 1:2]
        local = np.stack(section_offset(kappa, fractions[None, :] * s), axis=-1)  # (M, P, 3)
        out[:, i] = frames.points[:, i, None, :] + np.einsum("mij,mpj->mpi", frames.section_frames[:, i], local)
    return out


def interpolate(a: np.ndarray, b: np.ndarray, t: np.ndarray) -> np.ndarray:
    """Configurations on the straight line from ``a`` to ``b`` ((n, 3) each)
    at parameters ``t`` ((M,) in [0, 1]): kappa and s linear, phi along the
    shorter way round.  Returns (M, n, 3)."""
    delta = np.asarray(b, dtype=float) - np.asarray(a, dtype=float)
    delta[:, 2] = wrap_to_pi(delta[:, 2])
    out = np.asarray(a, dtype=float)[None] + np.asarray(t, dtype=float)[:, None, None] * delta[None]
    out[..., 2] = wrap_to_pi(out[..., 2])
    return out


def sample_segment(a: np.ndarray, b: np.ndarray, resolution_cm: float) -> np.ndarray:
    """Samples of the straight line from ``a`` to ``b``, both ends included,
    no backbone point moving more than ``resolution_cm`` (cm) between
    neighbours (the module docstring).

    Returns
    -------
    (M, n, 3) float
    """
    t = np.linspace(0.0, 1.0, 9)
    for _ in range(MAX_PASSES):
        points = backbones(interpolate(a, b, t))
        moves = np.max(np.linalg.norm(np.diff(points, axis=0), axis=-1), axis=(1, 2))
        if np.all(moves <= resolution_cm):
            break
        pieces = [t[:1]]
        for k, move in enumerate(moves):
            parts = max(1, int(math.ceil(move / resolution_cm * 1.05)))
            pieces.append(np.linspace(t[k], t[k + 1], parts + 1)[1:])
        t = np.concatenate(pieces)
    return interpolate(a, b, t)


def reach_then_wrap(start: np.ndarray, grasp: np.ndarray, first_on_circle: int) -> list[np.ndarray]:
    """The waypoints of the reach-then-wrap plan ((n, 3) each): the
    wrapping sections straighten (kappa 0; nothing to do from the default
    start); the sections before the circle take their final shape; the
    wrapping sections, still straight, take their final phi and length (a
    straight chain turning about its own axis: the backbone does not move);
    they curl (kappa from 0 to its final value)."""
    j = first_on_circle
    straight = np.array(start, dtype=float)
    straight[j:, 0] = 0.0
    reached = straight.copy()
    reached[:j] = grasp[:j]
    turned = reached.copy()
    turned[j:, 1:] = grasp[j:, 1:]
    return [np.array(start, dtype=float), straight, reached, turned, np.array(grasp, dtype=float)]


def chain_samples(waypoints: Any, resolution_cm: float) -> np.ndarray:
    """Samples ((M, n, 3)) of a chain of straight lines through waypoints
    ((W, n, 3)) at a resolution (:func:`sample_segment`), each
    waypoint once; repeated waypoints are skipped."""
    path = [np.asarray(waypoints[0], dtype=float)[None]]
    for a, b in zip(waypoints[:-1], waypoints[1:]):
        if np.any(np.abs(np.asarray(b) - np.asarray(a)) > 0):
            path.append(sample_segment(a, b, resolution_cm)[1:])
    return np.concatenate(path)
