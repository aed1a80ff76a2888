"""A graspability map: where in the workspace the arm can grasp an object.

:func:`reach_map` places the object's grasp point (the given one, else its
centre of mass) at every point of a grid over a box, in ``rotations``
orientations each (turns about the base frame's z axis by ``2 pi k / K``,
k = 0..K-1, after the object's ``rotation``: the one given, else a TOML
file's own), and runs the grasp search
for each as one batch job (:func:`batch.run_batch`: in this process or on
Dask, resumable, locked).  The output is a batch output whose records are a
summary of each search::

    {"at": [30.0, 37.5, 60.0], "rotation": [0.0, 0.0, 1.5708], "status": "ok",
     "grasps": 3, "epsilon": 0.019, "load_margin": 1.2, "force_closure": true,
     "payload_N": 17.2, "safety_factor": 2.3, "holds": true,
     "model": 1, "seconds": 0.8, "file": "...", "key": "..."}

(``epsilon``, ``load_margin``, ``force_closure``, ``payload_N``,
``safety_factor``, ``holds``, ``model``: of the best grasp, null without one;
``error`` or ``reason`` when the record has one).  Its header carries
``"records": "reach"``, so that a grasp batch and a map never resume into
each other's file.  A point is *graspable* when at least one of its
orientations has a grasp that holds the object (status ok: every grasp of a
weightless one, ``mass=0``).  :func:`plot_reach` draws the map as
slices through the workspace: one panel per z level, the points coloured
by their best grasp's epsilon (a circle: graspable; a cross: searched, no
grasp that holds; a hollow square: not decided, an error or a partial search), the
arm's base and the circle of its reach at that height.

The world (``world``) goes with the object: obstacles in its frame (files, and a TOML
file's ``[[obstacle]]`` tables) are placed with it at every point, and a support lies under
it at every point.

The search uses :data:`REACH_PLANES` cutting planes by default (32, not the
256 of ``grasp``): a map runs hundreds of searches, and the principal axes'
planes, always cut, carry most objects' best grasps.
"""

from __future__ import annotations

import functools
import io
import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable

import numpy as np
from scipy.spatial.transform import Rotation

from ..core.errors import InputError
from ..core.limits import MAX_COORDINATE_CM, MAX_MESH_BYTES, bounded_vector, regular_file_size
from ..core.problem import read_toml, vector3
from ..core.robot import Robot, octarm
from ..objects.loading import object_table
from ..objects.pose import Pose
from ..objects.world import World
from ..runtime.atomicio import write_atomic
from .batchfile import check_output
from .jobs import Job, job_keys
from .runner import Engine, run_batch, run_job, run_options

#: Cutting planes of a map's searches unless given.
REACH_PLANES = 32
#: Most grid points times orientations of one map.
MAX_REACH_JOBS = 100_000


def grid_points(box: Any, step: float) -> np.ndarray:
    """The grid over a box: every ``min + i * step`` up to ``max`` on each axis (both ends
    included when the step divides the side), x slowest.

    Parameters
    ----------
    box : (6,) float
        XMIN XMAX YMIN YMAX ZMIN ZMAX, cm.
    step : float
        cm, > 0.

    Returns
    -------
    (n, 3) float, cm.
    """
    values = [float(v) for v in box]
    if len(values) != 6 or not all(math.isfinite(v) for v in values):
        raise InputError(f"the box must be six finite numbers XMIN XMAX YMIN YMAX ZMIN ZMAX, got {box!r}")
    if isinstance(step, bool) or not isinstance(step, (int, float)) or not (math.isfinite(step) and step > 0):
        raise InputError(f"the step must be a positive number of cm, got {step!r}")
    counts = []
    for name, low, high in zip("xyz", values[0::2], values[1::2]):
        if high < low:
            raise InputError(f"the box's {name} range is empty: {low:g} > {high:g}")
        bounded_vector([low, high, 0.0], f"the box's {name} range (cm)", MAX_COORDINATE_CM)
        counts.append(int(math.floor((high - low) / step + 1e-9)) + 1)
    total = math.prod(counts)  # checked before the grid is made (a 1000 cm box at 1 cm was 7.5 GiB)
    if total > MAX_REACH_JOBS:
        raise InputError(
            f"the box holds {' x '.join(map(str, counts))} = {total} grid points at a step of {step:g} cm (at most "
            f"{MAX_REACH_JOBS} searches in a map): a larger --step or a smaller --box"
        )
    axes = [low + step * np.arange(count) for low, count in zip(values[0::2], counts)]
    return np.array(np.meshgrid(*axes, indexing="ij")).reshape(3, -1).T


