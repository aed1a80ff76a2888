"""Interactive 3-D scenes of a grasp: the object, the arm as a tube, the object circle.

:func:`grasp_scene` builds a ``trimesh.Scene`` of one configuration: the object mesh (grey,
semi-transparent), one tube of diameter ``robot.width`` per section around its backbone (coloured
by :data:`SECTION_COLOURS`), the object circle as a thin purple tube, optional contact points
(yellow spheres) and a plate under the arm's base.  :func:`write_scene` writes it as GLB (any glTF
viewer, Blender) or as one HTML page that a browser opens with no network: the geometry is
embedded as base64 float32/uint arrays and drawn by the small WebGL viewer below (drag: rotate,
shift-drag or right-drag: pan, wheel: zoom, double-click: reset).

Why not ``trimesh.viewer.notebook.scene_to_html``: in trimesh 5.2 its template
(``resources/templates/viewer.zip``) fetches nothing from a CDN but inlines a minified three.js r140,
~700 kB in every page; that would work offline, but the page still carries URL strings (a link in
a comment, the XHTML namespace) that a check for external references cannot tell from a load, it
has no legend, and the template is trimesh's private resource, free to change.  The page here is
an ~11 kB template, and its Content-Security-Policy forbids every load, so a browser would refuse
to fetch anything even if a later edit tried to.

Geometry names say what they are: ``object``, ``section-1`` .. ``section-n``, ``object-circle``,
``contacts``, ``base``.  Units are cm.
"""

from __future__ import annotations

import base64
import html
import json
import os
import secrets
from pathlib import Path
from typing import Any

import numpy as np
import trimesh

from .circle import ObjectCircle
from .errors import InputError
from .kinematics import backbone_points, frames_from_config
from .robot import Robot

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

CIRCLE_TUBE_RADIUS_CM = 0.4  # thin, yet a few pixels wide for a scene ~150 cm across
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


def _tube_faces(rings: int, sides: int, closed: bool) -> np.ndarray:
    """Triangles of a tube of ``rings`` rings of ``sides`` vertices, outward (counter-clockwise
    seen from outside) when each ring runs counter-clockwise about the tangent.  An open tube's
    two cap centres are vertices ``rings * sides`` (start) and ``rings * sides + 1`` (end)."""
    j = np.arange(rings if closed else rings - 1)[:, None]
    k = np.arange(sides)[None, :]
    j_next, k_next = (j + 1) % rings, (k + 1) % sides
    a, b = j * sides + k, j * sides + k_next
    c, d = j_next * sides + k, j_next * sides + k_next
    faces = [np.stack([a, b, d], axis=-1).reshape(-1, 3), np.stack([a, d, c], axis=-1).reshape(-1, 3)]
    if not closed:
        ring = np.arange(sides)
        last = (rings - 1) * sides
        faces.append(np.stack([np.full(sides, rings * sides), (ring + 1) % sides, ring], axis=-1))
        faces.append(np.stack([np.full(sides, rings * sides + 1), last + ring, last + (ring + 1) % sides], axis=-1))
    return np.concatenate(faces)


def sweep_tube(
    centres: np.ndarray,
    normals: np.ndarray,
    binormals: np.ndarray,
    radius: float,
    sides: int = 24,
    closed: bool = False,
) -> trimesh.Trimesh:
    """A tube of circular cross-section swept along a centre line.

    Parameters
    ----------
    centres : (m, 3) float
        Centre line in cm, m >= 2.
    normals, binormals : (m, 3) float
        Unit vectors spanning each ring's plane, with ``normal x binormal`` the tangent; a
        rotation-minimising frame keeps the tube from twisting.
    radius : float
        Tube radius in cm.
    sides : int
        Vertices per ring.
    closed : bool
        Join the last ring to the first (a loop) instead of capping both ends.

    Returns
    -------
    trimesh.Trimesh
        ``m * sides`` ring vertices (ring j first), plus the two cap centres of an open tube;
        watertight, normals outward.
    """
    alpha = 2.0 * np.pi * np.arange(sides) / sides
    offsets = radius * (np.cos(alpha)[:, None] * normals[:, None, :] + np.sin(alpha)[:, None] * binormals[:, None, :])
    vertices = (centres[:, None, :] + offsets).reshape(-1, 3)
    if not closed:
        vertices = np.concatenate([vertices, centres[[0, -1]]])
    return trimesh.Trimesh(vertices=vertices, faces=_tube_faces(len(centres), sides, closed), process=False)


