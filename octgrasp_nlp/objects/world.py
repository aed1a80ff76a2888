"""The world around the object: obstacles, a support, scene files.

An **obstacle** is a mesh the arm's whole tube must stay clear of (no compliance delta: delta
is for the squeeze on the target), by at least a **clearance** (cm, default 0).  Obstacles come
from

- files (``--obstacle PATH``, repeatable; ``obstacles`` in a manifest line): meshes in the
  object's frame and units, placed with it by the same :class:`pose.Pose` (the scene is placed
  as a whole), named by their file's stem;
- ``[[obstacle]]`` tables of an object TOML: a primitive (``shape``, its sizes) or a mesh
  (``file``), with ``name``, ``translation`` and ``rotation`` in the object's frame (sizes and
  translation in its units, scaled with it);
- a scene file (GLB/glTF, or an OBJ with several objects) with a ``target``: the geometry of
  that name is grasped, every other one is an obstacle under its own name;
- a **support** (:func:`support_slab`): a horizontal slab 2 cm thick under the object's lowest
  point, its top touching it, three times the object's footprint; or with its top at a height
  Z (cm, base frame).  It is named ``support``.

:class:`World` holds what a caller asks for (files, support, clearance, target);
:func:`world_obstacles` turns it into :class:`Obstacle` values in the base frame.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np
import trimesh

from ..core.errors import InputError
from ..core.limits import MAX_COORDINATE_CM, cell_number
from ..core.options import plain

#: The support slab: its thickness (cm) and how many times the object's footprint it spans.
SUPPORT_THICKNESS_CM = 2.0
SUPPORT_SPAN = 3.0
SUPPORT_NAME = "support"
#: Keys of a :class:`World` in manifests, headers and the API.
WORLD_KEYS = ("obstacles", "support", "clearance", "target")
#: Keys of an ``[[obstacle]]`` table besides its shape's sizes.
OBSTACLE_KEYS = ("name", "shape", "file", "translation", "rotation")


@dataclass(frozen=True)
class Obstacle:
    """One obstacle, placed.

    Attributes
    ----------
    name : str
    mesh : trimesh.Trimesh
        cm, base frame.
    support : bool
        The support slab (:func:`support_slab`), whose warnings and words are its own; an
        obstacle a user names "support" is not one.
    """

    name: str
    mesh: trimesh.Trimesh
    support: bool = False


@dataclass(frozen=True)
class World:
    """What surrounds the object, as asked for (:func:`world_obstacles` places it).

    Attributes
    ----------
    obstacles : tuple of str
        Mesh files, in the object's frame and units.
    support : None, True or float
        None: no support; True: a slab under the object's lowest point; a number: a slab with
        its top at this height, cm, base frame.
    clearance : float
        Least distance the arm's tube keeps from every obstacle, cm (>= 0).
    target : str or None
        In a scene file: the geometry grasped (the rest are obstacles).
    """

    obstacles: tuple[str, ...] = ()
    support: bool | float | None = None
    clearance: float = 0.0
    target: str | None = None

    def __post_init__(self) -> None:
        obstacles = (self.obstacles,) if isinstance(self.obstacles, (str, Path)) else self.obstacles  # one path
        if not isinstance(obstacles, (tuple, list)):
            raise InputError(f"obstacles must be mesh paths (a tuple or a list), not {type(obstacles).__name__}")
        if not all(isinstance(p, (str, Path)) for p in obstacles):
            bad = next(p for p in obstacles if not isinstance(p, (str, Path)))
            raise InputError(
                f"obstacles are mesh files (paths), not {type(bad).__name__}: export a mesh made in memory "
                "(mesh.export('wall.stl')) and give its path"
            )
        object.__setattr__(self, "obstacles", tuple(str(p) for p in obstacles))
        object.__setattr__(self, "support", check_support(plain(self.support)))
        object.__setattr__(self, "clearance", check_clearance(plain(self.clearance)))
        if self.target is not None and (not isinstance(self.target, str) or not self.target.strip()):
            raise InputError(f"target must be the name of a scene's geometry, got {self.target!r}")

    def over(self, own: Mapping[str, Any]) -> World:
        """This world with ``own``'s world keys over it (a job's over the run's)."""
        fields = {k: getattr(self, k) for k in WORLD_KEYS}
        fields.update({k: own[k] for k in WORLD_KEYS if k in own})
        return World(**fields)

    def header(self) -> dict[str, Any]:
        """The keys that differ from the default, as JSON gives them (a batch header has them
        only when given, so that outputs written before the world resume)."""
        out: dict[str, Any] = {}
        if self.obstacles:
            out["obstacles"] = list(self.obstacles)
        if self.support is not None:
            out["support"] = self.support
        if self.clearance:
            out["clearance"] = self.clearance
        if self.target is not None:
            out["target"] = self.target
        return out