def turns(rotations: int) -> list[float]:
    """The turns about the base frame's z axis of a map's orientations: ``2 pi k / rotations``, rad."""
    if isinstance(rotations, bool) or not isinstance(rotations, int) or not 1 <= rotations <= 360:
        raise InputError(f"rotations must be an integer in [1, 360], got {rotations!r}")
    return (2 * math.pi * np.arange(rotations) / rotations).tolist()


def reach_jobs(
    mesh: str | Path, points: np.ndarray, rotations: int, rotation: Any = None, grasp_point: Any = None
) -> list[Job]:
    """One job per (point, orientation), point-major: the object turned about z after its own
    ``rotation`` (rad), its grasp point ``at`` the point; a given ``grasp_point`` (cm, in the frame
    of the object rotated by ``rotation`` but not moved) turns with it."""
    own = Rotation.from_rotvec(np.zeros(3) if rotation is None else np.asarray(rotation, dtype=float))
    orientations = []
    for angle in turns(rotations):
        turn = Rotation.from_rotvec([0.0, 0.0, angle])
        pose = {"rotation": (turn * own).as_rotvec().tolist()}
        if grasp_point is not None:
            pose["grasp_point"] = turn.apply(np.asarray(grasp_point, dtype=float)).tolist()
        orientations.append(pose)
    if len(points) * len(orientations) > MAX_REACH_JOBS:
        raise InputError(f"the map has {len(points) * len(orientations)} searches (at most {MAX_REACH_JOBS})")
    return [Job(Path(mesh), {"at": [float(v) for v in p], **o}) for p in points for o in orientations]


def base_rotation(mesh: str | Path, rotation: Any = None) -> Any:
    """The rotation the turns start from: ``rotation`` if given, else a TOML ``[object]``'s own
    (the map turns the object as the file poses it), else None; a missing file is an InputError."""
    regular_file_size(mesh, MAX_MESH_BYTES, "mesh")
    if rotation is not None or Path(mesh).suffix.lower() != ".toml":
        return rotation
    _, table = object_table(read_toml(mesh), Path(mesh))
    return vector3(table["rotation"], "object.rotation") if "rotation" in table else None


def reach_summary(record: dict[str, Any], job: Job) -> dict[str, Any]:
    """A map's record of one search: where, how, and its best grasp's quality (null without one)."""
    grasps = record.get("grasps") or []
    best = grasps[0] if grasps else None
    quality = best["quality"] if best is not None else {}
    summary: dict[str, Any] = {
        "at": job.own["at"],
        "rotation": job.own["rotation"],
        "status": record["status"],
        "grasps": len(grasps),
        "epsilon": quality.get("epsilon"),
        "load_margin": quality.get("load_margin"),
        "force_closure": quality.get("force_closure"),
        "payload_N": quality.get("payload_N"),
        "safety_factor": quality.get("safety_factor"),
        "holds": quality.get("holds"),
        "model": best["model"] if best is not None else None,
    }
    for key in ("reason", "error", "seconds"):
        if record.get(key) is not None:
            summary[key] = record[key]
    return summary


def _last_records(out: Path) -> dict[str, dict[str, Any]]:
    """The last record of every key in a batch output."""
    found: dict[str, dict[str, Any]] = {}
    with open(out, "rb") as handle:
        for line in handle:
            try:
                entry = json.loads(line)
            except ValueError:
                continue
            if isinstance(entry, dict) and isinstance(entry.get("key"), str):
                found[entry["key"]] = entry
    return found


