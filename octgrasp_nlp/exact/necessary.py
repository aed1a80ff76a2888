"""Geometric necessary conditions of the grasping models: can the sections before the circle put their tip on it?

Model k of an n-section arm puts its last k sections on the object circle, so
the first of them, section ``j + 1`` (``j = n - k``), starts at the tip
``p_j`` of the j sections before it.  Every configuration the search accepts
(:func:`core.models.check_configuration`) has ``p_j`` on the circle: its junction
conditions hold to 1e-4 cm, so ``p_j`` lies within 3e-4 cm of the circle
(the compliance ``delta`` bounds the on-circle backbone's deviation too).
Hence, with ``tol = ACCEPT_DEVIATION * delta + 1e-3`` cm:

- ``j = 0`` (Model 3 of the OctArm): the base ``p0 = 0`` itself must lie
  within ``tol`` of the circle;
- ``j = 1`` (Model 2): ``p1`` lies in section 1's tip workspace ``W1``;
- ``j >= 2`` (Model 1): ``p_j`` lies within ``sum(s_max)`` of sections 2..j
  of ``W1`` (an arc is no shorter than its chord).

``W1`` is closed-form in polar coordinates about the base with axis z0 (the
arm's initial tangent): the arc of curvature kappa and length s has its tip
at distance ``d = 2 sin(kappa s / 2) / kappa`` and angle ``alpha = kappa s / 2``
from z0, so a tip at ``(d, alpha)`` is reached by the one arc of curvature
``2 sin(alpha) / d`` and length ``d alpha / sin(alpha)``; with ``|kappa| <= K``
(phi turns it about z0) and ``s`` in ``[s_min, s_max]``::

    W1 = {alpha <= K s_max / 2,  L(alpha) <= d <= s_max sinc(alpha)},
    L(alpha) = sinc(alpha) max(s_min, 2 alpha / K).

It ignores section 1's phi range and any gap in its curvature range around
0, so it contains the true workspace: the conditions stay necessary.  (A
section that can turn a full circle, ``K s_max >= 2 pi``, is bounded by the
ball of radius ``s_max`` instead.)  A circle is tested at points at most
``pi r / N`` apart (arc), every test widened by that much, each point against
the box of polar coordinates its ``eps``-ball spans: never a false rejection.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..core.circle import ObjectCircle
from ..core.models import ACCEPT_DEVIATION, GraspModel
from ..core.robot import Robot

#: cm: slack on top of ``ACCEPT_DEVIATION * delta`` for the junction's own 1e-4 cm conditions.
JUNCTION_SLACK_CM = 1e-3

#: cm: the largest arc between two tested points of a circle (about; at most MAX_SAMPLES points),
#: or a quarter of the test's tolerance where that is larger (the test is widened by half the arc).
SAMPLE_SPACING_CM = 0.5
MAX_SAMPLES = 4096

#: Relative slack on section 1's ranges (the bounds are checked with 1e-9 slack).
RANGE_SLACK = 1e-9


def _sinc(alpha: np.ndarray) -> np.ndarray:
    """sin(alpha) / alpha, 1 at 0."""
    return np.sinc(np.asarray(alpha, dtype=float) / math.pi)


@dataclass(frozen=True)
class Workspace:
    """Section 1's tip workspace W1 (module docstring), in polar coordinates about the base.

    Attributes
    ----------
    kappa_max : float
        Largest ``|kappa|`` of the section, 1/cm.
    s_min, s_max : float
        Its length range, cm.
    """

    kappa_max: float
    s_min: float
    s_max: float

    @staticmethod
    def of(robot: Robot) -> Workspace:
        section = robot.sections[0]
        kappa = max(abs(section.kappa[0]), abs(section.kappa[1]))
        lo, hi = section.length
        return Workspace(kappa * (1 + RANGE_SLACK), lo * (1 - RANGE_SLACK), hi * (1 + RANGE_SLACK))

    @property
    def closed_form(self) -> bool:
        """Whether the section turns less than a full circle (else only ``d <= s_max`` is used)."""
        return self.kappa_max * self.s_max < 2 * math.pi

    @property
    def alpha_max(self) -> float:
        """Largest angle of the tip from z0, rad (pi when not :attr:`closed_form`)."""
        return self.kappa_max * self.s_max / 2 if self.closed_form else math.pi

    @property
    def alpha_knee(self) -> float:
        """Where the lower distance bound turns from the shortest arc to the tightest one, rad."""
        return min(self.kappa_max * self.s_min / 2, self.alpha_max)

    def lower(self, alpha: np.ndarray) -> np.ndarray:
        """L(alpha): the nearest tip at angle ``alpha`` (rad, at most :attr:`alpha_max`), cm."""
        alpha = np.asarray(alpha, dtype=float)
        if not self.closed_form:
            return np.zeros_like(alpha)
        tight = 2 * np.sin(alpha) / (self.kappa_max if self.kappa_max > 0 else 1.0)
        return np.where(alpha <= self.alpha_knee, self.s_min * _sinc(alpha), tight)

    def upper(self, alpha: np.ndarray) -> np.ndarray:
        """The farthest tip at angle ``alpha`` (rad), cm."""
        return self.s_max * _sinc(alpha) if self.closed_form else np.full(np.shape(alpha), self.s_max)

    @property
    def distance_range(self) -> tuple[float, float]:
        """The nearest and farthest tip from the base, cm."""
        lowest = min(float(self.lower(self.alpha_knee)), float(self.lower(self.alpha_max)))
        return lowest, self.s_max

    def boundary(self, count: int = 256) -> np.ndarray:
        """Points of W1's boundary in a half plane through z0, ``(rho, z)`` cm, (4 count, 2): the
        shortest and the longest arcs of every curvature, the tightest and the straight arcs of
        every length."""
        kappa = np.linspace(0.0, self.kappa_max, count)
        length = np.linspace(self.s_min, self.s_max, count)
        kappa = np.concatenate([kappa, kappa, np.full(count, self.kappa_max), np.zeros(count)])
        length = np.concatenate([np.full(count, self.s_min), np.full(count, self.s_max), length, length])
        turned = kappa * length
        safe = np.where(kappa > 0, kappa, 1.0)
        rho = np.where(kappa > 0, (1 - np.cos(turned)) / safe, 0.0)
        return np.stack([rho, np.where(kappa > 0, np.sin(turned) / safe, length)], axis=-1)

    def distance(self, d: np.ndarray, alpha: np.ndarray) -> np.ndarray:
        """About how far points at distance ``d`` (cm) and angle ``alpha`` (rad) from z0 lie from
        W1, cm (0 inside; to within the boundary's sampling, a tenth of a cm): for the messages.

        Parameters
        ----------
        d, alpha : (M,) float

        Returns
        -------
        (M,) float
        """
        d, alpha = np.asarray(d, dtype=float), np.asarray(alpha, dtype=float)
        if not self.closed_form:
            return np.maximum(d - self.s_max, 0.0)
        # W1 is a solid of revolution about z0: the distance is the one in the point's half plane
        flat = np.stack([d * np.sin(alpha), d * np.cos(alpha)], axis=-1)
        edge = self.boundary()
        gap = np.sqrt(np.min(np.sum((flat[:, None, :] - edge[None, :, :]) ** 2, axis=-1), axis=1))
        return np.where(self.near(d, alpha, 1e-12), 0.0, gap)

    def near(self, d: np.ndarray, alpha: np.ndarray, eps: float) -> np.ndarray:
        """Whether a point at distance ``d`` (cm) and angle ``alpha`` (rad) from z0 may lie
        within ``eps`` cm of W1: the box of polar coordinates its ``eps``-ball spans (d within
        eps, alpha within asin(eps / d)) meets W1.  Never False for a point that does.

        Parameters
        ----------
        d, alpha : (M,) float
        eps : float, > 0

        Returns
        -------
        (M,) bool
        """
        d, alpha = np.asarray(d, dtype=float), np.asarray(alpha, dtype=float)
        if not self.closed_form:
            return d - eps <= self.s_max
        beta = np.where(d > eps, np.arcsin(np.clip(eps / np.maximum(d, eps), 0.0, 1.0)), math.pi)
        p, q = np.maximum(alpha - beta, 0.0), np.minimum(alpha + beta, self.alpha_max)
        # the upper bound falls with alpha: it holds somewhere in [p, q] iff it holds at p; where it
        # fails at q, it is met with equality inside, where the lower bound (below it) holds too
        lowest = np.minimum(self.lower(np.clip(self.alpha_knee, p, np.maximum(p, q))), self.lower(np.maximum(p, q)))
        reach_q = self.upper(np.maximum(p, q)) >= d - eps
        return (p <= q) & (self.upper(p) >= d - eps) & (~reach_q | (lowest <= d + eps))


@dataclass(frozen=True)
class Shortfall:
    """A necessary condition a (circle, model) pair fails, with its numbers.

    Attributes
    ----------
    model : int
    before : int
        Sections before the circle, j: the tip that must be on it is the base (0) or section j's.
    kind : str
        ``"base"`` (the base is off the circle), ``"far"`` (every point of the circle is beyond
        the tip's reach), ``"near"`` (every point is nearer the base than the tip can be) or
        ``"workspace"`` (no point comes within tolerance of the tip's workspace).
    centre_cm : float
        Distance from the base to the circle's centre.
    radius_cm : float
    nearest_cm, farthest_cm : float
        Distances from the base to the circle's nearest and farthest points.
    gap_cm : float
        About how near the circle comes to section 1's tip workspace (:meth:`Workspace.distance`
        of its sampled points; for the message), or to the base.
    tolerance_cm : float
        How far off the circle the tip may lie (``ACCEPT_DEVIATION * delta`` + slack).
    """

    model: int
    before: int
    kind: str
    centre_cm: float
    radius_cm: float
    nearest_cm: float
    farthest_cm: float
    gap_cm: float
    tolerance_cm: float


def base_distances(circle: ObjectCircle) -> tuple[float, float]:
    """Distances from the base (0, 0, 0) to the circle's nearest and farthest points, cm."""
    rel = -circle.center
    height = float(rel @ circle.normal)
    across = float(np.linalg.norm(rel - height * circle.normal))
    return math.hypot(height, across - circle.radius), math.hypot(height, across + circle.radius)


def circle_samples(circle: ObjectCircle, spacing: float = SAMPLE_SPACING_CM) -> tuple[np.ndarray, float]:
    """Points of the circle at most ``spacing`` cm apart (at least 64, at most MAX_SAMPLES), and
    the largest distance (cm) from a point of the circle to the nearest of them (half the arc
    between two).

    Returns
    -------
    points : (N, 3) float, cm
    gap : float, cm
    """
    count = int(min(MAX_SAMPLES, max(64, math.ceil(2 * math.pi * circle.radius / spacing))))
    t = np.linspace(0.0, 2 * math.pi, count, endpoint=False)
    u, v = circle.basis()
    points = circle.center + circle.radius * (np.cos(t)[:, None] * u + np.sin(t)[:, None] * v)
    return points, math.pi * circle.radius / count


def polar_samples(circle: ObjectCircle, spacing: float = SAMPLE_SPACING_CM) -> tuple[np.ndarray, np.ndarray, float]:
    """:func:`circle_samples` in polar coordinates about the base: distances (cm), angles from
    z0 (rad), each (N,), and the gap (cm)."""
    points, gap = circle_samples(circle, spacing)
    d = np.linalg.norm(points, axis=1)
    return d, np.arccos(np.clip(points[:, 2] / np.maximum(d, 1e-300), -1.0, 1.0)), gap


def _reach(robot: Robot, before: int) -> tuple[float, float]:
    """How far off the circle the tip may lie (``ACCEPT_DEVIATION * delta`` + slack), and the
    most sections 2..``before`` add to section 1's tip reach, cm."""
    rest = sum(s.length[1] for s in robot.sections[1:before]) * (1 + RANGE_SLACK)
    return ACCEPT_DEVIATION * robot.delta + JUNCTION_SLACK_CM, rest


def _samples(circle: ObjectCircle, tol: float, rest: float, samples: list) -> tuple[np.ndarray, np.ndarray, float]:
    """:func:`polar_samples` of the circle at the test's spacing, computed once into ``samples``."""
    if not samples:
        samples.extend(polar_samples(circle, max(SAMPLE_SPACING_CM, (tol + rest) / 4)))
    return samples[0], samples[1], samples[2]


def _failed_kind(robot: Robot, model_number: int, circle: ObjectCircle, samples: list) -> str | None:
    """The kind of necessary condition (:class:`Shortfall`) ``circle`` fails for Model
    ``model_number``, or None; ``samples`` as in :func:`_samples`."""
    j = GraspModel(model_number, robot.n_sections).first_on_circle
    tol, rest = _reach(robot, j)
    nearest, farthest = base_distances(circle)
    if j == 0:
        return "base" if nearest > tol else None
    space = Workspace.of(robot)
    lo, hi = space.distance_range
    if nearest > hi + rest + tol:
        return "far"
    if farthest < lo - rest - tol:
        return "near"
    d, alpha, gap = _samples(circle, tol, rest, samples)
    if not np.any(space.near(d, alpha, tol + rest + gap)):
        return "workspace"
    return None


def meets_conditions(robot: Robot, model_number: int, circle: ObjectCircle) -> bool:
    """Whether ``circle`` meets every necessary condition of Model ``model_number``
    (:func:`shortfall` is None), without the numbers of the one it fails: the screen's test
    (the gap to the workspace, for the messages only, costs more than the test)."""
    return _failed_kind(robot, model_number, circle, []) is None


def shortfall(robot: Robot, model_number: int, circle: ObjectCircle) -> Shortfall | None:
    """The necessary condition (module docstring) that ``circle`` fails for Model
    ``model_number`` of ``robot``, with its numbers, or None when it meets them all (the search decides)."""
    samples: list = []
    kind = _failed_kind(robot, model_number, circle, samples)
    if kind is None:
        return None
    j = GraspModel(model_number, robot.n_sections).first_on_circle
    tol, rest = _reach(robot, j)
    nearest, farthest = base_distances(circle)
    if j == 0:
        gap = nearest
    else:
        d, alpha, _ = _samples(circle, tol, rest, samples)
        gap = float(np.min(Workspace.of(robot).distance(d, alpha)))
    centre = float(np.linalg.norm(circle.center))
    return Shortfall(model_number, j, kind, centre, circle.radius, nearest, farthest, gap, tol)


def span_text(values: list[float], digits: int = 2) -> str:
    """``"76.85"``, or ``"76.20-77.31"`` when the values differ at ``digits`` decimals (for messages)."""
    lo, hi = f"{min(values):.{digits}f}", f"{max(values):.{digits}f}"
    return lo if lo == hi else f"{lo}-{hi}"


def _tip(before: int) -> str:
    return "the arm's base" if before == 0 else f"section {before}'s tip"


def _where(robot: Robot, before: int) -> str:
    """Where section ``before``'s tip can be: section 1's workspace, widened by the sections
    after it."""
    space = Workspace.of(robot)
    lo, hi = space.distance_range
    said = f"section 1's tip lies {lo:.2f}-{hi:.2f} cm from the base"
    if space.closed_form:
        said += f", within {math.degrees(space.alpha_max):.1f} deg of z0"
    if before >= 2:
        rest = sum(s.length[1] for s in robot.sections[1:before])
        said += f", and section {before}'s tip within {rest:g} cm of it"
    return said


def circles_text(count: int) -> str:
    """``"1 circle"``, ``"3 circles"``."""
    return f"{count} circle{'s' if count > 1 else ''}"


def _phrase(kind: str, found: list[Shortfall]) -> str:
    """What ``found`` (circles of one model that fail the same way) have, in words."""
    count = circles_text(len(found))
    if kind == "base":
        centres, radii = span_text([f.centre_cm for f in found]), span_text([f.radius_cm for f in found])
        return (
            f"the base is {centres} cm from the centre of {radii} cm circles, {_nearest(found)} cm off them ({count})"
        )
    if kind == "far":
        return f"the nearest points of {count} are {_nearest(found)} cm from the base"
    if kind == "near":
        return f"the farthest points of {count} are {span_text([f.farthest_cm for f in found])} cm from the base"
    return f"{count} pass about {span_text([f.gap_cm for f in found], 1)} cm from section 1's tip's reach"


def _nearest(found: list[Shortfall]) -> str:
    return span_text([f.nearest_cm for f in found])


def describe(robot: Robot, failures: list[Shortfall]) -> list[str]:
    """The failed conditions in words with numbers, one phrase per model, in model order.

    Returns
    -------
    list of str
        E.g. ``"Model 3 needs the arm's base on the circle (within 0.501 cm): the base is 76.85
        cm from the centre of 52.50 cm circles, 24.35 cm off them (259 circles)"``, or ``"Model 2
        needs section 1's tip on the circle (within 0.501 cm): section 1's tip lies 27.53-42.00
        cm from the base, within 27.4 deg of z0; the nearest points of 4 circles are 46.78-50.10
        cm from the base; 3 circles pass about 2.1-9.8 cm from section 1's tip's reach"``.
    """
    models: dict[int, dict[str, list[Shortfall]]] = {}
    for f in failures:
        models.setdefault(f.model, {}).setdefault(f.kind, []).append(f)
    out = []
    for model, kinds in sorted(models.items()):
        first = next(iter(kinds.values()))[0]
        need = f"Model {model} needs {_tip(first.before)} on the circle (within {first.tolerance_cm:.3g} cm)"
        phrases = [_phrase(kind, kinds[kind]) for kind in ("base", "far", "near", "workspace") if kind in kinds]
        where = [] if first.before == 0 else [_where(robot, first.before)]
        out.append(f"{need}: " + "; ".join(where + phrases))
    return out
