"""Pictures: grasps and solutions in 3-D, the families map (the paper's Fig. 10), and how far
the configurations of an over-determined model miss exact tangency.

Every 3-D picture shows two views side by side: along the object circle's normal (the wrap
seen face-on) and edge-on from the side (the circle as a line: whether the arm passes through
a hole), orthographic, with one scale on all three axes and limits that contain every drawn
point, the arm's base included (:func:`axis_limits`), and one legend.

The functions take plain data (circles, configurations, meshes), not result objects, so that
the result types can offer ``.plot()`` without this module depending on them.  Each picture
has a ``*_figure`` function that returns the matplotlib figure (for inspection) and a
``plot_*`` function that writes it to PNG.  matplotlib is imported when a picture is asked
for, with the Agg backend, so that the rest of the package never needs a display.
"""

from __future__ import annotations

import io
import math
from pathlib import Path
from typing import Any, Callable, Mapping, Sequence

import numpy as np

from .atomicio import write_atomic
from .circle import ObjectCircle
from .errors import InputError
from .kinematics import backbone_points
from .problem import Problem

_MARKERS = {"nlp": ("x", 60), "exact": ("o", 40), "sweep": ("^", 40)}
#: Section colours, base first (the scenes' palette: dark grey, red, green, blue, orange).
SECTION_COLOURS = ("dimgray", "tab:red", "tab:green", "tab:blue", "tab:orange")
#: Extra room around the drawn points: a fraction of the largest extent, and the arm's radius (cm).
MARGIN, PAD_CM = 0.05, 3.0


def _pyplot() -> Any:
    # Deferred: matplotlib costs about 0.4 s to import; only pictures need it.
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def axis_limits(points: np.ndarray, margin: float = MARGIN, pad: float = PAD_CM) -> np.ndarray:
    """Limits of an equal-scale 3-D box around every point.

    Parameters
    ----------
    points : (m, 3) float
        Every drawn point, cm.
    margin : float
        Extra half-range, as a fraction of the largest extent.
    pad : float
        Extra half-range in cm (the arm's tube is drawn around its backbone).

    Returns
    -------
    (3, 2) float
        ``[lo, hi]`` per axis, cm: the bounding box's centre plus or minus one half-range on all
        three axes (half the largest extent, grown by ``margin`` and ``pad``).
    """
    points = np.asarray(points, dtype=float).reshape(-1, 3)
    lo, hi = points.min(axis=0), points.max(axis=0)
    half = float((hi - lo).max()) / 2 * (1 + margin) + pad
    centre = (lo + hi) / 2
    return np.stack([centre - half, centre + half], axis=1)


def view_angles(direction: np.ndarray) -> tuple[float, float]:
    """matplotlib's ``(elev, azim)`` in degrees for a camera looking from ``direction`` ((3,),
    towards the centre)."""
    d = np.asarray(direction, dtype=float) / np.linalg.norm(direction)
    return math.degrees(math.asin(float(np.clip(d[2], -1, 1)))), math.degrees(math.atan2(d[1], d[0]))


def views(circle: ObjectCircle | None) -> list[tuple[str, float, float]]:
    """The two views ``(title, elev, azim)``: along the circle's normal (seen from above its
    plane) and edge-on, horizontally; without a circle, an oblique view and one from above."""
    if circle is None:
        return [("oblique view", 25.0, -60.0), ("view from above (+z)", 90.0, -90.0)]
    normal = circle.normal if circle.normal[2] >= 0 else -circle.normal
    side = np.cross([0.0, 0.0, 1.0], normal)
    side = side if np.linalg.norm(side) > 1e-6 else np.array([1.0, 0.0, 0.0])
    return [
        ("along the object circle's normal", *view_angles(normal)),
        ("edge-on: the circle's plane seen from the side", *view_angles(side)),
    ]


def _ring(circle: ObjectCircle, count: int = 200) -> np.ndarray:
    """(count, 3) float: points along a circle, cm."""
    u, v = circle.basis()
    t = np.linspace(0, 2 * np.pi, count)
    return circle.center + circle.radius * (np.cos(t)[:, None] * u + np.sin(t)[:, None] * v)


