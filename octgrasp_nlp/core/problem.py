"""Problem files: an object circle, a grasping model and an arm (TOML).

::

    model = 1                      # grasping model: 1, 2 or 3
    situation = "general"          # Model 1 only: "general" or "special"
    [circle]                       # object circle, already grown by w/2 - delta
    center = [45.0, 37.5, 60.0]
    normal = [-0.55, 0.0, 0.83]
    radius = 22.5
    [robot]                        # optional; the OctArm when left out
    preset = "octarm"

Every malformed input raises :class:`~octgrasp_nlp.errors.InputError` with a
one-line message.
"""

from __future__ import annotations

import math
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Mapping

import numpy as np

from .circle import ObjectCircle
from .errors import InputError, did_you_mean
from .kinematics import circle_from_section
from .limits import MAX_COORDINATE_CM, MAX_TEXT_BYTES, bounded_vector, read_regular_file
from .models import GraspModel, on_circle_curvature, on_circle_lengths
from .options import plain
from .robot import Robot, octarm, robot_from_dict

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib


@dataclass(frozen=True)
class Problem:
    """A grasping problem.

    Attributes
    ----------
    robot : Robot
    model : GraspModel
    circle : ObjectCircle
    name : str
        The file's stem, for tables.
    """

    robot: Robot
    model: GraspModel
    circle: ObjectCircle
    name: str = "problem"


def read_toml(path: str | Path) -> dict[str, Any]:
    """Parse a TOML file, turning every failure into an InputError; the file
    must be a regular file of at most :data:`limits.MAX_TEXT_BYTES` (a FIFO or
    a device is refused without being opened)."""
    path = Path(path)
    data = read_regular_file(path, MAX_TEXT_BYTES, "TOML file")
    try:
        return tomllib.loads(data.decode("utf-8"))
    except UnicodeDecodeError:
        raise InputError(f"{path} is not UTF-8 text") from None
    except tomllib.TOMLDecodeError as exc:
        raise InputError(f"{path} is not valid TOML: {exc}") from None


def vector3(value: Any, what: str, limit: float | None = None) -> np.ndarray:
    """A finite 3-vector from parsed TOML, of length at most ``limit`` when
    given, or an InputError naming ``what``."""
    if not isinstance(value, (list, tuple)) or len(value) != 3:
        raise InputError(f"{what} must be a list of three numbers, got {value!r}")
    for v in value:
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            raise InputError(f"{what} must hold numbers, got {v!r}")
    arr = np.array(value, dtype=float)
    if not np.all(np.isfinite(arr)):
        raise InputError(f"{what} must be finite, got {value!r}")
    return arr if limit is None else np.array(bounded_vector(arr, what, limit))


def problem_from_dict(data: Mapping[str, Any], robot: Robot | None = None, name: str = "problem") -> Problem:
    """Build a problem from parsed TOML.

    Parameters
    ----------
    data : mapping
        The file's top-level table.
    robot : Robot, optional
        Overrides the file's ``[robot]`` table (the CLI's ``--robot``).
    """
    no_unknown_keys(data, ("model", "situation", "circle", "robot", "name"), "the top level")
    if "model" not in data:
        raise InputError("missing key: model")
    model_number = plain(data["model"])
    if isinstance(model_number, bool) or not isinstance(model_number, int):
        raise InputError(f"model must be an integer 1, 2 or 3, got {model_number!r}")
    situation = data.get("situation", "general")
    if situation not in ("general", "special"):
        raise InputError(f'situation must be "general" or "special", got {situation!r}')
    if "circle" not in data:
        raise InputError("missing table: [circle]")
    circle_raw = data["circle"]
    if not isinstance(circle_raw, Mapping):
        raise InputError("[circle] must be a table")
    # unknown keys first: a misspelt key ("centre") is also a missing one, and its hint says which
    no_unknown_keys(circle_raw, ("center", "normal", "radius"), "[circle]")
    for key in ("center", "normal", "radius"):
        if key not in circle_raw:
            raise InputError(f"missing key: circle.{key}")
    circle = checked_circle(circle_raw["center"], circle_raw["normal"], circle_raw["radius"], "circle.")
    if robot is None:
        robot = robot_from_dict(data["robot"]) if "robot" in data else octarm()
    model = GraspModel(model_number, robot.n_sections, special=(situation == "special"))
    return Problem(robot=robot, model=model, circle=circle, name=str(data.get("name", name)))


