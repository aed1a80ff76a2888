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
    "Check": "models",
    "Comparison": "results",
    "Grasp": "grasping",
    "GraspModel": "models",
    "GraspObject": "objects",
    "GraspOptions": "options",
    "GraspResult": "grasping",
    "InputError": "errors",
    "ObjectCircle": "circle",
    "Problem": "problem",
    "Result": "results",
    "Robot": "robot",
    "Section": "robot",
    "Solution": "results",
    "SolveOptions": "options",
    "UnsupportedMethod": "errors",
    "backbone_points": "kinematics",
    "check_configuration": "models",
    "circle_from_section": "kinematics",
    "compare": "comparison",
    "frames_from_config": "kinematics",
    "grasp": "grasping",
    "grasp_batch": "batch",
    "grasp_object": "grasping",
    "load_object": "objects",
    "load_problem": "problem",
    "load_robot": "problem",
    "octarm": "robot",
    "placement_warnings": "placement",
    "problem_from_dict": "problem",
    "solve": "solver",
    "suitable_models": "circle",
    "wrappable_radii": "circle",
}

__all__ = [
    "Check",
    "Comparison",
    "Grasp",
    "GraspModel",
    "GraspObject",
    "GraspOptions",
    "GraspResult",
    "InputError",
    "ObjectCircle",
    "Problem",
    "Result",
    "Robot",
    "Section",
    "Solution",
    "SolveOptions",
    "UnsupportedMethod",
    "backbone_points",
    "check_configuration",
    "circle_from_section",
    "compare",
    "frames_from_config",
    "grasp",
    "grasp_batch",
    "grasp_object",
    "load_object",
    "load_problem",
    "load_robot",
    "octarm",
    "placement_warnings",
    "problem_from_dict",
    "solve",
    "suitable_models",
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
    return sorted(set(globals()) | set(_EXPORTS))


if TYPE_CHECKING:  # what the lazy names are, for type checkers and IDEs
    from .batch import grasp_batch
    from .circle import ObjectCircle, suitable_models, wrappable_radii
    from .comparison import compare
    from .errors import InputError, UnsupportedMethod
    from .grasping import Grasp, GraspResult, grasp, grasp_object
    from .kinematics import backbone_points, circle_from_section, frames_from_config
    from .models import Check, GraspModel, check_configuration
    from .objects import GraspObject, load_object
    from .options import GraspOptions, SolveOptions
    from .placement import placement_warnings
    from .problem import Problem, load_problem, load_robot, problem_from_dict
    from .results import Comparison, Result, Solution
    from .robot import Robot, Section, octarm
    from .solver import solve
