"""How the command line's ``simulate`` runs (its parser is in :mod:`arguments`).

The grasp comes from a search of the object with the grasp options, or from a grasp JSON
(``--grasps``, the output of ``octgrasp grasp --json``); the object is loaded either way, for its
extent and volume. Like :mod:`cli`, this module imports no numerical package until the command runs.
"""

from __future__ import annotations

import argparse
import json
import warnings
from pathlib import Path
from typing import Any, Callable

from ..core.errors import InputError
from ..runtime.atomicio import write_atomic


def _read_grasps(path: str, index: int, robot: Any) -> tuple[dict, dict]:
    """The grasp JSON's top level and its grasp ``index``, checked against the robot."""
    try:
        data = json.loads(Path(path).read_text())
        grasps = data["grasps"]
        chosen = grasps[index] if 0 <= index < len(grasps) else None
    except FileNotFoundError:
        raise InputError(f"--grasps {path}: no such file") from None
    except (OSError, ValueError, KeyError, TypeError) as exc:
        raise InputError(f"--grasps {path}: not the JSON of octgrasp grasp ({exc})") from None
    if chosen is None:
        raise InputError(f"--grasps {path}: grasp index {index} is out of range ({len(grasps)} grasp(s))")
    if (data.get("width"), data.get("delta")) != (robot.width, robot.delta):
        raise InputError(
            f"--grasps {path}: made for an arm of width {data.get('width')} and delta {data.get('delta')} cm, "
            f"not this robot's {robot.width} and {robot.delta}"
        )
    return data, chosen


def _file_analysis(path: str, data: dict, chosen: dict) -> Any:
    """The hold analysis of a grasp JSON for another weight: its least squeeze scaled by the weight
    (the program is linear in it), its payload (which does not depend on the weight), and the
    safety factor and verdict those give at the weight simulated, with the file's safety factor to
    reach; None where the file's object is weightless (nothing to scale)."""
    import math  # deferred with the rest (see cli)

    from ..grasping.holding import verdict  # deferred: numpy, scipy
    from ..physics.prediction import Prediction  # deferred: numpy

    quality = chosen.get("quality") or {}
    weight = data.get("weight_N") or 0.0
    if not weight or "required_squeeze_N" not in quality:
        return None
    required, payload = quality["required_squeeze_N"], quality.get("payload_N")
    per_newton = math.inf if required is None else required / weight
    safety = float(data.get("safety", 2.0))
    source = f"hold analysis of {path} (its mu and gravity), for this weight"

    def analysis(weight_N: float) -> tuple[Any, dict]:
        least = math.inf if math.isinf(per_newton) else per_newton * weight_N
        factor, holds = verdict(payload, required is not None, weight_N, safety)  # Hold.holds' rule
        figures = {
            "required_squeeze_N": None if required is None else per_newton * weight_N,
            "payload_N": payload,
            "safety_factor": None if factor is None or math.isinf(factor) else factor,
            "holds": holds,
            "weight_N": weight_N,
        }
        return Prediction(least, source), figures

    return analysis


#: How far (cm) the sections' depths in the object may differ from those a grasp JSON records for
#: its grasp to count as one of this object in this pose: rounding, far below any other pose's.
SAME_POSE_CM = 1e-6


def _depths(values: Any) -> str:
    return "[" + ", ".join(f"{float(v):.4g}" for v in values) + "]"


def _check_same_object(path: str, index: int, data: dict, config: Any, model: Any, obj: Any, robot: Any) -> None:
    """Refuse grasp ``index`` of the JSON at ``path`` (its top level ``data``) where it was found
    on another object or pose: its sections' depths in ``obj`` (the exact check, as the search
    measured them) must be the file's ``penetration_cm``."""
    import numpy as np  # deferred: numpy (see cli)

    from ..objects.collision import ObjectModel, check_contact  # deferred: fcl, libigl

    try:
        recorded = np.asarray(data["grasps"][index]["penetration_cm"], dtype=float).reshape(robot.n_sections)
    except (KeyError, TypeError, ValueError) as exc:
        raise InputError(f"--grasps {path}: grasp {index} is malformed ({exc})") from None
    here = check_contact(ObjectModel(obj.mesh), config, robot.width, robot.delta, model.first_on_circle).penetration
    if not np.allclose(here, recorded, rtol=0.0, atol=SAME_POSE_CM):
        raise InputError(
            f"--grasps {path}: grasp {index} is not a grasp of {obj.name} as posed here: its sections sink "
            f"{_depths(recorded)} cm into the object it was found on ({data.get('object')}), "
            f"{_depths(here)} cm into this one; give the mesh and the pose options it was found with"
        )


