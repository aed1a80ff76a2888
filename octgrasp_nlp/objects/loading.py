"""Objects to grasp: meshes from files or primitives, with a unit and a pose.

Geometry is in cm, in the arm's base frame.  A mesh file (STL, OBJ, PLY, GLB/GLTF,
anything trimesh reads as a mesh: :func:`mesh_file`) is loaded as one mesh (a scene's
geometry merged), its coordinates multiplied by ``scale`` (1 by default) and read in
``units`` (``mm``, ``cm`` or ``m``; cm by default); a TOML file with an ``[object]``
table builds a primitive::

    [object]
    shape = "cylinder"          # cylinder | box | sphere | capsule | mesh
    radius = 20.0               # cylinder, sphere, capsule
    height = 4.0                # cylinder, capsule (the straight part)
    # extents = [10.0, 20.0, 30.0]   # box
    # file = "mug.stl"               # mesh (relative to the TOML file)
    # units = "m"                    # of radius, height, extents and the file's vertices
    # scale = 0.05                   # multiplies them (a unit-less mesh, as a URDF's <mesh scale>)
    translation = [45.0, 37.5, 60.0]   # cm, always
    rotation = [0.0, 0.0, 0.0]  # rotation vector (axis times angle, rad), object to base frame
    # at = [45.0, 37.5, 60.0]        # instead of translation: where the grasp point goes (cm)
    grasp_point = [45.0, 37.5, 60.0]   # optional, base frame (cm): replaces the centre of mass
    # mass = 1.5                     # kg; or density = 700 (kg/m^3, times the volume): :mod:`mass`

Unknown keys, and keys of another shape, are rejected with the known ones named.
The scale and the unit act on the mesh before the pose: translation, ``at`` and grasp
points stay in cm.  The scale multiplies; the unit moves the decimal point (:func:`to_cm`).
The point the cutting planes pass through is the grasp point when given, else the centre
of mass of a watertight mesh, else the centroid of its surface
(:attr:`GraspObject.point_source` says which).
"""

from __future__ import annotations

import glob
import importlib.util
import math
import sys
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping

import numpy as np
import trimesh
from scipy.spatial.transform import Rotation

from ..core.errors import InputError
from ..core.limits import (
    MAX_COORDINATE_CM,
    MAX_MESH_BYTES,
    MAX_ROTATION_RAD,
    bounded_vector,
    check_scale,
    regular_file_size,
)
from ..core.options import check_density
from ..core.problem import no_unknown_keys, read_toml, vector3
from .mass import check_mass, solid_defect
from .mjcf import mjcf_advice, mjcf_root
from .pose import KEYS as POSE_KEYS
from .pose import UNITS, Pose, check_units
from .urdf import urdf_advice
from .world import OBSTACLE_KEYS, Obstacle, World, placed, scene_parts, support_slab, unique_names

