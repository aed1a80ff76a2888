"""The grasping models and their conditions.

Model k puts the last k sections of an n-section arm on the object circle
(for the OctArm: Model 1 = section 3, Model 2 = sections 2 and 3, Model 3 =
all three).  Model 1 has a *special situation* in which the two sections
before the circle share one circle of their own.

The sections on the circle form one arc: the first of them, index ``j``,
must start on the circle, tangent to it, with its plane turned into the
circle's plane; the others continue it (same curvature, ``phi = 0``).  Those
are five scalar conditions on the chain before the circle:

- well-determined (Model 1, general situation): the free variables leave a
  two-parameter family (the paper's k1, phi1), and all five conditions are
  equalities;
- over-determined (Model 2, Model 1's special situation, Model 3): too few
  variables remain (docs/circles.md, "What the methods do"), so the base point stays exactly on
  the circle with its plane turned in, and the *tangency* mismatch is
  minimised instead of being required to vanish.  A configuration is then
  accepted when its on-circle arc stays within the arm's compliance
  ``delta`` of the circle (see :data:`ACCEPT_DEVIATION`).

All residuals are in cm; angles are multiplied by the circle's radius, so
that "0.0105 rad on a 30.83 cm circle" reads as 0.32 cm, comparable to the
compliance ``delta``.
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass
from typing import Any

import numpy as np

from .circle import ObjectCircle
from .errors import InputError, UnsupportedMethod
from .kinematics import Frames, SectionCircle, backbone_points, circle_from_section, frames_from_config
from .representation import shared_curvature
from .robot import Robot

#: An over-determined model's configuration is accepted when the backbone of
#: its on-circle sections strays from the object circle by at most this
#: fraction of delta.  The object circle was grown by w/2 - delta, so an arc
#: within delta of it still presses into the object (tight wrap) without
#: exceeding the compliance the paper relies on.
ACCEPT_DEVIATION = 1.0


@dataclass(frozen=True)
class GraspModel:
    """A grasping model for an n-section arm.

    Attributes
    ----------
    number : int
        k in 1..n: the last k sections lie on the object circle.
    special : bool
        Model 1's special situation: the two sections before the circle share
        one circle.
    n_sections : int
    """

    number: int
    n_sections: int
    special: bool = False

    def __post_init__(self) -> None:
        if not isinstance(self.number, int) or isinstance(self.number, bool):
            raise InputError(f"model must be an integer, got {self.number!r}")
        if not 1 <= self.number <= self.n_sections:
            raise InputError(
                f"model must be in 1..{self.n_sections} for a {self.n_sections}-section arm, got {self.number}"
            )
        if self.special and (self.number != 1 or self.n_sections < 3):
            raise InputError("the special situation exists for Model 1 of an arm of 3 or more sections only")

    @property
    def first_on_circle(self) -> int:
        """0-based index j of the first section on the object circle."""
        return self.n_sections - self.number

    @property
    def on_circle(self) -> range:
        return range(self.first_on_circle, self.n_sections)

    @property
    def tied(self) -> tuple[tuple[int, int], ...]:
        """Pairs (a, a + 1) of off-circle sections forced onto one circle."""
        j = self.first_on_circle
        return ((j - 2, j - 1),) if self.special else ()

    @property
    def free_dof(self) -> int:
        """Effective number of free variables before the circle: three per
        free section, plus the first on-circle section's phi; a tie removes a
        curvature, a phi, and (as the split of one arc into two lengths does
        not change its shape) a length."""
        return 3 * self.first_on_circle + 1 - 3 * len(self.tied)

    @property
    def over_determined(self) -> bool:
        """Fewer free variables than the five circle conditions need for a
        two-parameter family: no exact solution for a generic circle."""
        return self.free_dof < 5

    @property
    def prefix_variables(self) -> tuple[int, ...]:
        """Flat indices into ``[k1, s1, phi1, k2, ...]`` of a full prefix: every
        variable of the sections before the last two free ones, and the
        curvature and phi of the first of those.  Pinned, they leave a
        well-determined model with a finite set of solutions (the co-spherical
        reduction behind the prefix, :mod:`prefix`)."""
        j = self.first_on_circle
        if j < 2:
            return ()
        return tuple(range(3 * (j - 2))) + (3 * (j - 2), 3 * (j - 2) + 2)

    @property
    def label(self) -> str:
        return f"model {self.number}" + (" (special situation)" if self.special else "")


def on_circle_lengths(robot: Robot, model: GraspModel, radius: float) -> list[float]:
    """Lengths of the on-circle sections under the paper's rule.

    Each takes its maximum length, the whole arc being capped at one full
    turn ``2 pi r``; a section never goes below its minimum length.

    Returns
    -------
    list of float
        One length in cm per on-circle section, base first.
    """
    remaining = 2 * math.pi * radius
    lengths = []
    for i in model.on_circle:
        lo, hi = robot.sections[i].length
        s = max(lo, min(hi, remaining))
        lengths.append(s)
        remaining -= s
    return lengths


def on_circle_curvature(robot: Robot, model: GraspModel, radius: float) -> float | None:
    """Signed curvature (1/cm) given to every on-circle section: the one they
    all admit for a circle of ``radius`` cm (+1/r preferred), or None when the
    circle is too tight (or too loose) for one of them
    (:func:`representation.shared_curvature`)."""
    return shared_curvature([robot.sections[i] for i in model.on_circle], radius)


def _dot(a: Any, b: Any) -> Any:
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def circle_conditions(
    base: Any,
    frame_x: Any,
    frame_y: Any,
    frame_z: Any,
    kappa: Any,
    center: Any,
    normal: Any,
    u: Any,
    v: Any,
    radius: Any,
) -> dict[str, Any]:
    """The conditions for a section starting at ``base`` to lie on a circle.

    Backend-agnostic (numpy arrays with a trailing axis of 3, or CasADi
    (3, 1) vectors).  All values are in cm and vanish on the circle.

    Parameters
    ----------
    base : (3,)
        The section's base point.
    frame_x, frame_y, frame_z : (3,)
        Columns of the section's frame ``R_j``.
    kappa : float or CasADi expression
        Its signed curvature (1/cm), nonzero; ``|kappa| = 1/radius``.
    center, normal, u, v : (3,)
        The object circle: centre, unit normal, in-plane orthonormal basis.
    radius : float

    Returns
    -------
    dict
        ``center`` (three components of ``c_j - c``), ``tilt_u``, ``tilt_v``
        (``r y_j . u``, ``r y_j . v``: plane alignment), ``plane``
        (``(p - c) . n``), ``radius`` (``(|p - c|^2 - r^2) / 2r``), ``phi``
        (``r x_j . n``: the section's plane turned into the circle's),
        ``tilt`` (``r z_j . n``) and ``radial`` (``z_j . (p - c)``): the
        tangency mismatch; ``side`` (``sign(kappa) x_j . (p - c)``, must be
        >= 0, written ``r kappa x_j . (p - c)``: the centre lies on the
        correct side).
    """
    rel = [base[i] - center[i] for i in range(3)]
    inv = 1.0 / kappa
    return {
        "center": [base[i] - inv * frame_x[i] - center[i] for i in range(3)],
        "tilt_u": radius * _dot(frame_y, u),
        "tilt_v": radius * _dot(frame_y, v),
        "plane": _dot(rel, normal),
        "radius": (_dot(rel, rel) - radius * radius) / (2.0 * radius),
        "phi": radius * _dot(frame_x, normal),
        "tilt": radius * _dot(frame_z, normal),
        "radial": _dot(frame_z, rel),
        "side": radius * kappa * _dot(frame_x, rel),
    }


@dataclass(frozen=True)
class Check:
    """Independent numpy re-check of one configuration.

    Attributes
    ----------
    in_bounds : bool
        Inside the robot's ranges as written (1e-9 slack).
    residual : float
        Largest violation of the model's conditions in cm: the five circle
        conditions at the first on-circle section, the continuation of the
        other on-circle sections, and the ties of the special situation.
    tangency : float
        Tangency mismatch at the first on-circle section in rad.
    deviation : float
        Largest distance of the on-circle backbone from the object circle in
        cm (sampled at 32 points per section).
    accepted : bool
        In bounds, and the conditions hold: to 1e-6 cm for a well-determined
        model, or within ``ACCEPT_DEVIATION * delta`` of deviation for an
        over-determined one.
    """

    in_bounds: bool
    residual: float
    tangency: float
    deviation: float
    accepted: bool


EXACT_TOLERANCE = 1e-6  # cm: a well-determined model's conditions must hold to this


def check_configuration(
    config: np.ndarray, robot: Robot, model: GraspModel, circle: ObjectCircle, frames: Frames | None = None
) -> Check:
    """Re-evaluate a configuration with the numpy kinematics.

    Parameters
    ----------
    config : (n, 3) or (3n,) float
        Per section kappa (1/cm), s (cm), phi (rad); the paper's 9-vector for the OctArm.
    robot : Robot
    model : GraspModel or int
        The model, or its number (the last ``model`` sections on the circle).
    circle : ObjectCircle
    frames : Frames, optional
        :func:`kinematics.frames_from_config` of ``config``, when the caller has it.

    Returns
    -------
    Check
        Not accepted, its figures inf, for a configuration that is not finite; an InputError for
        one of another size than the arm's 3n numbers.
    """
    config = np.asarray(config, dtype=float)
    n = robot.n_sections
    if config.shape != (n, 3):
        if config.size != 3 * n:
            raise InputError(f"a configuration of this arm is {3 * n} numbers ({n} x 3), got shape {config.shape}")
        config = config.reshape(n, 3)  # the paper's 9-vector
    if not isinstance(model, GraspModel):
        if isinstance(model, bool) or not isinstance(model, numbers.Integral):
            raise InputError(f"model must be a GraspModel or a model number, not {model!r}")
        model = GraspModel(int(model), n)
    if not np.all(np.isfinite(config)):
        return Check(False, math.inf, math.inf, math.inf, False)
    frames = frames_from_config(config) if frames is None else frames
    j = model.first_on_circle
    kappa = config[j, 0]
    if kappa == 0:
        return Check(robot.contains(config), math.inf, math.inf, math.inf, False)
    u, v = circle.basis()
    R = frames.section_frames[j]
    cond = circle_conditions(
        frames.points[j], R[:, 0], R[:, 1], R[:, 2], kappa, circle.center, circle.normal, u, v, circle.radius
    )
    r = circle.radius
    junction = [abs(cond[k]) for k in ("plane", "radius", "phi")]
    junction.append(max(0.0, -cond["side"]))
    junction.append(abs(1.0 / abs(kappa) - r))
    tangency_cm = max(abs(cond["tilt"]), abs(cond["radial"]))
    ties = []
    for a, b in model.tied:
        ties.append(_circle_mismatch(circle_from_section(config, a, frames), circle_from_section(config, b, frames)))
    on_circle_points = backbone_points(config, per_section=32, frames=frames)[list(model.on_circle)].reshape(-1, 3)
    deviation = float(np.max(circle.distance(on_circle_points)))
    residual = float(max(junction + ties + [tangency_cm, deviation]))
    tangency = float(math.hypot(cond["tilt"], cond["radial"]) / r)
    in_bounds = robot.contains(config)
    if model.over_determined:
        accepted = in_bounds and deviation <= ACCEPT_DEVIATION * robot.delta and max(junction + ties) < 1e-4
    else:
        accepted = in_bounds and residual <= EXACT_TOLERANCE
    return Check(in_bounds, residual, tangency, deviation, accepted)


def _circle_mismatch(a: SectionCircle, b: SectionCircle) -> float:
    """How far two section circles are from being one, in cm: centre
    distance, radius difference, and plane tilt times the radius."""
    if not (np.isfinite(a.radius) and np.isfinite(b.radius)):
        return 0.0 if not (np.isfinite(a.radius) or np.isfinite(b.radius)) else math.inf
    tilt = float(np.linalg.norm(np.cross(a.normal, b.normal)))
    return float(max(np.linalg.norm(a.center - b.center), abs(a.radius - b.radius), tilt * a.radius))


# -- Which method handles which problem -------------------------------------------------------------------------
#
# A problem's *structure* says what closed-form machinery applies to it; the
# table below says which methods handle each structure and which pins they
# take there.  Every "can method X solve this?" question in the package is
# answered here, never by trying and catching an error.

#: Model 1, general situation, of a 3-section arm: the co-spherical reduction
#: and its (k1, phi1) family map.
COSPHERICAL = "cospherical"
#: Model 2 of a 3-section arm: the co-spherical construction through the base
#: line's tangent points (over-determined: least violation).
MODEL2 = "model2"
#: A well-determined model with two or more free sections before the circle
#: on another arm: the reduction behind a pinned prefix.
PREFIX = "prefix"
#: Anything else (over-determined models, ties): the NLP alone.
GENERAL = "general"

#: method -> structure -> which pins the method takes there: ``"any"``,
#: ``"k1-phi1"`` (section 1's curvature and phi only), ``"full-prefix"``
#: (exactly the model's :attr:`GraspModel.prefix_variables`), ``"none"``.
#: A structure missing from a method's row is not handled by it.
METHOD_SUPPORT: dict[str, dict[str, str]] = {
    "nlp": {COSPHERICAL: "any", MODEL2: "any", PREFIX: "any", GENERAL: "any"},
    "exact": {COSPHERICAL: "k1-phi1", MODEL2: "none", PREFIX: "full-prefix"},
    "sweep": {COSPHERICAL: "k1-phi1", MODEL2: "none"},
}

_PIN_POLICY_TEXT = {
    "k1-phi1": "pins on k1 and phi1 only",
    "full-prefix": "pins on exactly its full prefix (GraspModel.prefix_variables)",
    "none": "no pins",
}


def structure(robot: Robot, model: GraspModel) -> str:
    """The structure of (arm, model): one of :data:`COSPHERICAL`,
    :data:`MODEL2`, :data:`PREFIX`, :data:`GENERAL`."""
    if robot.n_sections == 3 and model.number == 1 and not model.special:
        return COSPHERICAL
    if robot.n_sections == 3 and model.number == 2:
        return MODEL2
    if not model.over_determined and not model.special and model.first_on_circle >= 2:
        return PREFIX
    return GENERAL


def _pins_allowed(policy: str, model: GraspModel, pins: set[int]) -> bool:
    if policy == "any":
        return True
    if policy == "k1-phi1":
        return pins <= {0, 2}
    if policy == "full-prefix":
        return pins == set(model.prefix_variables)
    return not pins


def supported_methods(
    robot: Robot, model: GraspModel, pins: set[int] | frozenset[int] = frozenset()
) -> tuple[str, ...]:
    """The methods that handle (arm, model) with these pinned flat indices,
    in :data:`METHOD_SUPPORT`'s order (``nlp`` always among them)."""
    kind = structure(robot, model)
    return tuple(
        method for method, row in METHOD_SUPPORT.items() if kind in row and _pins_allowed(row[kind], model, set(pins))
    )


def require_method(method: str, robot: Robot, model: GraspModel, pins: set[int] | frozenset[int] = frozenset()) -> None:
    """Raise :class:`UnsupportedMethod` unless ``method`` handles the problem.

    The message names what the method would need and the methods that do
    handle it.  ``method`` must be a known method name (a key of
    :data:`METHOD_SUPPORT`); unknown names are an input error, checked where
    options are read.
    """
    supported = supported_methods(robot, model, pins)
    if method in supported:
        return
    kind = structure(robot, model)
    policy = METHOD_SUPPORT[method].get(kind)
    where = f"{model.label} of a {robot.n_sections}-section arm"
    if policy is None:
        reason = f"method {method} does not handle {where}"
    else:
        reason = f"method {method} takes {_PIN_POLICY_TEXT[policy]} for {where}"
    raise UnsupportedMethod(f"{reason}; supported here: {', '.join(supported)}", method, supported)
