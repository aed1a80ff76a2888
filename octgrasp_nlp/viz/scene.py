"""Interactive 3-D scenes of a grasp: the object, the arm as a tube, the object circle.

:func:`grasp_scene` builds a ``trimesh.Scene`` of one configuration: the object mesh (grey,
semi-transparent), one tube of diameter ``robot.width`` per section around its backbone (coloured
by :data:`SECTION_COLOURS`), the object circle as a thin purple tube, optional contact points
(yellow spheres) and a plate under the arm's base.  :func:`write_scene` writes it as GLB (any glTF
viewer, Blender) or as one HTML page that a browser opens with no network: the geometry is
embedded as base64 float32/uint arrays and drawn by the small WebGL viewer in ``viewer.html`` (drag: rotate,
shift-drag or right-drag: pan, wheel: zoom, double-click: reset).

Why not ``trimesh.viewer.notebook.scene_to_html``: in trimesh 5.2 its template
(``resources/templates/viewer.zip``) fetches nothing from a CDN but inlines a minified three.js r140,
~700 kB in every page; that would work offline, but the page still carries URL strings (a link in
a comment, the XHTML namespace) that a check for external references cannot tell from a load, it
has no legend, and the template is trimesh's private resource, free to change.  The page here is
an ~11 kB template, and its Content-Security-Policy forbids every load, so a browser would refuse
to fetch anything even if a later edit tried to.

Geometry names say what they are: ``object``, ``section-1`` .. ``section-n``, ``object-circle``,
``contacts``, ``base``, and ``obstacle-NAME`` for each obstacle of the world (grey).  Units are cm.
"""

from __future__ import annotations

import base64
import html
import json
from importlib import resources
from pathlib import Path
from typing import Any, Sequence

import numpy as np
import trimesh

from ..core.circle import ObjectCircle
from ..core.errors import InputError
from ..core.kinematics import backbone_points
from ..core.robot import Robot
from ..runtime.atomicio import write_atomic
from .tubes import circle_tube, section_tubes, spheres

RGBA = tuple[int, int, int, int]

#: Colours (RGBA, 0-255) of the arm's sections, base first.  Saturated and far apart, so that a
#: screenshot test can find each one under shading; an arm with more sections cycles through them.
SECTION_COLOURS: tuple[RGBA, ...] = (
    (64, 64, 64, 255),  # section 1: dark grey
    (220, 30, 30, 255),  # section 2: red
    (20, 160, 40, 255),  # section 3: green
    (30, 80, 230, 255),  # section 4: blue
    (255, 140, 0, 255),  # section 5: orange
)
#: The object: grey, alpha 130/255 so that the arm shows through it.
OBJECT_COLOUR: RGBA = (125, 125, 135, 130)
CIRCLE_COLOUR: RGBA = (140, 40, 200, 255)  # purple
CONTACT_COLOUR: RGBA = (250, 215, 0, 255)  # yellow
BASE_COLOUR: RGBA = (20, 20, 20, 255)
#: The world's obstacles and support: grey, a little more opaque than the object.
OBSTACLE_COLOUR: RGBA = (150, 150, 150, 170)

SUFFIXES = (".glb", ".html")


def section_colour(index: int) -> RGBA:
    """RGBA colour of section ``index`` (0-based)."""
    return SECTION_COLOURS[index % len(SECTION_COLOURS)]


def _material(rgba: RGBA, name: str) -> trimesh.visual.TextureVisuals:
    """One colour per mesh as a glTF material: glTF blends only under a material whose
    ``alphaMode`` is BLEND (vertex colours' alpha is ignored otherwise), and a material costs no
    per-vertex bytes."""
    opaque = rgba[3] == 255
    material = trimesh.visual.material.PBRMaterial(
        name=name,
        baseColorFactor=list(rgba),
        metallicFactor=0.0,
        roughnessFactor=0.8,
        alphaMode="OPAQUE" if opaque else "BLEND",
        doubleSided=not opaque,
    )
    return trimesh.visual.TextureVisuals(material=material)


