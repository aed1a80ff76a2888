"""Object circles: the circle a grasp wraps the arm along.

An object circle is the minimum bounding circle of a cross-section of the
object, grown by ``w/2 - delta`` (the paper's Section III).  Here it is the
plain geometric object: centre, unit normal, radius.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .errors import InputError
from .options import WRAP_RULES
from .representation import admits_curvature
from .robot import Robot


@dataclass(frozen=True)
class ObjectCircle:
    """A circle in space.

    Attributes
    ----------
    center : (3,) float
        Centre in cm, base frame.
    normal : (3,) float
        Unit plane normal (normalised on construction).
    radius : float
        Radius in cm, > 0.
    """

    center: np.ndarray
    normal: np.ndarray
    radius: float

    def __post_init__(self) -> None:
        center = np.asarray(self.center, dtype=float).reshape(-1)
        normal = np.asarray(self.normal, dtype=float).reshape(-1)
        if center.shape != (3,) or normal.shape != (3,):
            raise InputError("circle center and normal must be 3-vectors")
        if not (np.all(np.isfinite(center)) and np.all(np.isfinite(normal))):
            raise InputError("circle center and normal must be finite")
        norm = float(np.linalg.norm(normal))
        if not norm > 1e-9:
            raise InputError("circle normal must not be the zero vector")
        radius = float(self.radius)
        if not (math.isfinite(radius) and radius > 0):
            raise InputError(f"circle radius must be a positive number, got {self.radius}")
        object.__setattr__(self, "center", center)
        object.__setattr__(self, "normal", normal / norm)
        object.__setattr__(self, "radius", radius)

    def basis(self) -> tuple[np.ndarray, np.ndarray]:
        """Two unit vectors ``u, v`` spanning the circle's plane, with
        ``u x v = normal``."""
        n = self.normal
        helper = np.eye(3)[int(np.argmin(np.abs(n)))]
        u = np.cross(n, helper)
        u /= np.linalg.norm(u)
        return u, np.cross(n, u)

    def distance(self, points: np.ndarray) -> np.ndarray:
        """Distance of points to the circle (the curve, not the disc).

        Parameters
        ----------
        points : (..., 3) float, cm

        Returns
        -------
        (...) float, cm
        """
        rel = np.asarray(points, dtype=float) - self.center
        height = rel @ self.normal
        in_plane = np.linalg.norm(rel - height[..., None] * self.normal, axis=-1)
        return np.hypot(height, in_plane - self.radius)

    def to_dict(self) -> dict:
        return {"center": self.center.tolist(), "normal": self.normal.tolist(), "radius": self.radius}


def suitable_models(circle_radius: float, robot: Robot, wrap: float = 0.7, rule: str = "at-least") -> list[int]:
    """Models whose size condition (paper, eqs. 1-3) the circle meets.

    Model k puts the last k sections on the circle; it suits the circle when
    their curvature ranges admit ``1/r`` and their lengths meet the size
    condition of ``rule`` (:data:`WRAP_RULES`): by default the sections can
    wrap at least ``a pi r`` (``sum(s_max) >= a pi r``) without overlapping
    themselves at their shortest (``sum(s_min) <= 2 pi r``); the paper reads
    it as the two-sided ``sum(s_min) <= a pi r <= sum(s_max)``, under which a
    small a suits nothing.

    Parameters
    ----------
    circle_radius : float
        Radius of the (grown) object circle in cm.
    robot : Robot
    wrap : float
        The coefficient ``a`` in (0, 2]: how much of the circle must be wrapped.
    rule : str
        One of :data:`WRAP_RULES`.

    Returns
    -------
    list of int
        Suitable model numbers, ascending.
    """
    if not (0 < wrap <= 2):
        raise InputError(f"wrap coefficient a must be in (0, 2], got {wrap}")
    if rule not in WRAP_RULES:
        raise InputError(f"unknown wrap rule {rule!r} (known: {', '.join(WRAP_RULES)})")
    need = wrap * math.pi * circle_radius
    models = []
    for k in range(1, robot.n_sections + 1):
        on_circle = robot.sections[-k:]
        lo = sum(s.length[0] for s in on_circle)
        hi = sum(s.length[1] for s in on_circle)
        fits = (lo <= need <= hi) if rule == "paper" else (need <= hi and lo <= 2 * math.pi * circle_radius)
        if fits and all(admits_curvature(s, 1.0 / circle_radius) for s in on_circle):
            models.append(k)
    return models


def model_radius_range(
    robot: Robot, model_number: int, wrap: float = 1.0, rule: str = "at-least"
) -> tuple[float, float]:
    """The circle radii (cm) that Model ``model_number`` suits
    (:func:`suitable_models`'s conditions solved for r); (inf, -inf) when none.

    The curvature condition needs ``1/r`` within every on-circle section's
    reach (either sign); the length conditions bound ``a pi r`` (and, for
    ``at-least``, ``2 pi r``) by the sections' total lengths.
    """
    on_circle = robot.sections[-model_number:]
    lo = sum(s.length[0] for s in on_circle)
    hi = sum(s.length[1] for s in on_circle)
    tightest = min(max(s.kappa[1], -s.kappa[0]) for s in on_circle)  # largest |kappa| every section admits
    loosest = max(min(abs(s.kappa[0]), abs(s.kappa[1])) if s.kappa[0] > 0 or s.kappa[1] < 0 else 0.0 for s in on_circle)
    r_lo = 1.0 / tightest if tightest > 0 else math.inf
    r_hi = 1.0 / loosest if loosest > 0 else math.inf
    if rule == "paper":
        r_lo, r_hi = max(r_lo, lo / (wrap * math.pi)), min(r_hi, hi / (wrap * math.pi))
    else:
        r_lo, r_hi = max(r_lo, lo / (2 * math.pi)), min(r_hi, hi / (wrap * math.pi))
    return (r_lo, r_hi) if r_lo <= r_hi else (math.inf, -math.inf)