def section_tubes(config: np.ndarray, radius: float, per_section: int = 48, sides: int = 24) -> list[trimesh.Trimesh]:
    """One capped tube per section around the arm's backbone.

    The ring frames are the kinematics' own frames ``R_i Ry(-kappa_i s)`` along the section: a
    constant-curvature section is a planar arc, whose Frenet frame has no torsion and so is
    exactly rotation-minimising.  Section i's last ring and section i+1's first ring lie on one
    circle (``R_{i+1}`` is ``R_tip(i)`` turned about the tangent by ``phi_{i+1}``), so the tubes
    meet without a gap; their vertices are turned by ``phi_{i+1}`` against each other.

    Parameters
    ----------
    config : (n, 3) float
        Rows ``(kappa [1/cm], s [cm], phi [rad])``.
    radius : float
        Tube radius in cm (half the arm's width).
    per_section : int
        Ring intervals per section (``per_section + 1`` rings).
    sides : int
        Vertices per ring.

    Returns
    -------
    list of n trimesh.Trimesh
        Each with ``(per_section + 1) * sides + 2`` vertices, untextured.
    """
    config = np.asarray(config, dtype=float)
    centres = backbone_points(config, per_section)  # (n, m + 1, 3)
    rotations = frames_from_config(config).section_frames  # (n, 3, 3)
    theta = config[:, 0:1] * config[:, 1:2] * np.linspace(0.0, 1.0, per_section + 1)  # (n, m + 1) rad
    local_x = np.stack([np.cos(theta), np.zeros_like(theta), np.sin(theta)], axis=-1)  # Ry(-theta) e_x
    normals = np.einsum("nij,nmj->nmi", rotations, local_x)
    binormals = np.broadcast_to(rotations[:, None, :, 1], normals.shape)  # y_i: the arc's plane normal
    return [sweep_tube(centres[i], normals[i], binormals[i], radius, sides) for i in range(len(config))]


def circle_tube(
    circle: ObjectCircle, radius: float = CIRCLE_TUBE_RADIUS_CM, rings: int = 160, sides: int = 12
) -> trimesh.Trimesh:
    """The object circle as a closed thin tube (a torus) of tube radius ``radius`` cm."""
    u, v = circle.basis()
    t = 2.0 * np.pi * np.arange(rings) / rings
    radial = np.cos(t)[:, None] * u + np.sin(t)[:, None] * v
    # normal x radial is the tangent (basis: u x v = normal), as sweep_tube wants
    return sweep_tube(
        circle.center + circle.radius * radial,
        np.broadcast_to(circle.normal, radial.shape),
        radial,
        radius,
        sides,
        closed=True,
    )


def _spheres(points: np.ndarray, radius: float) -> trimesh.Trimesh:
    """Small spheres of ``radius`` cm at ``points`` ((k, 3), cm), as one mesh."""
    ball = trimesh.creation.icosphere(subdivisions=1, radius=radius)
    vertices = (points[:, None, :] + ball.vertices[None]).reshape(-1, 3)
    faces = (ball.faces[None] + len(ball.vertices) * np.arange(len(points))[:, None, None]).reshape(-1, 3)
    return trimesh.Trimesh(vertices=vertices, faces=faces, process=False)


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


