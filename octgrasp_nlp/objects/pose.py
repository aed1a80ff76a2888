"""Where an object (and the world around it) goes: one :class:`Pose` value.

A pose says how a mesh's own coordinates become the arm's base frame, in this order:

1. ``units`` (``mm``, ``cm`` or ``m``) and ``scale`` (a factor) turn its coordinates into cm;
2. ``rotation`` (a rotation vector, rad) turns it, object to base frame;
3. ``translation`` (cm) moves it; or, instead, ``at`` (cm) moves it so that its grasp point lands
   there;
4. ``grasp_point`` (cm, base frame; with ``at``: of the object rotated but not yet moved) is the
   point the cutting planes pass through (default: the centre of mass).

Every field may be None: not given, so a file's own value or the default holds
(:func:`objects.load_object`).  The obstacles of a world are placed by the same pose as the
object: the scene is placed as a whole.  The same value travels from the command line, a batch
manifest and the API to :func:`objects.load_object`.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any, Mapping

import numpy as np

from ..core.errors import InputError
from ..core.limits import MAX_COORDINATE_CM, MAX_ROTATION_RAD, bounded_vector, check_scale

#: Length units of meshes and primitive sizes: the power of ten that turns one into cm.
UNITS = {"mm": -1, "cm": 0, "m": 2}

#: The 3-vectors of a pose, with the words its errors name them by and their bound.
_VECTORS = {
    "translation": ("translation (cm)", MAX_COORDINATE_CM),
    "rotation": ("rotation vector (rad)", MAX_ROTATION_RAD),
    "at": ("at (cm)", MAX_COORDINATE_CM),
    "grasp_point": ("grasp point (cm)", MAX_COORDINATE_CM),
}

#: The order of the pose's keys in a batch output's header (version 1 of the format wrote them
#: so; ``scale`` came later and is written only when given, so that older outputs resume).
HEADER_ORDER = ("translation", "rotation", "grasp_point", "units", "at", "scale")


def check_units(units: Any) -> str:
    """``units`` if it is one of :data:`UNITS`, else an InputError naming them."""
    if not isinstance(units, str) or units not in UNITS:
        raise InputError(f"unknown units {units!r} (known: {', '.join(UNITS)})")
    return units


Vector = tuple[float, float, float]


@dataclass(frozen=True)
class Pose:
    """How an object's coordinates become the base frame (the module docstring); None: not given.

    Attributes
    ----------
    units : {"mm", "cm", "m"} or None
        Of the mesh's coordinates (a primitive's sizes).
    scale : float or None
        Multiplies them, with the units, before the rest.
    translation : (3,) float or None
        cm.
    rotation : (3,) float or None
        Rotation vector (axis times angle), rad, object to base frame.
    at : (3,) float or None
        Instead of ``translation``: where the grasp point goes, cm.
    grasp_point : (3,) float or None
        The planes' common point, cm, base frame.

    Raises
    ------
    InputError
        A bad unit or scale, a vector that is not three finite numbers in range, or both a
        translation and ``at``.
    """

    units: str | None = None
    scale: float | None = None
    translation: Vector | None = None
    rotation: Vector | None = None
    at: Vector | None = None
    grasp_point: Vector | None = None

    def __post_init__(self) -> None:
        if self.translation is not None and self.at is not None:
            raise InputError("give the object's translation or at (where its grasp point goes), not both")
        if self.units is not None:
            check_units(self.units)
        if self.scale is not None:
            object.__setattr__(self, "scale", check_scale(self.scale))
        for key, (what, limit) in _VECTORS.items():
            value = getattr(self, key)
            if value is not None:  # finite and bounded (limits), so that no NaN or overflow reaches the cuts
                object.__setattr__(self, key, bounded_vector(value, what, limit))

    @staticmethod
    def of(pose: Pose | None = None, **keywords: Any) -> Pose:
        """``pose`` (default: nothing given) with the keywords that are not None over it (the
        API's loose keywords: ``translation``, ``rotation``, ``grasp_point``, ``units``, ``at``,
        ``scale``); an ``at`` or a ``translation`` among them replaces both of ``pose``'s."""
        unknown = sorted(set(keywords) - set(KEYS))
        if unknown:
            raise TypeError(f"unknown pose keywords: {', '.join(unknown)}")
        if pose is not None and not isinstance(pose, Pose):
            raise InputError(f"pose must be a Pose (objects.Pose(units=..., at=...)), not {type(pose).__name__}")
        given = {k: v for k, v in keywords.items() if v is not None}
        base = Pose() if pose is None else pose
        return base.over(given) if given else base

    def over(self, own: Mapping[str, Any]) -> Pose:
        """This pose with ``own``'s pose keys over it (a job's over the run's; other keys are
        ignored): an ``at`` or a ``translation`` in ``own`` replaces both of this pose's."""
        fields = self.to_dict()
        if "at" in own or "translation" in own:
            fields["at"] = fields["translation"] = None
        fields.update({k: own[k] for k in KEYS if k in own})
        return Pose(**fields)

    def to_dict(self) -> dict[str, Any]:
        """The fields by name (vectors as tuples; None: not given)."""
        return {k: getattr(self, k) for k in KEYS}

    def header(self) -> dict[str, Any]:
        """The pose in a batch output's header: :data:`HEADER_ORDER`, vectors as lists, ``scale``
        left out when not given."""
        return {
            k: list(getattr(self, k)) if isinstance(getattr(self, k), tuple) else getattr(self, k)
            for k in HEADER_ORDER
            if getattr(self, k) is not None or k != "scale"
        }

    def vector(self, key: str) -> np.ndarray | None:
        """A vector field as a (3,) float array, or None when not given."""
        value = getattr(self, key)
        return None if value is None else np.array(value, dtype=float)

    @property
    def factor(self) -> float:
        """The scale, 1 when not given."""
        return 1.0 if self.scale is None else self.scale

    @property
    def placed(self) -> bool:
        """Whether a translation, ``at``, rotation or scale is given (a file's own pose then yields)."""
        return any(v is not None for v in (self.translation, self.at, self.rotation, self.scale))


#: A pose's keys, in one order: the order they act in (object files, manifests and the API).
KEYS = tuple(f.name for f in dataclasses.fields(Pose))
