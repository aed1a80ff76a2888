"""Bounds on everything the package reads: file kinds and sizes, counts, numbers.

A problem or robot file must be a regular file of at most
:data:`MAX_TEXT_BYTES`, a mesh file one of at most :data:`MAX_MESH_BYTES`:
the kind and size are checked with ``os.stat`` before the file is opened, so
that a FIFO never blocks and ``/dev/zero`` is never read, and a text file is
then read through a non-blocking descriptor, at most one byte past the cap.
Counts (starts, planes, workers ...) and poses have caps too: beyond them the
machine, not the arm, would decide the answer (memory, floating point).

Plain Python (no numpy), so that the options and the command line can use it
before any numerical package is imported.
"""

from __future__ import annotations

import math
import numbers
import os
import stat
from pathlib import Path
from typing import Any

from .errors import InputError

#: Largest problem, robot or object TOML file, bytes.
MAX_TEXT_BYTES = 1 << 20
#: Largest mesh file, bytes.
MAX_MESH_BYTES = 512 << 20
#: Caps of the counts a caller chooses (CLI and API alike, see :mod:`options`).
MAX_STARTS = 100_000
MAX_PLANES = 100_000
MAX_WORKERS = 256
MAX_TOP = 10_000
MAX_SOLVES = 100_000
MAX_REFINE = 10_000
#: Largest |translation| and |grasp point| (cm) and circle centre coordinate.
MAX_COORDINATE_CM = 1e6
#: Largest |rotation vector| (rad).
MAX_ROTATION_RAD = 1e3
#: Smallest and largest scale factor of a mesh (``--scale``): a micron mesh read in m, a km one in mm.
MIN_SCALE = 1e-6
MAX_SCALE = 1e6


def _megabytes(size: int) -> str:
    return f"{size / (1 << 20):.3g} MB"


def regular_file_size(path: str | Path, cap: int, what: str) -> int:
    """The size of ``path`` (bytes) if it is a regular file of at most ``cap``
    bytes, else an InputError saying which of those it is not; nothing is
    opened (a FIFO, a device or a socket is refused by its ``stat``)."""
    try:
        info = os.stat(path)
    except (FileNotFoundError, NotADirectoryError):
        raise InputError(f"no such file: {path}") from None
    except OSError as exc:
        raise InputError(f"cannot read {path}: {exc.strerror}") from None
    if stat.S_ISDIR(info.st_mode):
        raise InputError(f"{path} is a directory, not a file")
    if not stat.S_ISREG(info.st_mode):
        raise InputError(f"{path} is not a regular file (a device, FIFO or socket), so it cannot be a {what}")
    if info.st_size > cap:
        raise InputError(f"{path} is {_megabytes(info.st_size)}, more than a {what} may be ({_megabytes(cap)})")
    return info.st_size


def read_regular_file(path: str | Path, cap: int, what: str) -> bytes:
    """The bytes of a regular file of at most ``cap`` bytes (see
    :func:`regular_file_size`), read through a non-blocking descriptor and
    never more than ``cap + 1`` bytes, whatever the file turns out to be."""
    regular_file_size(path, cap, what)
    try:
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0))
    except OSError as exc:
        raise InputError(f"cannot read {path}: {exc.strerror}") from None
    chunks: list[bytes] = []
    total = 0
    try:
        if not stat.S_ISREG(os.fstat(fd).st_mode):  # replaced since the check
            raise InputError(f"{path} is not a regular file (a device, FIFO or socket), so it cannot be a {what}")
        while total <= cap:
            chunk = os.read(fd, min(1 << 20, cap + 1 - total))
            if not chunk:
                break
            chunks.append(chunk)
            total += len(chunk)
    except OSError as exc:
        raise InputError(f"cannot read {path}: {exc.strerror}") from None
    finally:
        os.close(fd)
    if total > cap:
        raise InputError(f"{path} grew beyond what a {what} may be ({_megabytes(cap)})")
    return b"".join(chunks)


def check_limit(value: int, cap: int, what: str) -> int:
    """``value`` if it is at most ``cap``, else an InputError naming the cap."""
    if value > cap:
        raise InputError(f"{what} must be at most {cap}, got {value}")
    return value


def cell_number(value: Any, what: str) -> Any:
    """A CSV cell's number: a string parsed as a float (else an InputError, ``"{what}, got ..."``);
    any other value as it is, for the caller's own check."""
    if not isinstance(value, str):
        return value
    try:
        return float(value)
    except ValueError:
        raise InputError(f"{what}, got {value!r}") from None


def check_scale(value: Any, what: str = "scale") -> float:
    """``value`` as a float if it is a number in [:data:`MIN_SCALE`, :data:`MAX_SCALE`] (a factor,
    no unit), else an InputError naming ``what`` and the range; a bool is not a number here."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real):  # numpy's scalars are Real too
        raise InputError(f"{what} must be a number, got {value!r}")
    if not (math.isfinite(value) and MIN_SCALE <= value <= MAX_SCALE):
        raise InputError(f"{what} must be a number from {MIN_SCALE:g} to {MAX_SCALE:g}, got {value!r}")
    return float(value)


def bounded_vector(value: Any, what: str, limit: float) -> tuple[float, float, float]:
    """Three finite numbers whose Euclidean norm is at most ``limit``, else
    an InputError naming ``what``; accepts lists, tuples and numpy arrays (not text: "30" is
    not a number here, as it is not for the scalar settings)."""
    try:
        raw = list(value) if not isinstance(value, (str, bytes)) else None
        if raw is None or any(isinstance(v, (str, bytes, bool)) for v in raw):
            raise TypeError
        items = [float(v) for v in raw]
    except (TypeError, ValueError):
        raise InputError(f"{what} must be three numbers, got {value!r}") from None
    if len(items) != 3:
        raise InputError(f"{what} must be three numbers, got {len(items)}")
    if not all(math.isfinite(v) for v in items):
        raise InputError(f"{what} must be finite, got {items}")
    # every component is checked first, so that the norm cannot overflow
    if max(abs(v) for v in items) > limit or math.hypot(*items) > limit:
        raise InputError(f"{what} {items} is out of range: its length must be at most {limit:g}")
    return items[0], items[1], items[2]
