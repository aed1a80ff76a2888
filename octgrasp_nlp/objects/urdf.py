"""The mesh a URDF names: robotics packages (pybullet_data, robosuite) ship objects as a URDF
beside its mesh, the mesh in the URDF's own units times the URDF's ``scale`` (metres, by the URDF
convention).  octgrasp grasps meshes; this reads which mesh and scale a URDF gives, so that the
answer to a URDF path can say what to run instead.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from pathlib import Path

from ..core.errors import InputError


def urdf_mesh(urdf: str | Path) -> tuple[Path, float]:
    """The URDF's first collision mesh (else its first visual mesh) and its scale.

    Parameters
    ----------
    urdf : str or Path
        A URDF file.

    Returns
    -------
    Path, float
        The mesh file, resolved beside the URDF, and the one factor its coordinates are
        multiplied by to give metres.

    Raises
    ------
    InputError
        When the file is not XML, names no mesh, or scales the mesh unevenly (a job takes one
        factor).
    """
    meshes = urdf_meshes(urdf)
    return meshes[_taken(meshes)]


def _taken(meshes: dict[str, tuple[Path, float]]) -> str:
    """Which of :func:`urdf_meshes`' entries :func:`urdf_mesh` takes: the collision mesh, else the visual."""
    return "collision" if "collision" in meshes else "visual"


def urdf_meshes(urdf: str | Path) -> dict[str, tuple[Path, float]]:
    """The URDF's first collision mesh and first visual mesh, each with its scale: the
    ``collision`` and ``visual`` entries, those it has with one scale factor (at least the one
    :func:`urdf_mesh` takes: an InputError when that one is missing or scaled unevenly; a visual
    mesh scaled unevenly beside a collision mesh is left out, as it is not the one taken)."""
    urdf = Path(urdf)
    return _meshes_in(_parsed(urdf), urdf)


def _parsed(urdf: Path) -> ET.Element:
    """The URDF's root element; an InputError when it is not XML."""
    try:
        return ET.parse(urdf).getroot()
    except (ET.ParseError, OSError) as exc:
        raise InputError(f"cannot read {urdf} as a URDF: {exc}") from None


def _meshes_in(root: ET.Element, urdf: Path) -> dict[str, tuple[Path, float]]:
    """:func:`urdf_meshes` of the parsed URDF ``root`` (its file ``urdf``, for the paths and the errors)."""
    found: dict[str, tuple[Path, float]] = {}
    errors: dict[str, InputError] = {}
    for kind in ("collision", "visual"):
        mesh = root.find(f"./link/{kind}/geometry/mesh")
        if mesh is None or not mesh.get("filename"):
            continue
        try:
            factors = [float(v) for v in mesh.get("scale", "1 1 1").split()]
        except ValueError:
            errors[kind] = InputError(f"{urdf}: its {kind} mesh scale {mesh.get('scale')!r} is not three numbers")
            continue
        if len(factors) != 3 or len(set(factors)) != 1:
            errors[kind] = InputError(
                f"{urdf}: its {kind} mesh scale {factors} is not one factor (octgrasp takes one scale)"
            )
            continue
        found[kind] = ((urdf.parent / mesh.get("filename", "")).resolve(), factors[0])
    taken = next((kind for kind in ("collision", "visual") if kind in found or kind in errors), None)
    if taken is None:
        raise InputError(f"{urdf} names no mesh (no link/collision or link/visual geometry/mesh)")
    if taken in errors:
        raise errors[taken]
    return found


def _first_link(root: ET.Element, child: str) -> ET.Element | None:
    """The first link with a ``child`` element (``collision/geometry/mesh``: the mesh
    :func:`_meshes_in` takes; ``collision/geometry``: the primitive :func:`_collision_primitive` says)."""
    return next((link for link in root.findall("./link") if link.find(child) is not None), None)