def _grasp_from_file(path: str, index: int, robot: Any, obj: Any) -> tuple[Any, Any, tuple[int, ...], str, Any]:
    """Grasp ``index`` of a grasp JSON, checked to be a grasp of ``obj`` as posed: its
    configuration, circle, on-circle sections, a label and its hold analysis (:func:`_file_analysis`)."""
    import numpy as np  # deferred: numpy (see cli)

    from ..core.circle import ObjectCircle  # deferred: numpy
    from ..core.models import GraspModel  # deferred: numpy

    data, chosen = _read_grasps(path, index, robot)
    try:
        circle = ObjectCircle(chosen["circle"]["center"], chosen["circle"]["normal"], chosen["circle"]["radius"])
        config = np.asarray(chosen["config"], dtype=float).reshape(robot.n_sections, 3)
        model = GraspModel(int(chosen["model"]), robot.n_sections)
    except (KeyError, TypeError, ValueError) as exc:
        raise InputError(f"--grasps {path}: grasp {index} is malformed ({exc})") from None
    _check_same_object(path, index, data, config, model, obj, robot)
    label = f"grasp {index} of {path} (model {model.number})"
    return config, circle, tuple(model.on_circle), label, _file_analysis(path, data, chosen)


def _settings(args: argparse.Namespace) -> Any:
    """The simulation's settings, and the actuation checked, before any search."""
    from ..physics.settings import SimulationSettings  # deferred: numpy (see cli)
    from ..physics.simulation import check_actuation  # deferred: numpy

    check_actuation(args.squeeze, args.tighten, one=False)
    if args.hold_squeeze and args.tighten is not None:
        raise InputError("--hold-squeeze holds a target squeeze: give --squeeze N (or the default), not --tighten")
    return SimulationSettings(
        seconds=args.seconds,
        bending_stiffness_Nm2=args.stiffness,
        time_step_s=args.time_step,
        hold_squeeze=args.hold_squeeze,
    )


def _check_from_file(args: argparse.Namespace, obj: Any, robot: Any, settings: dict, simulation: Any) -> tuple:
    """The check of a grasp of ``--grasps``, the object's mass from the options or its file."""
    from ..objects.mass import object_mass  # deferred: trimesh
    from ..physics.check import simulate_configuration  # deferred: the physics layer

    config, circle, on_circle, label, analysis = _grasp_from_file(args.grasps, args.index, robot, obj)
    mass, _ = object_mass(obj.mesh, obj.name, settings["mass"], settings["density"], obj.mass_kg, obj.density_kg_m3)
    check = simulate_configuration(
        config, circle, on_circle, obj.mesh, robot, mass_kg=mass.mass_kg, friction=settings["friction"],
        gravity=settings["gravity"], squeeze_N=args.squeeze, tighten=args.tighten, settings=simulation,
        analysis=analysis,
    )  # fmt: skip
    return check, label


def _check_from_search(args: argparse.Namespace, obj: Any, robot: Any, settings: dict, simulation: Any) -> tuple:
    """The check of grasp ``--index`` of a search of the object with the grasp options and its
    label; None and the reason when the search finds no grasp."""
    from ..grasping.pipeline import grasp_object  # deferred: casadi, scipy, trimesh, fcl
    from ..physics.check import simulate_grasp  # deferred: the physics layer

    result = grasp_object(obj, robot=robot, **settings)
    if not result.grasps:  # an answer, not an error: there is no wrap to simulate
        return None, f"no grasp to simulate: {result.reason or result.status}"
    if args.index >= len(result.grasps):
        raise InputError(f"grasp index {args.index} is out of range: {obj.name} has {len(result.grasps)} grasp(s)")
    check = simulate_grasp(result, args.index, squeeze_N=args.squeeze, tighten=args.tighten, settings=simulation)
    return check, f"grasp {args.index} of {len(result.grasps)} (model {result.grasps[args.index].model.number})"


def run_simulate_command(
    args: argparse.Namespace,
    settings: dict[str, Any],
    pose: Any,
    say: Callable[[str], None],
    warn: Callable[[str], None],
) -> None:
    """Simulate the grasp; print the verdict (or the JSON), write the JSON and the picture."""
    from ..core.robot import octarm  # deferred: numpy (see cli)
    from ..objects.loading import load_object  # deferred: trimesh
    from ..physics.picture import plot_hold  # deferred: matplotlib when it draws

    simulation = _settings(args)
    robot = settings.pop("robot") or octarm()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # a non-watertight mesh is said in the notes (its mass, its cylinder)
        obj = load_object(args.mesh, pose=pose)
    for note in obj.warnings:
        warn(f"warning: {note}")
    run = _check_from_file if args.grasps else _check_from_search
    check, label = run(args, obj, robot, settings, simulation)
    if check is None:  # infeasible: the reason is the label
        out = {"object": obj.name, "status": "infeasible", "reason": label, "settings": simulation.to_dict()}
        if args.plot:
            warn(f"warning: no picture written to {args.plot}: {label}")
    else:
        checked = check.to_dict(not args.no_timing)
        out = {"object": obj.name, "status": "ok", "grasp": label, "settings": simulation.to_dict(), **checked}
        if args.plot:
            plot_hold(check, args.plot, f"{obj.name}: {label}")
    text = json.dumps(out, indent=2, allow_nan=False)
    if args.json == "-":
        say(text)
    elif args.json:
        write_atomic(args.json, (text + "\n").encode())
    if args.json != "-":
        say(f"{obj.name}: infeasible: {label}" if check is None else f"{obj.name}: {label}: {check.table()}")
