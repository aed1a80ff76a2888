"""Objects to grasp: meshes from files or primitives, with a pose.

Units are cm, in the arm's base frame.  A mesh file (STL, OBJ, PLY, GLB/GLTF,
anything trimesh reads) is loaded as one mesh (a scene's geometry merged);
a TOML file with an ``[object]`` table builds a primitive::

    [object]
    shape = "cylinder"          # cylinder | box | sphere | capsule | mesh
    radius = 20.0               # cylinder, sphere, capsule
    height = 4.0                # cylinder, capsule (the straight part)
    # extents = [10.0, 20.0, 30.0]   # box
    # file = "mug.stl"               # mesh (relative to the TOML file)
    translation = [45.0, 37.5, 60.0]
    rotation = [0.0, 0.0, 0.0]  # rotation vector (axis times angle, rad), object to base frame
    grasp_point = [45.0, 37.5, 60.0]   # optional, base frame: replaces the centre of mass

The point the cutting planes pass through is the grasp point when given, else
the centre of mass of a watertight mesh, else the centroid of its surface
(:attr:`GraspObject.point_source` says which).
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping

import numpy as np
import trimesh
from scipy.spatial.transform import Rotation

from .errors import InputError
from .limits import MAX_COORDINATE_CM, MAX_MESH_BYTES, MAX_ROTATION_RAD, bounded_vector, regular_file_size
from .problem import read_toml, vector3

PRIMITIVES = ("cylinder", "box", "sphere", "capsule")


@dataclass
class GraspObject:
    """A mesh in the base frame and the point to cut it through.

    Attributes
    ----------
    mesh : trimesh.Trimesh
        In cm, base frame.
    point : (3,) float
        The cutting planes' common point, cm.
    point_source : str
        ``"grasp point"``, ``"centre of mass"`` or ``"centroid"``.
    rotation : (3, 3) float
        Object frame to base frame (the planes' normals are spread in the
        object's frame).
    name : str
    warnings : list of str
    """

    mesh: trimesh.Trimesh
    point: np.ndarray
    point_source: str
    rotation: np.ndarray = field(default_factory=lambda: np.eye(3))
    name: str = "object"
    warnings: list[str] = field(default_factory=list)


def _positive(table: Mapping[str, Any], key: str, what: str) -> float:
    if key not in table:
        raise InputError(f"{what} needs {key}")
    value = table[key]
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) or value <= 0:
        raise InputError(f"{what}.{key} must be a positive number, got {value!r}")
    return float(value)


def _as_mesh(loaded: Any, source: str) -> trimesh.Trimesh:
    """One Trimesh from whatever trimesh loaded; bad kinds are input errors."""
    if isinstance(loaded, trimesh.Scene):
        meshes = [g for g in loaded.dump() if isinstance(g, trimesh.Trimesh)] if loaded.geometry else []
        if not meshes:
            raise InputError(f"{source} holds no triangle mesh")
        loaded = trimesh.util.concatenate(meshes)
    if isinstance(loaded, trimesh.PointCloud):
        raise InputError(f"{source} is a point cloud, not a mesh")
    if isinstance(loaded, (trimesh.path.Path2D, trimesh.path.Path3D)):
        raise InputError(f"{source} is a path, not a mesh")
    if not isinstance(loaded, trimesh.Trimesh):
        raise InputError(f"{source} is not a triangle mesh")
    if len(loaded.faces) == 0:
        raise InputError(f"{source} has no faces")
    if not np.all(np.isfinite(loaded.vertices)):
        raise InputError(f"{source} has non-finite vertices")
    if np.max(np.abs(loaded.vertices)) > MAX_COORDINATE_CM:
        raise InputError(f"{source} has vertices beyond {MAX_COORDINATE_CM:g} cm of its origin")
    return loaded


def unreadable_mesh(path: Path, exc: Exception) -> InputError:
    """The error for a file trimesh cannot load, in words: its loaders raise
    whatever their parsing meets (an index error, a missing optional package
    it wanted for guessing a text encoding ...), none of it meant for a user."""
    kind = path.suffix.lstrip(".").upper() or "mesh"
    if isinstance(exc, ImportError):
        return InputError(f"cannot read {path}: it is neither a binary {kind} file nor UTF-8 text")
    if isinstance(exc, MemoryError):
        return InputError(f"cannot read {path}: it would need more memory than there is")
    if isinstance(exc, ValueError) and str(exc) and "not supported" in str(exc):
        return InputError(f"cannot read {path}: trimesh does not read {kind} files")
    if type(exc) in (ValueError, NotImplementedError) and str(exc):  # trimesh's own messages are words
        return InputError(f"cannot read {path} as a mesh: {str(exc).splitlines()[0]}")
    return InputError(f"cannot read {path}: it is not a valid {kind} file (damaged, or another format)")


def load_mesh(path: str | Path) -> trimesh.Trimesh:
    """Load a mesh file (cm) as one mesh: a regular file of at most
    :data:`limits.MAX_MESH_BYTES`."""
    path = Path(path)
    if regular_file_size(path, MAX_MESH_BYTES, "mesh file") == 0:
        raise InputError(f"{path} is empty")
    try:
        loaded = trimesh.load(str(path))
    except Exception as exc:  # trimesh raises many kinds for unreadable files
        raise unreadable_mesh(path, exc) from None
    return _as_mesh(loaded, str(path))


def primitive(shape: str, table: Mapping[str, Any]) -> trimesh.Trimesh:
    """A primitive mesh in its own frame (axis along z, centred at 0)."""
    what = f"[object] {shape}"
    if shape == "cylinder":
        return trimesh.creation.cylinder(
            radius=_positive(table, "radius", what), height=_positive(table, "height", what), sections=96
        )
    if shape == "capsule":
        return trimesh.creation.capsule(
            height=_positive(table, "height", what), radius=_positive(table, "radius", what), count=[48, 48]
        )
    if shape == "sphere":
        return trimesh.creation.icosphere(subdivisions=4, radius=_positive(table, "radius", what))
    if shape == "box":
        extents = vector3(table.get("extents"), f"{what}.extents") if "extents" in table else None
        if extents is None or np.any(extents <= 0):
            raise InputError(f"{what} needs extents = [x, y, z], all > 0")
        return trimesh.creation.box(extents=extents)
    raise InputError(f"unknown object shape {shape!r} (known: {', '.join(PRIMITIVES + ('mesh',))})")


def place(
    mesh: trimesh.Trimesh, translation: np.ndarray, rotation_vector: np.ndarray
) -> tuple[trimesh.Trimesh, np.ndarray]:
    """The mesh moved into the base frame; returns it and the rotation matrix."""
    rotation = Rotation.from_rotvec(rotation_vector).as_matrix()
    transform = np.eye(4)
    transform[:3, :3] = rotation
    transform[:3, 3] = translation
    moved = mesh.copy()
    moved.apply_transform(transform)
    return moved, rotation


def _bounded(value: Any, what: str, limit: float) -> np.ndarray:
    return np.zeros(3) if value is None else np.array(bounded_vector(value, what, limit))


def make_object(
    mesh: trimesh.Trimesh,
    translation: np.ndarray | None = None,
    rotation: np.ndarray | None = None,
    grasp_point: np.ndarray | None = None,
    name: str = "object",
) -> GraspObject:
    """Pose a mesh and choose the point the planes pass through.

    Parameters
    ----------
    mesh : trimesh.Trimesh
        In its own frame, cm.
    translation, rotation : (3,) float, optional
        Object pose: translation (cm) and rotation vector (rad).
    grasp_point : (3,) float, optional
        In the base frame; must lie within the (posed) mesh's bounding box.
    """
    # finite and bounded (limits), so that no NaN or overflow reaches the cuts
    translation = _bounded(translation, "translation (cm)", MAX_COORDINATE_CM)
    rotation = _bounded(rotation, "rotation vector (rad)", MAX_ROTATION_RAD)
    grasp_point = None if grasp_point is None else _bounded(grasp_point, "grasp point (cm)", MAX_COORDINATE_CM)
    placed, rot = place(mesh, translation, rotation)
    notes = []
    if not placed.is_watertight:
        notes.append(f"{name} is not watertight: using the centroid of its surface, not a centre of mass")
        warnings.warn(notes[-1], stacklevel=2)
    if grasp_point is not None:
        lo, hi = placed.bounds
        if np.any(grasp_point < lo - 1e-9) or np.any(grasp_point > hi + 1e-9):
            raise InputError(
                f"grasp point {grasp_point.tolist()} lies outside the object's bounds "
                f"{lo.round(3).tolist()} .. {hi.round(3).tolist()}"
            )
        point, source = np.asarray(grasp_point, float), "grasp point"
    elif placed.is_watertight and placed.is_volume:
        point, source = np.asarray(placed.center_mass, float), "centre of mass"
    else:
        point, source = np.asarray(placed.centroid, float), "centroid"
    return GraspObject(placed, point, source, rot, name, notes)


def load_object(
    path: str | Path,
    translation: np.ndarray | None = None,
    rotation: np.ndarray | None = None,
    grasp_point: np.ndarray | None = None,
) -> GraspObject:
    """An object from a mesh file or a TOML ``[object]`` file.

    Pose and grasp point given here override a TOML file's.
    """
    path = Path(path)
    if path.suffix.lower() != ".toml":
        return make_object(load_mesh(path), translation, rotation, grasp_point, name=path.stem)
    data = read_toml(path)
    table = data.get("object")
    if not isinstance(table, Mapping):
        raise InputError(f"{path} has no [object] table")
    shape = table.get("shape")
    if shape == "mesh":
        if not isinstance(table.get("file"), str):
            raise InputError('[object] shape = "mesh" needs file = "..."')
        mesh = load_mesh(path.parent / table["file"])
    elif isinstance(shape, str):
        mesh = primitive(shape, table)
    else:
        raise InputError(f"[object] needs shape = one of {', '.join(PRIMITIVES + ('mesh',))}")
    t = (
        translation
        if translation is not None
        else (vector3(table["translation"], "object.translation") if "translation" in table else None)
    )
    r = (
        rotation
        if rotation is not None
        else (vector3(table["rotation"], "object.rotation") if "rotation" in table else None)
    )
    g = (
        grasp_point
        if grasp_point is not None
        else (vector3(table["grasp_point"], "object.grasp_point") if "grasp_point" in table else None)
    )
    return make_object(mesh, t, r, g, name=path.stem)
