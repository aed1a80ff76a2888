"""The ``octgrasp`` command line's arguments: one parser per command, and
the argument types that turn a bad value into a one-line usage error.

Kept free of numpy and the solvers, so that ``octgrasp --help`` and an
argument error answer at once (:mod:`cli` runs the commands).
"""

from __future__ import annotations

import argparse
import difflib
import math
import re
from typing import Any

from ..core.errors import InputError
from ..core.options import (
    GRASP_OBJECTIVES,
    METHODS,
    OBJECTIVES,
    STARTS_WITH_MAP,
    STARTS_WITHOUT_MAP,
    STARTS_WITHOUT_SEEDS,
    check_address,
)
from ..version import VERSION

#: The ``--units`` choices (objects.UNITS; repeated here so that --help imports no numpy).
UNIT_CHOICES = ("mm", "cm", "m")
SCENE_HELP = "write a 3-D scene of {what}: PATH.glb (glTF) or PATH.html (opens offline in a browser)"


#: A negative number as a command line writes it: -1, -0.5, -.5, -1e-3, -2.5E+4.
NEGATIVE_NUMBER = re.compile(r"^-(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?$")


class CommandParser(argparse.ArgumentParser):
    """argparse that reports a usage error as one line and exit code 2, an unknown option with
    the command's nearest one (``--plnaes``: did you mean --planes?)."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        # argparse takes "-1e-3" for an option (its pattern knows -1 and -.5, not exponents), so
        # "--gravity 0 0 -1e-3" was "expected 3 arguments": negative numbers in every notation
        self._negative_number_matcher = NEGATIVE_NUMBER

    def error(self, message: str) -> None:  # type: ignore[override]
        raise InputError(message)

    def parse_args(self, args: Any = None, namespace: Any = None) -> argparse.Namespace:  # type: ignore[override]
        parsed, extras = self.parse_known_args(args, namespace)
        if extras:
            self.error(f"unrecognized arguments: {' '.join(extras)}{self._nearest(parsed, extras)}")
        return parsed

    def _nearest(self, parsed: argparse.Namespace, extras: list[str]) -> str:
        """`` (did you mean --x?)`` for the first unknown option near one of the command's."""
        commands = next((a.choices for a in self._actions if isinstance(a, argparse._SubParsersAction)), {})
        parser = commands.get(getattr(parsed, "command", None), self)
        known = [o for a in parser._actions for o in a.option_strings if o.startswith("--")]
        for extra in extras:
            if extra.startswith("--"):
                near = difflib.get_close_matches(extra.split("=", 1)[0], known, n=1, cutoff=0.7)
                if near:
                    return f" (did you mean {near[0]}?)"
        return ""


