"""octgrasp: whole-arm grasping configurations of continuum arms.

Li & Xiao's grasping models posed as nonlinear programs (CasADi + IPOPT),
seeded and certified by an exact co-spherical reduction.

Typical use::

    from octgrasp_nlp import load_problem, solve
    result = solve(load_problem("problems/table1-row1.toml"))
    print(result.table())

The names below are loaded on first use (PEP 562), so that importing the
package, or running ``octgrasp --help``, does not import casadi, scipy and
trimesh before they are needed.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

from .version import VERSION as __version__

#: public name -> the module that defines it
_EXPORTS = {
    "Approach": "motion.approach",
    "Check": "core.models",
    "Comparison": "solving.results",
    "ContactForces": "grasping.holding",
    "Grasp": "grasping.pipeline",
    "GraspModel": "core.models",
    "GraspObject": "objects.loading",
    "GraspOptions": "core.options",
    "GraspResult": "grasping.pipeline",
    "Hold": "grasping.holding",
    "GraspCheck": "physics.check",
    "HoldSimulation": "physics.simulation",
    "ObjectCylinder": "physics.cylinder",
    "InputError": "core.errors",
    "ManifestError": "batch.jobs",
    "ObjectCircle": "core.circle",
    "ObjectMass": "objects.mass",
    "ObjectModel": "objects.collision",
    "PlanAnswer": "online.plananswer",
    "Pose": "objects.pose",
    "Planner": "online.planner",
    "Problem": "core.problem",
    "ReachMap": "batch.reach",
    "Result": "solving.results",
    "Robot": "core.robot",
    "Section": "core.robot",
    "SimulationSettings": "physics.settings",
    "Solution": "solving.results",
    "SolveOptions": "core.options",
    "UnsupportedMethod": "core.errors",
    "World": "objects.world",
    "backbone_points": "core.kinematics",
    "check_configuration": "core.models",
    "circle_from_section": "core.kinematics",
    "compare": "solving.comparison",
    "config_distance": "core.metric",
    "contact_forces": "grasping.holding",
    "disc_obstacle": "motion.approach",
    "first_solution": "exact.closedform",
    "frames_from_config": "core.kinematics",
    "grasp": "grasping.pipeline",
    "grasp_batch": "batch.runner",
    "grasp_object": "grasping.pipeline",
    "load_object": "objects.loading",
    "make_object": "objects.loading",
    "load_problem": "core.problem",
    "load_robot": "core.problem",
    "model_radii": "core.circle",
    "object_mass": "objects.mass",
    "octarm": "core.robot",
    "placement_warnings": "objects.placement",
    "plan_approach": "motion.approach",
    "problem_from_dict": "core.problem",
    "reach_map": "batch.reach",
    "simulate_hold": "physics.simulation",
    "solve": "solving.solver",
    "suitable_models": "core.circle",
    "supported_methods": "core.models",
    "wrappable_radii": "core.circle",
}

__all__ = [
    "Approach",
    "Check",
    "Comparison",
    "ContactForces",
    "Grasp",
    "GraspModel",
    "GraspObject",
    "GraspOptions",
    "GraspCheck",
    "GraspResult",
    "Hold",
    "InputError",
    "ManifestError",
    "ObjectCircle",
    "ObjectMass",
    "ObjectModel",
    "HoldSimulation",
    "ObjectCylinder",
    "PlanAnswer",
    "Pose",
    "Planner",
    "Problem",
    "ReachMap",
    "Result",
    "Robot",
    "Section",
    "SimulationSettings",
    "Solution",
    "SolveOptions",
    "UnsupportedMethod",
    "World",
    "backbone_points",
    "check_configuration",
    "circle_from_section",
    "compare",
    "config_distance",
    "contact_forces",
    "disc_obstacle",
    "first_solution",
    "frames_from_config",
    "grasp",
    "grasp_batch",
    "grasp_object",
    "load_object",
    "make_object",
    "load_problem",
    "load_robot",
    "model_radii",
    "object_mass",
    "octarm",
    "placement_warnings",
    "plan_approach",
    "problem_from_dict",
    "reach_map",
    "simulate_hold",
    "solve",
    "suitable_models",
    "supported_methods",
    "wrappable_radii",
    "__version__",
]


def __getattr__(name: str) -> Any:
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module 'octgrasp_nlp' has no attribute {name!r}")
    value = getattr(importlib.import_module(f".{module}", __name__), name)
    globals()[name] = value  # later look-ups skip this function
    return value


def __dir__() -> list[str]:
    return sorted(__all__)  # what the package offers, not the names this module uses


if TYPE_CHECKING:  # what the lazy names are, for type checkers and IDEs
    from .batch.jobs import ManifestError
    from .batch.reach import ReachMap, reach_map
    from .batch.runner import grasp_batch
    from .core.circle import ObjectCircle, model_radii, suitable_models, wrappable_radii
    from .core.errors import InputError, UnsupportedMethod
    from .core.kinematics import backbone_points, circle_from_section, frames_from_config
    from .core.metric import config_distance
    from .core.models import Check, GraspModel, check_configuration, supported_methods
    from .core.options import GraspOptions, SolveOptions
    from .core.problem import Problem, load_problem, load_robot, problem_from_dict
    from .core.robot import Robot, Section, octarm
    from .exact.closedform import first_solution
    from .grasping.holding import ContactForces, Hold, contact_forces
    from .grasping.pipeline import Grasp, GraspResult, grasp, grasp_object
    from .motion.approach import Approach, disc_obstacle, plan_approach
    from .objects.collision import ObjectModel
    from .objects.loading import GraspObject, load_object, make_object
    from .objects.mass import ObjectMass, object_mass
    from .objects.placement import placement_warnings
    from .objects.world import World
    from .online.plananswer import PlanAnswer
    from .online.planner import Planner
    from .physics.check import GraspCheck
    from .physics.cylinder import ObjectCylinder
    from .physics.settings import SimulationSettings
    from .physics.simulation import HoldSimulation, simulate_hold
    from .solving.comparison import compare
    from .solving.results import Comparison, Result, Solution
    from .solving.solver import solve
