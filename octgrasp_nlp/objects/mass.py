"""An object's mass and weight: given, or its density times its volume.

The mass is the caller's ``mass`` (kg), else the caller's ``density`` (kg/m^3)
times the object's volume, else the object file's ``mass``, else its
``density`` times the volume, else :data:`DEFAULT_DENSITY_KG_M3` (water)
times the volume.  The volume is the mesh's when it is watertight (a closed
solid, trimesh's ``is_volume``), else its convex hull's, with a warning: an
open surface encloses no volume of its own.  Lengths are cm in the package,
so the volume in cm^3 is turned into m^3 (times 1e-6) before the density
multiplies it.  The weight is the mass times :data:`GRAVITY_M_S2`.  A mass of
0 is a weightless object: the grasp search's geometric answer.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import trimesh

from ..core.errors import InputError
from ..core.options import MAX_MASS, check_amount, check_density

#: Standard gravity, m/s^2 (rounded: the weights are N = kg x 9.81).
GRAVITY_M_S2 = 9.81
#: Density of an object nobody gave a mass or density for: water's, kg/m^3.
DEFAULT_DENSITY_KG_M3 = 1000.0
#: One cm^3 in m^3.
M3_PER_CM3 = 1e-6


def check_mass(value: Any, what: str) -> float:
    """A mass (kg): a finite number in [0, :data:`options.MAX_MASS`] (beyond any object an arm
    lifts), else an InputError; a density is :func:`options.check_density`'s (> 0)."""
    return check_amount(value, what, MAX_MASS)


@dataclass(frozen=True)
class ObjectMass:
    """An object's mass and how it was found.

    Attributes
    ----------
    mass_kg : float
    weight_N : float
        ``mass_kg * GRAVITY_M_S2``.
    source : str
        ``"given"``, ``"density x mesh volume"`` or ``"density x convex hull volume"``.
    density_kg_m3 : float or None
        The density used (None: the mass was given).
    volume_cm3 : float or None
        The volume it multiplied, cm^3 (None: the mass was given).
    """

    mass_kg: float
    weight_N: float
    source: str
    density_kg_m3: float | None = None
    volume_cm3: float | None = None

    @property
    def weightless(self) -> bool:
        return self.mass_kg == 0.0

    def to_dict(self) -> dict[str, Any]:
        return {
            "mass_kg": self.mass_kg,
            "weight_N": self.weight_N,
            "mass_source": self.source,
            "density_kg_m3": self.density_kg_m3,
            "volume_cm3": self.volume_cm3,
        }


def solid_defect(mesh: trimesh.Trimesh) -> str:
    """What keeps ``mesh`` from being a closed solid (trimesh's ``is_volume``), as the words after
    its name: "is not watertight", "has faces wound both ways", "is inside out (its volume is
    negative)" or "is not a closed solid"; "" when it is one."""
    if mesh.is_watertight and mesh.is_volume:
        return ""
    if not mesh.is_watertight:
        return "is not watertight"
    if not mesh.is_winding_consistent:
        return "has faces wound both ways"
    return "is inside out (its volume is negative)" if mesh.volume < 0 else "is not a closed solid"


def mass_centre(mesh: trimesh.Trimesh) -> np.ndarray:
    """(3,) float, cm: the centre of mass of a watertight mesh (a solid of uniform density),
    else the centroid of its surface."""
    return np.asarray(mesh.center_mass if mesh.is_watertight and mesh.is_volume else mesh.centroid, dtype=float)


def mesh_volume_cm3(mesh: trimesh.Trimesh) -> tuple[float, bool]:
    """The mesh's volume, cm^3, and whether it is its own (a watertight solid) rather than
    its convex hull's."""
    if mesh.is_watertight and mesh.is_volume:
        return float(abs(mesh.volume)), True
    try:
        with np.errstate(invalid="ignore", divide="ignore"):  # a flat hull's centre of mass is 0 / 0 in trimesh
            return float(mesh.convex_hull.volume), False
    except Exception:  # qhull cannot hull a flat or degenerate surface: it encloses nothing
        return 0.0, False


def object_mass(
    mesh: trimesh.Trimesh,
    name: str = "object",
    mass: float | None = None,
    density: float | None = None,
    file_mass: float | None = None,
    file_density: float | None = None,
) -> tuple[ObjectMass, list[str]]:
    """The object's mass (see the module docstring) and the warnings it gives.

    Parameters
    ----------
    mesh : trimesh.Trimesh
        The object, cm.
    name : str
        For the warnings.
    mass, density : float, optional
        The caller's mass (kg) or density (kg/m^3): not both.
    file_mass, file_density : float, optional
        The object file's.

    Returns
    -------
    ObjectMass
    list of str
        A warning when the volume is the convex hull's.
    """
    if mass is not None and density is not None:
        raise InputError("give the object's mass or its density, not both")  # as GraspOptions says
    given = mass if mass is not None else (None if density is not None else file_mass)
    if given is not None:
        kg = check_mass(given, "mass")
        return ObjectMass(kg, kg * GRAVITY_M_S2, "given"), []
    chosen = density if density is not None else file_density
    rho = DEFAULT_DENSITY_KG_M3 if chosen is None else check_density(chosen)
    volume, own = mesh_volume_cm3(mesh)
    if not volume > 0:  # a flat sheet or a line: no density gives it a mass, and weightless is a claim
        raise InputError(
            f"{name} encloses no volume (its convex hull is flat): a density cannot give its mass; "
            "give --mass KG (0 for a weightless object)"
        )
    kg = rho * volume * M3_PER_CM3
    source = "density x mesh volume" if own else "density x convex hull volume"
    notes = [] if own else [
        f"{name} {solid_defect(mesh)}: its mass is the density {rho:g} kg/m^3 times its convex hull's volume "
        f"{volume:.4g} cm^3 = {kg:.4g} kg (give --mass KG for its own)"
    ]  # fmt: skip
    return ObjectMass(kg, kg * GRAVITY_M_S2, source, rho, volume), notes