def number(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number: {text!r}") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"not a finite number: {text!r}")
    return value


def count(text: str, least: int = 0) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not an integer: {text!r}") from None
    if value < least:
        raise argparse.ArgumentTypeError(f"must be >= {least}: {text!r}")
    return value


def positive(text: str) -> int:
    """An integer >= 1 (planes, workers, rotations, a model number)."""
    return count(text, least=1)


def path_text(text: str) -> str:
    if not text:
        raise argparse.ArgumentTypeError("an empty path (give a file name, or - for stdout where allowed)")
    return text


def host_port(text: str) -> str:
    """HOST:PORT to listen on (:func:`options.check_address`)."""
    try:
        return check_address(text, "the address")
    except InputError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


def pin_value(text: str) -> tuple[int, float]:
    index, sep, value = text.partition("=")
    if not sep:
        raise argparse.ArgumentTypeError(f"not INDEX=VALUE: {text!r}")
    try:
        return int(index), number(value)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not INDEX=VALUE: {text!r}") from None


def add_problem_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("problem", help="problem file (TOML)")
    p.add_argument("--robot", help="arm description (TOML) replacing the problem's [robot]")
    p.add_argument(
        "--starts",
        type=count,
        default=None,
        help=f"Sobol starts besides the closed-form seeds, used as given (default {STARTS_WITH_MAP} where a family "
        f"map covers the problem, {STARTS_WITHOUT_MAP} otherwise, {STARTS_WITHOUT_SEEDS} where there is no "
        "closed-form seed; 0 is refused where none can exist: the OctArm's Model 3 and special situation)",
    )
    p.add_argument("--seed", type=count, default=0, help="seed of the Sobol starts (default 0)")
    p.add_argument("--json", type=path_text, metavar="PATH", help="write JSON to PATH, or - for stdout")


def add_solve(sub: Any) -> None:
    s = sub.add_parser("solve", help="grasping configurations for one object circle")
    add_problem_arguments(s)
    s.add_argument("--method", default="nlp", help=f"one of {', '.join(METHODS)} (default nlp)")
    s.add_argument(
        "--objective",
        default="feasible",
        help=f"one of {', '.join(OBJECTIVES)} (default feasible; the others need --method nlp)",
    )
    s.add_argument("--pin-k1", type=number, help="fix section 1's curvature (1/cm)")
    s.add_argument("--pin-phi1", type=number, help="fix section 1's orientation (rad)")
    s.add_argument(
        "--pin",
        type=pin_value,
        action="append",
        default=[],
        metavar="INDEX=VALUE",
        help="fix any variable before the circle, by flat index into [k1, s1, phi1, k2, ...] (repeatable)",
    )
    s.add_argument("--time-limit", type=number, metavar="S", help="stop after S seconds with status partial")
    s.add_argument(
        "--plot",
        type=path_text,
        metavar="PNG",
        help="write a PNG of the solutions in two projections (with --approach: of the path)",
    )
    s.add_argument(
        "--reference",
        metavar="K1,S1,PHI1,...|FILE",
        help="objective near: the configuration to be near (3n numbers, or a JSON/TOML file with a config array)",
    )
    s.add_argument(
        "--approach",
        action="store_true",
        help="also plan a path to the grasp that does not push through the object (the JSON's stats.approach)",
    )
    s.add_argument(
        "--object",
        metavar="MESH|OBJECT.toml",
        help="the object the approach avoids (default: the circle's disc, one arm width thick)",
    )
    s.add_argument("--scene", metavar="PATH", help=SCENE_HELP.format(what="the first solution and its circle"))
    s.add_argument("--start", metavar="K1,S1,PHI1,...|FILE", help="the approach's start (default: the straight arm)")


def add_track(sub: Any) -> None:
    t = sub.add_parser(
        "track", help="re-plan the nearest grasp as the object moves: one JSON circle per line in, one answer out"
    )
    t.add_argument("--robot", help="arm description (TOML); the OctArm by default")
    t.add_argument("--model", type=positive, default=1, help="grasping model (default 1)")
    t.add_argument("--special", action="store_true", help="Model 1's special situation")
    t.add_argument(
        "--reference",
        metavar="K1,S1,PHI1,...|FILE",
        help="a standing reference (default: stay near the last grasp found)",
    )
    t.add_argument("--starts", type=count, default=16, help="Sobol starts of a full search without a map")


def add_compare(sub: Any) -> None:
    c = sub.add_parser("compare", help="every method on one problem, in one run")
    add_problem_arguments(c)
    c.add_argument("--plot", type=path_text, metavar="PNG", help="write the families map (k1, phi1) to PNG")


def add_weight_options(g: argparse.ArgumentParser) -> None:
    """The object's mass or density and the safety factor a grasp must reach."""
    weight = g.add_mutually_exclusive_group()
    weight.add_argument(
        "--mass",
        type=number,
        metavar="KG",
        help="the object's mass, kg (0: weightless; default: the file's, else --density)",
    )
    weight.add_argument(
        "--density",
        type=number,
        metavar="KG_M3",
        help="the object's density, kg/m^3, times its volume (default: the file's, else 1000)",
    )
    g.add_argument(
        "--safety",
        type=number,
        default=2.0,
        metavar="S",
        help="a grasp holds when its payload is S times the weight (default 2)",
    )


def add_grasp_options(g: argparse.ArgumentParser, planes: int = 256) -> None:
    g.add_argument("--robot", help="arm description (TOML); the OctArm by default")
    g.add_argument(
        "--planes", type=positive, default=planes, help=f"spiral cutting planes besides the principal axes' ({planes})"
    )
    g.add_argument("--wrap", type=number, default=0.7, help="wrap at least a*pi*r, a in (0, 2] (default 0.7)")
    g.add_argument(
        "--wrap-rule", default="at-least", help="at-least (default) or paper (sum s_min <= a pi r <= sum s_max)"
    )
    g.add_argument(
        "--method",
        default="nlp",
        help=f"one of {', '.join(METHODS)} (default nlp): where the configurations come from; Model 1 takes the "
        "exact (k1, s1) grid's with nlp and exact, the paper's sweep with sweep (stats.member_sources)",
    )
    g.add_argument(
        "--objective",
        default="max-wrap",
        help=f"one of {', '.join(GRASP_OBJECTIVES)} (default max-wrap; feasible chooses alike, every configuration "
        "wrapping the most); min-s1 needs --method nlp",
    )
    g.add_argument("--top", type=positive, default=5, help="grasps to report: the first of the ranking (default 5)")
    g.add_argument(
        "--max-solves", type=count, metavar="N", help="search at most N (circle, model) pairs (status partial)"
    )
    g.add_argument("--friction", type=number, default=0.5, metavar="MU", help="friction coefficient mu (default 0.5)")
    add_weight_options(g)
    g.add_argument(
        "--gravity", type=number, nargs=3, default=(0.0, 0.0, -1.0), metavar=("GX", "GY", "GZ"),
        help="direction of the object's weight, base frame (default 0 0 -1)",
    )  # fmt: skip
    g.add_argument(
        "--workers", type=positive, metavar="N",
        help="processes of the search, or with --scheduler local of the cluster (default: one per usable CPU)",
    )  # fmt: skip
    g.add_argument("--quiet", action="store_true", help="no progress bar (there is one only when stderr is a terminal)")
    g.add_argument("--time-limit", type=number, metavar="S", help="stop searching after S seconds (status partial)")
    add_pose_options(g)
    add_world_options(g)


def add_pose_options(g: argparse.ArgumentParser) -> None:
    """The object's pose (:class:`objects.pose.Pose`): grasp point, units, scale, translation or at, rotation."""
    g.add_argument(
        "--grasp-point",
        type=number,
        nargs=3,
        metavar=("X", "Y", "Z"),
        help="point the planes pass through, base frame, cm (default: centre of mass; with --at: "
        "of the object rotated but not yet moved)",
    )
    g.add_argument(
        "--units", choices=UNIT_CHOICES, help="unit of the mesh's coordinates (default: the file's, else cm)"
    )
    g.add_argument(
        "--scale",
        type=number,
        metavar="F",
        help="multiply the mesh's coordinates (a primitive's sizes) by F, with --units and before the pose "
        "(default: the file's, else 1)",
    )
    pose = g.add_mutually_exclusive_group()
    pose.add_argument("--translate", type=number, nargs=3, metavar=("X", "Y", "Z"), help="object translation, cm")
    pose.add_argument(
        "--at",
        type=number,
        nargs=3,
        metavar=("X", "Y", "Z"),
        help="put the object's grasp point here, cm (instead of --translate; for the OctArm: --at 30 37.5 60)",
    )
    g.add_argument("--rotate", type=number, nargs=3, metavar=("RX", "RY", "RZ"), help="object rotation vector, rad")


def add_world_options(g: Any) -> None:
    """The world around the object: obstacles, a support, the clearance, a scene's target."""
    g.add_argument(
        "--obstacle", action="append", metavar="PATH",
        help="a mesh the arm's whole tube stays clear of, in the object's frame and units, placed with it "
        "(repeatable)",
    )  # fmt: skip
    g.add_argument(
        "--support", nargs="?", const=True, type=number, metavar="Z",
        help="a slab 2 cm thick under the object's lowest point, 3 times its footprint (with Z: its top at "
        "height Z cm)",
    )  # fmt: skip
    g.add_argument("--clearance", type=number, metavar="CM", help="least distance from every obstacle, cm (default 0)")
    g.add_argument("--target", metavar="NAME", help="in a scene file (GLB, glTF, OBJ): the geometry to grasp")


#: Planes of each search of a reach map (reach.REACH_PLANES; repeated: no numpy here).
REACH_PLANES = 32
SCHEDULER_HELP = (
    "run the jobs on Dask: 'local' starts a LocalCluster of --workers processes (default: one per CPU this "
    "process may use), an address (tcp://host:8786, tls://host:8786 with Dask's TLS settings) uses that cluster "
    "(default: one job after another in this process)"
)


def add_batch_outputs(p: argparse.ArgumentParser) -> None:
    """The output file of ``batch`` and ``reach``, how it resumes, and the engine."""
    p.add_argument(
        "--out", required=True, type=path_text, metavar="JSONL", help="output file (lines already there are kept)"
    )
    p.add_argument("--force", action="store_true", help="resume an output made with other options")
    p.add_argument("--retry-errors", action="store_true", help="redo the jobs recorded as errors")
    p.add_argument("--scheduler", metavar="local|ADDRESS", help=SCHEDULER_HELP)
    p.add_argument(
        "--dashboard",
        type=host_port,
        metavar="HOST:PORT",
        help="where --scheduler local's dashboard listens (default 127.0.0.1, a free port: this machine only; "
        "0.0.0.0:8787 for every interface)",
    )


def add_batch(sub: Any) -> None:
    """The ``batch`` parser: its inputs and outputs, and the options it shares with ``grasp``."""
    b = sub.add_parser("batch", help="grasps of many objects or jobs, one JSON line each (resumable, Dask)")
    b.add_argument(
        "objects", help="a folder of objects, a glob pattern, or a job manifest (.jsonl or .csv, one job a line)"
    )
    add_batch_outputs(b)
    add_grasp_options(b)


def add_reach(sub: Any) -> None:
    """The ``reach`` parser: the grid, its outputs, and the options it shares with ``grasp``
    (``--planes`` defaults to 32 here: reach.REACH_PLANES)."""
    r = sub.add_parser(
        "reach",
        help="a graspability map: the grasp search with the object at every point of a grid (and turns about z)",
        description="Places the object's grasp point at every grid point of the box (in --rotations turns about z) "
        "and searches each for grasps, as batch jobs; --planes is 32 here unless given.",
    )
    r.add_argument("mesh", help="mesh file or TOML with an [object] table")
    r.add_argument(
        "--box", type=number, nargs=6, required=True, metavar=("XMIN", "XMAX", "YMIN", "YMAX", "ZMIN", "ZMAX"),
        help="where the grasp point goes, base frame, cm",
    )  # fmt: skip
    r.add_argument("--step", type=number, required=True, metavar="S", help="grid step, cm")
    r.add_argument("--rotations", type=positive, default=1, metavar="K", help="turns about z per point: 2 pi k / K (1)")
    r.add_argument(
        "--plot", type=path_text, metavar="PNG", help="write the map: one panel per z level, coloured by best epsilon"
    )
    add_batch_outputs(r)
    add_grasp_options(r, planes=REACH_PLANES)


def add_simulate(sub: Any) -> None:
    """The ``simulate`` parser: the object, which grasp, the load and the actuation, the simulation's
    settings, and the options it shares with ``grasp`` (the search that finds the grasp)."""
    m = sub.add_parser(
        "simulate",
        help="does a grasp hold its object? the arm as a Cosserat rod in PyElastica (the [physics] extra)",
        description="Finds the object's grasps (or reads them from --grasps) and simulates grasp --index holding "
        "the object under gravity: the arm a Cosserat rod clamped at its base, squeezing with the sections on the "
        "object, the object a rigid cylinder (the grasp's circle; other shapes are approximated by it).",
    )
    m.add_argument("mesh", help="mesh file or TOML with an [object] table")
    m.add_argument("--index", type=count, default=0, metavar="I", help="which grasp, 0 = the best (default 0)")
    m.add_argument(
        "--grasps", type=path_text, metavar="JSON",
        help="take the grasp from this output of octgrasp grasp --json (of the same object and pose) instead of "
        "searching again",
    )  # fmt: skip
    actuation = m.add_mutually_exclusive_group()
    actuation.add_argument(
        "--squeeze", type=number, metavar="N",
        help="the actuation as a target total normal force before the weight, N (default: 2 x the least "
        "squeeze the hold analysis predicts)",
    )  # fmt: skip
    actuation.add_argument(
        "--tighten", type=number, metavar="F",
        help="the actuation as how much tighter than the grasp's the squeezing sections' rest curvature is "
        "(0.02: 2 %%)",
    )  # fmt: skip
    m.add_argument(
        "--hold-squeeze", action="store_true",
        help="keep correcting the actuation while the weight is on so that the squeeze stays the target (a "
        "force-controlled grasp, as the prediction assumes; default: the actuation stays as reached before the weight)",
    )  # fmt: skip
    m.add_argument("--seconds", type=number, default=2.0, metavar="S", help="simulated time with the weight on (2)")
    m.add_argument(
        "--stiffness", type=number, default=20.0, metavar="EI",
        help="the arm's bending stiffness, N m^2 (default 20, assumed: no source gives the OctArm's)",
    )  # fmt: skip
    m.add_argument("--time-step", type=number, default=1e-4, metavar="DT", help="simulation time step, s (1e-4)")
    m.add_argument("--json", type=path_text, metavar="PATH", help="write JSON to PATH, or - for stdout")
    m.add_argument(
        "--plot", type=path_text, metavar="PNG", help="write the slip and the contact forces over time to PNG"
    )
    add_grasp_options(m)


def build_parser() -> argparse.ArgumentParser:
    parser = CommandParser(
        prog="octgrasp", description="Grasping configurations of continuum arms (Li & Xiao), as an NLP."
    )
    parser.add_argument("--version", action="version", version=f"octgrasp {VERSION}")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=CommandParser)
    add_solve(sub)
    add_track(sub)
    add_compare(sub)
    g = sub.add_parser("grasp", help="grasps of a 3-D object (mesh file or TOML [object])")
    g.add_argument("mesh", help="mesh file (STL, OBJ, PLY, GLB/GLTF ...) or TOML with an [object] table")
    g.add_argument("--json", type=path_text, metavar="PATH", help="write JSON to PATH, or - for stdout")
    g.add_argument(
        "--plot",
        type=path_text,
        metavar="PNG",
        help="write a PNG of the best grasp in two projections (with --approach: of the path)",
    )
    g.add_argument(
        "--approach",
        action="store_true",
        help="also plan a path to the best grasp that does not push through the object (the JSON's stats.approach)",
    )
    g.add_argument(
        "--approach-grasp", type=count, metavar="I", help="with --approach: plan to grasp I of the ranking (default 0)"
    )
    g.add_argument("--start", metavar="K1,S1,PHI1,...|FILE", help="the approach's start (default: the straight arm)")
    g.add_argument("--scene", metavar="PATH", help=SCENE_HELP.format(what="the best grasp, the object and its circle"))
    add_grasp_options(g)
    add_batch(sub)
    add_reach(sub)
    add_simulate(sub)
    for command in sub.choices.values():
        command.add_argument(
            "--no-timing",
            action="store_true",
            help="leave wall times out of the JSON (equal seeds then give equal bytes)",
        )
        command.add_argument(
            "--debug", action="store_true", help="on an internal error (a bug), print its traceback too"
        )
    return parser
