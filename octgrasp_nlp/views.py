"""How the pictures are framed: the two 3-D views (along the object
circle's normal and edge-on), equal-scale limits around every drawn point,
the section colours, the common marks (circle, contacts, base), and writing
a figure atomically.  :mod:`plot` draws the pictures themselves.
"""

from __future__ import annotations

import io
import math
from pathlib import Path
from typing import Any, Callable

import numpy as np

from .atomicio import write_atomic
from .circle import ObjectCircle
from .errors import InputError

#: An axis whose direction is this close to the line of sight (|cos|) gets no tick labels.
END_ON = 0.8

#: Section colours, base first (the scenes' palette: dark grey, red, green, blue, orange).
SECTION_COLOURS = ("dimgray", "tab:red", "tab:green", "tab:blue", "tab:orange")
#: Extra room around the drawn points: a fraction of the largest extent, and the arm's radius (cm).
MARGIN, PAD_CM = 0.05, 3.0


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


def ring(circle: ObjectCircle, count: int = 200) -> np.ndarray:
    """(count, 3) float: points along a circle, cm."""
    u, v = circle.basis()
    t = np.linspace(0, 2 * np.pi, count)
    return circle.center + circle.radius * (np.cos(t)[:, None] * u + np.sin(t)[:, None] * v)


def frame_axes(ax: Any, limits: np.ndarray, title: str, elev: float, azim: float) -> None:
    ax.set_xlim(*limits[0])
    ax.set_ylim(*limits[1])
    ax.set_zlim(*limits[2])
    ax.set_box_aspect((1.0, 1.0, 1.0))
    ax.set_proj_type("ortho")
    ax.view_init(elev=elev, azim=azim)
    e, a = math.radians(elev), math.radians(azim)
    looking = (math.cos(e) * math.cos(a), math.cos(e) * math.sin(a), math.sin(e))
    for axis, along, name in zip((ax.xaxis, ax.yaxis, ax.zaxis), looking, "xyz"):
        # Seen (nearly) end-on, an axis is foreshortened to under 0.6 of its
        # length and its tick labels run into one another: leave them out.
        end_on = abs(along) > END_ON
        if end_on:
            axis.set_major_formatter("")
        axis.set_label_text("" if end_on else f"{name} (cm)")
    ax.set_title(title, fontsize=9)


def two_views(title: str, points: list[np.ndarray], circle: ObjectCircle | None, draw: Callable[[Any], None]) -> Any:
    """A figure of two 3-D views of what ``draw(ax)`` draws, framed around ``points``."""
    plt = pyplot()
    fig = plt.figure(figsize=(13.0, 6.8))
    limits = axis_limits(np.concatenate([np.reshape(p, (-1, 3)) for p in points]))
    for k, (label, elev, azim) in enumerate(views(circle)):
        ax = fig.add_subplot(1, 2, k + 1, projection="3d")
        draw(ax)
        frame_axes(ax, limits, label, elev, azim)
    handles, labels = fig.axes[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=min(4, max(1, len(labels))), fontsize=8)
    fig.suptitle(title, fontsize=10)
    fig.subplots_adjust(left=0.02, right=0.98, top=0.9, bottom=0.16, wspace=0.08)
    return fig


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


def draw_common(ax: Any, circle: ObjectCircle | None, contacts: np.ndarray | None) -> None:
    """The object circle, the contact points and the arm's base."""
    if circle is not None:
        ax.plot(
            *ring(circle).T, color="tab:purple", lw=1.2, ls="--", label=f"object circle, r = {circle.radius:.1f} cm"
        )
    if contacts is not None and len(contacts):
        ax.scatter(*np.asarray(contacts).T, color="gold", edgecolors="black", s=30, label=f"{len(contacts)} contact(s)")
    ax.scatter([0], [0], [0], color="black", marker="s", s=30, label="arm base (0, 0, 0)")


def draw_mesh(ax: Any, mesh: Any, max_faces: int, alpha: float = 0.35) -> None:
    """The object's faces, at most ``max_faces`` of them (a large mesh is
    subsampled for the picture only, with a fixed seed)."""
    # Deferred with matplotlib itself (see pyplot).
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    faces = mesh.faces
    if len(faces) > max_faces:
        faces = faces[np.random.default_rng(0).choice(len(faces), max_faces, replace=False)]
    face, edge = (0.6, 0.6, 0.65, alpha), (0.3, 0.3, 0.3, 0.08)
    ax.add_collection3d(
        Poly3DCollection(mesh.vertices[faces], facecolor=face, edgecolor=edge, linewidth=0.2, label="object")
    )
