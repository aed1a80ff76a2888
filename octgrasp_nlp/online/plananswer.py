"""What one update of the re-planning :class:`planner.Planner` answers: :class:`PlanAnswer`."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..core.models import Check


@dataclass
class PlanAnswer:
    """One update's answer.

    Attributes
    ----------
    status : str
        ``"ok"`` or ``"infeasible"`` (no grasp for this circle).
    config : (n, 3) float or None
        The nearest verified grasp, canonical representation (the answer's own copy).
    distance : float
        Its :func:`metric.config_distance` to the reference (NaN if none).
    check : Check or None
        The independent re-check it passed.
    kind : str
        How it was found: ``"warm"`` (the tracks re-solved), ``"recovered"``
        (the answer's family ended; the grid's minima polished beside the
        other tracks) or ``"full"`` (the full ``near`` search).
    reason : str
        Why it was not warm ("" when warm); when infeasible, then why no grasp was found
        ("the circle jumped 355.00 cm; the full search found no configuration on this circle").
    family : int or None
        Its family on the map of the last full search.
    reference : (n, 3) float or None
        The reference used (canonical).
    seconds : float
        Wall time of the update.
    """

    status: str
    config: np.ndarray | None
    distance: float
    check: Check | None
    kind: str
    reason: str
    family: int | None = None
    reference: np.ndarray | None = None
    seconds: float = 0.0

    def __post_init__(self) -> None:
        # the answer's own arrays: the planner keeps its tracks' configurations, and a caller that edits
        # the answer in place (a unit conversion) must not move them
        for name in ("config", "reference"):
            value = getattr(self, name)
            if value is not None:
                setattr(self, name, np.array(value, dtype=float))

    @property
    def warm(self) -> bool:
        """Served by the warm tracks alone."""
        return self.kind == "warm"

    def to_dict(self, timing: bool = True) -> dict[str, Any]:
        """JSON-ready fields (``seconds`` left out without ``timing``)."""
        out: dict[str, Any] = {
            "status": self.status,
            "config": None if self.config is None else [[float(v) for v in row] for row in self.config],
            "distance": None if not math.isfinite(self.distance) else self.distance,
            "warm": self.warm,
            "kind": self.kind,
            "reason": self.reason,
            "family": self.family,
            "residual": None if self.check is None else self.check.residual,
        }
        if timing:
            out["seconds"] = round(self.seconds, 6)
        return out