def default_view(points: np.ndarray, avoid: np.ndarray | None = None) -> tuple[float, float]:
    """A camera direction (azimuth, elevation) in rad, z up, that spreads ``points`` ((m, 3), cm)
    widest on the screen: the largest area (determinant of the 2-D covariance) of their projection
    among 24 azimuths and elevations 0.3, 0.6 and 0.9 rad, looking from above as a person would.

    ``avoid`` ((3,) unit vector, e.g. the object circle's normal) excludes directions within 30
    degrees of it: a wrap seen face-on is widest but looks flat.
    """
    centred = points - points.mean(axis=0)
    azimuth, elevation = np.meshgrid(np.arange(24) * (2 * np.pi / 24), [0.3, 0.6, 0.9])
    azimuth, elevation = azimuth.ravel(), elevation.ravel()
    eye = np.stack([np.cos(elevation) * np.cos(azimuth), np.cos(elevation) * np.sin(azimuth), np.sin(elevation)], -1)
    right = np.stack([-np.sin(azimuth), np.cos(azimuth), np.zeros_like(azimuth)], axis=-1)
    up = np.cross(eye, right)
    plane = np.stack([right, up], axis=1)  # (views, 2, 3): screen axes
    area = np.linalg.det(plane @ (centred.T @ centred) @ plane.transpose(0, 2, 1))  # 2-D covariances
    if avoid is not None:
        area = np.where(np.abs(eye @ avoid) > np.cos(np.radians(30.0)), -np.inf, area)
    best = int(np.argmax(area))
    return float(azimuth[best]), float(elevation[best])


def _check_config(config: Any, robot: Robot) -> np.ndarray:
    try:
        arr = np.asarray(config, dtype=float)
    except (TypeError, ValueError):
        raise InputError(f"config must be an (n, 3) array of numbers, got {type(config).__name__}") from None
    if arr.ndim != 2 or arr.shape[1] != 3:
        raise InputError(f"config must have shape (n, 3), got {arr.shape}")
    if arr.shape[0] != robot.n_sections:
        raise InputError(f"config has {arr.shape[0]} rows but the robot has {robot.n_sections} sections")
    if not np.all(np.isfinite(arr)) or np.any(arr[:, 1] <= 0):
        raise InputError("config must be finite with section lengths s > 0")
    return arr


def _check_points(points: Any) -> np.ndarray:
    try:
        arr = np.atleast_2d(np.asarray(points, dtype=float))
    except (TypeError, ValueError):
        raise InputError("contacts must be a (k, 3) array of numbers") from None
    if arr.ndim != 2 or arr.shape[1] != 3 or not np.all(np.isfinite(arr)):
        raise InputError(f"contacts must be a finite (k, 3) array, got shape {arr.shape}")
    return arr


def _base_plate(width: float) -> trimesh.Trimesh:
    """A plate just below the base, not touching the first tube's cap (which would z-fight)."""
    plate = trimesh.creation.cylinder(radius=width, height=1.0)
    plate.apply_translation([0.0, 0.0, -0.52])
    return plate


def _check_kinds(mesh: Any, circle: Any, per_section: int, sides: int) -> None:
    if mesh is not None and not isinstance(mesh, trimesh.Trimesh):
        raise InputError(f"mesh must be a trimesh.Trimesh or None, got {type(mesh).__name__}")
    if circle is not None and not isinstance(circle, ObjectCircle):
        raise InputError(f"circle must be an ObjectCircle or None, got {type(circle).__name__}")
    if per_section < 1 or sides < 3:
        raise InputError(f"tube resolution needs per_section >= 1 and sides >= 3, got {per_section}, {sides}")


def _solids(
    mesh: trimesh.Trimesh | None, name: str, obstacles: Sequence[tuple[str, trimesh.Trimesh]]
) -> list[tuple[str, RGBA, str, trimesh.Trimesh]]:
    """(node, colour, label, copy) of the object and of each obstacle (grey), copies not processed."""
    given = ([("object", OBJECT_COLOUR, name, mesh)] if mesh is not None else []) + [
        (f"obstacle-{label}", OBSTACLE_COLOUR, f"obstacle {label}", obstacle) for label, obstacle in obstacles
    ]
    return [
        (node, rgba, label, trimesh.Trimesh(vertices=np.array(m.vertices), faces=np.array(m.faces), process=False))
        for node, rgba, label, m in given
    ]


