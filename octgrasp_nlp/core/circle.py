"""Object circles: the circle a grasp wraps the arm along.

An object circle is the minimum bounding circle of a cross-section of the
object, grown by ``w/2 - delta`` (the paper's Section III).  Here it is the
plain geometric object: centre, unit normal, radius.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from .errors import InputError
from .kinematics import cross
from .options import WRAP_RULES
from .representation import admits_curvature
from .robot import Robot, Section


@dataclass(frozen=True)
class ObjectCircle:
    """A circle in space.

    Attributes
    ----------
    center : (3,) float
        Centre in cm, base frame (a copy of the one given).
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
        # its own copies: a caller's buffer reused for the next circle (or edited) changes neither this
        # circle nor a result or a planner that keeps it (not read-only: scipy's Rotation.apply refuses those)
        center, normal = center.copy(), normal / norm
        object.__setattr__(self, "center", center)
        object.__setattr__(self, "normal", normal)
        object.__setattr__(self, "radius", radius)

    def __eq__(self, other: object) -> bool:
        # the same circle to the bit (the generated comparison would compare arrays, and fail)
        if not isinstance(other, ObjectCircle):
            return NotImplemented
        same = self.radius == other.radius
        return bool(same and np.array_equal(self.center, other.center) and np.array_equal(self.normal, other.normal))

    def __hash__(self) -> int:
        # + 0.0: -0.0 and 0.0 compare equal, so they must hash alike
        return hash(((self.center + 0.0).tobytes(), (self.normal + 0.0).tobytes(), self.radius))

    def basis(self) -> tuple[np.ndarray, np.ndarray]:
        """Two unit vectors ``u, v`` spanning the circle's plane, with
        ``u x v = normal`` (computed once: the circle is immutable)."""
        found = self.__dict__.get("_basis")
        if found is None:
            found = _unit_basis(self.normal.tobytes())
            object.__setattr__(self, "_basis", found)
        return found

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


def plane_basis(normal: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """:meth:`ObjectCircle.basis` of the plane with this normal ((3,) float, any length but
    zero: normalised as :class:`ObjectCircle` normalises it), without building a circle: the
    screen's tilted planes ask for it hundreds of times an object (the same floats, read-only)."""
    normal = np.asarray(normal, dtype=float).reshape(-1)
    norm = float(np.linalg.norm(normal))
    if normal.shape != (3,) or not (np.all(np.isfinite(normal)) and norm > 1e-9):
        raise InputError("circle normal must be a finite nonzero 3-vector")
    return _unit_basis((normal / norm).tobytes())


@lru_cache(maxsize=4096)
def _unit_basis(normal_bytes: bytes) -> tuple[np.ndarray, np.ndarray]:
    """The basis of a unit normal (its float64 bytes), computed once (read-only arrays)."""
    n = np.frombuffer(normal_bytes, dtype=float)
    helper = np.eye(3)[int(np.argmin(np.abs(n)))]
    u = cross(n, helper)
    u /= np.linalg.norm(u)
    found = (u, cross(n, u))
    for vector in found:
        vector.setflags(write=False)  # shared by every caller
    return found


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


def _radius_intervals(section: Section) -> list[tuple[float, float]]:
    """Radii (cm, ``inf`` for a straight section) whose curvature ``1/r``
    the section admits with one sign or the other, as closed intervals."""
    lo, hi = section.kappa
    out = []
    for a, b in ((max(lo, 0.0), hi), (max(-hi, 0.0), -lo)):  # |kappa| reachable as +kappa, as -kappa
        if b >= a and b > 0:
            out.append((1.0 / b, math.inf if a == 0 else 1.0 / a))
    return out


def model_radii(robot: Robot, wrap: float = 0.7, rule: str = "at-least") -> dict[int, tuple[float, float]]:
    """The grown object-circle radii each model suits, as :func:`suitable_models` decides.

    The length condition, solved for r (``at-least``: ``sum(s_min) / 2 pi <=
    r <= sum(s_max) / a pi``; ``paper``: ``sum(s_min) / a pi <= r <=
    sum(s_max) / a pi``), intersected with the radii whose curvature every
    on-circle section admits.

    Parameters
    ----------
    robot : Robot
    wrap : float
        The coefficient ``a`` in (0, 2].
    rule : str
        One of :data:`options.WRAP_RULES`.

    Returns
    -------
    dict
        Model number to ``(r_lo, r_hi)`` in cm, the hull of the radii it suits (models that suit
        none are left out).  For the OctArm at the default a = 0.7: Model 1 (12.38, 24.33), Model 2
        (26.39, 44.34), Model 3 (43.86, 63.43); the paper's rule at a = 1: (12.38, 17.03),
        (26.39, 31.04), (43.86, 44.40).
    """
    if not (0 < wrap <= 2):
        raise InputError(f"wrap coefficient a must be in (0, 2], got {wrap}")
    if rule not in WRAP_RULES:
        raise InputError(f"unknown wrap rule {rule!r} (known: {', '.join(WRAP_RULES)})")
    out = {}
    for k in range(1, robot.n_sections + 1):
        on_circle = robot.sections[-k:]
        shortest, longest = sum(s.length[0] for s in on_circle), sum(s.length[1] for s in on_circle)
        low = shortest / (wrap * math.pi) if rule == "paper" else shortest / (2 * math.pi)
        allowed = [(low, longest / (wrap * math.pi))]
        for section in on_circle:  # intersect with each section's curvature radii
            allowed = [
                (max(a, c), min(b, d))
                for a, b in allowed
                for c, d in _radius_intervals(section)
                if max(a, c) <= min(b, d)
            ]
        if allowed:
            out[k] = (min(a for a, _ in allowed), max(b for _, b in allowed))
    return out


def wrappable_radii(robot: Robot, wrap: float = 0.7, rule: str = "at-least") -> tuple[float, float]:
    """The smallest and largest object-circle radius (cm, grown by ``w/2 - delta``) that some
    grasping model suits at wrap coefficient ``a``.

    The smallest is set by the last section's largest curvature (OctArm: ``1 / 0.0808 = 12.38``
    cm, section 3 alone) or by its minimum length; the largest by the whole arm's length, which
    must cover ``a pi r`` (OctArm at a = 0.7: ``139.5 / 0.7 pi = 63.43`` cm).  Between them some
    radii may suit no model (OctArm at a = 0.7: 24.33 to 26.39 cm; see :func:`model_radii`).  An
    object whose every cut is smaller (or larger) cannot be grasped.

    Returns
    -------
    (r_min, r_max) : tuple of float
        cm; ``(nan, nan)`` when no model suits any radius.
    """
    ranges = model_radii(robot, wrap, rule)
    if not ranges:
        return math.nan, math.nan
    return min(lo for lo, _ in ranges.values()), max(hi for _, hi in ranges.values())
