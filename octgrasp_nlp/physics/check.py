"""The physics check of a grasp: its object as a cylinder, its arm as a rod, and what the statics predict.

:func:`simulate_grasp` takes a ranked grasp (``GraspResult.simulate`` calls it) and
:func:`simulate_configuration` a configuration with its circle and object (``octgrasp simulate
--grasps`` calls it with a grasp JSON's). Both approximate the object by its grasp's cylinder
(:func:`cylinder.cylinder_from_grasp`, the note says how), squeeze with the sections on the circle,
and set beside the simulation what the statics predict: the hold analysis's least squeeze
(:func:`prediction.from_hold`) where the grasp has one, and the closed form W / mu where it applies
(:func:`prediction.closed_form`).

The actuation is a target squeeze (N) or a fraction by which the squeezing sections' rest curvature
is tighter than the grasp's; by default twice the predicted least squeeze (the default safety
factor of the hold analysis). A rest curvature beyond a section's curvature range, or a bending
moment beyond its limit, is said in the notes: the arm's actuation could not make it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Callable, Sequence

import numpy as np

from ..core.circle import ObjectCircle
from ..core.errors import InputError
from ..core.robot import Robot
from ..objects.mass import GRAVITY_M_S2, object_mass
from ..runtime.serial import serialised
from .cylinder import ObjectCylinder, cylinder_from_grasp
from .prediction import Prediction, closed_form, from_hold
from .rod import M_PER_CM
from .settings import SimulationSettings
from .simulation import HoldSimulation, simulate_hold

#: the default actuation: this many times the predicted least squeeze
DEFAULT_SQUEEZE_FACTOR = 2.0


@dataclass
class GraspCheck:
    """A grasp simulated, beside the prediction.

    Attributes
    ----------
    simulation : HoldSimulation
    cylinder : ObjectCylinder
        The object as simulated.
    prediction : Prediction
        The least squeeze the statics predict: the hold analysis's where the grasp has one, else
        the closed form's (None where neither applies).
    closed_form : Prediction
        The closed form W / mu (None where it does not apply).
    predicted_holds : bool or None
        Whether the squeeze simulated before the weight holds it, as :attr:`prediction` says.
    config : (n, 3) float
    wrap_rad : float
    analysis : dict or None
        The hold analysis's figures for the simulated weight (``required_squeeze_N``,
        ``payload_N``, ``safety_factor``, ``holds``, ...), where the grasp has them.
    notes : list of str
        Besides the simulation's: the actuation against the arm's ranges and limits, the mass's source.
    """

    simulation: HoldSimulation
    cylinder: ObjectCylinder
    prediction: Prediction
    closed_form: Prediction
    predicted_holds: bool | None
    config: np.ndarray
    wrap_rad: float
    analysis: dict[str, Any] | None = None
    notes: list[str] = field(default_factory=list)

    @property
    def agrees(self) -> bool | None:
        """Whether the simulation's verdict is the prediction's (None: no prediction)."""
        return None if self.predicted_holds is None else self.predicted_holds == self.simulation.stays

    def to_dict(self, timing: bool = True) -> dict[str, Any]:
        return {
            "config": [[float(v) for v in row] for row in self.config],
            "wrap_angle_rad": self.wrap_rad,
            "cylinder": self.cylinder.to_dict(),
            "simulation": self.simulation.to_dict(timing),
            "prediction": self.prediction.to_dict(),
            "closed_form": self.closed_form.to_dict(),
            "hold_analysis": self.analysis,
            "predicted_holds": self.predicted_holds,
            "agrees": self.agrees,
            "notes": self.notes + self.simulation.notes,
        }

    def table(self) -> str:
        """A few lines: the verdict, the forces, the prediction, the notes."""
        sim = self.simulation
        on = ", ".join(str(i + 1) for i in sim.sections)
        verdict = "stays" if sim.stays else "drops"
        lines = [
            f"{verdict}: slips {sim.slip_cm:.2f} cm relative to the arm in {sim.seconds:.2f} s "
            f"(limit {sim.slip_limit_cm:g} cm); squeeze {sim.squeeze_N:.3g} N with the weight on, "
            f"{sim.settled_squeeze_N:.3g} N before; support {sim.support_N:.3g} N of the weight {sim.weight_N:.3g} N "
            f"({sim.mass_kg:.3g} kg, mu {sim.friction:g}); rest curvature {100 * sim.tighten:.2f} % tighter on "
            f"section(s) {on}",
        ]
        least = self.prediction.least_squeeze_N
        if least is None:
            lines.append(f"prediction: none ({self.prediction.source})")
        else:
            said = "holds" if self.predicted_holds else "drops"
            figure = "no squeeze holds it" if math.isinf(least) else f"least squeeze {least:.3g} N"
            # of another shape, the simulation tests its stand-in cylinder: its verdict is not the object's
            stand_in = (
                " (of the stand-in cylinder, not the object: the note on the object)" if self.cylinder.stands_in else ""
            )
            lines.append(
                f"prediction: {figure} ({self.prediction.source}): {said}; the simulation{stand_in} "
                f"{'agrees' if self.agrees else 'disagrees'}"
            )
        if self.closed_form is not self.prediction:  # where none applies, the line says why
            closed = self.closed_form.least_squeeze_N
            lines.append(f"closed form W / mu: {closed:.3g} N" if closed is not None else self.closed_form.source)
        if self.analysis and self.analysis.get("payload_N") is not None:
            factor = self.analysis.get("safety_factor")
            lines.append(
                f"hold analysis within the arm's limits: payload {self.analysis['payload_N']:.3g} N"
                + ("" if factor is None else f", safety factor {factor:.2f}")
                + f", holds: {'yes' if self.analysis.get('holds') else 'no'}"
            )
        lines += [f"note: {note}" for note in self.notes + sim.notes]
        return "\n".join(lines)


def _actuation_notes(config: np.ndarray, robot: Robot, sim: HoldSimulation, stiffness_Nm2: float) -> list[str]:
    """Where the squeezing sections' rest curvature lies beyond their curvature ranges, or the moment
    that bends them to it (EI times the added curvature) beyond their bending limit."""
    notes = []
    for i in sim.sections:
        section = robot.sections[i]
        rest = abs(float(config[i, 0])) * (1 + sim.tighten)
        reach = max(abs(v) for v in section.kappa)
        if rest > reach:
            notes.append(
                f"section {i + 1}'s rest curvature {rest:.4f} 1/cm lies beyond its range (|kappa| <= {reach:.4f}): "
                "the arm's actuation could not give this squeeze"
            )
        moment = stiffness_Nm2 * abs(float(config[i, 0])) * sim.tighten / M_PER_CM  # N m: EI times 1/m
        limit = getattr(section, "max_bending_Nm", None)
        if limit is not None and moment > limit:
            notes.append(f"section {i + 1}'s actuation moment {moment:.3g} N m exceeds its bending limit {limit:g} N m")
    return notes


def _default_mass_kg(mesh: Any, notes: list[str]) -> float:
    """1000 kg/m^3 times the mesh's volume (:func:`objects.mass.object_mass`), said in the notes."""
    found, _ = object_mass(mesh)
    notes.append(f"mass {found.mass_kg:.3g} kg: {found.density_kg_m3:g} kg/m^3 x the {found.source.split(' x ')[-1]}")
    return found.mass_kg