def check_support(value: Any) -> bool | float | None:
    """None, True (under the object) or a finite height in cm; False is None."""
    if value is None or value is False:
        return None
    if value is True:
        return True
    if isinstance(value, str):  # a CSV cell
        if value.strip().lower() in ("true", "false"):
            return check_support(value.strip().lower() == "true")
        value = cell_number(value, "support must be true or a height in cm")
    if isinstance(value, (int, float)) and math.isfinite(value) and abs(value) <= MAX_COORDINATE_CM:
        return float(value)
    raise InputError(
        f"support must be true or a height in cm in [-{MAX_COORDINATE_CM:g}, {MAX_COORDINATE_CM:g}], got {value!r}"
    )


def check_clearance(value: Any) -> float:
    """A clearance in cm: a finite number >= 0 (a CSV cell parsed)."""
    value = cell_number(value, "clearance must be a number of cm")
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not (0 <= value <= MAX_COORDINATE_CM):
        raise InputError(f"clearance must be a number of cm in [0, {MAX_COORDINATE_CM:g}], got {value!r}")
    return float(value)


def support_slab(object_mesh: trimesh.Trimesh, top: float | None = None) -> Obstacle:
    """The support (the module docstring): under ``object_mesh``'s lowest point (``top`` None)
    or with its top at ``top`` cm; :data:`SUPPORT_SPAN` times the object's footprint (its x and
    y extents, at least one cm each), centred under it, :data:`SUPPORT_THICKNESS_CM` thick."""
    lo, hi = object_mesh.bounds
    z = float(lo[2]) if top is None else float(top)
    footprint = np.maximum(hi[:2] - lo[:2], 1.0) * SUPPORT_SPAN
    centre = (lo[:2] + hi[:2]) / 2
    slab = trimesh.creation.box(extents=[footprint[0], footprint[1], SUPPORT_THICKNESS_CM])
    slab.apply_translation([centre[0], centre[1], z - SUPPORT_THICKNESS_CM / 2])
    return Obstacle(SUPPORT_NAME, slab, support=True)


def scene_parts(loaded: Any, source: str) -> dict[str, trimesh.Trimesh]:
    """The named meshes of a loaded scene, each in the scene's frame (its node's transform
    applied): by node name (the geometry's name where the node has none; the file's stem where
    it is the file's name, as a one-mesh file's is)."""
    if isinstance(loaded, trimesh.Trimesh):
        return {Path(source).stem: loaded}
    if not isinstance(loaded, trimesh.Scene):
        raise InputError(f"{source} is not a scene of triangle meshes")
    parts: dict[str, trimesh.Trimesh] = {}
    for node in sorted(loaded.graph.nodes_geometry):
        transform, geometry = loaded.graph[node]
        mesh = loaded.geometry.get(geometry)
        if isinstance(mesh, trimesh.Trimesh) and len(mesh.faces):
            # a one-mesh file (STL, PLY) loaded as a scene names its node by the file's name: the stem, as elsewhere
            name = Path(source).stem if str(node) == Path(source).name else str(node)
            parts[name] = mesh.copy().apply_transform(transform)
    if not parts:
        raise InputError(f"{source} holds no triangle mesh")
    return parts


def placed(name: str, mesh: trimesh.Trimesh, transform: np.ndarray) -> Obstacle:
    """An obstacle from a mesh in the object's frame (cm), moved by the object's pose."""
    moved = mesh.copy()
    moved.apply_transform(transform)
    return Obstacle(name, moved)


def unique_names(obstacles: Sequence[Obstacle], reserved: Sequence[str] = ()) -> list[Obstacle]:
    """The obstacles, a repeated name given a suffix (``box``, ``box-2``): reasons name them.  A
    ``reserved`` name is taken already (the support's): an obstacle of that name is suffixed too."""
    seen: dict[str, int] = {name: 1 for name in reserved}
    out = []
    for o in obstacles:
        seen[o.name] = seen.get(o.name, 0) + 1
        out.append(o if seen[o.name] == 1 else Obstacle(f"{o.name}-{seen[o.name]}", o.mesh, o.support))
    return out