def grasp_scene(
    mesh: trimesh.Trimesh | None,
    config: np.ndarray | None,
    robot: Robot,
    circle: ObjectCircle | None = None,
    contacts: np.ndarray | None = None,
    name: str | None = None,
    per_section: int = 48,
    sides: int = 24,
    obstacles: Sequence[tuple[str, trimesh.Trimesh]] = (),
) -> trimesh.Scene:
    """A 3-D scene of one grasp.

    Parameters
    ----------
    mesh : trimesh.Trimesh or None
        The object in the arm's base frame, cm (copied, not modified); None: a circle only.
    config : (n, 3) float or None
        Rows ``(kappa [1/cm], s [cm], phi [rad])``, one per section of ``robot``; None: no arm
        (the object, its circle and the base alone: where the object sits).
    robot : Robot
        Its ``width`` (cm) is the tubes' diameter.
    circle : ObjectCircle, optional
        Drawn as a thin purple tube.
    contacts : (k, 3) float, optional
        Contact points in cm, drawn as yellow spheres of radius ``width / 6``.
    name : str, optional
        The object's name for titles; default the mesh's ``metadata["name"]`` or "object".
    per_section, sides : int
        Tube resolution: ring intervals per section and vertices per ring.
    obstacles : sequence of (str, trimesh.Trimesh)
        The world's obstacles by name, cm, base frame: drawn in grey.

    Returns
    -------
    trimesh.Scene
        Geometry named as in the module docstring, each mesh's ``metadata["label"]`` its legend
        line; ``metadata["view"]``: the page's first camera direction (:func:`default_view`).
    """
    config = None if config is None else _check_config(config, robot)
    _check_kinds(mesh, circle, per_section, sides)
    points = None if contacts is None else _check_points(contacts)
    name = name if name is not None else str(mesh.metadata.get("name", "object")) if mesh is not None else "object"
    scene = trimesh.Scene(metadata={"name": name})

    def add(geometry: trimesh.Trimesh, node: str, rgba: RGBA, label: str) -> None:
        geometry.visual = _material(rgba, node)
        geometry.metadata["label"] = label
        scene.add_geometry(geometry, geom_name=node, node_name=node)

    for node, rgba, label, geometry in _solids(mesh, name, obstacles):
        add(geometry, node, rgba, label)
    rows = np.zeros((0, 3)) if config is None else config
    tubes = [] if config is None else section_tubes(config, robot.width / 2.0, per_section, sides)
    for i, (tube, (kappa, s, phi)) in enumerate(zip(tubes, rows)):
        label = f"section {i + 1}: kappa {kappa:.4f} 1/cm, s {s:.2f} cm, phi {phi:.3f} rad"
        add(tube, f"section-{i + 1}", section_colour(i), label)
    if circle is not None:
        add(circle_tube(circle), "object-circle", CIRCLE_COLOUR, f"object circle, r = {circle.radius:.2f} cm")
    if points is not None and len(points):
        add(spheres(points, robot.width / 6.0), "contacts", CONTACT_COLOUR, f"{len(points)} contact point(s)")
    add(_base_plate(robot.width), "base", BASE_COLOUR, "arm base (z0 = initial tangent)")
    scene.metadata["view"] = _first_view(scene, config, circle)
    return scene


def _first_view(scene: trimesh.Scene, config: np.ndarray | None, circle: ObjectCircle | None) -> tuple[float, float]:
    """:func:`default_view` of the arm and the circle, or of the object when there is no arm."""
    shown = [np.zeros((1, 3)) if config is None else backbone_points(config, 16).reshape(-1, 3)]
    if config is None and "object" in scene.geometry:
        shown.append(np.asarray(scene.geometry["object"].vertices))
    if circle is not None:
        shown.append(scene.geometry["object-circle"].vertices)
    return default_view(np.concatenate(shown), None if circle is None else circle.normal)


def _rgba_of(geometry: trimesh.Trimesh) -> list[int]:
    """The one colour a mesh is drawn with: its material's or its main vertex/face colour."""
    material = getattr(geometry.visual, "material", None)
    colour = getattr(material if material is not None else geometry.visual, "main_color", None)
    if colour is None:
        colour = OBJECT_COLOUR
    return [int(c) for c in np.asarray(colour).reshape(-1)[:4]]


def _b64(array: np.ndarray) -> str:
    return base64.b64encode(np.ascontiguousarray(array).tobytes()).decode("ascii")