def _actuation(weight_N: float, friction: float, prediction: Prediction) -> tuple[float | None, float | None, str]:
    """The default actuation (target squeeze, tighten) and its note."""
    if weight_N == 0:
        return None, 0.0, "actuation: none (a weightless object)"
    least = prediction.least_squeeze_N
    if least is None or not math.isfinite(least):
        if friction <= 0:
            raise InputError("without friction (mu 0) no squeeze holds a weight: give --squeeze or --tighten")
        least = weight_N / friction
    squeeze = DEFAULT_SQUEEZE_FACTOR * least
    return squeeze, None, f"actuation: a squeeze of {squeeze:.3g} N, {DEFAULT_SQUEEZE_FACTOR:g} x {least:.3g} N"


@serialised
def simulate_configuration(
    config: np.ndarray,
    circle: ObjectCircle,
    on_circle: Sequence[int],
    mesh: Any,
    robot: Robot,
    mass_kg: float | None = None,
    friction: float = 0.5,
    gravity: Sequence[float] = (0.0, 0.0, -1.0),
    squeeze_N: float | None = None,
    tighten: float | None = None,
    settings: SimulationSettings | None = None,
    analysis: Callable[[float], tuple[Prediction, dict | None]] | None = None,
) -> GraspCheck:
    """Simulate a configuration holding its object.

    Parameters
    ----------
    config : (n, 3) float
        The grasp.
    circle : ObjectCircle
        Its object circle (grown by w/2 - delta).
    on_circle : sequence of int
        The sections on the circle (0-based): they squeeze.
    mesh : trimesh.Trimesh
        The object, cm, base frame: its extent along the circle's normal, its volume.
    robot : Robot
    mass_kg : float, optional
        Default: 1000 kg/m^3 times the mesh's volume (:func:`objects.mass.object_mass`).
    friction, gravity
        mu, and the weight's direction (base frame).
    squeeze_N, tighten : float, optional
        The actuation (:func:`simulation.simulate_hold`); neither: :data:`DEFAULT_SQUEEZE_FACTOR`
        times the predicted least squeeze (W / mu where there is none).
    settings : SimulationSettings, optional
    analysis : callable, optional
        The hold analysis for a weight (N): its prediction and its figures (or None).

    Returns
    -------
    GraspCheck
    """
    config = np.asarray(config, dtype=float)
    settings = SimulationSettings() if settings is None else settings
    notes: list[str] = []
    if mass_kg is None:
        mass_kg = _default_mass_kg(mesh, notes)
    watertight = bool(mesh.is_watertight and mesh.is_volume)
    cylinder = cylinder_from_grasp(circle, np.asarray(mesh.vertices), abs(float(mesh.volume)) if watertight else None,
                                   robot)  # fmt: skip
    wrap = float(sum(config[i, 1] for i in on_circle) / circle.radius)
    weight = GRAVITY_M_S2 * float(mass_kg)
    closed = closed_form(weight, friction, wrap, np.asarray(gravity, dtype=float), cylinder.axis)
    prediction, figures = analysis(weight) if analysis is not None else (closed, None)
    if squeeze_N is None and tighten is None:
        squeeze_N, tighten, said = _actuation(weight, friction, prediction)
        notes.append(said)
    sim = simulate_hold(
        config, cylinder, float(mass_kg), friction, gravity, squeeze_N=squeeze_N, tighten=tighten,
        rod_radius_cm=robot.width / 2 - robot.delta, sections=tuple(on_circle), settings=settings,
    )  # fmt: skip
    notes += _actuation_notes(config, robot, sim, settings.bending_stiffness_Nm2)
    held = prediction.holds(sim.settled_squeeze_N)
    return GraspCheck(sim, cylinder, prediction, closed, held, config, wrap, figures, notes)