def _frame(ax: Any, limits: np.ndarray, title: str, elev: float, azim: float) -> None:
    ax.set_xlim(*limits[0])
    ax.set_ylim(*limits[1])
    ax.set_zlim(*limits[2])
    ax.set_box_aspect((1.0, 1.0, 1.0))
    ax.set_proj_type("ortho")
    ax.view_init(elev=elev, azim=azim)
    e, a = math.radians(elev), math.radians(azim)
    looking = (math.cos(e) * math.cos(a), math.cos(e) * math.sin(a), math.sin(e))
    for axis, along, name in zip((ax.xaxis, ax.yaxis, ax.zaxis), looking, "xyz"):
        if abs(along) > 0.95:  # seen end-on: its tick labels would pile up in one spot
            axis.set_major_formatter("")
        axis.set_label_text("" if abs(along) > 0.95 else f"{name} (cm)")
    ax.set_title(title, fontsize=9)


def _two_views(title: str, points: list[np.ndarray], circle: ObjectCircle | None, draw: Callable[[Any], None]) -> Any:
    """A figure of two 3-D views of what ``draw(ax)`` draws, framed around ``points``."""
    plt = _pyplot()
    fig = plt.figure(figsize=(13.0, 6.8))
    limits = axis_limits(np.concatenate([np.reshape(p, (-1, 3)) for p in points]))
    for k, (label, elev, azim) in enumerate(views(circle)):
        ax = fig.add_subplot(1, 2, k + 1, projection="3d")
        draw(ax)
        _frame(ax, limits, label, elev, azim)
    handles, labels = fig.axes[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=min(4, max(1, len(labels))), fontsize=8)
    fig.suptitle(title, fontsize=10)
    fig.subplots_adjust(left=0.02, right=0.98, top=0.9, bottom=0.16, wspace=0.08)
    return fig


def _save(plt: Any, fig: Any, path: str | Path, tight: bool = False) -> Path:
    """Write a figure to PNG (or the format the suffix names), rendered in
    memory and then written atomically (:func:`atomicio.write_atomic`: a full
    disk leaves no half PNG); an unwritable path is an InputError."""
    if tight:
        fig.tight_layout()
    path = Path(path)
    image = io.BytesIO()
    try:
        fig.savefig(image, dpi=110, format=path.suffix.lstrip(".").lower() or "png")
    except ValueError as exc:  # an unknown format
        raise InputError(f"cannot write {path}: {str(exc).splitlines()[0]}") from None
    finally:
        plt.close(fig)
    write_atomic(path, image.getvalue())
    return path


def _draw_common(ax: Any, circle: ObjectCircle | None, contacts: np.ndarray | None) -> None:
    """The object circle, the contact points and the arm's base."""
    if circle is not None:
        ax.plot(
            *_ring(circle).T, color="tab:purple", lw=1.2, ls="--", label=f"object circle, r = {circle.radius:.1f} cm"
        )
    if contacts is not None and len(contacts):
        ax.scatter(*np.asarray(contacts).T, color="gold", edgecolors="black", s=30, label=f"{len(contacts)} contact(s)")
    ax.scatter([0], [0], [0], color="black", marker="s", s=30, label="arm base (0, 0, 0)")


def grasp_figure(
    mesh: Any,
    circle: ObjectCircle | None,
    config: np.ndarray | None,
    title: str,
    contacts: np.ndarray | None = None,
    max_faces: int = 4000,
    reach: float | None = None,
) -> Any:
    """The figure of :func:`plot_grasp` (matplotlib ``Figure``, two 3-D axes)."""
    # Deferred with matplotlib itself (see _pyplot).
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    faces = mesh.faces
    if len(faces) > max_faces:
        faces = faces[np.random.default_rng(0).choice(len(faces), max_faces, replace=False)]
    backbone = None if config is None else backbone_points(config, 48)
    points = [mesh.vertices, np.zeros(3)]
    points += [] if circle is None else [_ring(circle)]
    points += [] if backbone is None else [backbone]
    points += [] if contacts is None else [np.asarray(contacts)]
    straight = None if reach is None or config is not None else np.array([[0.0, 0.0, 0.0], [0.0, 0.0, reach]])
    points += [] if straight is None else [straight]

    def draw(ax: Any) -> None:
        face, edge = (0.6, 0.6, 0.65, 0.35), (0.3, 0.3, 0.3, 0.08)
        polys = Poly3DCollection(mesh.vertices[faces], facecolor=face, edgecolor=edge, linewidth=0.2, label="object")
        ax.add_collection3d(polys)
        # linewidth in points ~ tube diameter on screen: a rough, readable tube
        for i, section in enumerate([] if backbone is None else backbone):
            colour = SECTION_COLOURS[i % len(SECTION_COLOURS)]
            ax.plot(*section.T, color=colour, lw=6, alpha=0.8, solid_capstyle="round", label=f"section {i + 1}")
        if straight is not None:  # the arm's size, for scale
            ax.plot(*straight.T, color="grey", ls=":", lw=1.5, label=f"the arm held straight up ({reach:g} cm)")
        _draw_common(ax, circle, contacts)

    return _two_views(title, points, circle, draw)


