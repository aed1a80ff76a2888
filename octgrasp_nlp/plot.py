"""Pictures: the families map (the paper's Fig. 10).

matplotlib is imported when a picture is asked for, with the Agg backend, so
that the rest of the package never needs a display.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from .errors import InputError

if TYPE_CHECKING:  # pragma: no cover
    from .compare import Comparison

_MARKERS = {"nlp": ("x", 60), "exact": ("o", 40), "sweep": ("^", 40)}


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _equal_axes(ax, points: np.ndarray) -> None:
    """One scale on the three axes of a 3-D plot, around ``points`` ((m, 3), cm)."""
    centre, half = points.mean(axis=0), (points.max(axis=0) - points.min(axis=0)).max() / 2
    ax.set_xlim(centre[0] - half, centre[0] + half)
    ax.set_ylim(centre[1] - half, centre[1] + half)
    ax.set_zlim(centre[2] - half, centre[2] + half)
    ax.set_xlabel("x (cm)")
    ax.set_ylabel("y (cm)")
    ax.set_zlabel("z (cm)")


def _save(plt, fig, path: str | Path) -> Path:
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


def plot_family_map(comparison: "Comparison", path: str | Path) -> Path:
    """Write a PNG of the (k1, phi1) plane: each family's region of the
    reference map coloured, each method's solutions marked.

    Parameters
    ----------
    comparison : Comparison
    path : str or Path
        Output PNG.
    """
    plt = _pyplot()
    from .solve import Result

    fig, ax = plt.subplots(figsize=(8, 5.5))
    cmap = plt.get_cmap("tab10")
    if comparison.map_nodes is not None and comparison.map_labels is not None and len(comparison.map_nodes):
        nodes, labels = comparison.map_nodes, np.asarray(comparison.map_labels)
        for fam in range(int(labels.max()) + 1):
            mask = np.asarray(labels == fam)
            ax.scatter(
                nodes[mask, 0, 2],
                nodes[mask, 0, 0],
                s=4,
                color=cmap(fam % 10),
                alpha=0.35,
                label=f"family {fam} (map, {int(mask.sum())} nodes)",
            )
    for name, res in comparison.results.items():
        if not isinstance(res, Result) or not res.solutions:
            continue
        marker, size = _MARKERS.get(name, ("s", 30))
        pts = np.array([[s.config[0, 2], s.config[0, 0]] for s in res.solutions])
        ax.scatter(
            pts[:, 0],
            pts[:, 1],
            marker=marker,
            s=size,
            facecolors="none" if marker != "x" else None,
            edgecolors="black" if marker != "x" else None,
            color="black" if marker == "x" else None,
            label=f"{name}: {len(res.solutions)} solution(s)",
        )
    k_hi = comparison.problem.robot.sections[0].kappa[1]
    ax.axhline(k_hi, color="grey", lw=0.8, ls="--")
    ax.set_xlabel("phi1 (rad)")
    ax.set_ylabel("k1 (1/cm)")
    ax.set_title(f"{comparison.problem.name}: families over (k1, phi1); dashed: k1 upper bound")
    ax.legend(fontsize=7, loc="best")
    return _save(plt, fig, path)


def plot_solutions(result, path: str | Path) -> Path:
    """Write a 3-D PNG of a :class:`solve.Result`: the object circle and each
    solution's backbone (one colour per solution, thicker for section 3)."""
    from .kinematics import backbone_points

    plt = _pyplot()
    fig = plt.figure(figsize=(7.5, 6.5))
    ax = fig.add_subplot(projection="3d")
    circle = result.problem.circle
    u, v = circle.basis()
    t = np.linspace(0, 2 * np.pi, 200)
    ring = circle.center + circle.radius * (np.cos(t)[:, None] * u + np.sin(t)[:, None] * v)
    ax.plot(*ring.T, color="tab:purple", lw=1, ls="--", label=f"object circle r = {circle.radius:.1f} cm")
    points = [ring, np.zeros((1, 3))]
    cmap = plt.get_cmap("tab10")
    for k, sol in enumerate(result.solutions):
        backbone = backbone_points(sol.config, 32)
        for i, section in enumerate(backbone):
            ax.plot(
                *section.T,
                color=cmap(k % 10),
                lw=2 + 2 * (i == len(backbone) - 1),
                label=f"solution {k} (family {sol.family})" if i == 0 else None,
            )
        points.append(backbone.reshape(-1, 3))
    _equal_axes(ax, np.concatenate(points))
    ax.set_title(
        f"{result.problem.name}: {result.problem.model.label}, {len(result.solutions)} solution(s)", fontsize=9
    )
    ax.legend(fontsize=7, loc="upper left")
    return _save(plt, fig, path)


def plot_grasp(result, path: str | Path, index: int = 0, max_faces: int = 4000) -> Path:
    """Write a 3-D PNG of an object, one grasp's object circle and the arm's
    tube coloured by section.

    Parameters
    ----------
    result : grasping.GraspResult
    path : str or Path
    index : int
        Which grasp (0 = best).
    max_faces : int
        Faces drawn at most (a large mesh is subsampled for the picture only).
    """
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    from .kinematics import backbone_points

    plt = _pyplot()
    mesh = result.object.mesh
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
    if result.grasps:
        grasp = result.grasps[min(index, len(result.grasps) - 1)]
        circle = grasp.circle
        u, v = circle.basis()
        t = np.linspace(0, 2 * np.pi, 200)
        ring = circle.center + circle.radius * (np.cos(t)[:, None] * u + np.sin(t)[:, None] * v)
        ax.plot(*ring.T, color="tab:purple", lw=1, ls="--", label=f"object circle r = {circle.radius:.1f} cm")
        backbone = backbone_points(grasp.config, 48)
        # linewidth in points ~ tube diameter on screen: a rough, readable tube
        for i, (section, colour) in enumerate(
            zip(backbone, ("black", "tab:red", "tab:green", "tab:blue", "tab:orange"))
        ):
            ax.plot(*section.T, color=colour, lw=6, alpha=0.8, solid_capstyle="round", label=f"section {i + 1}")
        points.append(backbone.reshape(-1, 3))
        title = (
            f"{result.object.name}: grasp {index} of {len(result.grasps)}, model {grasp.model.number}, "
            f"clearance {grasp.clearance:.2f} cm"
        )
    else:
        title = f"{result.object.name}: no grasp"
    _equal_axes(ax, np.concatenate(points))
    ax.scatter([0], [0], [0], color="black", marker="s", s=30, label="arm base")
    ax.set_title(title, fontsize=9)
    ax.legend(fontsize=7, loc="upper left")
    return _save(plt, fig, path)
