"""Arm descriptions: constant-curvature sections with their ranges.

A section is described by the closed ranges of its three controllable
variables (curvature ``kappa`` in 1/cm, length ``s`` in cm, orientation
``phi`` in rad, the paper's Section II).  An arm is a chain of sections, base
first, plus the width ``w`` of its body and the compliance ``delta`` that the
paper uses to grow object circles by ``w/2 - delta``.

The OctArm preset carries the paper's ranges with one correction: the paper
prints kappa2 in [0.0327, 0.0379], but its text says every range includes 0
and its Table II uses kappa2 = 0.0324, 0.0143 and 0.0056, so the lower bound
is -0.0327 (a lost minus sign).

A section may also carry the limits the arm's statics are checked against
(:mod:`grasping.rodstatics`): the largest bending moment and twist its
actuation gives (N m), the largest tension and compression (N), and its
mass per length (kg/m).  A limit left out (None) is unlimited.  The OctArm
preset's limits are assumed (:data:`OCTARM_LIMITS_SOURCE`): no source found
gives the OctArm's; the docs (docs/objects.md, "What holds assumes") derive
them from a McKibben actuator model.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property
from typing import Any, Iterable, Mapping

import numpy as np

from .errors import InputError, did_you_mean

#: Limits of a plausible section (10 km long, 10 um radius of curvature):
#: beyond them floating point, not the arm, decides the answers.
MAX_LENGTH_CM = 1e6
MAX_CURVATURE = 1e3
#: The heaviest section per metre accepted (a solid steel bar 40 cm thick).
MAX_MASS_PER_LENGTH = 1e3


#: The limits of a section (:class:`Section`), SI units in their names.
LIMIT_FIELDS = ("max_bending_Nm", "max_twist_Nm", "max_tension_N", "max_compression_N")
#: The keys of a ``[[robot.sections]]`` table besides the ranges.
STATICS_FIELDS = (*LIMIT_FIELDS, "mass_per_length_kg_m")


@dataclass(frozen=True)
class Section:
    """Ranges of one constant-curvature section, and its limits.

    Attributes
    ----------
    kappa : (2,) tuple of float
        Curvature range ``(lo, hi)`` in 1/cm; must contain 0 for the arm to
        be able to straighten, but that is not enforced.
    length : (2,) tuple of float
        Arc-length range ``(lo, hi)`` in cm, ``0 < lo <= hi``.
    phi : (2,) tuple of float
        Orientation range ``(lo, hi)`` in rad, within ``[-pi, pi]``.
    max_bending_Nm, max_twist_Nm : float or None
        The largest bending moment (about an axis across the backbone) and
        twisting moment (about the backbone) the section's actuation holds,
        N m; None: unlimited.
    max_tension_N, max_compression_N : float or None
        The largest axial pull and push it holds, N; None: unlimited.
    mass_per_length_kg_m : float
        Its mass per unit length, kg/m (0: weightless).
    """

    kappa: tuple[float, float]
    length: tuple[float, float]
    phi: tuple[float, float] = (-math.pi, math.pi)
    max_bending_Nm: float | None = None
    max_twist_Nm: float | None = None
    max_tension_N: float | None = None
    max_compression_N: float | None = None
    mass_per_length_kg_m: float = 0.0

    def __post_init__(self) -> None:
        for name in LIMIT_FIELDS:
            value = getattr(self, name)
            if value is not None and not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
                raise InputError(f"section {name} must be a positive number or left out (unlimited), got {value!r}")
        mass = self.mass_per_length_kg_m
        if not (isinstance(mass, (int, float)) and math.isfinite(mass) and 0 <= mass <= MAX_MASS_PER_LENGTH):
            raise InputError(f"section mass_per_length_kg_m must be in [0, {MAX_MASS_PER_LENGTH:g}] kg/m, got {mass!r}")
        for name in ("kappa", "length", "phi"):
            lo, hi = getattr(self, name)
            if not (math.isfinite(lo) and math.isfinite(hi)):
                raise InputError(f"section {name} range {lo, hi} is not finite")
            if lo > hi:
                raise InputError(f"section {name} range [{lo}, {hi}] has lo > hi")
        if self.length[0] <= 0:
            raise InputError(f"section length range [{self.length[0]}, {self.length[1]}] must be > 0")
        if self.length[1] > MAX_LENGTH_CM or max(abs(self.kappa[0]), abs(self.kappa[1])) > MAX_CURVATURE:
            raise InputError(
                f"section ranges kappa {list(self.kappa)}, length {list(self.length)} are beyond a physical arm "
                f"(|kappa| <= {MAX_CURVATURE:g} 1/cm, length <= {MAX_LENGTH_CM:g} cm)"
            )
        if self.phi[0] < -math.pi - 1e-9 or self.phi[1] > math.pi + 1e-9:
            raise InputError(f"section phi range [{self.phi[0]}, {self.phi[1]}] must lie in [-pi, pi]")

    @property
    def full_turn(self) -> bool:
        """True when phi covers the whole circle, so that (kappa, phi) and
        (-kappa, phi + pi) are interchangeable."""
        return self.phi[1] - self.phi[0] >= 2 * math.pi - 1e-9


@dataclass(frozen=True)
class Robot:
    """A chain of constant-curvature sections, base first.

    Attributes
    ----------
    sections : tuple of Section
        At least one section; the grasping models need at least three.
    width : float
        Diameter ``w`` of the arm's body in cm (the paper gives none; 6 cm).
    delta : float
        Compliance ``delta`` in cm by which a tight wrap may press into the
        object (0.5 cm by default).
    name : str
        A label for tables.
    limits_source : str
        Where the sections' limits come from, in words (printed with every
        holding answer): the OctArm's are assumed (:data:`OCTARM_LIMITS_SOURCE`).
    """

    sections: tuple[Section, ...]
    width: float = 6.0
    delta: float = 0.5
    name: str = "custom"
    limits_source: str = "the robot description"

    def __post_init__(self) -> None:
        if len(self.sections) < 1:
            raise InputError("robot needs at least one section")
        if not (math.isfinite(self.width) and self.width > 0):
            raise InputError(f"robot width must be a positive number, got {self.width}")
        if not (math.isfinite(self.delta) and 0 <= self.delta < self.width / 2):
            raise InputError(f"robot delta must be in [0, width/2), got {self.delta}")

    @property
    def n_sections(self) -> int:
        return len(self.sections)

    @cached_property
    def lower(self) -> np.ndarray:
        """(n, 3) float: lower bounds of ``(kappa, s, phi)`` per section
        (computed once, read-only: the robot is immutable)."""
        return _read_only([[s.kappa[0], s.length[0], s.phi[0]] for s in self.sections])

    @cached_property
    def upper(self) -> np.ndarray:
        """(n, 3) float: upper bounds of ``(kappa, s, phi)`` per section
        (computed once, read-only)."""
        return _read_only([[s.kappa[1], s.length[1], s.phi[1]] for s in self.sections])

    @property
    def reach(self) -> float:
        """Total maximum length of the arm in cm."""
        return float(sum(s.length[1] for s in self.sections))

    def contains(self, config: np.ndarray, tol: float = 1e-9) -> bool:
        """Whether a configuration lies inside the ranges as it is written.

        Parameters
        ----------
        config : (n, 3) float
            Rows ``(kappa, s, phi)``.
        tol : float
            Slack on every bound, in the variable's own unit.
        """
        config = np.asarray(config, dtype=float)
        return bool(np.all(config >= self.lower - tol) and np.all(config <= self.upper + tol))


def _read_only(rows: list) -> np.ndarray:
    out = np.array(rows, dtype=float)
    out.setflags(write=False)
    return out


#: Where the OctArm preset's limits come from.
OCTARM_LIMITS_SOURCE = (
    'assumed: no source found gives the OctArm\'s strength (a McKibben estimate: docs/objects.md, "What holds assumes")'
)

#: The OctArm's assumed limits per section, base first (docs/objects.md, "What holds assumes"):
#: bending = channels' worst-direction moment 1.5 F r, F = P pi d^2 / 4 = 260 N, r = 2 cm;
#: twist a quarter of it (no actuator twists a section); tension 3 F a channel's actuators,
#: compression half of it (a soft column buckles); masses per length assumed.
OCTARM_LIMITS = (
    {"max_bending_Nm": 15.6, "max_twist_Nm": 3.9, "max_tension_N": 1560.0, "max_compression_N": 780.0,
     "mass_per_length_kg_m": 1.0},
    {"max_bending_Nm": 15.6, "max_twist_Nm": 3.9, "max_tension_N": 1560.0, "max_compression_N": 780.0,
     "mass_per_length_kg_m": 0.8},
    {"max_bending_Nm": 7.8, "max_twist_Nm": 1.95, "max_tension_N": 780.0, "max_compression_N": 390.0,
     "mass_per_length_kg_m": 0.5},
)  # fmt: skip


def octarm() -> Robot:
    """The OctArm of the paper (Section II), kappa2's lower bound corrected to
    -0.0327 1/cm (see the module docstring), with assumed limits
    (:data:`OCTARM_LIMITS`)."""
    ranges = (((-0.0189, 0.0228), (28.0, 42.0)), ((-0.0327, 0.0379), (26.5, 44.0)), ((-0.045, 0.0808), (32.5, 53.5)))
    return Robot(
        sections=tuple(
            Section(kappa=kappa, length=length, **limits) for (kappa, length), limits in zip(ranges, OCTARM_LIMITS)
        ),
        name="octarm",
        limits_source=OCTARM_LIMITS_SOURCE,
    )


PRESETS = {"octarm": octarm}


def _pair(value: Any, what: str) -> tuple[float, float]:
    if not isinstance(value, (list, tuple)) or len(value) != 2:
        raise InputError(f"{what} must be a list of two numbers, got {value!r}")
    out = []
    for v in value:
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            raise InputError(f"{what} must hold numbers, got {v!r}")
        out.append(float(v))
    return out[0], out[1]


def _number(value: Any, what: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise InputError(f"{what} must be a number, got {value!r}")
    return float(value)


def _meant(unknown: set, known: Iterable[str]) -> str:
    """``; did you mean K?`` for each unknown key near a known one (``max_bend_Nm``: ``max_bending_Nm``)."""
    hints = (did_you_mean(key, known, len(unknown) > 1) for key in sorted(unknown))
    return "".join("; " + h for h in hints if h)


def robot_from_dict(table: Mapping[str, Any]) -> Robot:
    """Build a robot from the ``[robot]`` table of a TOML file.

    Either ``preset = "octarm"`` (optionally with ``width``/``delta``
    overrides) or a list ``sections`` of tables with ``kappa``, ``length``
    and optional ``phi`` ranges.
    """
    if not isinstance(table, Mapping):
        raise InputError("[robot] must be a table")
    known = {"preset", "sections", "width", "delta", "name"}
    unknown = set(table) - known
    if unknown:
        raise InputError(f"[robot] has unknown keys: {', '.join(sorted(unknown))}{_meant(unknown, known)}")
    width = _number(table.get("width", 6.0), "robot.width")
    delta = _number(table.get("delta", 0.5), "robot.delta")
    if "preset" in table:
        if "sections" in table:
            raise InputError("[robot] gives both preset and sections")
        preset = table["preset"]
        if preset not in PRESETS:
            raise InputError(f"unknown robot preset {preset!r} (known: {', '.join(PRESETS)})")
        base = PRESETS[preset]()
        return Robot(sections=base.sections, width=width, delta=delta, name=base.name, limits_source=base.limits_source)
    sections_raw = table.get("sections")
    if not isinstance(sections_raw, list) or not sections_raw:
        raise InputError('[robot] needs preset = "octarm" or a non-empty list of [[robot.sections]]')
    sections = []
    for i, raw in enumerate(sections_raw, start=1):
        if not isinstance(raw, Mapping):
            raise InputError(f"robot section {i} must be a table")
        extra = set(raw) - {"kappa", "length", "phi", *STATICS_FIELDS}
        if extra:
            raise InputError(
                f"robot section {i} has unknown keys: {', '.join(sorted(extra))} "
                f"(known: kappa, length, phi, {', '.join(STATICS_FIELDS)})"
                f"{_meant(extra, ('kappa', 'length', 'phi', *STATICS_FIELDS))}"
            )
        for key in ("kappa", "length"):
            if key not in raw:
                raise InputError(f"robot section {i} is missing {key}")
        try:
            sections.append(
                Section(
                    kappa=_pair(raw["kappa"], f"robot section {i} kappa"),
                    length=_pair(raw["length"], f"robot section {i} length"),
                    phi=_pair(raw.get("phi", [-math.pi, math.pi]), f"robot section {i} phi"),
                    **{k: _number(raw[k], f"robot section {i} {k}") for k in STATICS_FIELDS if k in raw},
                )
            )
        except InputError as exc:
            msg = str(exc)
            raise InputError(msg if msg.startswith("robot section") else f"robot section {i}: {msg}") from None
    name = table.get("name", "custom")
    given = any(k in raw for raw in sections_raw for k in LIMIT_FIELDS)
    source = "the robot file" if given else "none given in the robot file: unlimited"
    return Robot(sections=tuple(sections), width=width, delta=delta, name=str(name), limits_source=source)