def grasp_scene(
    mesh: trimesh.Trimesh | None,
    config: np.ndarray,
    robot: Robot,
    circle: ObjectCircle | None = None,
    contacts: np.ndarray | None = None,
    name: str | None = None,
    per_section: int = 48,
    sides: int = 24,
) -> trimesh.Scene:
    """A 3-D scene of one grasp.

    Parameters
    ----------
    mesh : trimesh.Trimesh or None
        The object in the arm's base frame, cm; not modified (the scene holds a recoloured copy).
        None for a problem that has only a circle.
    config : (n, 3) float
        Rows ``(kappa [1/cm], s [cm], phi [rad])``, one per section of ``robot``.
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

    Returns
    -------
    trimesh.Scene
        Geometry (and node) names ``object``, ``section-1`` .. ``section-n``, ``object-circle``,
        ``contacts``, ``base``, the ones given; each mesh's ``metadata["label"]`` is a legend line,
        the scene's ``metadata["name"]`` the object's name and ``metadata["view"]`` the HTML
        page's first camera direction (:func:`default_view` of the arm and the circle).
    """
    config = _check_config(config, robot)
    if mesh is not None and not isinstance(mesh, trimesh.Trimesh):
        raise InputError(f"mesh must be a trimesh.Trimesh or None, got {type(mesh).__name__}")
    if circle is not None and not isinstance(circle, ObjectCircle):
        raise InputError(f"circle must be an ObjectCircle or None, got {type(circle).__name__}")
    if per_section < 1 or sides < 3:
        raise InputError(f"tube resolution needs per_section >= 1 and sides >= 3, got {per_section}, {sides}")
    points = None if contacts is None else _check_points(contacts)
    if name is None:
        name = str(mesh.metadata.get("name", "object")) if mesh is not None else "object"

    scene = trimesh.Scene()
    scene.metadata["name"] = name

    def add(geometry: trimesh.Trimesh, node: str, rgba: RGBA, label: str) -> None:
        geometry.visual = _material(rgba, node)
        geometry.metadata["label"] = label
        scene.add_geometry(geometry, geom_name=node, node_name=node)

    if mesh is not None:
        copy = trimesh.Trimesh(vertices=np.array(mesh.vertices), faces=np.array(mesh.faces), process=False)
        add(copy, "object", OBJECT_COLOUR, name)
    for i, tube in enumerate(section_tubes(config, robot.width / 2.0, per_section, sides)):
        kappa, s, phi = config[i]
        label = f"section {i + 1}: kappa {kappa:.4f} 1/cm, s {s:.2f} cm, phi {phi:.3f} rad"
        add(tube, f"section-{i + 1}", section_colour(i), label)
    if circle is not None:
        add(circle_tube(circle), "object-circle", CIRCLE_COLOUR, f"object circle, r = {circle.radius:.2f} cm")
    if points is not None and len(points):
        add(_spheres(points, robot.width / 6.0), "contacts", CONTACT_COLOUR, f"{len(points)} contact point(s)")
    # a plate just below the base (not touching the first tube's cap, which would z-fight)
    plate = trimesh.creation.cylinder(radius=robot.width, height=1.0)
    plate.apply_translation([0.0, 0.0, -0.52])
    add(plate, "base", BASE_COLOUR, "arm base (z0 = initial tangent)")
    shown = [backbone_points(config, 16).reshape(-1, 3)]
    if circle is not None:
        shown.append(scene.geometry["object-circle"].vertices)
    scene.metadata["view"] = default_view(np.concatenate(shown), None if circle is None else circle.normal)
    return scene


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
    data = json.dumps({"meshes": meshes, "view": view}, separators=(",", ":")).replace("</", "<\\/")
    return (
        _PAGE.replace("__TITLE__", html.escape(title))
        .replace("__LEGEND__", "\n".join(legend))
        .replace("__DATA__", data)
    )


def _write_atomic(path: Path, data: bytes) -> None:
    """Write ``data`` to ``path`` through a temporary file in the same folder and ``os.replace``,
    so that a reader never sees half a file; the temporary file is made like ``open`` makes files
    (mode 0666 less the umask, which the kernel applies), not 0600 like ``mkstemp``."""
    temporary = path.with_name(f".{path.name}.{secrets.token_hex(6)}.tmp")
    try:
        fd = os.open(temporary, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666)
    except OSError as exc:
        raise InputError(f"cannot write {path}: {exc.strerror}") from None
    try:
        with os.fdopen(fd, "wb") as handle:
            handle.write(data)
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(temporary, path)
    except OSError as exc:
        try:
            os.unlink(temporary)
        except OSError:
            pass
        raise InputError(f"cannot write {path}: {exc.strerror}") from None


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
    _write_atomic(path, data)
    return path


