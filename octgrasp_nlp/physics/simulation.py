"""Does the object stay? The grasp simulated in PyElastica: a Cosserat rod squeezing a rigid cylinder.

The arm is a Cosserat rod clamped at its base, at rest in the grasp's shape (its rest curvature is the
curvature of the configuration's frames, :mod:`rod`); the actuation makes the rest curvature of the
sections on the object tighter, by a given fraction (``tighten``) or by as much as gives a target
total normal force (``squeeze_N``, reached by adjusting the fraction while the object settles). The
object is a rigid cylinder (:mod:`cylinder`) with PyElastica's rod-cylinder contact and Coulomb
friction, its rotation locked, its weight applied after the squeeze has settled. The object *stays*
when it moves less than ``slip_limit_cm`` relative to the arm's elements that touched it, over
``seconds`` of simulated time with the weight on.

What PyElastica cannot model, and what is done instead:

- *Rotation of the object.* Its rod-cylinder contact leaves ``omega x r`` out of the slip velocity, so
  a spinning object would see wrong friction: the object's rotation is locked and the check is of its
  translation. (A tilt is also what the arm's width resists, which a centre-line contact cannot
  represent.)
- *Static friction.* Friction is regularised (:mod:`settings`): a held object creeps slowly; the result
  carries the bound on that creep.
- *Flat ends.* The cylinder is a capsule (rounded ends beyond its length); only the arm's contact on
  its side is meant.
- *Meshes.* Contact is with a cylinder only; other objects are approximated by one (:mod:`cylinder`).

PyElastica is imported in :func:`require_elastica` only; without it, the error names the extra to
install. SI units inside (m, kg, N, s).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Any, Sequence

import numpy as np

from ..core.errors import InputError
from .cylinder import ObjectCylinder
from .rod import M_PER_CM, RodShape, rod_shape
from .settings import (
    GRAVITY_M_S2,
    SimulationSettings,
    creep_speed_m_s,
    friction_damping,
    node_mass_kg,
    object_inertia_kg,
    rod_density_kg_m3,
)

INSTALL_HINT = "pip install 'pyelastica>=1.0' (the [physics] extra: pip install -e '.[physics]' in a checkout)"

#: a section squeezes when this fraction of its elements lies on the cylinder (within ON_SURFACE_CM)
WRAPPED_FRACTION = 0.8
#: how far from the cylinder's surface an element still counts as on it (or touching it), cm
ON_SURFACE_CM = 0.6
#: the averaging window of the recorded forces and slip, s (friction chatters from step to step)
WINDOW_S = 0.05
#: the largest relative change of the actuation per window while it holds the squeeze
HELD_STEP = 0.05
#: the run stops once the object has slipped this many times the limit (it has dropped)
DROPPED_FACTOR = 5.0


def require_elastica() -> Any:
    """The ``elastica`` module (PyElastica), or an InputError naming the extra that installs it."""
    try:
        import elastica  # deferred: PyElastica and numba only for a simulation
    except ImportError as exc:
        raise InputError(f"the physics check needs PyElastica ({exc}): {INSTALL_HINT}") from None
    return elastica


@dataclass
class HoldSimulation:
    """What the simulation of a grasp says.

    Attributes
    ----------
    stays : bool
        The object moved less than ``slip_limit_cm`` relative to the arm while its weight was on.
    slip_cm : float
        The largest such movement, cm.
    squeeze_N : float
        Mean total normal contact force once the weight is fully on (after the load's ramp), N:
        the simulated squeeze.
    settled_squeeze_N : float
        The same before the weight, N.
    support_N : float
        Mean contact force on the object against gravity with the weight on, N (friction, for
        gravity along the cylinder's axis); ``weight_N`` when it is held.
    weight_N, mass_kg, friction : float
        The object's weight (m g), mass, and the friction coefficient mu.
    tighten : float
        The actuation: the sections' rest curvature over their grasp curvature, less 1.
    sections : tuple of int
        The sections that squeeze (0-based).
    seconds : float
        Simulated time with the weight on, s (short of the asked time when it dropped).
    touching : int
        Elements touching the object when the weight came on.
    creep_bound_cm : float
        How far friction's regularisation lets a held object creep in ``seconds`` past an arm at
        rest under the run's last contact forces, cm (:func:`settings.creep_speed_m_s`; where
        those cannot hold the weight, the even share of the elements that touched).
    slip_limit_cm : float
        The limit ``stays`` is judged by, cm.
    notes : list of str
        The model's assumptions and approximations for this run.
    history : dict of str to list of float
        Per averaging window: ``t_s``, ``slip_cm``, ``squeeze_N``, ``support_N``.
    wall_seconds : float
    """

    stays: bool
    slip_cm: float
    squeeze_N: float
    settled_squeeze_N: float
    support_N: float
    weight_N: float
    mass_kg: float
    friction: float
    tighten: float
    sections: tuple[int, ...]
    seconds: float
    touching: int
    creep_bound_cm: float
    slip_limit_cm: float = 1.0
    notes: list[str] = field(default_factory=list)
    history: dict[str, list[float]] = field(default_factory=dict)
    wall_seconds: float = 0.0

    def to_dict(self, timing: bool = True) -> dict[str, Any]:
        out = {
            "stays": self.stays,
            "slip_cm": self.slip_cm,
            "squeeze_N": self.squeeze_N,
            "settled_squeeze_N": self.settled_squeeze_N,
            "support_N": self.support_N,
            "weight_N": self.weight_N,
            "mass_kg": self.mass_kg,
            "friction": self.friction,
            "tighten": self.tighten,
            "sections": [i + 1 for i in self.sections],  # 1-based, as the docs name sections
            "seconds": self.seconds,
            "touching": self.touching,
            "creep_bound_cm": self.creep_bound_cm,
            "slip_limit_cm": self.slip_limit_cm,
            "notes": list(self.notes),
        }
        if timing:
            out["wall_seconds"] = round(self.wall_seconds, 3)
        return out


def wrapped_sections(shape: RodShape, cylinder: ObjectCylinder, rod_radius_cm: float) -> tuple[int, ...]:
    """The sections that lie on the cylinder: at least :data:`WRAPPED_FRACTION` of their elements'
    midpoints within :data:`ON_SURFACE_CM` of the surface the rod's axis touches it on."""
    distance, height = cylinder.radial(shape.midpoints_m() / M_PER_CM)
    on = (np.abs(distance - cylinder.radius - rod_radius_cm) <= ON_SURFACE_CM) & (np.abs(height) <= cylinder.length / 2)
    count = int(shape.section.max()) + 1
    return tuple(i for i in range(count) if np.mean(on[shape.section == i]) >= WRAPPED_FRACTION)


def contact_overlaps_m(
    nodes_m: np.ndarray, centre_m: np.ndarray, axis: np.ndarray, reach_m: float, half_length_m: float
) -> np.ndarray:
    """How far each element of a rod presses into a cylinder, as PyElastica's rod-cylinder contact
    measures it: the element's segment starts at its midpoint and runs one element length along it
    (so the tip's reaches half an element beyond the rod's end, and carries its contact there), and
    the overlap is ``reach_m`` less its least distance from the cylinder's axis.

    Parameters
    ----------
    nodes_m : (n + 1, 3) float
        The rod's nodes, m.
    centre_m, axis : (3,) float
        The cylinder's centre (m) and unit axis.
    reach_m : float
        The rod's radius plus the cylinder's, m.
    half_length_m : float
        Half the cylinder's length, m: an element whose nearest point lies beyond it counts 0 (its
        contact would be with PyElastica's rounded end, not the side).

    Returns
    -------
    (n,) float
        m, 0 where an element does not touch.
    """
    edges = np.diff(nodes_m, axis=0)
    start = 0.5 * (nodes_m[1:] + nodes_m[:-1]) - centre_m
    across_start = start - np.outer(start @ axis, axis)  # the components across the axis
    across_edge = edges - np.outer(edges @ axis, axis)
    share = -np.sum(across_start * across_edge, axis=1) / np.maximum(np.sum(across_edge**2, axis=1), 1e-30)
    nearest = start + np.clip(share, 0.0, 1.0)[:, None] * edges
    height = nearest @ axis
    distance = np.linalg.norm(nearest - np.outer(height, axis), axis=1)
    return np.where(np.abs(height) <= half_length_m, np.maximum(reach_m - distance, 0.0), 0.0)


def _check_load(mass_kg: float, friction: float, gravity: Sequence[float]) -> np.ndarray:
    """The unit gravity direction, after checking the mass and mu."""
    if not (math.isfinite(mass_kg) and mass_kg >= 0):
        raise InputError(f"mass must be a non-negative number of kg, got {mass_kg}")
    if not (math.isfinite(friction) and friction >= 0):
        raise InputError(f"friction coefficient must be a non-negative number, got {friction}")
    down = np.asarray(gravity, dtype=float).reshape(-1)
    if down.shape != (3,) or not np.all(np.isfinite(down)) or not np.linalg.norm(down) > 1e-12:
        raise InputError(f"gravity must be a finite non-zero 3-vector, got {list(np.ravel(gravity))}")
    return down / np.linalg.norm(down)


def check_actuation(squeeze_N: float | None, tighten: float | None, one: bool = True) -> None:
    """An InputError unless the actuation is usable: exactly one of the two (``one``; else at most
    one), a positive squeeze (N) or a fraction in [0, 10]."""
    if (squeeze_N is None) == (tighten is None) and (one or squeeze_N is not None):
        raise InputError("give the actuation as one of squeeze_N (a target total normal force) or tighten")
    if squeeze_N is not None and not (math.isfinite(squeeze_N) and squeeze_N > 0):
        raise InputError(f"squeeze must be a positive number of N, got {squeeze_N}")
    if tighten is not None and not (math.isfinite(tighten) and 0 <= tighten <= 10):
        raise InputError(f"tighten must be a fraction in [0, 10], got {tighten}")


def simulate_hold(
    config: np.ndarray,
    cylinder: ObjectCylinder,
    mass_kg: float,
    friction: float,
    gravity: Sequence[float] = (0.0, 0.0, -1.0),
    *,
    squeeze_N: float | None = None,
    tighten: float | None = None,
    rod_radius_cm: float = 2.5,
    sections: Sequence[int] | None = None,
    settings: SimulationSettings | None = None,
) -> HoldSimulation:
    """Simulate a grasp holding a cylinder under gravity.

    Parameters
    ----------
    config : (n, 3) float
        The grasp, rows ``(kappa [1/cm], s [cm], phi [rad])``.
    cylinder : ObjectCylinder
        The object (cm).
    mass_kg : float
        Its mass; its weight ``m g`` acts along ``gravity``.
    friction : float
        Coulomb coefficient mu between arm and object.
    gravity : (3,) float
        Direction of the weight, base frame (normalised).
    squeeze_N, tighten : float
        The actuation, exactly one: a target total normal force before the weight, N; or how much
        tighter than the grasp's the rest curvature of the squeezing sections is (0.1: 10 %).
    rod_radius_cm : float
        The arm's radius in the contact, cm: ``w/2 - delta``, so that the grasp's shape touches its
        circle's object without overlap and the squeeze comes from the actuation.
    sections : sequence of int, optional
        The sections that squeeze (0-based); by default those on the cylinder (:func:`wrapped_sections`).
    settings : SimulationSettings, optional

    Returns
    -------
    HoldSimulation
    """
    settings = SimulationSettings() if settings is None else settings
    down = _check_load(float(mass_kg), float(friction), gravity)
    check_actuation(squeeze_N, tighten)
    if not (math.isfinite(rod_radius_cm) and rod_radius_cm > 0):
        raise InputError(f"rod radius must be a positive number of cm, got {rod_radius_cm}")
    shape = rod_shape(config, settings.element_cm)
    squeezing = wrapped_sections(shape, cylinder, rod_radius_cm) if sections is None else tuple(sections)
    if not squeezing or not all(0 <= i <= int(shape.section.max()) for i in squeezing):
        raise InputError(
            "no section of the configuration lies on the cylinder, so none can squeeze it"
            if not squeezing
            else f"sections {list(squeezing)} are not sections of the configuration"
        )
    started = time.perf_counter()
    elastica = require_elastica()
    run = _Run(elastica, shape, cylinder, float(mass_kg), float(friction), down, rod_radius_cm, squeezing, settings)
    result = run.hold(run.settle(squeeze_N, tighten), squeeze_N)
    result.wall_seconds = time.perf_counter() - started
    return result


class _Recorder:
    """Sums of the contact's forces over the steps of a window: PyElastica's friction flips sign from
    one step to the next where it sticks, so only averages over many steps mean anything."""

    def __init__(self) -> None:
        self.take()

    def add(self, normal_N: float, force_N: np.ndarray) -> None:
        self.normal_N += normal_N
        self.force_N += force_N
        self.steps += 1

    def take(self) -> tuple[float, np.ndarray]:
        """The means since the last take (total normal force N, force on the object (3,) N); reset."""
        steps = max(getattr(self, "steps", 0), 1)
        means = (getattr(self, "normal_N", 0.0) / steps, getattr(self, "force_N", np.zeros(3)) / steps)
        self.normal_N, self.force_N, self.steps = 0.0, np.zeros(3), 0
        return means


def _recording_contact(elastica: Any) -> type:
    """PyElastica's rod-cylinder contact, recording per step what it applied: the total normal force
    (the rod's contact forces along the outward radial direction at its nodes; friction is tangential)
    and the total force on the object."""

    class RecordingContact(elastica.RodCylinderContact):
        def __init__(self, recorder: _Recorder, **kwargs: Any) -> None:
            super().__init__(**kwargs)
            self.recorder = recorder

        def apply_contact(self, system_one: Any, system_two: Any, time: float = 0.0) -> None:
            on_rod = system_one.external_forces.copy()
            on_object = system_two.external_forces[:, 0].copy()
            super().apply_contact(system_one, system_two, time)
            on_rod = system_one.external_forces - on_rod
            rel = system_one.position_collection - system_two.position_collection
            axis = system_two.director_collection[2, :, 0]
            perp = rel - np.outer(axis, axis @ rel)
            radial = perp / np.maximum(np.linalg.norm(perp, axis=0), 1e-12)
            self.recorder.add(float(np.sum(on_rod * radial)), system_two.external_forces[:, 0] - on_object)

    return RecordingContact


def _weight_forcing(elastica: Any) -> type:
    """The object's weight, growing linearly from ``start_s`` over ``ramp_s``."""

    class Weight(elastica.NoForces):
        def __init__(self, force_N: np.ndarray, start_s: float, ramp_s: float) -> None:
            super().__init__()
            self.force_N, self.start_s, self.ramp_s = force_N, start_s, ramp_s

        def apply_forces(self, system: Any, time: float = 0.0) -> None:
            if time < self.start_s:
                return
            share = 1.0 if self.ramp_s <= 0 else min(1.0, (time - self.start_s) / self.ramp_s)
            system.external_forces[:, 0] += share * self.force_N

    return Weight


class _Run:
    """One simulation: the PyElastica system, its clock and the actuation."""

    def __init__(
        self,
        elastica: Any,
        shape: RodShape,
        cylinder: ObjectCylinder,
        mass_kg: float,
        friction: float,
        down: np.ndarray,
        rod_radius_cm: float,
        sections: tuple[int, ...],
        settings: SimulationSettings,
    ) -> None:
        self.ea, self.shape, self.cylinder, self.settings = elastica, shape, cylinder, settings
        self.mass_kg, self.friction, self.down, self.sections = mass_kg, friction, down, sections
        self.radius_m = rod_radius_cm * M_PER_CM
        node_kg = node_mass_kg(settings, self.radius_m)
        self.wrapped = np.isin(shape.section, sections)
        self.inertia_kg = object_inertia_kg(mass_kg, int(self.wrapped.sum()), node_kg)
        self.damping = friction_damping(settings, node_kg)
        self.recorder = _Recorder()
        self._build()
        self.base_kappa = np.array(self.rod.rest_kappa)
        self.squeezing = self.wrapped[1:] & self.wrapped[:-1]  # voronoi points inside squeezing sections
        self.stepper = elastica.PositionVerlet()
        self.time = 0.0

    def _body_radius_m(self) -> float:
        """The cylinder's radius in the simulation, m: the object's, less the sagitta ``l^2 / 8 R`` of
        the rod's straight elements on it, so that the discretised grasp shape starts touching without
        overlap (0.3 mm for 2 cm elements on a 14.5 cm circle)."""
        nodes = self.shape.positions_m
        length = float(np.mean(np.linalg.norm(np.diff(nodes, axis=0), axis=1)[self.wrapped]))
        circle = self.cylinder.radius * M_PER_CM + self.radius_m
        return self.cylinder.radius * M_PER_CM - length**2 / (8 * circle)

    def _build(self) -> None:
        ea, s, shape = self.ea, self.settings, self.shape

        class System(ea.BaseSystemCollection, ea.Constraints, ea.Forcing, ea.Damping, ea.Contact):
            pass

        system = System()
        nodes = shape.positions_m
        rod = ea.CosseratRod.straight_rod(
            shape.n_elements,
            nodes[0],
            shape.directors[0, 2],
            shape.directors[0, 0],
            shape.length_m,
            self.radius_m,
            rod_density_kg_m3(s, self.radius_m),
            youngs_modulus=s.bending_stiffness_Nm2 / (math.pi * self.radius_m**4 / 4),
            position=np.ascontiguousarray(nodes.T),
            directors=np.ascontiguousarray(np.transpose(shape.directors, (1, 2, 0))),
        )
        rod.rest_kappa[:] = rod.kappa  # at rest in the grasp's shape
        axis, length = self.cylinder.axis, self.cylinder.length * M_PER_CM
        radius = self._body_radius_m()
        side = np.cross(axis, np.eye(3)[int(np.argmin(np.abs(axis)))])
        body = ea.Cylinder(
            self.cylinder.center * M_PER_CM - axis * length / 2,
            axis,
            side / np.linalg.norm(side),
            length,
            radius,
            self.inertia_kg / (math.pi * radius**2 * length),
        )
        system.append(rod)
        system.append(body)
        system.constrain(rod).using(ea.OneEndFixedBC, constrained_position_idx=(0,), constrained_director_idx=(0,))
        system.constrain(body).using(
            ea.GeneralConstraint,
            constrained_position_idx=(0,),
            constrained_director_idx=(0,),
            translational_constraint_selector=np.array([False, False, False]),
            rotational_constraint_selector=np.array([True, True, True]),
        )
        weight = GRAVITY_M_S2 * self.mass_kg * self.down
        system.add_forcing_to(body).using(_weight_forcing(ea), force_N=weight, start_s=s.settle_s, ramp_s=s.ramp_s)
        system.detect_contact_between(rod, body).using(
            _recording_contact(ea),
            recorder=self.recorder,
            k=s.contact_stiffness_N_m,
            nu=s.contact_damping_Ns_m,
            velocity_damping_coefficient=self.damping,
            friction_coefficient=self.friction,
        )
        system.dampen(rod).using(
            ea.AnalyticalLinearDamper, uniform_damping_constant=s.rod_damping_per_s, time_step=s.time_step_s
        )
        system.finalize()
        self.system, self.rod, self.body, self.body_radius_m = system, rod, body, radius

    def _actuate(self, fraction: float) -> None:
        """Rest curvature of the squeezing sections ``(1 + fraction)`` times the grasp's."""
        mask = self.squeezing
        self.rod.rest_kappa[:, mask] = self.base_kappa[:, mask] * (1.0 + fraction)

    def _advance(self, until_s: float, fraction_from: float, fraction_to: float) -> None:
        """Step to ``until_s``, the actuation moving linearly between the two fractions (a step
        change would kick the arm)."""
        dt = self.settings.time_step_s
        start, steps = self.time, max(1, int(round((until_s - self.time) / dt)))
        for k in range(steps):
            if fraction_to != fraction_from or k == 0:
                self._actuate(fraction_from + (fraction_to - fraction_from) * (k + 1) / steps)
            self.time = float(self.stepper.step(self.system, self.time, dt))
            if k % 200 == 0 and not np.all(np.isfinite(self.rod.position_collection)):
                raise InputError(
                    f"the simulation diverged at t = {self.time:.3f} s: lower time_step_s (now {dt:g} s) "
                    "or the contact stiffness"
                )
        self.time = start + steps * dt

    def _overlaps_m(self) -> np.ndarray:
        """(n,) float: how far each element presses into the object now, m (:func:`contact_overlaps_m`)."""
        return contact_overlaps_m(
            self.rod.position_collection.T, self.body.position_collection[:, 0], self.body.director_collection[2, :, 0],
            self.body_radius_m + self.radius_m, self.cylinder.length * M_PER_CM / 2,
        )  # fmt: skip

    def _slip_step_m(self, before: tuple[np.ndarray, np.ndarray, np.ndarray]) -> np.ndarray:
        """The object's movement relative to the arm where it touches, since ``before`` (the
        nodes, the object's centre and the elements' overlaps then), m: the object's displacement
        less the displacement of the touching elements' contact segments (each centred on the
        element's far node, :meth:`_overlaps_m`), weighted by how hard each presses (the contact
        force is ``k`` times the overlap)."""
        nodes, centre, weights = before
        moved = self.rod.position_collection.T[1:] - nodes[1:]
        arm = weights @ moved / weights.sum() if weights.sum() > 0 else np.zeros(3)
        return self.body.position_collection[:, 0] - centre - arm

    def _snapshot(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        return (self.rod.position_collection.T.copy(), self.body.position_collection[:, 0].copy(), self._overlaps_m())

    def settle(self, squeeze_N: float | None, tighten: float | None) -> tuple[float, float]:
        """Squeeze without the weight for ``settle_s``. With a target squeeze, the fraction is
        corrected every third window by the ratio of the target to the last window's squeeze (the
        squeeze grows about linearly with the fraction): one window to move, two to settle.
        Returns the last window's squeeze (N) and the fraction."""
        s = self.settings
        windows = max(3, int(round(s.settle_s / WINDOW_S)))
        ramp = max(1, windows // 8)  # the actuation comes on smoothly over the first windows
        fraction = 0.01 if tighten is None else tighten  # a first guess, then corrected
        current, normal, corrections = 0.0, 0.0, 0
        for w in range(windows):
            goal = fraction * min(w + 1, ramp) / ramp
            self._advance(s.settle_s * (w + 1) / windows, current, goal)
            current = goal
            normal, _ = self.recorder.take()
            if squeeze_N is not None and w + 1 >= ramp + 2 and (w + 1 - ramp) % 3 == 2 and w < windows - 3:
                bound = 4.0 if corrections == 0 else 2.0  # the first guess may be far off
                ratio = squeeze_N / normal if normal > 0 else bound
                fraction = min(10.0, fraction * min(bound, max(1 / bound, ratio)))
                corrections += 1
        return normal, current

    def hold(self, settled: tuple[float, float], target_N: float | None) -> HoldSimulation:
        """The weight on for ``seconds`` (it stops early once the object has dropped). The slip is
        summed window by window (:meth:`_slip_step_m`), so that it follows the object past the
        elements it slides over."""
        s = self.settings
        settled_N, fraction = settled
        touching = int(np.count_nonzero(self._overlaps_m()))
        start, slip = self.time, np.zeros(3)
        history: dict[str, list[float]] = {"t_s": [], "slip_cm": [], "squeeze_N": [], "support_N": []}
        windows = max(1, int(round(s.seconds / WINDOW_S)))
        normal = settled_N
        for w in range(windows):
            before = self._snapshot()
            goal = self._held_fraction(fraction, normal, target_N)
            self._advance(start + s.seconds * (w + 1) / windows, fraction, goal)
            fraction = goal
            normal, force = self.recorder.take()
            slip = slip + self._slip_step_m(before)
            values = (self.time - start, float(np.linalg.norm(slip)) / M_PER_CM, normal, float(-force @ self.down))
            for key, value in zip(history, values):
                history[key].append(value)
            if history["slip_cm"][-1] > DROPPED_FACTOR * s.slip_limit_cm:
                break
        forces = s.contact_stiffness_N_m * self._overlaps_m()
        return self._result(settled_N, fraction, touching, history, target_N, forces)

    def _held_fraction(self, fraction: float, normal_N: float, target_N: float | None) -> float:
        """The actuation for the next window: unchanged, or with :attr:`SimulationSettings.hold_squeeze`
        and a target, moved half way to the fraction that the last window's squeeze says gives the
        target (the squeeze grows about linearly with it), by at most :data:`HELD_STEP` a window (the arm
        answers within a few windows; a larger step would overshoot)."""
        if not (self.settings.hold_squeeze and target_N is not None and normal_N > 0):
            return fraction
        change = 0.5 * (target_N / normal_N - 1.0)
        return min(10.0, fraction * (1.0 + min(HELD_STEP, max(-HELD_STEP, change))))

    def _result(
        self, settled_N: float, fraction: float, touching: int, history: dict[str, list[float]],
        target_N: float | None, forces_N: np.ndarray,
    ) -> HoldSimulation:  # fmt: skip
        s = self.settings
        loaded = [i for i, t in enumerate(history["t_s"]) if t > s.ramp_s + 1e-9] or [len(history["t_s"]) - 1]
        weight_N = GRAVITY_M_S2 * self.mass_kg
        # the creep of an arm at rest under the contact forces at the end; where they cannot hold
        # the weight (it dropped), the even share of the elements that touched
        creep_m_s = creep_speed_m_s(forces_N, self.friction, weight_N, self.damping)
        if not math.isfinite(creep_m_s):
            creep_m_s = weight_N / (2 * self.damping * max(touching, 1))
        notes = [
            f"object: {self.cylinder.note}",
            f"arm: a Cosserat rod of {self.shape.n_elements} elements, base clamped, radius w/2 - delta = "
            f"{self.radius_m / M_PER_CM:.2f} cm, EI {s.bending_stiffness_Nm2:g} N m^2 (assumed: no source gives "
            "the OctArm's), weightless",
            f"masses scaled for the time step {s.time_step_s:g} s: arm density "
            f"{rod_density_kg_m3(s, self.radius_m):.3g} kg/m^3, "
            f"object inertia {self.inertia_kg:.3g} kg (its weight is m g = {weight_N:.3g} N)",
            "the object's rotation is locked (PyElastica's rod-cylinder friction leaves omega x r out of the slip)",
        ]
        if s.hold_squeeze and target_N is not None:
            notes.append(
                f"the actuation held the squeeze at {target_N:.3g} N while the weight was on (force control): the "
                f"rest curvature ended {100 * fraction:.2f} % tighter"
            )
        if target_N is not None and abs(settled_N - target_N) > 0.05 * target_N:
            notes.append(
                f"the target squeeze {target_N:.3g} N was not reached: {settled_N:.3g} N after {s.settle_s:g} s"
            )
        return HoldSimulation(
            stays=bool(max(history["slip_cm"]) < s.slip_limit_cm),  # a run stopped early has slipped far more
            slip_cm=float(max(history["slip_cm"])),
            squeeze_N=float(np.mean([history["squeeze_N"][i] for i in loaded])),
            settled_squeeze_N=float(settled_N),
            support_N=float(np.mean([history["support_N"][i] for i in loaded])),
            weight_N=weight_N,
            mass_kg=self.mass_kg,
            friction=self.friction,
            tighten=float(fraction),
            sections=tuple(int(i) for i in self.sections),
            seconds=float(history["t_s"][-1]),
            touching=touching,
            creep_bound_cm=creep_m_s * s.seconds / M_PER_CM,
            slip_limit_cm=s.slip_limit_cm,
            notes=notes,
            history=history,
        )
