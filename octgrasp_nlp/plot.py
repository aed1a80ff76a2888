"""Pictures: the families map (the paper's Fig. 10), solutions and grasps in 3-D.

The functions take plain data (circles, configurations, meshes), not result
objects, so that the result types can offer ``.plot()`` without this module
depending on them.  matplotlib is imported when a picture is asked for, with
the Agg backend, so that the rest of the package never needs a display.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Sequence

import numpy as np

from .circle import ObjectCircle
from .errors import InputError
from .kinematics import backbone_points
from .problem import Problem

_MARKERS = {"nlp": ("x", 60), "exact": ("o", 40), "sweep": ("^", 40)}


def _pyplot() -> Any:
    # Deferred: matplotlib costs about 0.4 s to import; only pictures need it.
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _equal_axes(ax: Any, points: np.ndarray) -> None:
    """One scale on the three axes of a 3-D plot, around ``points`` ((m, 3), cm)."""
    centre, half = points.mean(axis=0), (points.max(axis=0) - points.min(axis=0)).max() / 2
    ax.set_xlim(centre[0] - half, centre[0] + half)
    ax.set_ylim(centre[1] - half, centre[1] + half)
    ax.set_zlim(centre[2] - half, centre[2] + half)
    ax.set_xlabel("x (cm)")
    ax.set_ylabel("y (cm)")
    ax.set_zlabel("z (cm)")


def _save(plt: Any, fig: Any, path: str | Path) -> Path:
    """Write a figure to PNG; an unwritable path is an InputError."""
    fig.tight_layout()
    path = Path(path)
    try:
        fig.savefig(path, dpi=110)
    except OSError as exc:
        raise InputError(f"cannot write {path}: {exc.strerror}") from None
    finally:
        plt.close(fig)
    return path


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
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(8, 5.5))
    cmap = plt.get_cmap("tab10")
    if map_nodes is not None and map_labels is not None and len(map_nodes):
        labels = np.asarray(map_labels)
        for fam in range(int(labels.max()) + 1):
            mask = np.asarray(labels == fam)
            ax.scatter(
                map_nodes[mask, 0, 2],
                map_nodes[mask, 0, 0],
                s=4,
                color=cmap(fam % 10),
                alpha=0.35,
                label=f"family {fam} (map, {int(mask.sum())} nodes)",
            )
    for name, pts in marks.items():
        marker, size = _MARKERS.get(name, ("s", 30))
        ax.scatter(
            pts[:, 0],
            pts[:, 1],
            marker=marker,
            s=size,
            facecolors="none" if marker != "x" else None,
            edgecolors="black" if marker != "x" else None,
            color="black" if marker == "x" else None,
            label=f"{name}: {len(pts)} solution(s)",
        )
    k_hi = problem.robot.sections[0].kappa[1]
    ax.axhline(k_hi, color="grey", lw=0.8, ls="--")
    ax.set_xlabel("phi1 (rad)")
    ax.set_ylabel("k1 (1/cm)")
    ax.set_title(f"{problem.name}: families over (k1, phi1); dashed: k1 upper bound")
    ax.legend(fontsize=7, loc="best")
    return _save(plt, fig, path)


def _ring(circle: ObjectCircle, count: int = 200) -> np.ndarray:
    """(count, 3) float: points along a circle, cm."""
    u, v = circle.basis()
    t = np.linspace(0, 2 * np.pi, count)
    return circle.center + circle.radius * (np.cos(t)[:, None] * u + np.sin(t)[:, None] * v)


def plot_solutions(
    circle: ObjectCircle, configs: Sequence[np.ndarray], families: Sequence[int], title: str, path: str | Path
) -> Path:
    """Write a 3-D PNG of configurations on their object circle (one colour
    per configuration, thicker for the last section).

    Parameters
    ----------
    circle : ObjectCircle
    configs : list of (n, 3) float
    families : list of int
        Family label of each configuration (legend).
    title : str
    path : str or Path
    """
    plt = _pyplot()
    fig = plt.figure(figsize=(7.5, 6.5))
    ax = fig.add_subplot(projection="3d")
    ring = _ring(circle)
    ax.plot(*ring.T, color="tab:purple", lw=1, ls="--", label=f"object circle r = {circle.radius:.1f} cm")
    points = [ring, np.zeros((1, 3))]
    cmap = plt.get_cmap("tab10")
    for k, (config, family) in enumerate(zip(configs, families)):
        backbone = backbone_points(config, 32)
        for i, section in enumerate(backbone):
            ax.plot(
                *section.T,
                color=cmap(k % 10),
                lw=2 + 2 * (i == len(backbone) - 1),
                label=f"solution {k} (family {family})" if i == 0 else None,
            )
        points.append(backbone.reshape(-1, 3))
    _equal_axes(ax, np.concatenate(points))
    ax.set_title(title, fontsize=9)
    ax.legend(fontsize=7, loc="upper left")
    return _save(plt, fig, path)


def plot_grasp(
    mesh: Any,
    circle: ObjectCircle | None,
    config: np.ndarray | None,
    title: str,
    path: str | Path,
    max_faces: int = 4000,
) -> Path:
    """Write a 3-D PNG of an object, a grasp's object circle and the arm's
    tube coloured by section.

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
    """
    # Deferred with matplotlib itself (see _pyplot).
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    plt = _pyplot()
    fig = plt.figure(figsize=(7.5, 6.5))
    ax = fig.add_subplot(projection="3d")
    faces = mesh.faces
    if len(faces) > max_faces:
        faces = faces[np.random.default_rng(0).choice(len(faces), max_faces, replace=False)]
    ax.add_collection3d(
        Poly3DCollection(
            mesh.vertices[faces], facecolor=(0.6, 0.6, 0.65, 0.35), edgecolor=(0.3, 0.3, 0.3, 0.08), linewidth=0.2
        )
    )
    points = [mesh.vertices, np.zeros((1, 3))]
    if circle is not None and config is not None:
        ring = _ring(circle)
        ax.plot(*ring.T, color="tab:purple", lw=1, ls="--", label=f"object circle r = {circle.radius:.1f} cm")
        backbone = backbone_points(config, 48)
        # linewidth in points ~ tube diameter on screen: a rough, readable tube
        for i, (section, colour) in enumerate(
            zip(backbone, ("black", "tab:red", "tab:green", "tab:blue", "tab:orange"))
        ):
            ax.plot(*section.T, color=colour, lw=6, alpha=0.8, solid_capstyle="round", label=f"section {i + 1}")
        points.append(backbone.reshape(-1, 3))
    _equal_axes(ax, np.concatenate(points))
    ax.scatter([0], [0], [0], color="black", marker="s", s=30, label="arm base")
    ax.set_title(title, fontsize=9)
    ax.legend(fontsize=7, loc="upper left")
    return _save(plt, fig, path)


def plot_approach(
    mesh: Any,
    circle: ObjectCircle | None,
    configs: np.ndarray,
    title: str,
    path: str | Path,
    highlight: int | None = None,
    frames: int = 6,
    max_faces: int = 4000,
) -> Path:
    """Write a 3-D PNG of an approach: the object, a few configurations of
    the path as ghosted frames (fainter towards the start), the last one (the
    grasp) solid and coloured by section.

    Parameters
    ----------
    mesh : trimesh.Trimesh or None
        The object, cm, base frame.
    circle : ObjectCircle or None
        The grasp's object circle.
    configs : (M, n, 3) float
        The path's samples, start first.
    title : str
    path : str or Path
    highlight : int, optional
        A sample drawn in red as well (a plan's first penetrating one).
    frames : int
        Ghosted frames besides the grasp.
    max_faces : int
    """
    # Deferred with matplotlib itself (see _pyplot).
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    plt = _pyplot()
    fig = plt.figure(figsize=(7.5, 6.5))
    ax = fig.add_subplot(projection="3d")
    points = [np.zeros((1, 3))]
    if mesh is not None:
        faces = mesh.faces
        if len(faces) > max_faces:
            faces = faces[np.random.default_rng(0).choice(len(faces), max_faces, replace=False)]
        ax.add_collection3d(Poly3DCollection(mesh.vertices[faces], facecolor=(0.6, 0.6, 0.65, 0.3), linewidth=0))
        points.append(mesh.vertices)
    if circle is not None:
        ax.plot(*_ring(circle).T, color="tab:purple", lw=1, ls="--", label=f"object circle r = {circle.radius:.1f} cm")
    configs = np.asarray(configs, dtype=float)
    picks = np.unique(np.linspace(0, len(configs) - 1, frames + 1).round().astype(int))[:-1]
    for rank, k in enumerate(picks):
        backbone = backbone_points(configs[k], 24).reshape(-1, 3)
        alpha = 0.15 + 0.45 * rank / max(len(picks) - 1, 1)
        ax.plot(*backbone.T, color="grey", lw=3, alpha=alpha, label="path (ghosted)" if rank == 0 else None)
        points.append(backbone)
    if highlight is not None:
        backbone = backbone_points(configs[highlight], 24).reshape(-1, 3)
        ax.plot(*backbone.T, color="tab:red", lw=4, label=f"first penetrating sample ({highlight})")
    grasp = backbone_points(configs[-1], 48)
    for i, (section, colour) in enumerate(zip(grasp, ("black", "tab:red", "tab:green", "tab:blue", "tab:orange"))):
        ax.plot(*section.T, color=colour, lw=6, alpha=0.85, solid_capstyle="round", label=f"grasp, section {i + 1}")
    points.append(grasp.reshape(-1, 3))
    _equal_axes(ax, np.concatenate(points))
    ax.set_title(title, fontsize=9)
    ax.legend(fontsize=7, loc="upper left")
    return _save(plt, fig, path)
