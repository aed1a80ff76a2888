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
    if comparison.map_nodes is not None and len(comparison.map_nodes):
        nodes, labels = comparison.map_nodes, comparison.map_labels
        for fam in range(int(labels.max()) + 1):
            mask = labels == fam
            ax.scatter(nodes[mask, 0, 2], nodes[mask, 0, 0], s=4, color=cmap(fam % 10), alpha=0.35,
                       label=f"family {fam} (map, {int(mask.sum())} nodes)")
    for name, res in comparison.results.items():
        if not isinstance(res, Result) or not res.solutions:
            continue
        marker, size = _MARKERS.get(name, ("s", 30))
        pts = np.array([[s.config[0, 2], s.config[0, 0]] for s in res.solutions])
        ax.scatter(pts[:, 0], pts[:, 1], marker=marker, s=size, facecolors="none" if marker != "x" else None,
                   edgecolors="black" if marker != "x" else None, color="black" if marker == "x" else None,
                   label=f"{name}: {len(res.solutions)} solution(s)")
    k_hi = comparison.problem.robot.sections[0].kappa[1]
    ax.axhline(k_hi, color="grey", lw=0.8, ls="--")
    ax.set_xlabel("phi1 (rad)")
    ax.set_ylabel("k1 (1/cm)")
    ax.set_title(f"{comparison.problem.name}: families over (k1, phi1); dashed: k1 upper bound")
    ax.legend(fontsize=7, loc="best")
    fig.tight_layout()
    path = Path(path)
    try:
        fig.savefig(path, dpi=110)
    except OSError as exc:
        raise InputError(f"cannot write {path}: {exc.strerror}") from None
    finally:
        plt.close(fig)
    return path
