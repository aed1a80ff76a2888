"""How the pictures are framed: two true orthographic projections (onto the
object circle's plane and onto a plane through its normal), with axes that
are named directions of the base frame and ticks that are true coordinates
along them, equal-scale limits around every drawn point, the section
colours, the common marks (circle, contacts, base), and writing a figure
atomically.  :mod:`plot` draws the pictures themselves.

A projection maps a point p (cm, base frame) to ``(p . a, p . b)`` for two
orthonormal axes a and b: the arm's base, at the origin, is at (0, 0) in
every panel, and a tick reads a true distance along its axis.
"""

from __future__ import annotations

import io
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable

import numpy as np

from ..core.circle import ObjectCircle
from ..core.errors import InputError
from ..core.kinematics import cross
from ..runtime.atomicio import write_atomic

#: Section colours, base first (the scenes' palette: dark grey, red, green, blue, orange).
SECTION_COLOURS = ("dimgray", "tab:red", "tab:green", "tab:blue", "tab:orange")
#: Extra room around the drawn points: a fraction of the largest extent, and the arm's radius (cm).
MARGIN, PAD_CM = 0.05, 3.0
#: A picture axis this close to a base-frame axis (|cos|) is named by it ("+x", "-z").
NAMED = 1 - 1e-9


def pyplot() -> Any:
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
        Every drawn point, cm (in any orthonormal frame).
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


def picture_frame(circle: ObjectCircle | None) -> np.ndarray:
    """(3, 3) float: the orthonormal rows ``u, v, n`` (base frame) the pictures project onto.

    ``n`` is the circle's normal, turned to point up (``n_z >= 0``); ``u = z x n / |z x n|`` is
    the circle plane's horizontal direction and ``v = n x u`` its steepest, upward one
    (``v_z >= 0``), so that ``u x v = n``.  A horizontal circle (or none) gets the base frame's
    own axes: ``u, v, n = x, y, z``.
    """
    if circle is None:
        return np.eye(3)
    n = circle.normal if circle.normal[2] >= 0 else -circle.normal
    side = cross(np.array([0.0, 0.0, 1.0]), n)
    if np.linalg.norm(side) < 1e-9:  # horizontal: z x n vanishes
        return np.eye(3)
    u = side / np.linalg.norm(side)
    v = cross(n, u)
    return np.stack([u, v / np.linalg.norm(v), n])


@dataclass(frozen=True)
class Projection:
    """An orthographic projection onto the plane of two orthonormal axes.

    Attributes
    ----------
    axes : (2, 3) float
        The panel's horizontal and vertical directions, unit vectors, base frame.
    names : (str, str)
        Their names (``"u"``, ``"v"``, ``"n"``).
    title : str
    """

    axes: np.ndarray
    names: tuple[str, str]
    title: str

    def __call__(self, points: np.ndarray) -> np.ndarray:
        """(..., 2) float: the coordinates (cm) of points ((..., 3), cm) along the two axes."""
        return np.asarray(points, dtype=float) @ self.axes.T

    def label(self, k: int) -> str:
        """The axis label: the direction (base frame) and that the ticks are cm along it."""
        name, direction = self.names[k], direction_text(self.axes[k])
        return f"{name} (cm)" if direction == f"+{name}" else f"{name} (cm), {name} = {direction} in the base frame"


def direction_text(vector: np.ndarray) -> str:
    """A unit vector as text: ``"+x"`` for a base-frame axis, else ``"(+0.83, +0.00, +0.55)"``."""
    k = int(np.argmax(np.abs(vector)))
    if abs(vector[k]) >= NAMED:
        return ("+" if vector[k] > 0 else "-") + "xyz"[k]
    return "(" + ", ".join(f"{c:+.2f}" for c in np.round(vector, 2) + 0.0) + ")"  # + 0.0: no "-0.00"


def views(circle: ObjectCircle | None) -> list[Projection]:
    """The two projections of a picture (rows of :func:`picture_frame`): onto the circle's plane,
    seen from +n (axes u, v), and onto the plane of u and n, where the circle is edge-on (a
    segment at height c . n), seen from -v; without a circle, from above (+z) and from the front."""
    u, v, n = picture_frame(circle)
    if circle is None:
        return [
            Projection(np.stack([u, v]), ("x", "y"), "from above (+z)"),
            Projection(np.stack([u, n]), ("x", "z"), "from the front (-y)"),
        ]
    return [
        Projection(np.stack([u, v]), ("u", "v"), "onto the circle's plane, seen from +n"),
        Projection(np.stack([u, n]), ("u", "n"), "onto the plane of u and n: the circle edge-on, seen from -v"),
    ]


def ring(circle: ObjectCircle, count: int = 200) -> np.ndarray:
    """(count, 3) float: points along a circle, cm."""
    u, v = circle.basis()
    t = np.linspace(0, 2 * np.pi, count)
    return circle.center + circle.radius * (np.cos(t)[:, None] * u + np.sin(t)[:, None] * v)


def frame_panel(ax: Any, projection: Projection, limits: np.ndarray) -> None:
    """Limits ((2, 2) cm, along the projection's axes), equal aspect, labels and title."""
    ax.set_xlim(*limits[0])
    ax.set_ylim(*limits[1])
    ax.set_aspect("equal", adjustable="box")
    ax.set_xlabel(projection.label(0), fontsize=8)
    ax.set_ylabel(projection.label(1), fontsize=8)
    ax.set_title(projection.title, fontsize=9)
    ax.grid(True, lw=0.4, alpha=0.5)