def _of_link(root: ET.Element, link: ET.Element) -> str:
    """`` (of link NAME, the first of its N links with one)`` for a URDF of several links, else ""."""
    links = root.findall("./link")
    return f" (of link {link.get('name', '?')}, the first of its {len(links)} links with one)" if len(links) > 1 else ""


def inertial_mass(root: ET.Element, link: ET.Element | None = None) -> float | None:
    """The inertial mass of ``link`` (default the URDF's first link), kg, when it is a positive
    number (pybullet reads a mass of 0 as a fixed body, not a weightless one); else None."""
    mass = root.find("./link/inertial/mass") if link is None else link.find("inertial/mass")
    try:
        value = float(mass.get("value", "")) if mass is not None else math.nan
    except ValueError:
        return None
    return value if math.isfinite(value) and value > 0 else None


def _collision_primitive(root: ET.Element) -> str | None:
    """The URDF's first collision geometry when it is a primitive (sphere, box, cylinder), said as
    the ``[object]`` table that grasps it (sizes in cm, from the URDF's metres; with its link's
    inertial mass, and for a robot of several links the link named); else None."""
    link = _first_link(root, "collision/geometry")
    try:
        geometry = link.find("collision/geometry") if link is not None else None
        shape = next(iter(geometry)) if geometry is not None else None
        if shape is None:
            return None
        if shape.tag == "sphere":
            sizes = f"radius = {100 * float(shape.get('radius', '')):g}"
        elif shape.tag == "box":
            sizes = f"extents = [{', '.join(f'{100 * float(v):g}' for v in shape.get('size', '').split())}]"
        elif shape.tag == "cylinder":
            radius, length = 100 * float(shape.get("radius", "")), 100 * float(shape.get("length", ""))
            sizes = f"radius = {radius:g}, height = {length:g}"
        else:
            return None
    except ValueError:
        return None
    kg = inertial_mass(root, link)
    mass = "" if kg is None else f", mass = {kg:g} (kg)"
    table = f'shape = "{shape.tag}", {sizes} (cm){mass}'
    return f"its collision shape{_of_link(root, link)} is a {shape.tag}: an [object] table with {table} grasps it"


def urdf_advice(urdf: Path) -> InputError:
    """The error for a URDF given where a mesh is expected: the command that grasps its mesh (or
    the ``[object]`` table of its collision primitive, which a simulator holds)."""
    try:
        root = _parsed(urdf)  # once: the primitive, the mass and the meshes are read from it
    except InputError as exc:
        return InputError(f"{urdf} is a URDF, not a mesh, and no mesh can be read from it: {exc}")
    kg = inertial_mass(root)
    primitive = _collision_primitive(root)
    try:
        meshes = _meshes_in(root, urdf)
    except InputError as exc:
        if primitive is not None:
            return InputError(f"{urdf} is a URDF, not a mesh: {primitive}")
        return InputError(f"{urdf} is a URDF, not a mesh, and no mesh can be read from it: {exc}")
    kind = _taken(meshes)
    mesh, scale = meshes[kind]
    owner, where = _first_link(root, f"{kind}/geometry/mesh"), ""
    if len(root.findall("./link")) > 1 and owner is not None:  # a robot's links: the mass is the mesh's own link's
        kg, where = inertial_mass(root, owner), _of_link(root, owner)
    other = meshes.get("visual") if kind == "collision" else None
    # the collision mesh is the shape a simulator holds; a visual mesh that differs is named too
    also = f"; its visual mesh is {other[0]} at scale {other[1]:g}" if other and other[0] != mesh else ""
    missing = "" if mesh.is_file() else " (not there)"
    weight, why = ("", "") if kg is None else (f" --mass {kg:g}", "--mass: the URDF's inertial mass, kg; ")
    advice = (
        f"{urdf} is a URDF, not a mesh: its {kind} mesh{where} is {mesh}{missing} at scale {scale:g} (metres){also}; "
        f"grasp that mesh with --units m --scale {scale:g}{weight} ({why}and --at X Y Z to place it in reach)"
    )
    return InputError(advice if primitive is None else f"{advice}; {primitive}")
