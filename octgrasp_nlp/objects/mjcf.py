"""The mesh a MuJoCo model (MJCF, ``.xml``) names: robosuite ships its objects so, an XML whose
``<asset><mesh file=... scale=...>`` points at the mesh, in metres by MuJoCo's convention.
octgrasp grasps meshes; this reads which mesh and scale the XML gives, so that the answer to an
XML path can say what to run instead (as :mod:`urdf` does for a URDF).
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from pathlib import Path

from ..core.errors import InputError

#: Mesh formats trimesh reads, tried beside a mesh it does not (MuJoCo's binary ``.msh``).
READABLE_BESIDE = (".stl", ".obj", ".ply", ".off", ".glb")


def mjcf_root(path: Path) -> ET.Element | None:
    """The XML's root element when the file is a MuJoCo model (``<mujoco>``), else None."""
    try:
        root = ET.parse(path).getroot()
    except (ET.ParseError, OSError):
        return None
    return root if root.tag == "mujoco" else None


def mjcf_advice(path: Path, root: ET.Element) -> InputError:
    """The error for a MuJoCo model given where a mesh is expected: the first mesh it names,
    its scale and the options that grasp it; with a mesh trimesh cannot read (``.msh``), a
    readable one of the same name beside it, when there is one."""
    mesh = root.find("./asset/mesh")
    if mesh is None or not mesh.get("file"):
        return InputError(f"{path} is a MuJoCo model, not a mesh, and names no mesh (no asset/mesh file)")
    compiler = root.find("./compiler")
    folder = path.parent / (compiler.get("meshdir", "") if compiler is not None else "")
    named = (folder / mesh.get("file", "")).resolve()
    try:
        factors = [float(v) for v in mesh.get("scale", "1 1 1").split()]
    except ValueError:
        return InputError(f"{path} is a MuJoCo model: its mesh scale {mesh.get('scale')!r} is not three numbers")
    if len(factors) != 3 or len(set(factors)) != 1:
        return InputError(
            f"{path} is a MuJoCo model, not a mesh: it names {named} at scale {factors}, not one factor "
            "(octgrasp takes one scale)"
        )
    scale = factors[0]
    said = f"{path} is a MuJoCo model, not a mesh: it names {named} at scale {scale:g} (metres)"
    target = named
    if named.suffix.lower() not in READABLE_BESIDE:
        beside = [named.with_suffix(s) for s in READABLE_BESIDE if named.with_suffix(s).is_file()]
        if not beside:
            return InputError(
                f"{said}, a format trimesh does not read, and no .stl or .obj of that name lies beside it"
            )
        said += f", a format trimesh does not read; {beside[0].name} lies beside it"
        target = beside[0]
    weight, why = _weight_options(root, mesh.get("name"))
    return InputError(
        f"{said}; grasp {target} with --units m --scale {scale:g}{weight} ({why}and --at X Y Z to place it in reach)"
    )


def _weight_options(root: ET.Element, mesh_name: str | None) -> tuple[str, str]:
    """The ``--mass`` or ``--density`` the model gives the geom of that mesh (robosuite's milk:
    ``density="100"``), and the words that say so; ("", "") when it gives none (MuJoCo's default,
    1000 kg/m^3, is octgrasp's too) or gives something other than a positive number."""
    geom = next((g for g in root.iter("geom") if mesh_name is not None and g.get("mesh") == mesh_name), None)
    for key, unit in (("mass", "kg"), ("density", "kg/m^3")):
        try:
            value = float(geom.get(key, "nan")) if geom is not None else math.nan
        except ValueError:
            continue
        if math.isfinite(value) and value > 0:
            return f" --{key} {value:g}", f"--{key}: the model's, {unit}; "
    return "", ""