def two_views(
    title: str, points: list[np.ndarray], circle: ObjectCircle | None, draw: Callable[[Any, Projection], None]
) -> Any:
    """A figure of the two projections (:func:`views`) of what ``draw(ax, projection)`` draws,
    at one scale, framed around ``points`` (every drawn point, (m, 3) cm)."""
    plt = pyplot()
    fig = plt.figure(figsize=(13.0, 6.8))
    frame = picture_frame(circle)
    limits = axis_limits(np.concatenate([np.reshape(p, (-1, 3)) for p in points]) @ frame.T)  # along u, v, n
    for k, projection in enumerate(views(circle)):
        ax = fig.add_subplot(1, 2, k + 1)
        draw(ax, projection)
        frame_panel(ax, projection, limits[[0, k + 1]])
    handles, labels = fig.axes[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=min(4, max(1, len(labels))), fontsize=8)
    fig.suptitle(title, fontsize=10)
    fig.subplots_adjust(left=0.06, right=0.98, top=0.9, bottom=0.2, wspace=0.18)
    return fig


def check_figure_path(path: str | Path) -> Path:
    """``path`` if :func:`save_figure` can write its format (the suffix's; none: PNG), else an
    InputError naming the formats, so that a bad picture path fails before the work that draws it."""
    from matplotlib.backend_bases import FigureCanvasBase  # deferred: matplotlib, only for pictures (see pyplot)

    suffix = Path(path).suffix.lstrip(".").lower()
    formats = sorted(FigureCanvasBase.get_supported_filetypes())
    if suffix and suffix not in formats:
        raise InputError(f"cannot write a picture as .{suffix}: use .png (or {', '.join('.' + f for f in formats)})")
    return Path(path)


def save_figure(plt: Any, fig: Any, path: str | Path, tight: bool = False) -> Path:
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


def draw_common(ax: Any, projection: Projection, circle: ObjectCircle | None, contacts: np.ndarray | None) -> None:
    """The object circle, the contact points and the arm's base, projected."""
    if circle is not None:
        ax.plot(
            *projection(ring(circle)).T,
            color="tab:purple",
            lw=1.2,
            ls="--",
            zorder=4,
            label=f"object circle, r = {circle.radius:.1f} cm",
        )
    if contacts is not None and len(contacts):
        drawn = projection(np.reshape(contacts, (-1, 3)))
        ax.scatter(*drawn.T, color="gold", edgecolors="black", s=30, zorder=5, label=f"{len(drawn)} contact(s)")
    ax.scatter([0], [0], color="black", marker="s", s=30, zorder=5, label="arm base (0, 0, 0)")


#: The tint of the object's faces, and of the obstacles' (grey: the world around the object).
OBJECT_TINT = (0.95, 0.95, 1.0)
OBSTACLE_TINT = (0.62, 0.62, 0.62)


def draw_obstacles(ax: Any, projection: Projection, obstacles: Any, max_faces: int) -> None:
    """The obstacles' faces (trimesh meshes, cm), grey, behind the object (:func:`draw_mesh`)."""
    for k, mesh in enumerate(obstacles):
        draw_mesh(ax, projection, mesh, max_faces, 0.5, OBSTACLE_TINT, "obstacles" if k == 0 else None)


def draw_mesh(
    ax: Any,
    projection: Projection,
    mesh: Any,
    max_faces: int,
    opacity: float = 0.6,
    tint: tuple[float, float, float] = OBJECT_TINT,
    label: str | None = "object",
) -> None:
    """The object's faces, projected, at most ``max_faces`` of them (a large mesh is subsampled
    for the picture only, with a fixed seed): drawn far to near, shaded by how squarely each
    faces the viewer, opaque but pale (``opacity`` of the shade over white), so that
    overlapping faces do not darken one another and the arm, drawn over them, stays visible."""
    # Deferred with matplotlib itself (see pyplot).
    from matplotlib.collections import PolyCollection

    faces = np.asarray(mesh.faces)
    if len(faces) > max_faces:
        faces = faces[np.random.default_rng(0).choice(len(faces), max_faces, replace=False)]
    triangles = np.asarray(mesh.vertices, dtype=float)[faces]  # (F, 3, 3)
    towards = cross(projection.axes[0], projection.axes[1])  # the viewer's side of the picture plane
    order = np.argsort(triangles.mean(axis=1) @ towards, kind="stable")  # far first
    triangles = triangles[order]
    normals = cross(triangles[:, 1] - triangles[:, 0], triangles[:, 2] - triangles[:, 0])
    length = np.linalg.norm(normals, axis=1)
    facing = np.abs(normals @ towards) / np.where(length > 0, length, 1.0)
    shade = (0.45 + 0.4 * facing)[:, None] * np.array(tint)
    colours = 1 - opacity * (1 - shade)
    ax.add_collection(
        PolyCollection(
            projection(triangles),
            facecolors=colours,
            edgecolors=(0.3, 0.3, 0.3, 0.06),
            linewidths=0.2,
            zorder=1,
            label=label,
        )
    )