def simulate_grasp(
    result: Any, index: int = 0, mass_kg: float | None = None, friction: float | None = None,
    gravity: Sequence[float] | None = None, **options: Any,
) -> GraspCheck:  # fmt: skip
    """Simulate grasp ``index`` (0 = best) of a :class:`grasping.grasps.GraspResult`.

    ``mass_kg``, ``friction`` and ``gravity`` default to the search's (its mass, mu and gravity);
    ``options``: those of :func:`simulate_configuration` from ``squeeze_N`` on. The grasp's hold
    analysis is the prediction (:func:`prediction.from_hold`).
    """
    if not result.grasps:
        raise InputError(f"{result.object.name} has no grasp to simulate ({result.reason or result.status})")
    grasp = result.grasps[result.grasp_index(index)]
    hold = grasp.hold
    if mass_kg is None and result.mass is not None:
        mass_kg = result.mass.mass_kg
    friction = (0.5 if hold is None else hold.mu) if friction is None else friction
    gravity = ((0.0, 0.0, -1.0) if hold is None else tuple(hold.gravity)) if gravity is None else gravity

    def analysis(weight_N: float) -> tuple[Prediction, dict | None]:
        found = from_hold(hold, weight_N, float(friction), np.asarray(gravity, dtype=float))
        return found, hold.to_dict(weight_N, result.safety)

    return simulate_configuration(
        grasp.config, grasp.circle, tuple(grasp.model.on_circle), result.object.mesh, result.robot, mass_kg,
        float(friction), gravity, analysis=None if hold is None else analysis, **options,
    )  # fmt: skip
