"""Whether a grasp holds its object: contact forces in newtons, exact friction cones, the arm's limits.

A wrap touches the object along a stretch of the arm, not at a few points.
The contact is sampled along the backbone (:data:`HOLD_SAMPLES` samples per
section, :func:`rodstatics.arm_samples`): wherever the tube's surface lies
within delta of the object's (the rule of :func:`collision.check_contact`),
the sample's nearest point on the object is a contact, with the object's
outward normal there, and carries a point force: the stretch's line force
summed.  Each force ``f = -n N + t`` (the arm on the object) lies in its
exact Coulomb cone, ``|t| <= mu N``, a second-order cone constraint.

- **required_squeeze_N** (:func:`least_squeeze`): the least total normal
  force ``sum N`` with which the contact forces balance the object's weight
  ``W g`` (force and torque about its centre of mass): a second-order cone
  program, linear in W, so it is solved for 1 N and scaled.  None when no
  squeeze holds the weight (the contacts' cones cannot balance it).
- **payload_N** (:func:`payload`): the largest weight the grasp holds within
  the cones and the arm's limits: the contact forces and the weight are the
  program's variables, the arm's internal wrench (:mod:`rodstatics`: linear
  in the contact forces' reactions and the arm's own weight) is held to
  every section's bending, twist, tension and compression limits.  The
  actuation is what supplies that internal wrench; the moment that bends the
  arm into its grasp shape against its own stiffness is not counted (the
  robot file gives no stiffness).  None when nothing limits it (no limits).
- **disturbance_N** (:func:`cone_epsilon`): the continuous-contact
  counterpart of epsilon, in newtons.  ``epsilon_cone`` is the Ferrari-Canny
  epsilon of the exact cones' L1 grasp wrench space (torques divided by the
  characteristic length L): the radius of the largest ball of wrenches
  (force, torque / L) the contacts resist with a total normal force of at
  most 1; ``disturbance_N = epsilon_cone * required_squeeze_N`` is the
  radius of the ball of wrenches (force N, torque N m / L m) resisted with
  the required squeeze.  By superposition, squeezing twice the required
  force holds the weight and any disturbance within that ball.

The safety factor is ``payload_N / weight_N`` and the grasp holds when it
reaches the caller's (:attr:`options.GraspOptions.safety`); a weightless
object (mass 0) is held by every penetration-free wrap.  The figures but the
safety factor do not depend on the object's mass, so a grasp's
:class:`Hold` is computed once, in the search, and judged for any weight.

Interface for a physics engine's check (:func:`contact_forces`): the contact
samples of one grasp, their normals and the least-squeeze forces in N.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Any

import numpy as np
import trimesh

from ..core.kinematics import Frames, frames_from_config
from ..core.robot import Robot
from ..objects.collision import ContactReport, ObjectModel, check_contact
from ..objects.mass import mass_centre
from .conewrench import cone_epsilon
from .contactset import (
    ContactSamples,
    ContactSet,
    first_possible_contact,
    grid_contacts,
    known_distances,
    statics_contacts,
)
from .payload import payload
from .rodstatics import BindingLimit, arm_grid, arm_samples, weight_interval
from .squeeze import Squeeze, least_squeeze, pyramids_excluded, refined_squeeze
from .wrenchspace import load_wrench, margin_lp

#: Samples a section of the contact's stretches before refinement (:func:`squeeze.refined_squeeze`):
#: from 16 to 32 (and to 64, 128) the required squeeze of the shipped objects' grasps
#: changes by under 1 % (tests/test_holding.py).
HOLD_SAMPLES = 16
#: Samples a section of the statics (:mod:`rodstatics`), the contacts among them: from 32 to
#: 64 the payload of those grasps changes by up to 3.4 %, from 64 to 128 by under 0.2 %.
STATICS_SAMPLES = 64
#: Safety factors equal to this many significant digits tie in the ranking (epsilon decides).
SAFETY_DIGITS = 3


@dataclass(frozen=True)
class Hold:
    """What a grasp can hold, whatever the object's mass, found in three steps.

    1. :func:`hold_bound` (in the search, for every grasp): the contact's stretches and
       samples, and an upper bound on the payload from the arm before the first contact
       (:func:`rodstatics.weight_interval`);
    2. :meth:`evaluated` (where the ranking needs it): the least squeeze and the payload
       on those samples;
    3. :meth:`refined` and :meth:`completed` (for the grasps reported): the least squeeze
       over the whole contact (:func:`squeeze.refined_squeeze`) and the exact cones'
       epsilon.

    Attributes
    ----------
    config : (n, 3) float
        The grasp's configuration.
    robot : Robot
        The arm (its limits, masses, width and delta).
    samples : ContactSamples
        The contact samples of step 1 (:meth:`contactset.ContactSet.initial`).
    stretches : (r, 2) float or None
        The contact's stretches (:func:`contactset.contact_stretches`), arc lengths, cm, once
        found (step 3).
    known : (arc lengths, distances) or None
        The penetration check's samples' distances (:func:`contactset.known_distances`),
        which seed step 3's search for the stretches.
    bound_N : float
        The payload is at most this, N (inf: no limit before the contacts).
    centre : (3,) float
        The object's centre of mass, cm.
    mu : float
        The friction coefficient.
    gravity : (3,) float
        The unit direction of gravity.
    length : float
        The torques' characteristic length, cm (:func:`wrenches.characteristic_length`).
    feasible : bool or None
        Some squeeze holds the weight along gravity (on the samples); None: not known yet
        (step 2 solves it).
    evaluated_ : bool
        Step 2 done.
    squeeze_per_N : float or None
        The least total normal force per newton of weight, dimensionless, once solved
        (:meth:`squeezed`; refined after step 3); None: not yet, or none holds it.
    payload_N : float or None
        The largest weight held within the cones and the arm's limits, N; None: unbounded
        (no limit given).
    binding : BindingLimit or None
        The limit that binds at the payload (None: none given).
    refined_ : bool
        Step 3's squeeze done.
    epsilon_cone : float or None
        :func:`conewrench.cone_epsilon` of the samples (step 3).
    pyramids : (m, 6) float or None
        The friction pyramids' primitive wrenches of the grasp's contacts
        (:attr:`quality.QualityParts.pyramids`): where no squeeze holds the weight in the exact
        cones, a positive load margin of these (:func:`wrenchspace.margin_lp`) still counts as
        holding it, as it did when step 1 took the margin (None: no pyramids, the cones decide).
    """

    config: np.ndarray
    robot: Robot
    samples: ContactSamples
    stretches: np.ndarray | None
    known: tuple[np.ndarray, np.ndarray] | None
    bound_N: float
    centre: np.ndarray
    mu: float
    gravity: np.ndarray
    length: float
    feasible: bool | None = None
    evaluated_: bool = False
    squeeze_per_N: float | None = None
    payload_N: float | None = None
    binding: BindingLimit | None = None
    refined_: bool = False
    epsilon_cone: float | None = None
    pyramids: np.ndarray | None = None

    def evaluated(self) -> Hold:
        """Step 2: whether a squeeze holds the weight, when not known, and the payload on the
        samples (no distance measured)."""
        if self.evaluated_:
            return self
        if self.feasible is None:
            squeeze = least_squeeze(self.samples, self.centre, self.mu, self.gravity)
            per_newton = squeeze.per_newton if squeeze.per_newton is not None else self._pyramids_squeeze(squeeze)
            if per_newton is None:
                return replace(self, feasible=False, evaluated_=True, payload_N=0.0, binding=BindingLimit("friction"))
            return replace(self, feasible=True, squeeze_per_N=per_newton).evaluated()
        squeeze = Squeeze(1.0 if self.feasible else None, np.zeros((0, 3)), np.full(6, np.nan))
        contacts = statics_contacts(self.config, self.robot, self.samples, STATICS_SAMPLES)
        load = payload(contacts, self.centre, self.mu, self.gravity, squeeze)
        return replace(self, evaluated_=True, payload_N=load.newtons, binding=load.binding)

    def _pyramids_squeeze(self, squeeze: Squeeze) -> float | None:
        """Where the cones' least squeeze found none: the friction pyramids' least squeeze per
        newton, ``1 / margin`` (their load margin is the weight held per newton of total normal
        force), None when their margin is 0: the squeeze's certificate proves it
        (:func:`squeeze.pyramids_excluded`), else the LP decides.  The pyramids lie inside the
        cones, so a positive margin means the cones' solver failed numerically, and their
        squeeze bounds the cones' from above."""
        if self.pyramids is None or pyramids_excluded(squeeze, self.pyramids, self.length, self.gravity):
            return None
        margin = margin_lp(self.pyramids, load_wrench(self.gravity, None))  # the load quality_parts gives it
        return 1.0 / margin if margin > 0 else None

    def squeezed(self) -> Hold:
        """The least squeeze on the samples solved (itself when it is, or none holds)."""
        if self.squeeze_per_N is not None or not self.feasible:
            return self
        return replace(self, squeeze_per_N=least_squeeze(self.samples, self.centre, self.mu, self.gravity).per_newton)

    def refined(self, model: ObjectModel, per_section: int = HOLD_SAMPLES) -> Hold:
        """Step 3: the least squeeze over the whole contact (:func:`squeeze.refined_squeeze`
        from ``per_section`` samples a section; the object's ``model`` measures the new ones)."""
        hold = self.evaluated().squeezed()
        if hold.refined_ or hold.squeeze_per_N is None:
            return replace(hold, refined_=True)
        contact = ContactSet(
            self.config, self.robot, model, per_section, STATICS_SAMPLES, self.known, stretches=self.stretches
        )
        squeeze = refined_squeeze(contact, self.centre, self.mu, self.gravity)[2]
        best = hold.squeeze_per_N if squeeze.per_newton is None else min(squeeze.per_newton, hold.squeeze_per_N)
        return replace(hold, refined_=True, squeeze_per_N=best, stretches=contact.stretches)

    def completed(self) -> Hold:
        """The exact cones' epsilon of the samples (itself when known)."""
        if self.epsilon_cone is not None:
            return self
        return replace(self, epsilon_cone=cone_epsilon(self.samples.points, self.samples.normals, self.centre,
                                                       self.mu, self.length))  # fmt: skip

    def safety_factor(self, weight_N: float) -> float | None:
        """``payload_N / weight_N`` (step 2); None for a weightless object; inf when unbounded."""
        if weight_N == 0:
            return None
        self._check()
        return verdict(self.payload_N, bool(self.feasible), weight_N, 1.0)[0]

    def holds(self, weight_N: float, safety: float) -> bool:
        """A weightless object is held; another when the safety factor reaches ``safety``."""
        if weight_N != 0:
            self._check()
        return verdict(self.payload_N, bool(self.feasible), weight_N, safety)[1]

    def rank(self, weight_N: float, safety: float) -> tuple:
        """Its part of the ranking's key (smaller first): holding grasps first, then the safety
        factor to :data:`SAFETY_DIGITS` significant digits, descending (weightless: a tie)."""
        return _rank(self.safety_factor(weight_N), self.holds(weight_N, safety))

    def bound_rank(self, weight_N: float, safety: float) -> tuple:
        """:meth:`rank` of the payload's upper bound (step 1): never after the grasp's rank."""
        if self.evaluated_ or weight_N == 0:
            return self.rank(weight_N, safety)
        factor = self.bound_N / weight_N
        return _rank(factor, factor >= safety)

    def to_dict(self, weight_N: float, safety: float) -> dict[str, Any]:
        """The quality fields of a grasp holding ``weight_N`` (N) with the safety factor
        ``safety``: ``required_squeeze_N`` (0 weightless, None when no squeeze holds),
        ``disturbance_N`` (``epsilon_cone`` times it), ``epsilon_cone``, ``payload_N``,
        ``safety_factor`` (None weightless or unbounded), ``holds``, ``binding_limit``."""
        self._check()
        if self.feasible and self.squeeze_per_N is None:
            raise ValueError("the hold's squeeze is not solved yet (Hold.squeezed)")
        squeeze = None if self.squeeze_per_N is None else self.squeeze_per_N * weight_N
        factor = self.safety_factor(weight_N)
        epsilon = self.epsilon_cone
        return {
            "required_squeeze_N": squeeze,
            "disturbance_N": None if squeeze is None or epsilon is None else epsilon * squeeze,
            "epsilon_cone": epsilon,
            "payload_N": self.payload_N,
            "safety_factor": None if factor is None or math.isinf(factor) else factor,
            "holds": self.holds(weight_N, safety),
            "binding_limit": None if self.binding is None else self.binding.to_dict(),
        }

    def _check(self) -> None:
        if not self.evaluated_:
            raise ValueError("the hold is not evaluated yet (Hold.evaluated)")