# The viewer: WebGL 1 (any browser of the last ten years), no library.  Matrices are column-major
# Float32Arrays as WebGL wants them; the camera orbits the scene's bounding-sphere centre with z up
# (the arm's base axis), so that dragging turns the arm about its base like a turntable.
_PAGE = """<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<meta http-equiv="Content-Security-Policy"
      content="default-src 'none'; script-src 'unsafe-inline'; style-src 'unsafe-inline'">
<meta name="viewport" content="width=device-width, initial-scale=1">
<title>__TITLE__</title>
<style>
html, body { margin: 0; height: 100%; overflow: hidden; background: #f7f7f9; font: 12px sans-serif; color: #222; }
canvas { display: block; width: 100%; height: 100%; touch-action: none; cursor: grab; }
#panel { position: absolute; top: 6px; left: 6px; background: rgba(255,255,255,0.6); padding: 4px 8px;
         border-radius: 4px; pointer-events: none; }
#panel h1 { font-size: 13px; margin: 0 0 4px 0; }
#panel ul { list-style: none; margin: 0; padding: 0; }
.swatch { display: inline-block; width: 12px; height: 12px; margin-right: 6px; vertical-align: -2px;
          border: 1px solid #555; }
#hint { color: #666; margin-top: 4px; font-size: 11px; }
#error { color: #b00; font-weight: bold; }
</style>
</head>
<body>
<canvas id="view"></canvas>
<div id="panel">
<h1>__TITLE__</h1>
<ul>
__LEGEND__
</ul>
<div id="hint">drag: rotate &middot; shift/right-drag: pan &middot; wheel: zoom &middot; double-click: reset</div>
<div id="error"></div>
</div>
<script type="application/json" id="scene-data">__DATA__</script>
<script>
"use strict";
(function () {
  const data = JSON.parse(document.getElementById("scene-data").textContent);
  const canvas = document.getElementById("view");
  const gl = canvas.getContext("webgl", { antialias: true, preserveDrawingBuffer: true });
  if (!gl) { document.getElementById("error").textContent = "This browser has no WebGL."; return; }
  const wideIndices = gl.getExtension("OES_element_index_uint");

  function bytes(b64) {
    const text = atob(b64), out = new Uint8Array(text.length);
    for (let i = 0; i < text.length; i++) out[i] = text.charCodeAt(i);
    return out.buffer;
  }
  // area-weighted vertex normals: the unnormalised cross product weighs each face by its area
  function vertexNormals(p, idx) {
    const n = new Float32Array(p.length);
    for (let f = 0; f < idx.length; f += 3) {
      const a = 3 * idx[f], b = 3 * idx[f + 1], c = 3 * idx[f + 2];
      const ux = p[b] - p[a], uy = p[b + 1] - p[a + 1], uz = p[b + 2] - p[a + 2];
      const vx = p[c] - p[a], vy = p[c + 1] - p[a + 1], vz = p[c + 2] - p[a + 2];
      const nx = uy * vz - uz * vy, ny = uz * vx - ux * vz, nz = ux * vy - uy * vx;
      for (const v of [a, b, c]) { n[v] += nx; n[v + 1] += ny; n[v + 2] += nz; }
    }
    for (let v = 0; v < n.length; v += 3) {
      const len = Math.hypot(n[v], n[v + 1], n[v + 2]) || 1;
      n[v] /= len; n[v + 1] /= len; n[v + 2] /= len;
    }
    return n;
  }
  function shader(type, source) {
    const s = gl.createShader(type);
    gl.shaderSource(s, source);
    gl.compileShader(s);
    if (!gl.getShaderParameter(s, gl.COMPILE_STATUS)) throw new Error(gl.getShaderInfoLog(s));
    return s;
  }
  const program = gl.createProgram();
  gl.attachShader(program, shader(gl.VERTEX_SHADER, [
    "attribute vec3 position; attribute vec3 normal;",
    "uniform mat4 view; uniform mat4 projection; uniform mat3 rotation;",
    "varying vec3 viewNormal;",
    "void main() { viewNormal = rotation * normal; gl_Position = projection * view * vec4(position, 1.0); }"
  ].join("\\n")));
  // a headlight a little above and right of the eye; abs() lights both sides, since meshes may be open
  gl.attachShader(program, shader(gl.FRAGMENT_SHADER, [
    "precision mediump float;",
    "uniform vec4 colour; varying vec3 viewNormal;",
    "void main() {",
    "  float d = abs(dot(normalize(viewNormal), normalize(vec3(0.3, 0.4, 1.0))));",
    "  gl_FragColor = vec4(colour.rgb * (0.35 + 0.65 * d), colour.a);",
    "}"
  ].join("\\n")));
  gl.linkProgram(program);
  if (!gl.getProgramParameter(program, gl.LINK_STATUS)) throw new Error(gl.getProgramInfoLog(program));
  gl.useProgram(program);
  const loc = {
    position: gl.getAttribLocation(program, "position"), normal: gl.getAttribLocation(program, "normal"),
    view: gl.getUniformLocation(program, "view"), projection: gl.getUniformLocation(program, "projection"),
    rotation: gl.getUniformLocation(program, "rotation"), colour: gl.getUniformLocation(program, "colour")
  };

  const lo = [Infinity, Infinity, Infinity], hi = [-Infinity, -Infinity, -Infinity];
  const meshes = [];
  for (const m of data.meshes) {
    if (m.wide && !wideIndices) {
      document.getElementById("error").textContent = m.name + ": too many vertices for this browser";
      continue;
    }
    const p = new Float32Array(bytes(m.positions));
    const idx = m.wide ? new Uint32Array(bytes(m.indices)) : new Uint16Array(bytes(m.indices));
    for (let v = 0; v < p.length; v += 3) {
      for (let k = 0; k < 3; k++) { lo[k] = Math.min(lo[k], p[v + k]); hi[k] = Math.max(hi[k], p[v + k]); }
    }
    const buffers = [p, vertexNormals(p, idx)].map(function (array) {
      const b = gl.createBuffer();
      gl.bindBuffer(gl.ARRAY_BUFFER, b);
      gl.bufferData(gl.ARRAY_BUFFER, array, gl.STATIC_DRAW);
      return b;
    });
    const ib = gl.createBuffer();
    gl.bindBuffer(gl.ELEMENT_ARRAY_BUFFER, ib);
    gl.bufferData(gl.ELEMENT_ARRAY_BUFFER, idx, gl.STATIC_DRAW);
    meshes.push({ position: buffers[0], normal: buffers[1], index: ib, count: idx.length,
                  type: m.wide ? gl.UNSIGNED_INT : gl.UNSIGNED_SHORT,
                  colour: m.rgba.map(function (c) { return c / 255; }) });
  }
  const centre = [0, 1, 2].map(function (k) { return isFinite(lo[k]) ? (lo[k] + hi[k]) / 2 : 0; });
  const radius = isFinite(lo[0]) ? Math.max(1e-6, Math.hypot(hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]) / 2) : 1;
  const fov = 40 * Math.PI / 180;
  const home = { azimuth: data.view[0], elevation: data.view[1],
                 distance: radius / Math.sin(fov / 2) * 1.05, target: centre.slice() };
  let cam = JSON.parse(JSON.stringify(home));

  function lookAt(eye, target, up) {
    const z = normalise(sub(eye, target)), x = normalise(cross(up, z)), y = cross(z, x);
    return new Float32Array([x[0], y[0], z[0], 0, x[1], y[1], z[1], 0, x[2], y[2], z[2], 0,
                             -dot(x, eye), -dot(y, eye), -dot(z, eye), 1]);
  }
  function perspective(aspect, near, far) {
    const f = 1 / Math.tan(fov / 2);
    return new Float32Array([f / aspect, 0, 0, 0, 0, f, 0, 0, 0, 0, (far + near) / (near - far), -1,
                             0, 0, 2 * far * near / (near - far), 0]);
  }
  function sub(a, b) { return [a[0] - b[0], a[1] - b[1], a[2] - b[2]]; }
  function dot(a, b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
  function cross(a, b) { return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]; }
  function normalise(a) { const l = Math.hypot(a[0], a[1], a[2]) || 1; return [a[0] / l, a[1] / l, a[2] / l]; }
  function eyeDirection() {
    const ce = Math.cos(cam.elevation);
    return [ce * Math.cos(cam.azimuth), ce * Math.sin(cam.azimuth), Math.sin(cam.elevation)];
  }

  function draw() {
    const dpr = window.devicePixelRatio || 1;
    const w = Math.max(1, Math.round(canvas.clientWidth * dpr)), h = Math.max(1, Math.round(canvas.clientHeight * dpr));
    if (canvas.width !== w || canvas.height !== h) { canvas.width = w; canvas.height = h; }
    gl.viewport(0, 0, w, h);
    gl.clearColor(0.97, 0.97, 0.976, 1);
    gl.clear(gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT);
    const d = eyeDirection();
    const eye = [0, 1, 2].map(function (k) { return cam.target[k] + cam.distance * d[k]; });
    const view = lookAt(eye, cam.target, [0, 0, 1]);
    gl.uniformMatrix4fv(loc.view, false, view);
    // the view is rigid, so its upper 3x3 turns normals into view space
    const rotation = [view[0], view[1], view[2], view[4], view[5], view[6], view[8], view[9], view[10]];
    gl.uniformMatrix3fv(loc.rotation, false, new Float32Array(rotation));
    const near = Math.max(cam.distance - 2 * radius, cam.distance * 0.01), far = cam.distance + 2 * radius;
    gl.uniformMatrix4fv(loc.projection, false, perspective(w / h, near, far));
    gl.enable(gl.DEPTH_TEST);
    gl.disable(gl.BLEND);
    gl.depthMask(true);
    gl.disable(gl.CULL_FACE);
    for (const m of meshes) if (m.colour[3] >= 1) drawMesh(m);
    // transparent meshes after the opaque ones, without writing depth; back faces before front
    // faces is the right order for a convex-ish object without sorting triangles
    gl.enable(gl.BLEND);
    gl.blendFunc(gl.SRC_ALPHA, gl.ONE_MINUS_SRC_ALPHA);
    gl.depthMask(false);
    gl.enable(gl.CULL_FACE);
    for (const face of [gl.FRONT, gl.BACK]) {
      gl.cullFace(face);
      for (const m of meshes) if (m.colour[3] < 1) drawMesh(m);
    }
  }
  function drawMesh(m) {
    gl.uniform4fv(loc.colour, m.colour);
    gl.bindBuffer(gl.ARRAY_BUFFER, m.position);
    gl.enableVertexAttribArray(loc.position);
    gl.vertexAttribPointer(loc.position, 3, gl.FLOAT, false, 0, 0);
    gl.bindBuffer(gl.ARRAY_BUFFER, m.normal);
    gl.enableVertexAttribArray(loc.normal);
    gl.vertexAttribPointer(loc.normal, 3, gl.FLOAT, false, 0, 0);
    gl.bindBuffer(gl.ELEMENT_ARRAY_BUFFER, m.index);
    gl.drawElements(gl.TRIANGLES, m.count, m.type, 0);
  }
  let pending = false;
  function redraw() {
    if (!pending) { pending = true; requestAnimationFrame(function () { pending = false; draw(); }); }
  }

  let drag = null;
  canvas.addEventListener("contextmenu", function (e) { e.preventDefault(); });
  canvas.addEventListener("pointerdown", function (e) {
    drag = { x: e.clientX, y: e.clientY, pan: e.shiftKey || e.button === 2 };
    try { canvas.setPointerCapture(e.pointerId); } catch (err) { /* a synthetic pointer cannot be captured */ }
  });
  canvas.addEventListener("pointerup", function () { drag = null; });
  canvas.addEventListener("pointermove", function (e) {
    if (!drag) return;
    const dx = e.clientX - drag.x, dy = e.clientY - drag.y;
    drag.x = e.clientX; drag.y = e.clientY;
    if (drag.pan) {
      const d = eyeDirection(), right = normalise(cross([0, 0, 1], d)), up = cross(d, right);
      const scale = 2 * cam.distance * Math.tan(fov / 2) / canvas.clientHeight;
      for (let k = 0; k < 3; k++) cam.target[k] += scale * (-dx * right[k] + dy * up[k]);
    } else {
      cam.azimuth -= dx * 0.01;
      cam.elevation = Math.max(-1.55, Math.min(1.55, cam.elevation + dy * 0.01));
    }
    redraw();
  });
  canvas.addEventListener("wheel", function (e) {
    e.preventDefault();
    cam.distance *= Math.exp(Math.max(-1, Math.min(1, e.deltaY * 0.001)));
    redraw();
  }, { passive: false });
  canvas.addEventListener("dblclick", function () { cam = JSON.parse(JSON.stringify(home)); redraw(); });
  window.addEventListener("resize", redraw);
  draw();
})();
</script>
</body>
</html>
"""