def plot_grasp(
    mesh: Any,
    circle: ObjectCircle | None,
    config: np.ndarray | None,
    title: str,
    path: str | Path,
    max_faces: int = 4000,
    contacts: np.ndarray | None = None,
    reach: float | None = None,
) -> Path:
    """Write a PNG of an object, a grasp's object circle, the arm coloured by section, its
    base and contact points, in two views (see the module docstring).

    Parameters
    ----------
    mesh : trimesh.Trimesh
        The object, cm, base frame.
    circle : ObjectCircle or None
        The grasp's object circle (None: the object alone).
    config : (n, 3) float or None
        The grasp's configuration.
    title : str
    path : str or Path
    max_faces : int
        Faces drawn at most (a large mesh is subsampled for the picture only).
    contacts : (k, 3) float, optional
        Contact points, cm.
    reach : float, optional
        Without a configuration: the arm's length (cm), drawn straight up from the base for scale.
    """
    return _save(_pyplot(), grasp_figure(mesh, circle, config, title, contacts, max_faces, reach), path)


def solutions_figure(circle: ObjectCircle, configs: Sequence[np.ndarray], families: Sequence[int], title: str) -> Any:
    """The figure of :func:`plot_solutions` (matplotlib ``Figure``, two 3-D axes)."""
    cmap = _pyplot().get_cmap("tab10")
    backbones = [backbone_points(config, 32) for config in configs]

    def draw(ax: Any) -> None:
        for k, (backbone, family) in enumerate(zip(backbones, families)):
            for i, section in enumerate(backbone):
                label = f"solution {k} (family {family}); thick: on the circle" if i == 0 else None
                ax.plot(*section.T, color=cmap(k % 10), lw=2 + 2 * (i == len(backbone) - 1), label=label)
        _draw_common(ax, circle, None)

    return _two_views(title, [_ring(circle), np.zeros(3), *backbones], circle, draw)


def plot_solutions(
    circle: ObjectCircle, configs: Sequence[np.ndarray], families: Sequence[int], title: str, path: str | Path
) -> Path:
    """Write a PNG of configurations on their object circle in two views (one colour per
    configuration, thicker for the last section).

    Parameters
    ----------
    circle : ObjectCircle
    configs : list of (n, 3) float
    families : list of int
        Family label of each configuration (legend).
    title : str
    path : str or Path
    """
    return _save(_pyplot(), solutions_figure(circle, configs, families, title), path)


def family_map_figure(
    problem: Problem, map_nodes: np.ndarray | None, map_labels: np.ndarray | None, marks: dict[str, np.ndarray]
) -> Any:
    """The figure of :func:`plot_family_map`; its axes span section 1's whole (phi1, k1) box."""
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(8, 5.5))
    cmap = plt.get_cmap("tab10")
    if map_nodes is not None and map_labels is not None and len(map_nodes):
        labels = np.asarray(map_labels)
        for fam in range(int(labels.max()) + 1):
            mask = np.asarray(labels == fam)
            nodes = map_nodes[mask]
            label = f"family {fam} (map, {int(mask.sum())} nodes)"
            ax.scatter(nodes[:, 0, 2], nodes[:, 0, 0], s=4, color=cmap(fam % 10), alpha=0.35, label=label)
    for name, pts in marks.items():
        marker, size = _MARKERS.get(name, ("s", 30))
        hollow = {"facecolors": "none", "edgecolors": "black"} if marker != "x" else {"color": "black"}
        ax.scatter(pts[:, 0], pts[:, 1], marker=marker, s=size, label=f"{name}: {len(pts)} solution(s)", **hollow)
    first = problem.robot.sections[0]
    ax.axhline(first.kappa[1], color="grey", lw=0.8, ls="--")
    ax.set_xlim(first.phi[0] - 0.05, first.phi[1] + 0.05)
    ax.set_ylim(min(0.0, first.kappa[0]) - 0.001, first.kappa[1] + 0.001)
    ax.set_xlabel("phi1 (rad)")
    ax.set_ylabel("k1 (1/cm)")
    ax.set_title(f"{problem.name}: families over (k1, phi1); dashed: k1 upper bound")
    if ax.get_legend_handles_labels()[0]:
        ax.legend(fontsize=7, loc="best")
    return fig


