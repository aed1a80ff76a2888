"""How the simulation models the arm, the contact and the run (SI units, named in each field).

The check is quasi-static: whether friction holds the object's weight, not how fast anything moves.
Two choices follow from it and from PyElastica's explicit time stepping:

- **Masses are scaled for the time step.** The arm's density (:func:`rod_density_kg_m3`: an axial wave
  crosses an element in four time steps) and the object's inertia (:func:`object_inertia_kg`) are
  larger than a real arm's and object's, so that a time step of 1e-4 s is stable with stiff contact
  and a strong friction regularisation. Gravity acts on the object only, as its true weight ``m g``;
  the arm is weightless (its actuation is taken to carry its own weight, as the grasp's shape
  assumes).
- **Friction is regularised.** PyElastica's rod-cylinder friction is ``min(c |v_slip|, mu |F_n|)`` per
  element, with no true static friction: a held object creeps, at ``W / (2 c n)`` where ``n``
  elements share the squeeze evenly, faster where a few carry it (:func:`creep_speed_m_s`). ``c``
  is set from the stability limit of the lighter body it couples (:func:`friction_damping`), which
  keeps that creep at a few millimetres in 2 s for the weights of the benchmark; the result reports
  it (:attr:`simulation.HoldSimulation.creep_bound_cm`).

No source gives the OctArm's bending stiffness; ``bending_stiffness_Nm2`` is an assumption, printed
with every answer. The check's verdict (does friction hold?) depends on it only through the shape the
arm takes under the load.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, fields

import numpy as np

from ..core.errors import InputError
from ..objects.mass import GRAVITY_M_S2

# the weights are the hold analysis's, m g with g = 9.81 m/s^2 (re-exported for the callers here)
__all__ = ["GRAVITY_M_S2", "SimulationSettings", "creep_speed_m_s", "friction_damping", "node_mass_kg",
           "object_inertia_kg", "rod_density_kg_m3"]  # fmt: skip


#: The longest time step, s: the arm's density is scaled with its square (:func:`rod_density_kg_m3`),
#: 2.6e6 kg/m^3 at 1e-3 s, elements of some 100 kg beside a held object of a kilogram or so.
MAX_TIME_STEP_S = 1e-3
DEFAULT_TIME_STEP_S = 1e-4
#: The fewest steps in the hold (``seconds``) and in the settling (``settle_s``).
MIN_STEPS = 100


@dataclass(frozen=True)
class SimulationSettings:
    """The model's and the run's parameters.

    Attributes
    ----------
    seconds : float
        Simulated time with the weight on, s (the issue's 2 s).
    slip_limit_cm : float
        The object stays when it moves less than this relative to the arm, cm.
    settle_s : float
        Simulated time before the weight, s: the actuation squeezes and the object settles in the
        wrap (and a target squeeze is reached).
    load_ramp_s : float or None
        The weight grows linearly to ``m g`` over this time, s, at the start of ``seconds``; None:
        :attr:`ramp_s`, 0.5 s or a quarter of ``seconds`` when that is less.
    element_cm : float
        Target length of the rod's elements, cm.
    bending_stiffness_Nm2 : float
        EI of the arm, N m^2 (assumed: no source gives the OctArm's).
    rod_density_kg_m3 : float or None
        The arm's density, kg/m^3, scaled for the time step (the arm is weightless); None: the
        density :func:`rod_density_kg_m3` derives from the stiffness and the time step.
    time_step_s : float
        s.
    contact_stiffness_N_m : float
        Rod-cylinder contact spring, per element, N/m.
    contact_damping_Ns_m : float
        Rod-cylinder contact damping, per element, N s/m.
    rod_damping_per_s : float
        The arm's linear damping of its velocities and angular velocities alike (PyElastica's
        AnalyticalLinearDamper, uniform), 1/s.
    hold_squeeze : bool
        With a target squeeze, keep correcting the actuation while the weight is on, so that the
        squeeze stays the target (a force-controlled grasp: what the statics' prediction assumes);
        False: the actuation reached before the weight stays fixed, and the load may change the
        squeeze.
    """

    seconds: float = 2.0
    slip_limit_cm: float = 1.0
    settle_s: float = 0.8
    load_ramp_s: float | None = None
    element_cm: float = 2.0
    bending_stiffness_Nm2: float = 20.0
    rod_density_kg_m3: float | None = None
    time_step_s: float = DEFAULT_TIME_STEP_S
    contact_stiffness_N_m: float = 2e5
    contact_damping_Ns_m: float = 10.0
    rod_damping_per_s: float = 20.0
    hold_squeeze: bool = False

    def __post_init__(self) -> None:
        if not isinstance(self.hold_squeeze, bool):
            raise InputError(f"simulation setting hold_squeeze must be true or false, got {self.hold_squeeze!r}")
        for item in fields(self):
            value = getattr(self, item.name)
            if item.name == "hold_squeeze":
                continue
            if value is None and item.name in ("rod_density_kg_m3", "load_ramp_s"):
                continue
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
                raise InputError(f"simulation setting {item.name} must be a finite number, got {value!r}")
            may_be_zero = item.name in ("load_ramp_s", "contact_damping_Ns_m", "rod_damping_per_s")
            low_ok = value >= 0 if may_be_zero else value > 0
            if not low_ok:
                raise InputError(f"simulation setting {item.name} must be positive, got {value}")
            object.__setattr__(self, item.name, float(value))
        if self.load_ramp_s is not None and self.load_ramp_s > self.seconds:
            raise InputError(f"load_ramp_s ({self.load_ramp_s}) must not exceed seconds ({self.seconds})")
        if self.time_step_s > MAX_TIME_STEP_S:
            raise InputError(
                f"simulation setting time_step_s must be at most {MAX_TIME_STEP_S:g} s, got {self.time_step_s:g}: "
                "the arm's mass is scaled with the step's square to keep it stable, and beyond that its "
                f"inertia, not the contact, would decide (the default is {DEFAULT_TIME_STEP_S:g} s)"
            )
        phase = min(self.seconds, self.settle_s)
        if self.time_step_s * MIN_STEPS > phase:
            raise InputError(
                f"simulation setting time_step_s ({self.time_step_s:g} s) leaves fewer than {MIN_STEPS} steps in "
                f"the {'hold' if phase == self.seconds else 'settling'} of {phase:g} s: a shorter step or a longer "
                "simulation"
            )

    @property
    def ramp_s(self) -> float:
        """The time over which the weight comes on, s (:attr:`load_ramp_s`, or its default)."""
        return min(0.5, self.seconds / 4) if self.load_ramp_s is None else self.load_ramp_s

    def to_dict(self) -> dict:
        return asdict(self)


#: an axial wave crosses one element in this many time steps at the derived density
WAVE_STEPS = 4.0


def rod_density_kg_m3(settings: SimulationSettings, radius_m: float) -> float:
    """The arm's density in the simulation, kg/m^3: the given one, or ``E (WAVE_STEPS dt / l)^2``,
    at which the fastest (axial) wave, of speed ``sqrt(E / rho)``, crosses an element of length ``l``
    in :data:`WAVE_STEPS` steps (about 26,000 kg/m^3 for EI 20 N m^2, a 2.5 cm radius, 2 cm and 1e-4 s)."""
    if settings.rod_density_kg_m3 is not None:
        return settings.rod_density_kg_m3
    youngs = settings.bending_stiffness_Nm2 / (math.pi * radius_m**4 / 4)
    return youngs * (WAVE_STEPS * settings.time_step_s / (settings.element_cm * 0.01)) ** 2


def node_mass_kg(settings: SimulationSettings, radius_m: float) -> float:
    """The mass of one element of the (mass-scaled) rod, kg."""
    return rod_density_kg_m3(settings, radius_m) * math.pi * radius_m**2 * settings.element_cm * 0.01


def friction_damping(settings: SimulationSettings, node_kg: float) -> float:
    """PyElastica's friction regularisation ``c`` (velocity_damping_coefficient), N s/m per element:
    a quarter of the explicit stability limit ``m / dt`` of one rod element, the lighter body it acts on."""
    return 0.25 * node_kg / settings.time_step_s


def object_inertia_kg(mass_kg: float, wrapped_elements: int, node_kg: float) -> float:
    """The object's inertial mass in the simulation, kg: its mass, or, when that is less, the least
    for which the friction damping of :func:`friction_damping` is stable on the object were every
    wrapped element to touch it (``c n dt``: a quarter of their mass; the squeeze concentrates on a
    few of them, so that is a wide margin). Its weight stays ``m g``; a lighter object would let the
    time step, not the physics, decide."""
    return max(mass_kg, 0.25 * wrapped_elements * node_kg)


def creep_speed_m_s(forces_N: np.ndarray, friction: float, weight_N: float, damping: float) -> float:
    """How fast the regularised friction lets a held object creep past an arm that stands still,
    m/s: the speed ``v`` at which ``sum_i min(2 c v, mu F_i) = W`` over the elements' normal forces
    ``F_i`` (PyElastica's friction per element, ``c`` the :func:`friction_damping`; the factor 2 is
    its splitting of an element's force between two nodes). An element pressing lightly saturates
    at ``mu F_i`` and holds no more however fast the object creeps, so the speed is set by the
    elements that carry the squeeze: ``W / (2 c n)`` only where ``n`` elements share it evenly.

    Parameters
    ----------
    forces_N : (n,) float
        The elements' normal contact forces, N.
    friction, weight_N, damping : float
        mu, W (N) and c (N s/m).

    Returns
    -------
    float
        m/s; ``inf`` where ``mu sum F_i <= W`` (friction cannot hold the weight at any speed).
    """
    forces = np.sort(np.asarray(forces_N, dtype=float)[np.asarray(forces_N) > 0])
    if friction * forces.sum() <= weight_N:
        return math.inf
    # with the k lightest elements saturated, the others give 2 c v each: W = mu sum(F[:k]) + 2 c v (n - k)
    for k in range(forces.size):
        speed = (weight_N - friction * forces[:k].sum()) / (2 * damping * (forces.size - k))
        if 2 * damping * speed <= friction * forces[k]:
            return float(speed)
    return math.inf  # not reached: the loop ends at k = n - 1, where the remainder is under mu F_max