def verdict(payload_N: float | None, squeezable: bool, weight_N: float, safety: float) -> tuple[float | None, bool]:
    """The safety factor and whether the grasp holds: a weightless object (``weight_N`` 0) is
    held (factor None); another when some squeeze holds its weight (``squeezable``) and the
    payload (N; None: unbounded, factor inf) reaches ``safety`` times the weight."""
    if weight_N == 0:
        return None, True
    factor = math.inf if payload_N is None else payload_N / weight_N
    return factor, bool(squeezable and factor >= safety)


def evaluate_hold(hold: Hold) -> Hold:
    """:meth:`Hold.evaluated` (a function, for a process pool's map)."""
    return hold.evaluated()


def _rank(factor: float | None, holds: bool) -> tuple:
    rounded = 0.0 if factor is None else factor if math.isinf(factor) else float(f"{factor:.{SAFETY_DIGITS}g}")
    return (not holds, -rounded)


def hold_bound(
    config: np.ndarray, robot: Robot, model: ObjectModel, centre: np.ndarray, mu: float, gravity: np.ndarray,
    length: float = 1.0, report: ContactReport | None = None, pyramids: np.ndarray | None = None,
    frames: Frames | None = None,
) -> Hold:  # fmt: skip
    """Step 1 of :class:`Hold`: its contact samples, whether a squeeze is known to hold the
    weight, and the payload's bound from the arm before the first possible contact.

    The samples are the penetration check's (:func:`collision.check_contact`: the backbone
    samples of :data:`collision.SAMPLES_PER_SECTION` a section within the band, their
    nearest points and normals); the first possible contact is where the Lipschitz bound
    first fails to prove its samples clear of the band
    (:func:`contactset.first_possible_contact`), and before it the arm and the object are
    one body (:func:`rodstatics.weight_interval`).  ``report``: that check's report, when
    the caller has it (complete: then nothing is measured here), else it is made here.
    ``pyramids``: the friction pyramids' primitive wrenches of those contacts
    (:attr:`Hold.pyramids`: a positive load margin of theirs proves a squeeze holds the
    weight, as they lie inside the cones); step 2 solves the least squeeze first and the
    pyramids' LP only where the squeeze's certificate does not settle it.  ``frames``:
    :func:`kinematics.frames_from_config` of ``config``, when the caller has it."""
    gravity = np.asarray(gravity, dtype=float)
    config = np.asarray(config, dtype=float)
    centre = np.asarray(centre, dtype=float)
    known = None if report is None else known_distances(config, report.distance)
    if known is None:
        report = check_contact(model, config, robot.width, robot.delta, len(config) - 1)
        known = known_distances(config, report.distance)
    assert report is not None and report.distance is not None and known is not None
    frames = frames_from_config(config) if frames is None else frames
    samples = grid_contacts(config, robot, report.distance, report.contact_points, report.contact_normals, frames)
    hold = Hold(config, robot, samples, None, known, 0.0, centre, float(mu), gravity, float(length), pyramids=pyramids)
    first = first_possible_contact(known, robot.width / 2 + robot.delta)
    arm = arm_samples(config, robot, arm_grid(config, STATICS_SAMPLES), frames)
    before = int(np.searchsorted(arm.sigma, first, side="right")) if first is not None else arm.count
    lo, hi = weight_interval(arm, before, centre, gravity)  # the arm and the object one body up to there
    return replace(hold, bound_N=hi if lo <= hi else 0.0)