def no_unknown_keys(
    table: Mapping[str, Any], known: tuple[str, ...], where: str, hint: Callable[[str], str | None] | None = None
) -> None:
    """An InputError naming the keys of ``table`` not in ``known`` and the known ones, and for
    each unknown key ``hint(key)`` where it gives one, else the known key it most likely meant
    (a British "centre" for "center", say)."""
    unknown = sorted(set(table) - set(known))
    if not unknown:
        return
    hints = []
    for key in unknown:
        said = (None if hint is None else hint(key)) or did_you_mean(key, known, len(unknown) > 1)
        if said:
            hints.append(said)
    keys = f"key{'s' if len(unknown) > 1 else ''} {', '.join(unknown)}"
    raise InputError(f"unknown {keys} in {where} (known: {', '.join(known)}){''.join('; ' + h for h in hints)}")


def checked_circle(center: Any, normal: Any, radius: Any, prefix: str = "") -> ObjectCircle:
    """An object circle from parsed values (a problem file's ``[circle]``,
    a ``track`` line), or an InputError naming the value (``prefix`` +
    its key).  Coordinates and the radius are bounded by
    :data:`limits.MAX_COORDINATE_CM`: beyond it floating point, not the arm,
    decides (a normal's norm overflows, the closed form's squares too)."""
    center = vector3(center, f"{prefix}center", MAX_COORDINATE_CM)
    normal = vector3(normal, f"{prefix}normal", MAX_COORDINATE_CM)
    if isinstance(radius, bool) or not isinstance(radius, (int, float)):
        raise InputError(f"{prefix}radius must be a number, got {radius!r}")
    if not math.isfinite(radius) or radius <= 0 or radius > MAX_COORDINATE_CM:
        raise InputError(f"{prefix}radius must be a positive number up to {MAX_COORDINATE_CM:g} cm, got {radius!r}")
    if np.linalg.norm(normal) <= 1e-9:
        raise InputError(f"{prefix}normal must not be the zero vector")
    return ObjectCircle(center, normal, float(radius))


def load_robot(path: str | Path) -> Robot:
    """Read an arm description: a file with a ``[robot]`` table (or the
    table's keys at top level)."""
    data = read_toml(path)
    if "robot" not in data and "object" in data:
        raise InputError(
            f"{path} is an object file ([object]), not an arm description: give it as the object, and --robot "
            "a file with a [robot] table"
        )
    try:
        return robot_from_dict(data["robot"] if "robot" in data else data)
    except InputError as exc:  # which file: the message alone does not say
        raise InputError(f"{path}: {exc}") from None


def load_problem(path: str | Path, robot: Robot | str | Path | None = None) -> Problem:
    """Read a problem file.

    Parameters
    ----------
    path : str or Path
    robot : Robot or path, optional
        An arm that replaces the file's ``[robot]`` table.
    """
    if robot is not None and not isinstance(robot, Robot):
        robot = load_robot(robot)
    data = read_toml(path)
    try:
        return problem_from_dict(data, robot=robot, name=Path(path).stem)
    except InputError as exc:  # which file: a batch or a script reads many
        raise InputError(f"{path}: {exc}") from None


def random_problem(
    robot: Robot, model: GraspModel, rng: np.random.Generator, max_radius: float = 200.0
) -> tuple[np.ndarray, Problem]:
    """A random valid configuration and the problem of its own object circle.

    The configuration is drawn uniformly inside the ranges, then made to
    follow the model's rule (on-circle sections at the paper's lengths, the
    later ones continuing the first); the circle is the first on-circle
    section's.  For tests and benchmarks: the problem admits at least that
    configuration.

    Parameters
    ----------
    rng : numpy Generator
    max_radius : float
        Redraw while the circle is larger than this (cm): nearly straight
        sections make huge circles.

    Returns
    -------
    config : (n, 3) float
    problem : Problem
    """
    j = model.first_on_circle
    while True:
        config = robot.lower + (robot.upper - robot.lower) * rng.random((robot.n_sections, 3))
        if config[j, 0] == 0:
            continue
        radius = 1 / abs(config[j, 0])
        kappa_on = on_circle_curvature(robot, model, radius)
        if kappa_on is None or radius > max_radius:
            continue
        config[j, 0] = kappa_on
        lengths = on_circle_lengths(robot, model, radius)
        for k, i in enumerate(model.on_circle):
            config[i, 1] = lengths[k]
            if k > 0:
                config[i] = [kappa_on, lengths[k], 0.0]
        circle = circle_from_section(config, j)
        return config, Problem(robot, model, ObjectCircle(circle.center, circle.normal, float(circle.radius)), "random")