PRIMITIVES = ("cylinder", "box", "sphere", "capsule")
UNIT_NAMES = {"mm": "millimetres", "cm": "centimetres", "m": "metres"}
#: Keys of an ``[object]`` table: its size keys per shape, then the keys every shape takes.
SHAPE_KEYS = {
    "cylinder": ("radius", "height"),
    "capsule": ("radius", "height"),
    "sphere": ("radius",),
    "box": ("extents",),
    "mesh": ("file",),
}
#: Keys of an ``[object]`` table that give its mass (kg) or its density (kg/m^3): one of them.
MASS_KEYS = ("mass", "density")
#: Formats trimesh's loaders give point clouds from, not meshes.
POINT_CLOUD_FORMATS = ("xyz",)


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
    units : str
        The unit the mesh's own coordinates were read in (``mm``, ``cm``, ``m``).
    scale : float
        The factor those coordinates (a primitive's sizes) were multiplied by, with the unit
        (1: as written).
    transform : (4, 4) float
        The pose as placed: object frame (in cm, once scaled) to base frame, ``at``'s move
        included (what places the obstacles with the object).
    obstacles : tuple of Obstacle
        The world around it (:mod:`world`), base frame: the arm's whole tube stays clear of them.
    clearance : float
        By at least this much, cm.
    mass_kg, density_kg_m3 : float or None
        The object file's ``mass`` (kg) or ``density`` (kg/m^3), when it gives one
        (:func:`mass.object_mass` turns them, or the caller's, into its weight).
    """

    mesh: trimesh.Trimesh
    point: np.ndarray
    point_source: str
    rotation: np.ndarray = field(default_factory=lambda: np.eye(3))
    name: str = "object"
    warnings: list[str] = field(default_factory=list)
    units: str = "cm"
    scale: float = 1.0
    transform: np.ndarray = field(default_factory=lambda: np.eye(4))
    obstacles: tuple[Obstacle, ...] = ()
    clearance: float = 0.0
    mass_kg: float | None = None
    density_kg_m3: float | None = None


def to_cm(values: Any, units: str) -> np.ndarray:
    """Lengths in ``units`` as cm, by shifting their decimal point.

    Each value's shortest decimal form gets its exponent moved (``0.453`` m is read as
    ``45.3`` cm, the very float that ``45.3`` parses to), rather than multiplied by 100,
    which would round: so a mesh written in m or mm gives the same numbers, and the same
    grasps, as the same mesh written in cm.  About 1 us per value.

    Parameters
    ----------
    values : array_like of float
    units : {"mm", "cm", "m"}

    Returns
    -------
    ndarray of float, the shape of ``values``, cm.
    """
    arr = np.asarray(values, dtype=float)
    shift = UNITS[check_units(units)]
    if shift == 0:
        return arr.copy()

    def moved(x: float) -> float:
        mantissa, _, exponent = repr(x).partition("e")
        return float(f"{mantissa}e{int(exponent or 0) + shift}")

    return np.array([moved(x) for x in arr.ravel().tolist()], dtype=float).reshape(arr.shape)


def _size_cm(values: Any, units: str, scale: float, what: str) -> np.ndarray:
    """Sizes or coordinates in ``units`` multiplied by ``scale`` (skipped at 1, so that a mesh
    without a scale keeps its bytes), then in cm (:func:`to_cm`); an InputError when one ends up
    beyond :data:`limits.MAX_COORDINATE_CM`."""
    arr = np.asarray(values, dtype=float)
    cm = to_cm(arr * scale if scale != 1.0 else arr, units)
    reach = float(np.max(np.abs(cm), initial=0.0))
    if not reach <= MAX_COORDINATE_CM:  # also NaN or inf: an overflow of the scale or the unit
        scaled = f" and scaled by {scale:g}" if scale != 1.0 else ""
        raise InputError(f"{what}, read in {units}{scaled}, reaches {reach:g} cm: beyond {MAX_COORDINATE_CM:g} cm")
    return cm


def _positive(table: Mapping[str, Any], key: str, what: str, units: str = "cm", scale: float = 1.0) -> float:
    if key not in table:
        raise InputError(f"{what} needs {key}")
    value = table[key]
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) or value <= 0:
        raise InputError(f"{what}.{key} must be a positive number, got {value!r}")
    return float(_size_cm(float(value), units, scale, f"{what}.{key}"))


def _merge_note(scene: trimesh.Scene, meshes: int, source: str) -> str:
    """The note of a scene of ``meshes`` meshes grasped as one object, its geometries named."""
    names = sorted(str(node) for node in scene.graph.nodes_geometry)
    shown = ", ".join(names[:4]) + (f" and {len(names) - 4} more" if len(names) > 4 else "")
    return (
        f"{Path(source).name} holds {meshes} meshes ({shown}), grasped as one object: "
        "--target NAME grasps one of them, the others as obstacles"
    )


def _as_mesh(loaded: Any, source: str, notes: list[str] | None = None) -> trimesh.Trimesh:
    """One Trimesh from whatever trimesh loaded; bad kinds are input errors.  A scene of several
    meshes is merged into one, and ``notes`` (when given) gets a line naming them."""
    if isinstance(loaded, trimesh.Scene):
        meshes = [g for g in loaded.dump() if isinstance(g, trimesh.Trimesh)] if loaded.geometry else []
        if not meshes:
            raise InputError(f"{source} holds no triangle mesh")
        if len(meshes) > 1 and notes is not None:
            notes.append(_merge_note(loaded, len(meshes), source))
        loaded = trimesh.util.concatenate(meshes)
    if isinstance(loaded, trimesh.PointCloud):
        raise InputError(f"{source} is a point cloud, not a mesh")
    if isinstance(loaded, (trimesh.path.Path2D, trimesh.path.Path3D)):
        raise InputError(f"{source} is a path, not a mesh")
    if not isinstance(loaded, trimesh.Trimesh):
        raise InputError(f"{source} is not a triangle mesh")
    if len(loaded.faces) == 0:
        raise InputError(f"{source} has no faces")
    faces, count = np.asarray(loaded.faces), len(loaded.vertices)
    if faces.min() < 0 or faces.max() >= count:  # a mesh built in code with a wrong index
        raise InputError(f"{source} has faces naming vertices it does not have (indices must be 0..{count - 1})")
    if not np.all(np.isfinite(loaded.vertices)):
        raise InputError(f"{source} has non-finite vertices")
    if np.max(np.abs(loaded.vertices)) > MAX_COORDINATE_CM:
        raise InputError(f"{source} has vertices beyond {MAX_COORDINATE_CM:g} cm of its origin")
    return closed_at_seams(loaded)


def closed_at_seams(mesh: trimesh.Trimesh) -> trimesh.Trimesh:
    """The mesh made a closed solid where a repair of how it is written does it; else the mesh.

    trimesh reads an OBJ's vertex once per texture coordinate (and normal) it carries, so a
    textured mesh as packages ship it (pybullet_data's duck, soccer ball, torus) comes split
    along its UV seams: open, though its surface is closed.  Merged by position alone, the
    seams close, and the object gets its centre of mass and its volume's mass instead of its
    surface centroid and its convex hull's (the duck's hull is 27 % heavier).  Where merging
    is not enough, a copy without its degenerate faces (no area) and repeated faces, and
    with its faces wound consistently outwards (an inside-out mesh's volume is negative), is
    taken when that closes it (a mug with one degenerate face: its convex hull was 22 %
    heavier).  A mesh open anyway (a tray, a cup without a bottom) is returned as it is."""
    if mesh.is_watertight and mesh.is_volume:
        return mesh
    merged = trimesh.Trimesh(vertices=mesh.vertices, faces=mesh.faces, process=False)
    merged.merge_vertices()  # positions only: the copy has no texture or normals to keep apart
    if merged.is_watertight and merged.is_volume:
        return merged
    repaired = merged.copy()
    repaired.update_faces(repaired.nondegenerate_faces())
    repaired.update_faces(repaired.unique_faces())
    repaired.remove_unreferenced_vertices()
    if repaired.is_watertight:
        trimesh.repair.fix_normals(repaired)  # one winding, outwards
    if repaired.is_watertight and repaired.is_volume:
        return repaired
    return merged if merged.is_watertight else mesh


#: Formats trimesh reads only with an optional package: the suffix, the module, the package to install.
LOADER_PACKAGES = {
    ".dae": ("collada", "pycollada"),
    ".step": ("cascadio", "cascadio"),
    ".stp": ("cascadio", "cascadio"),
    ".3mf": ("lxml", "lxml"),
}


def unreadable_mesh(path: Path, exc: Exception) -> InputError:
    """The error for a file trimesh cannot load, in words: its loaders raise
    whatever their parsing meets (an index error, a missing optional package
    it wanted for guessing a text encoding ...), none of it meant for a user."""
    kind = path.suffix.lstrip(".").upper() or "mesh"
    module, package = LOADER_PACKAGES.get(path.suffix.lower(), (None, None))
    if isinstance(exc, ImportError) and module is not None and importlib.util.find_spec(module) is None:
        return InputError(f"cannot read {path}: trimesh needs {package} to read {kind} files (pip install {package})")
    if isinstance(exc, ImportError):
        return InputError(f"cannot read {path}: it is neither a binary {kind} file nor UTF-8 text")
    if isinstance(exc, MemoryError):
        return InputError(f"cannot read {path}: it would need more memory than there is")
    if isinstance(exc, (ValueError, NotImplementedError)) and str(exc) and "not supported" in str(exc):
        # robosuite keeps each MuJoCo .msh beside the .stl it was made from: name the one to give
        beside = sorted(p.name for p in path.parent.glob(f"{glob.escape(path.stem)}.*") if p != path and mesh_file(p))
        also = f"; beside it: {', '.join(beside)}" if beside else ""
        return InputError(f"cannot read {path}: trimesh does not read {kind} files{also}")
    if type(exc) in (ValueError, NotImplementedError) and str(exc):  # trimesh's own messages are words
        return InputError(f"cannot read {path} as a mesh: {str(exc).splitlines()[0]}")
    return InputError(f"cannot read {path}: it is not a valid {kind} file (damaged, or another format)")


def _mesh_named(path: str | Path, named_by: str) -> trimesh.Trimesh:
    """:func:`load_mesh` of a mesh another input names (an option, a TOML key): its error says which."""
    try:
        return load_mesh(path)
    except InputError as exc:
        raise InputError(f"{named_by}: {exc}") from None


def load_mesh(path: str | Path, units: str = "cm", notes: list[str] | None = None) -> trimesh.Trimesh:
    """Load a mesh file as one mesh, its coordinates read in ``units`` and returned in cm:
    a regular file of at most :data:`limits.MAX_MESH_BYTES`; ``notes`` (when given) gets a line
    when the file was a scene of several meshes, merged."""
    path = Path(path)
    check_units(units)
    if regular_file_size(path, MAX_MESH_BYTES, "mesh file") == 0:
        raise InputError(f"{path} is empty")
    if path.suffix.lower() == ".urdf":  # a robotics package's object: say which mesh it names
        raise urdf_advice(path)
    if path.suffix.lower() == ".xml" and (model := mjcf_root(path)) is not None:  # robosuite's: the same
        raise mjcf_advice(path, model)
    try:
        loaded = trimesh.load(str(path))
    except Exception as exc:  # trimesh raises many kinds for unreadable files
        raise unreadable_mesh(path, exc) from None
    if notes is not None and path.suffix.lower() == ".obj" and isinstance(loaded, trimesh.Trimesh):
        _note_obj_objects(path, notes)
    return in_cm(_as_mesh(loaded, str(path), notes), units)


def _note_obj_objects(path: Path, notes: list[str]) -> None:
    """The merge note of a scene (:func:`_as_mesh`) for an OBJ of several ``o`` objects, which trimesh
    loads as one mesh without a word (a scene file of the same meshes is said to be merged); the
    mesh grasped stays the one trimesh loaded."""
    with open(path, "rb") as handle:  # most OBJs name one object or none: read the scene only for two
        named = {line.split(maxsplit=1)[1].strip() for line in handle if line.startswith(b"o ") and len(line) > 2}
    if len(named) < 2:
        return
    try:
        scene = trimesh.load(str(path), force="scene", split_objects=True, group_material=False)
    except Exception:  # noqa: BLE001 - the note is a courtesy: the mesh itself loaded
        return
    if not isinstance(scene, trimesh.Scene) or len(scene.geometry) < 2:
        return
    parts = [g for g in scene.dump() if isinstance(g, trimesh.Trimesh)]
    if not _one_body(parts):
        notes.append(_merge_note(scene, len(parts), str(path)))


def _one_body(parts: list[trimesh.Trimesh]) -> bool:
    """Whether the parts' bounding boxes meet in one cluster: the pieces of one body (a convex
    decomposition, as pybullet_data's VHACD hulls), not objects apart (a can beside a wall)."""
    boxes = [np.asarray(p.bounds, dtype=float) for p in parts if len(p.faces)]
    if len(boxes) < 2:
        return True
    span = float(np.max([b[1] for b in boxes]) - np.min([b[0] for b in boxes]))
    slack = 1e-3 * span  # boxes this close count as meeting (pieces share faces)
    reached, frontier = {0}, [0]
    while frontier:
        a = boxes[frontier.pop()]
        for j, b in enumerate(boxes):
            if j not in reached and np.all(a[0] <= b[1] + slack) and np.all(b[0] <= a[1] + slack):
                reached.add(j)
                frontier.append(j)
    return len(reached) == len(boxes)


def in_cm(mesh: trimesh.Trimesh, units: str, scale: float = 1.0) -> trimesh.Trimesh:
    """The mesh with its vertices, read in ``units`` and multiplied by ``scale``, in cm (the
    product's decimal point moved by :func:`to_cm`); the mesh itself when they already are
    (cm, scale 1).  An InputError for a bad unit or scale, or vertices beyond
    :data:`limits.MAX_COORDINATE_CM` once scaled."""
    scale = check_scale(scale)
    if check_units(units) == "cm" and scale == 1.0:
        return mesh
    vertices = _size_cm(mesh.vertices, units, scale, "the mesh")
    return trimesh.Trimesh(vertices=vertices, faces=mesh.faces, process=False)


def primitive(shape: str, table: Mapping[str, Any], units: str = "cm", scale: float = 1.0) -> trimesh.Trimesh:
    """A primitive mesh in its own frame (axis along z, centred at 0), cm; its sizes in
    ``table`` are read in ``units`` and multiplied by ``scale``."""
    what = f"[object] {shape}"
    scale = check_scale(scale)

    def size(key: str) -> float:
        return _positive(table, key, what, units, scale)

    if shape == "cylinder":
        return trimesh.creation.cylinder(radius=size("radius"), height=size("height"), sections=96)
    if shape == "capsule":
        return trimesh.creation.capsule(height=size("height"), radius=size("radius"), count=[48, 48])
    if shape == "sphere":
        return trimesh.creation.icosphere(subdivisions=4, radius=size("radius"))
    if shape == "box":
        extents = vector3(table.get("extents"), f"{what}.extents") if "extents" in table else None
        if extents is None or np.any(extents <= 0):
            raise InputError(f"{what} needs extents = [x, y, z], all > 0")
        return trimesh.creation.box(extents=_size_cm(extents, units, scale, f"{what}.extents"))
    raise InputError(f"unknown object shape {shape!r} (known: {', '.join(SHAPE_KEYS)})")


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


def _cutting_point(placed: trimesh.Trimesh, grasp_point: np.ndarray | None, at: Any = None) -> tuple[np.ndarray, str]:
    """The planes' point: the grasp point (checked against the bounds), else the centre of mass
    of a closed mesh, else its surface centroid; and which it is.  ``at``: where the grasp point
    will be put (the error then says in which frame it is given)."""
    if grasp_point is not None:
        lo, hi = placed.bounds
        if np.any(grasp_point < lo - 1e-9) or np.any(grasp_point > hi + 1e-9):
            where = None if at is None else [float(v) for v in at]
            frame = (
                "the base frame"
                if where is None
                else (f"the object's own frame, rotated but not yet moved: at = {where} puts that point there")
            )
            raise InputError(
                f"grasp point {grasp_point.tolist()} lies outside the object's bounds "
                f"{lo.round(3).tolist()} .. {hi.round(3).tolist()} (cm, in {frame})"
            )
        return np.asarray(grasp_point, float), "grasp point"
    if placed.is_watertight and placed.is_volume:
        return np.asarray(placed.center_mass, float), "centre of mass"
    return np.asarray(placed.centroid, float), "centroid"


def make_object(
    mesh: trimesh.Trimesh,
    translation: np.ndarray | None = None,
    rotation: np.ndarray | None = None,
    grasp_point: np.ndarray | None = None,
    name: str = "object",
    at: np.ndarray | None = None,
    units: str | None = None,
    scale: float | None = None,
    pose: Pose | None = None,
    world: World | None = None,
) -> GraspObject:
    """Pose a mesh and choose the point the planes pass through.

    Parameters
    ----------
    mesh : trimesh.Trimesh
        In its own frame, in the pose's units.
    translation, rotation, grasp_point, at, units, scale : optional
        The :class:`pose.Pose`'s fields as keywords, over ``pose``: translation (cm) and
        rotation vector (rad); the grasp point (cm, in the base frame of the posed object;
        with ``at``: of the object rotated but not yet moved), within the posed mesh's bounding
        box; ``at``, instead of ``translation``: where the grasp point (given, or the centre of
        mass) lands, cm; the unit of the mesh's coordinates (default cm) and a factor they are
        multiplied by (in [:data:`limits.MIN_SCALE`, :data:`limits.MAX_SCALE`]; default 1),
        both before the pose.
    name : str
    pose : Pose, optional
    world : World, optional
        Obstacles (files in the mesh's frame and units, placed with it), a support and the
        clearance, as for :func:`load_object`; not a target (a mesh is no scene).
    """
    pose = Pose.of(pose, translation=translation, rotation=rotation, grasp_point=grasp_point, at=at)
    pose = Pose.of(pose, units=units, scale=scale)
    if world is not None and world.target is not None:
        raise InputError(f"a target ({world.target!r}) names a geometry of a scene file: a mesh has none")
    unit = pose.units or "cm"
    mesh = _as_mesh(mesh, name)  # a mesh handed over by a script is checked as a loaded file is
    obj = posed_object(in_cm(mesh, unit, pose.factor), pose, name)
    obj.units, obj.scale = unit, pose.factor
    return obj if world is None else _in_world(obj, [], world)


#: The package's folder: frames in it are not the user's.
_PACKAGE = str(Path(__file__).parents[1])  # as the frames name their files (unresolved)


def _caller_outside() -> int:
    """The ``stacklevel`` of :func:`warnings.warn` that names the first frame outside the
    package, the user's own call, whichever of the loaders (``grasp``, ``load_object``,
    ``make_object``, a batch) led to the one that warns."""
    level, frame = 1, sys._getframe(1)  # 1: the warning function's own line
    while frame is not None and frame.f_code.co_filename.startswith(_PACKAGE):
        frame, level = frame.f_back, level + 1
    return level


def posed_object(mesh: trimesh.Trimesh, pose: Pose, name: str = "object", said: tuple[str, ...] = ()) -> GraspObject:
    """A mesh already in cm (the pose's units and scale applied) moved by the pose's rotation
    and translation or ``at``, with its cutting point (:func:`make_object`); its warnings (each
    also given to :func:`warnings.warn`) are whether it is open, then ``said`` of its loading."""
    translation = pose.vector("translation")
    rotation = pose.vector("rotation")
    placed, rot = place(
        mesh, np.zeros(3) if translation is None else translation, np.zeros(3) if rotation is None else rotation
    )
    transform = np.eye(4)
    transform[:3, :3] = rot
    transform[:3, 3] = 0.0 if translation is None else translation
    notes = list(said)
    defect = solid_defect(placed)
    if defect:  # said first
        notes.insert(0, f"{name} {defect}: using the centroid of its surface, not a centre of mass")
    for note in notes:
        warnings.warn(note, stacklevel=_caller_outside())
    point, source = _cutting_point(placed, pose.vector("grasp_point"), pose.at)
    if pose.at is not None:
        target = vector3(list(pose.at), "at")
        placed.apply_translation(target - point)
        transform[:3, 3] += target - point
        point = target
    return GraspObject(placed, point, source, rot, name, notes, transform=transform)


def _unknown_keys(given: Any, known: tuple[str, ...], where: str) -> None:
    """An InputError naming the keys of ``given`` not in ``known``, the known ones, and for each
    the shape it belongs to or the known key it most likely meant (:func:`problem.no_unknown_keys`)."""

    def shape_of(key: str) -> str | None:
        shapes = [shape for shape, keys in SHAPE_KEYS.items() if key in keys]
        return f"{key} is a key of shape {' or '.join(shapes)}" if shapes else None

    no_unknown_keys(given, known, where, shape_of)


def object_table(data: Mapping[str, Any], path: Path) -> tuple[str, Mapping[str, Any]]:
    """The shape and ``[object]`` table of a parsed object file, every key checked."""
    if "object" not in data and {"model", "circle"} & set(data):
        raise InputError(f"{path} is a problem file (model, [circle]), not an object: use octgrasp solve {path}")
    _unknown_keys(data, ("object", "obstacle"), f"{path}'s top level")
    table = data.get("object")
    if not isinstance(table, Mapping):
        raise InputError(f"{path} has no [object] table")
    shape = table.get("shape")
    if not isinstance(shape, str) or shape not in SHAPE_KEYS:
        got = "" if shape is None else f", got {shape!r}"
        raise InputError(f"[object] needs shape = one of {', '.join(SHAPE_KEYS)}{got}")
    _unknown_keys(table, ("shape", *SHAPE_KEYS[shape], *POSE_KEYS, *MASS_KEYS), f'[object] (shape = "{shape}")')
    if "translation" in table and "at" in table:
        raise InputError("[object] gives translation and at: give one (at places the grasp point)")
    if "mass" in table and "density" in table:
        raise InputError("[object] gives mass and density: give one (density is times the volume)")
    return shape, table


def _file_vector(table: Mapping[str, Any], key: str) -> np.ndarray | None:
    return vector3(table[key], f"object.{key}") if key in table else None


def _file_grasp_point(
    table: Mapping[str, Any],
    translation: np.ndarray | None,
    rotation: np.ndarray | None,
    at: np.ndarray | None,
    grown: float = 1.0,
) -> np.ndarray | None:
    """The file's grasp point for the final pose: it moves with the object when the caller's
    translation, rotation or ``at`` replace the file's (see :func:`make_object` for ``at``),
    and scales with it by ``grown``, the caller's scale over the file's."""
    given = _file_vector(table, "grasp_point")
    if given is None:
        return None
    file_t, file_r = _file_vector(table, "translation"), _file_vector(table, "rotation")
    own = Rotation.from_rotvec(np.zeros(3) if file_r is None else file_r)
    local = own.inv().apply(given - (np.zeros(3) if file_t is None else file_t)) * grown
    posed = Rotation.from_rotvec(np.zeros(3) if rotation is None else rotation).apply(local)
    return posed if at is not None else posed + (np.zeros(3) if translation is None else translation)


def load_object(
    path: str | Path,
    translation: np.ndarray | None = None,
    rotation: np.ndarray | None = None,
    grasp_point: np.ndarray | None = None,
    units: str | None = None,
    at: np.ndarray | None = None,
    scale: float | None = None,
    pose: Pose | None = None,
    world: World | None = None,
) -> GraspObject:
    """An object from a mesh file or a TOML ``[object]`` file, in its world.

    Parameters
    ----------
    path : str or Path
    translation, rotation, grasp_point, units, at, scale : optional
        The :class:`pose.Pose`'s fields as keywords, over ``pose``; what is given replaces a
        TOML file's own.  Translation (cm) and rotation vector (rad); grasp point (cm, base
        frame: see :func:`make_object`); the unit of the mesh's coordinates or the primitive's
        sizes (default the file's ``units``, else cm); ``at``, instead of a translation: where
        the grasp point goes, cm; ``scale``: multiplies the coordinates or sizes, with the unit
        and before the pose (default the file's ``scale``, else 1; a file's grasp point scales
        with it).
    pose : Pose, optional
    world : World, optional
        Obstacles (files in the object's frame and units), a support, the clearance and, for a
        scene file, the target's name (:mod:`world`); with a TOML file's ``[[obstacle]]``
        tables, placed by the same pose as the object.

    Raises
    ------
    InputError
        A missing or unreadable file, a bad value, an unknown key (the known ones are named),
        or both a translation and ``at``.
    """
    if not isinstance(path, (str, Path)):
        kind = type(path).__name__
        raise InputError(f"load_object reads a file: give its path, not a {kind} (make_object poses a mesh)")
    path = Path(path)
    pose = Pose.of(pose, translation=translation, rotation=rotation, grasp_point=grasp_point, at=at)
    pose = Pose.of(pose, units=units, scale=scale)  # checked before the mesh is read
    world = World() if world is None else world
    mass_table = None  # a TOML [object] table may give the mass or the density
    merged: list[str] = []  # a scene's meshes merged into one: said
    if path.suffix.lower() != ".toml":
        final = Pose.of(pose, units=pose.units or "cm")
        mesh, own = _mesh_file_parts(path, final, world.target, merged)
        name = path.stem if world.target is None else world.target
    else:
        if world.target is not None:
            raise InputError(f"--target names a geometry of a scene file (GLB, glTF, OBJ), not of {path}")
        data = read_toml(path)
        shape, table = object_table(data, path)
        mesh, final = _file_object(path, shape, table, pose)
        own, name = obstacle_tables(data, path, final.units or "cm", final.factor), path.stem
        mass_table = table
    obj = posed_object(mesh, final, name, tuple(merged))
    obj.units, obj.scale = final.units or "cm", final.factor
    if mass_table is not None:
        obj.mass_kg, obj.density_kg_m3 = (_file_mass(mass_table, key) for key in MASS_KEYS)
    if own or world != World():
        obj = _in_world(obj, own, world)
    return obj


def _mesh_file_parts(
    path: Path, pose: Pose, target: str | None, notes: list[str]
) -> tuple[trimesh.Trimesh, list[tuple[str, trimesh.Trimesh]]]:
    """A mesh file's object (cm, the pose's units and scale) and its scene's other meshes (name,
    mesh) when ``target`` names one; without a target a scene's meshes are one object, and
    ``notes`` gets the line that says so."""
    unit = pose.units or "cm"
    if target is None:
        return in_cm(load_mesh(path, notes=notes), unit, pose.factor), []
    chosen, rest = load_scene(path, target)
    return in_cm(chosen, unit, pose.factor), [(name, in_cm(m, unit, pose.factor)) for name, m in rest]


def _in_world(obj: GraspObject, own: list[tuple[str, trimesh.Trimesh]], world: World) -> GraspObject:
    """The object with its obstacles placed by its pose: the file's own (cm, object frame),
    the world's files (in the object's units and scale) and the support."""
    files = [(Path(p).stem, in_cm(_mesh_named(p, "--obstacle"), obj.units, obj.scale)) for p in world.obstacles]
    obstacles = [placed(name, mesh, obj.transform) for name, mesh in own + files]
    if world.support is None:
        obj.obstacles = tuple(unique_names(obstacles))
    else:  # the slab keeps its name, by which the reasons count it: an obstacle of that name is renamed
        slab = support_slab(obj.mesh, None if world.support is True else float(world.support))
        obj.obstacles = (*unique_names(obstacles, reserved=(slab.name,)), slab)
    obj.clearance = world.clearance
    return obj


def load_scene(path: Path, target: str) -> tuple[trimesh.Trimesh, list[tuple[str, trimesh.Trimesh]]]:
    """A scene file's ``target`` mesh and its other meshes (name, mesh), in the file's frame and
    units (:func:`world.scene_parts`); an InputError naming the geometries when none is ``target``."""
    if regular_file_size(path, MAX_MESH_BYTES, "scene file") == 0:
        raise InputError(f"{path} is empty")
    try:
        loaded = trimesh.load(str(path), force="scene", split_objects=True, group_material=False)
    except Exception as exc:  # trimesh raises many kinds for unreadable files
        raise unreadable_mesh(path, exc) from None
    parts = scene_parts(loaded, str(path))
    target = _target_node(loaded, parts, target, path)
    return _as_mesh(parts[target], f"{path}:{target}"), [(n, m) for n, m in parts.items() if n != target]


def _target_node(loaded: Any, parts: dict[str, trimesh.Trimesh], target: str, path: Path) -> str:
    """The part ``target`` names: a node (as :func:`world.scene_parts` names the parts), else the
    one node placing the geometry of that name; an InputError naming the parts otherwise."""
    if target in parts:
        return target
    graph = getattr(loaded, "graph", None)
    nodes = [n for n in sorted(graph.nodes_geometry) if graph[n][1] == target] if graph is not None else []
    placed = [str(n) for n in nodes if str(n) in parts]
    if len(placed) == 1:
        return placed[0]
    if len(placed) > 1:
        raise InputError(
            f"{path}: the geometry {target!r} is placed by {len(placed)} nodes ({', '.join(placed)}): "
            "name one of them as the target (the others are obstacles)"
        )
    raise InputError(f"{path} has no geometry named {target!r} (it has: {', '.join(parts)})")


def obstacle_tables(data: Mapping[str, Any], path: Path, units: str, scale: float) -> list[tuple[str, trimesh.Trimesh]]:
    """An object file's ``[[obstacle]]`` tables as (name, mesh) in the object's frame, cm: a
    primitive (``shape`` and its sizes) or a mesh (``file``, relative to the file), its sizes,
    vertices and ``translation`` in the object's ``units`` times ``scale``, turned by
    ``rotation`` (rad), named by ``name`` (default ``obstacle-K``)."""
    tables = data.get("obstacle", [])
    if not isinstance(tables, list) or not all(isinstance(t, Mapping) for t in tables):
        raise InputError(f"{path}: obstacles are [[obstacle]] tables")
    out = []
    for k, table in enumerate(tables, start=1):
        where = f"[[obstacle]] {k}"
        shape = table.get("shape", "mesh" if "file" in table else None)
        if shape not in SHAPE_KEYS:
            raise InputError(f"{where} needs shape = one of {', '.join(SHAPE_KEYS)} (or file = ...)")
        _unknown_keys(table, (*OBSTACLE_KEYS, *SHAPE_KEYS[shape]), f'{where} (shape = "{shape}")')
        if shape == "mesh":
            if not isinstance(table.get("file"), str):
                raise InputError(f'{where} shape = "mesh" needs file = "..."')
            mesh = in_cm(_mesh_named(path.parent / table["file"], f"{path}: {where} file"), units, scale)
        else:
            mesh = primitive(shape, table, units, scale)
        given = _file_vector(table, "translation")
        shift = np.zeros(3) if given is None else _size_cm(given, units, scale, f"{where}.translation")
        turn = table.get("rotation", (0.0, 0.0, 0.0))
        mesh, _ = place(mesh, shift, np.array(bounded_vector(turn, f"{where}.rotation (rad)", MAX_ROTATION_RAD)))
        name = table.get("name", f"obstacle-{k}")
        if not isinstance(name, str) or not name.strip():
            raise InputError(f"{where}: name must be a word, got {name!r}")
        out.append((name, mesh))
    return out


def _file_object(path: Path, shape: str, table: Mapping[str, Any], pose: Pose) -> tuple[trimesh.Trimesh, Pose]:
    """An ``[object]`` table's mesh or primitive in cm (scaled, in its unit) and its final pose:
    the caller's over the file's."""
    unit = check_units(pose.units if pose.units is not None else table.get("units", "cm"))
    own_scale = check_scale(table.get("scale", 1.0), "object.scale")
    factor = own_scale if pose.scale is None else pose.scale
    translation, at, rotation = pose.vector("translation"), pose.vector("at"), pose.vector("rotation")
    if translation is None and at is None:
        translation, at = _file_vector(table, "translation"), _file_vector(table, "at")
    rotation = rotation if rotation is not None else _file_vector(table, "rotation")
    point = pose.vector("grasp_point")
    if point is None:  # the file's, as written for its own pose, else moved with the object
        point = (
            _file_vector(table, "grasp_point")
            if not pose.placed
            else _file_grasp_point(table, translation, rotation, at, factor / own_scale)
        )
    final = Pose(unit, factor, _tuple(translation), _tuple(rotation), _tuple(at), _tuple(point))
    if shape == "mesh":
        if not isinstance(table.get("file"), str):
            raise InputError('[object] shape = "mesh" needs file = "..."')
        return in_cm(_mesh_named(path.parent / table["file"], f"{path}: [object] file"), unit, factor), final
    return primitive(shape, table, unit, factor), final  # built in cm, its sizes read in the unit and scaled


def _tuple(vector: np.ndarray | None) -> tuple[float, float, float] | None:
    return None if vector is None else (float(vector[0]), float(vector[1]), float(vector[2]))


def _file_mass(table: Mapping[str, Any], key: str) -> float | None:
    """The file's ``mass`` or ``density`` (checked by :func:`mass.check_mass`, a density by
    :func:`options.check_density`: > 0), None when not given."""
    check = check_density if key == "density" else check_mass
    return None if key not in table else check(table[key], f"object.{key}")


def mesh_formats() -> list[str]:
    """The file formats trimesh reads meshes from here, as suffixes without the dot: its mesh
    loaders' (but point clouds') and its archives' (``zip``, ``tar.gz`` ...), sorted.  Images,
    materials (``mtl``), URDF and path formats (``dxf``, ``svg``) are not among them."""
    loading = trimesh.exchange.load
    formats = (set(loading.mesh_formats()) | set(loading.compressed_loaders)) - set(POINT_CLOUD_FORMATS)
    return sorted(formats)


def mesh_file(path: str | Path) -> bool:
    """Whether trimesh reads the file as a mesh, by its name's ending (:func:`mesh_formats`,
    any case: ``MUG.STL``, ``scene.tar.gz``); the file is not opened."""
    name = Path(path).name.lower()
    return any(name.endswith(f".{suffix}") for suffix in mesh_formats())


def object_kind(path: str | Path) -> str | None:
    """``"mesh"`` for a file trimesh reads as a mesh (:func:`mesh_file`), ``"object"`` for a TOML
    file with an ``[object]`` table, ``"urdf"`` and ``"mjcf"`` for a robotics package's object
    description (``grasp`` names the mesh it holds), None otherwise (for the CLI's hint that such
    files go to ``grasp``)."""
    path = Path(path)
    suffix = path.suffix.lower().lstrip(".")
    if suffix == "urdf":
        return "urdf"
    if suffix == "xml":
        return "mjcf" if path.is_file() and mjcf_root(path) is not None else None
    if suffix != "toml":
        return "mesh" if mesh_file(path) else None
    try:
        return "object" if isinstance(read_toml(path).get("object"), Mapping) else None
    except InputError:
        return None