def scene_html(scene: trimesh.Scene, title: str | None = None) -> str:
    """A self-contained HTML page that draws ``scene`` with WebGL, no network needed.

    Every node's mesh is embedded in world coordinates (positions as little-endian float32,
    triangles as uint16 or uint32, base64), drawn in one colour (its material's or main colour)
    with a headlight; meshes with alpha < 255 are drawn after the opaque ones, back faces first.
    Vertices are split where faces meet at more than 30 degrees, so that smooth shading keeps
    edges such as a disc's rim sharp.

    Parameters
    ----------
    scene : trimesh.Scene
        Triangle meshes only.
    title : str, optional
        The page's title; default "<scene.metadata['name']>: grasp scene".

    Returns
    -------
    str
    """
    if title is None:
        title = f"{scene.metadata.get('name', 'object')}: grasp scene"
    order = {geom_name: k for k, geom_name in enumerate(scene.geometry)}
    nodes = sorted(scene.graph.nodes_geometry, key=lambda node: order.get(scene.graph[node][1], len(order)))
    meshes, legend = [], []
    for node in nodes:
        transform, geom_name = scene.graph[node]
        geometry = scene.geometry[geom_name]
        if not isinstance(geometry, trimesh.Trimesh):
            raise InputError(
                f"scene node {node!r} holds a {type(geometry).__name__}; the HTML viewer draws meshes only"
            )
        if len(geometry.faces) == 0:
            continue
        shaded = trimesh.graph.smooth_shade(geometry, angle=np.radians(30.0))
        vertices = trimesh.transform_points(shaded.vertices, transform)
        wide = len(vertices) > 65535
        rgba = _rgba_of(geometry)
        meshes.append(
            {
                "name": str(node),
                "rgba": rgba,
                "positions": _b64(vertices.astype("<f4")),
                "indices": _b64(shaded.faces.astype("<u4" if wide else "<u2")),
                "wide": wide,
            }
        )
        label = html.escape(str(geometry.metadata.get("label", node)))
        swatch = f"rgba({rgba[0]},{rgba[1]},{rgba[2]},{rgba[3] / 255:.2f})"
        legend.append(f'<li><span class="swatch" style="background:{swatch}"></span>{label}</li>')
    # "</" must not end the data script early; base64 and numbers never contain it
    view = [float(a) for a in scene.metadata.get("view", (-0.9, 0.35))]
    data = json.dumps({"meshes": meshes, "view": view}, separators=(",", ":"), allow_nan=False).replace("</", "<\\/")
    page = resources.files(__package__).joinpath("viewer.html").read_text(encoding="utf-8")
    return (
        page.replace("__TITLE__", html.escape(title)).replace("__LEGEND__", "\n".join(legend)).replace("__DATA__", data)
    )


def write_scene(path: str | Path, scene: Any, *args: Any, title: str | None = None, **kwargs: Any) -> Path:
    """Write a grasp scene to ``.glb`` or ``.html`` (chosen by the suffix), atomically.

    Parameters
    ----------
    path : str or Path
        ``.glb``: binary glTF (trimesh's exporter); ``.html``: a self-contained page
        (:func:`scene_html`) that opens in a browser offline.
    scene : trimesh.Scene, or the first argument of :func:`grasp_scene`
        A built scene, or the object mesh followed in ``args``/``kwargs`` by the rest of
        :func:`grasp_scene`'s arguments: ``write_scene("g.html", mesh, config, robot, circle)``.
    title : str, optional
        The HTML page's title (ignored for GLB).

    Returns
    -------
    Path
        ``path``.

    Raises
    ------
    InputError
        For another suffix, a path that cannot be written, or bad scene arguments.
    """
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in SUFFIXES:
        raise InputError(f"cannot write a scene as {suffix or 'a file without suffix'!r}: use {' or '.join(SUFFIXES)}")
    if isinstance(scene, trimesh.Scene):
        if args or kwargs:
            raise InputError("write_scene takes either a trimesh.Scene or grasp_scene's arguments, not both")
    else:
        scene = grasp_scene(scene, *args, **kwargs)
    data = scene.export(file_type="glb") if suffix == ".glb" else scene_html(scene, title).encode("utf-8")
    write_atomic(path, data)
    return path