def analyse(
    config: np.ndarray, robot: Robot, model: ObjectModel, centre: np.ndarray, mu: float, gravity: np.ndarray,
    length: float = 1.0, per_section: int = HOLD_SAMPLES,
) -> Hold:  # fmt: skip
    """Every step of :class:`Hold` for one configuration (the squeeze refined from
    ``per_section`` samples a section)."""
    hold = hold_bound(config, robot, model, centre, mu, gravity, length)
    return hold.refined(model, per_section).completed()


@dataclass(frozen=True)
class ContactForces:
    """The contact of one grasp in newtons: what a physics engine's check needs.

    Attributes
    ----------
    points : (k, 3) float
        Contact samples on the object's surface, cm, base frame, in order along the arm.
    normals : (k, 3) float
        The object's outward unit normals there.
    forces : (k, 3) float
        The least-squeeze contact forces (the arm on the object) that hold the weight, N
        (zeros when none does).
    backbone : (k, 3) float
        The backbone points in contact, cm.
    arc_cm : (k,) float
        Their arc lengths from the arm's base, cm.
    section : (k,) int
        Their sections, 0-based.
    required_squeeze_N : float or None
        ``sum`` of the forces' normal components, N (None: no squeeze holds the weight).
    payload_N : float or None
        The largest weight the grasp holds within the cones and the arm's limits, N
        (None: unbounded).
    binding_limit : BindingLimit or None
        The limit that binds at the payload.
    """

    points: np.ndarray
    normals: np.ndarray
    forces: np.ndarray
    backbone: np.ndarray
    arc_cm: np.ndarray
    section: np.ndarray
    required_squeeze_N: float | None
    payload_N: float | None
    binding_limit: BindingLimit | None