@dataclass
class ReachMap:
    """A graspability map.

    Attributes
    ----------
    points : (n, 3) float
        The grid, cm.
    rotations : int
        Orientations per point (turns about z).
    records : list of dict or None
        Point-major, ``len(points) * len(orientations)``: each job's last
        record in the output (None: not in it, e.g. a run stopped early).
    written : list of dict
        The records this run wrote.
    """

    points: np.ndarray
    rotations: int
    records: list[dict[str, Any] | None]
    written: list[dict[str, Any]]

    def per_point(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """(graspable (n,) bool, best epsilon (n,) float (NaN: none), orientations with a
        grasp that holds (n,) int, decided (n,) bool: graspable, or every orientation searched
        completely).  A grasp holds (status ok) when its safety factor reaches the run's; every
        grasp of a weightless object holds."""
        k = self.rotations
        rows = [self.records[i * k : (i + 1) * k] for i in range(len(self.points))]
        counts = np.array([sum(bool(r and r["status"] == "ok") for r in row) for row in rows])
        # A best grasp whose epsilon was not computed (null: qhull failed) gives no figure.
        epsilons = [
            [r["epsilon"] for r in row if r and r["status"] == "ok" and r["epsilon"] is not None] for row in rows
        ]
        best = np.array([max(values, default=math.nan) for values in epsilons])
        finished = ("ok", "infeasible")
        decided = np.array([all(r is not None and r["status"] in finished for r in row) for row in rows])
        return counts > 0, best, counts, decided | (counts > 0)

    def draw(self, path: str | Path, reach_cm: float, name: str) -> None:
        """:func:`plot_reach` of the map to ``path``, with the arm's reach (cm) and the object's name."""
        graspable, best, counts, decided = self.per_point()
        plot_reach(self.points, graspable, best, counts, decided, self.rotations, reach_cm, name, path)


def reach_map(
    mesh: str | Path,
    box: Any,
    step: float,
    out: str | Path,
    rotations: int = 1,
    robot: Robot | None = None,
    rotation: Any = None,
    grasp_point: Any = None,
    units: str | None = None,
    timing: bool = True,
    scheduler: Any = None,
    plot: str | Path | None = None,
    progress: bool = False,
    on_record: Callable[[dict[str, Any]], None] | None = None,
    on_message: Callable[[str], None] | None = None,
    force: bool = False,
    retry_errors: bool = False,
    scale: float | None = None,
    dashboard: str | None = None,
    world: World | None = None,
    **settings: Any,
) -> ReachMap:
    """Map where the object can be grasped (the module docstring): one search per grid point
    and orientation, recorded in ``out`` (a batch output: resumable), drawn to ``plot``.

    Parameters
    ----------
    mesh, box, step : str or Path, (6,) float, float
        A mesh or TOML ``[object]`` file; XMIN XMAX YMIN YMAX ZMIN ZMAX of the grasp point, and the grid step, cm.
    out, plot : str or Path
        The JSONL output (see the module docstring); the picture's file (:func:`plot_reach`), optional.
    rotations : int
        Orientations per point: turns about z spread evenly over a full turn.
    robot, rotation, grasp_point, units, scale
        The arm; the object's rotation before the turns (rad); its grasp point (cm, in the
        frame of the object rotated but not moved); the mesh's units and scale factor.
    scheduler, progress, on_record, on_message, force, retry_errors, timing, dashboard
        As for :func:`batch.grasp_batch`.
    world : World, optional
        What surrounds the object, with it at every point (:func:`map_world`).
    **settings
        :class:`options.GraspOptions` fields (``planes`` default :data:`REACH_PLANES`).

    Returns
    -------
    ReachMap
    """
    settings.setdefault("planes", REACH_PLANES)
    world = map_world(world)
    pose = Pose(units=units, scale=scale)  # the jobs give the rest
    engine, options = Engine.prepare(scheduler, settings, dashboard)
    points = grid_points(box, step)
    jobs = reach_jobs(mesh, points, rotations, base_rotation(mesh, rotation), grasp_point)
    header = dict(run_options(options, robot, pose, world), records="reach")
    out = check_output(out)
    keywords = {"robot": robot, "pose": pose, "settings": settings, "timing": timing, "world": world}
    work = functools.partial(run_job, summary=reach_summary, **keywords)
    written = run_batch(jobs, out, header, work, engine, on_record, force, retry_errors, progress, on_message)
    found = _last_records(out)
    result = ReachMap(points, rotations, [found.get(k) for k in job_keys(jobs)], written)
    if plot is not None:
        result.draw(plot, (robot if robot is not None else octarm()).reach, Path(mesh).stem)
    return result


def map_world(world: World | None) -> World | None:
    """The world of a map, checked: its obstacles are in the object's frame and placed with it at
    every point (as a TOML file's ``[[obstacle]]`` tables are), its support lies under the object
    at every point; a support at a fixed height is refused (the map moves the object in z)."""
    if world is not None and world.support is not None and world.support is not True:
        raise InputError(
            f"reach moves the object in z: a support at height {world.support:g} cm would cut through the object "
            "or lie below it at most grid points (a support without a height lies under the object at every point)"
        )
    return world


def _pyplot() -> Any:
    # Deferred: matplotlib costs about 0.4 s to import; only the picture needs it.
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _panel(ax: Any, xy: np.ndarray, marks: tuple[np.ndarray, ...], k: int, reach_cm: float, z: float, norm: Any):
    """One z level: the points by kind, the base and the reach circle at this height."""
    graspable, best, counts, decided = marks
    none, open_ = decided & ~graspable, ~decided
    ax.scatter(*xy[none].T, marker="x", c="0.55", s=30, label="no grasp")
    ax.scatter(*xy[open_].T, marker="s", facecolors="none", edgecolors="0.4", s=30, label="not decided")
    shown = ax.scatter(*xy[graspable].T, c=best[graspable], cmap="viridis", norm=norm, s=60, edgecolors="k")
    if k > 1:
        for (x, y), n in zip(xy[graspable], counts[graspable]):
            ax.annotate(f"{n}/{k}", (x, y), textcoords="offset points", xytext=(0, 6), ha="center", fontsize=7)
    ax.scatter([0.0], [0.0], marker="^", c="k", s=90, label="arm base (0, 0)")
    span = np.vstack([xy, [[0.0, 0.0]]])
    pad = max(5.0, 0.08 * float(np.ptp(span, axis=0).max()))
    low, high = span.min(axis=0) - pad, span.max(axis=0) + pad
    corner = float(np.hypot(*np.maximum(np.abs(low), np.abs(high))))
    if abs(z) < reach_cm and math.sqrt(reach_cm**2 - z**2) < corner:  # the reach's edge shows in the panel
        r = math.sqrt(reach_cm**2 - z**2)
        t = np.linspace(0, 2 * math.pi, 200)
        ax.plot(r * np.cos(t), r * np.sin(t), "k--", lw=0.8, label=f"reach {reach_cm:g} cm")
    ax.set_xlim(low[0], high[0])
    ax.set_ylim(low[1], high[1])
    ax.set_aspect("equal")
    ax.set_title(f"z = {z:g} cm")
    ax.set_xlabel("x (cm)")
    ax.set_ylabel("y (cm)")
    return shown


def plot_reach(
    points: np.ndarray,
    graspable: np.ndarray,
    best_epsilon: np.ndarray,
    counts: np.ndarray,
    decided: np.ndarray,
    rotations: int,
    reach_cm: float,
    name: str,
    path: str | Path,
) -> Path:
    """Write the map as slices through the workspace, one panel per z level (PNG).

    Parameters
    ----------
    points : (n, 3) float
        Grid points, cm.
    graspable, decided : (n,) bool
        A grasp in some orientation; every orientation searched completely.
    best_epsilon : (n,) float
        The best grasp's epsilon over the orientations (NaN: no grasp).
    counts : (n,) int
        Orientations with a grasp, of ``rotations``.
    reach_cm : float
        The arm's reach (the circle drawn at each height).
    name : str
    path : str or Path
    """
    plt = _pyplot()
    levels = np.unique(points[:, 2])
    columns = min(4, len(levels))
    rows = math.ceil(len(levels) / columns)
    fig, axes = plt.subplots(rows, columns, figsize=(4.2 * columns + 1.2, 4.0 * rows + 0.6), squeeze=False)
    top = float(np.nanmax(best_epsilon)) if np.any(graspable) else 0.0
    norm = plt.Normalize(0.0, max(top, 1e-3))
    marks = (graspable, np.nan_to_num(best_epsilon), counts, decided)
    shown = None
    for ax, z in zip(axes.ravel(), levels):
        at = points[:, 2] == z
        shown = _panel(ax, points[at, :2], tuple(m[at] for m in marks), rotations, reach_cm, float(z), norm)
    for ax in axes.ravel()[len(levels) :]:
        ax.set_visible(False)
    handles, labels = axes[0, 0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=len(labels), fontsize=8, frameon=False)
    fig.colorbar(shown, ax=axes.ravel().tolist(), label="best grasp's epsilon (Ferrari-Canny)", shrink=0.8)
    turned = f", {rotations} turns about z" if rotations > 1 else ""
    fig.suptitle(f"{name}: graspable at {int(graspable.sum())} of {len(points)} grid points{turned}")
    image = io.BytesIO()
    try:
        fig.savefig(image, dpi=100, format=Path(path).suffix.lstrip(".").lower() or "png")
    except ValueError as exc:
        raise InputError(f"cannot write {path}: {str(exc).splitlines()[0]}") from None
    finally:
        plt.close(fig)
    write_atomic(path, image.getvalue())
    return Path(path)