def plot_family_map(
    problem: Problem,
    map_nodes: np.ndarray | None,
    map_labels: np.ndarray | None,
    marks: dict[str, np.ndarray],
    path: str | Path,
) -> Path:
    """Write a PNG of the (k1, phi1) plane: each family's region of the
    reference map coloured, each method's solutions marked.

    Parameters
    ----------
    problem : Problem
    map_nodes : (N, 3, 3) float or None
        The reference map's solutions.
    map_labels : (N,) int or None
        Their families.
    marks : dict
        Method name to (M, 2) float: (phi1 [rad], k1 [1/cm]) of its solutions.
    path : str or Path
        Output PNG.
    """
    return _save(_pyplot(), family_map_figure(problem, map_nodes, map_labels, marks), path, tight=True)


def violation_figure(problem: Problem, solutions: Mapping[str, Sequence[tuple[np.ndarray, float, float]]]) -> Any:
    """The figure of :func:`plot_violation`: the configurations (3-D, along the circle's
    normal) and, per method and solution, the tangency mismatch (rad) and the deviation (cm)."""
    plt = _pyplot()
    fig = plt.figure(figsize=(13.0, 6.2))
    ax3 = fig.add_subplot(1, 2, 1, projection="3d")
    cmap = plt.get_cmap("tab10")
    points, bars = [_ring(problem.circle), np.zeros(3)], []  # bars: (name, colour, tangency, deviation)
    for m, (name, found) in enumerate(solutions.items()):
        for k, (config, tan, dev) in enumerate(found):
            backbone = backbone_points(config, 32)
            for i, section in enumerate(backbone):
                label = f"{name} {k}" if i == 0 else None
                ax3.plot(*section.T, color=cmap(m % 10), lw=2 + 2 * (i == len(backbone) - 1), label=label)
            points.append(backbone)
            bars.append((f"{name} {k}", cmap(m % 10), tan, dev))
    _draw_common(ax3, problem.circle, None)
    label, elev, azim = views(problem.circle)[0]
    _frame(ax3, axis_limits(np.concatenate([np.reshape(p, (-1, 3)) for p in points])), label, elev, azim)
    ax3.legend(fontsize=7, loc="upper left")
    for row, what in enumerate(("tangency mismatch (rad)", "deviation from the circle (cm)")):
        ax = fig.add_subplot(2, 2, 2 + 2 * row)
        ax.bar(range(len(bars)), [b[2 + row] for b in bars], color=[b[1] for b in bars])
        ax.set_xticks(range(len(bars)), [b[0] for b in bars], fontsize=8)
        ax.set_ylabel(what)
    if bars:
        ax.axhline(problem.robot.delta, color="grey", ls="--", lw=0.8, label=f"delta = {problem.robot.delta:g} cm")
        ax.legend(fontsize=7)
    fig.suptitle(
        f"{problem.name}: {problem.model.label}, each method's configurations and how far they miss "
        "tangency (an over-determined model's least violation; 0 = exact)",
        fontsize=10,
    )
    fig.subplots_adjust(left=0.02, right=0.97, top=0.9, bottom=0.1, wspace=0.2, hspace=0.35)
    return fig


def plot_violation(
    problem: Problem, solutions: Mapping[str, Sequence[tuple[np.ndarray, float, float]]], path: str | Path
) -> Path:
    """Write a PNG of an over-determined problem's comparison (Model 2, Model 3, the special
    situation): there is no family map to draw, only how close each configuration comes.

    Parameters
    ----------
    problem : Problem
    solutions : mapping
        Method name to its ``(config (n, 3), tangency [rad], deviation [cm])`` triples.
    path : str or Path
    """
    return _save(_pyplot(), violation_figure(problem, solutions), path)