def contact_forces(
    config: np.ndarray, robot: Robot, obj: ObjectModel | trimesh.Trimesh, mu: float, gravity: Any, weight_N: float,
    centre: Any = None, per_section: int = HOLD_SAMPLES,
) -> ContactForces:  # fmt: skip
    """The contact samples of one grasp, their normals and the least-squeeze forces that hold
    ``weight_N`` (N) along ``gravity``, with the required squeeze and the payload.

    Parameters
    ----------
    config : (n, 3) float
        The grasp's configuration.
    robot : Robot
        Its width, delta, limits and masses per length.
    obj : ObjectModel or trimesh.Trimesh
        The object, cm, base frame.
    mu : float
        Coulomb friction coefficient.
    gravity : (3,) float
        Direction of gravity, base frame (normalised here).
    weight_N : float
        The object's weight, N (>= 0).
    centre : (3,) float, optional
        Its centre of mass, cm; default :func:`objects.mass.mass_centre` of the mesh.
    per_section : int
        Samples a section (:data:`HOLD_SAMPLES`).
    """
    model = obj if isinstance(obj, ObjectModel) else ObjectModel(obj)
    centre = mass_centre(model.mesh) if centre is None else np.asarray(centre, dtype=float).reshape(3)
    direction = np.asarray(gravity, dtype=float).reshape(3)
    direction = direction / np.linalg.norm(direction)
    weight = float(weight_N)
    if not (math.isfinite(weight) and weight >= 0):
        raise ValueError(f"weight_N must be a finite number >= 0, got {weight_N}")
    config = np.asarray(config, dtype=float)
    hold = hold_bound(config, robot, model, centre, float(mu), direction).evaluated()
    coarse = least_squeeze(hold.samples, centre, float(mu), direction)
    contact = ContactSet(config, robot, model, per_section, STATICS_SAMPLES, hold.known)
    carrying, fine = refined_squeeze(contact, centre, float(mu), direction)[1:]
    # the least of the two, as Hold.refined takes it
    if fine.per_newton is None or (coarse.per_newton is not None and coarse.per_newton < fine.per_newton):
        carrying, fine = hold.samples, coarse
    samples = ContactSamples.joined([hold.samples, carrying])
    contacts = contact.arm_contacts(samples)
    forces = np.zeros((contacts.count, 3))
    if fine.per_newton is not None:
        forces[np.searchsorted(samples.sigma, carrying.sigma)] = fine.forces * weight
    per_newton = fine.per_newton
    arm = contacts.arm
    return ContactForces(
        contacts.points,
        contacts.normals,
        forces,
        arm.points[contacts.at],
        arm.sigma[contacts.at],
        arm.section[contacts.at],
        None if per_newton is None else per_newton * weight,
        hold.payload_N,
        hold.binding,
    )
