"""octgrasp: whole-arm grasping configurations of continuum arms.

Li & Xiao's grasping models posed as nonlinear programs (CasADi + IPOPT),
seeded and certified by an exact co-spherical reduction.

Typical use::

    from octgrasp_nlp import load_problem, solve
    result = solve(load_problem("problems/table1-row1.toml"))
    print(result.table())
"""

from .circle import ObjectCircle, suitable_models
from .compare import Comparison, compare
from .errors import InputError
from .grasping import Grasp, GraspResult, grasp, grasp_object
from .kinematics import backbone_points, circle_from_section, frames_from_config
from .models import GraspModel, check_configuration
from .objects import GraspObject, load_object
from .problem import Problem, load_problem, load_robot, problem_from_dict
from .robot import Robot, Section, octarm
from .solve import Result, Solution, solve

__all__ = [
    "Comparison",
    "Grasp",
    "GraspObject",
    "GraspResult",
    "compare",
    "grasp",
    "grasp_object",
    "load_object",
    "GraspModel",
    "InputError",
    "ObjectCircle",
    "Problem",
    "Result",
    "Robot",
    "Section",
    "Solution",
    "backbone_points",
    "check_configuration",
    "circle_from_section",
    "frames_from_config",
    "load_problem",
    "load_robot",
    "octarm",
    "problem_from_dict",
    "solve",
    "suitable_models",
]
__version__ = "0.1.0"
