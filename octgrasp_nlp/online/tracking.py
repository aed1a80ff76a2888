"""The ``track`` command's loop: one circle per JSON line in, one answer per line out.

Each input line is a JSON object ``{"center": [x, y, z], "normal": [x, y,
z], "radius": r}`` (cm), optionally with ``"reference": [k1, s1, phi1,
...]`` for that update; blank lines are skipped.  Each output line is the
:class:`plananswer.PlanAnswer` as JSON with the input's line number; a line that
cannot be read becomes ``{"line": k, "status": "error", "error": "..."}``
and the planner carries on with the next.  The output is strict JSON
(:func:`json_lines`): an answer holding a NaN or an infinity, a bug, becomes
its line's error record too, and is logged.
"""

from __future__ import annotations

import json
import logging
from typing import Any, Iterable, Iterator

from ..core.circle import ObjectCircle
from ..core.errors import InputError
from ..core.problem import checked_circle
from .planner import Planner

_log = logging.getLogger(__name__)

#: The keys a circle line may hold.
KEYS = {"center", "normal", "radius", "reference"}


def circle_from_record(record: Any) -> tuple[ObjectCircle, Any]:
    """The circle and the optional reference of one parsed line; an
    InputError with a one-line message otherwise."""
    if not isinstance(record, dict):
        raise InputError("a line must be a JSON object with center, normal and radius")
    unknown = set(record) - KEYS
    if unknown:
        raise InputError(f"unknown keys: {', '.join(sorted(unknown))}")
    for key in ("center", "normal", "radius"):
        if key not in record:
            raise InputError(f"missing key: {key}")
    circle = checked_circle(record["center"], record["normal"], record["radius"])
    return circle, record.get("reference")


def track_lines(planner: Planner, lines: Iterable[str], timing: bool = True) -> Iterator[dict[str, Any]]:
    """One answer (a JSON-ready dict) per non-blank input line, in order.

    Parameters
    ----------
    planner : Planner
    lines : iterable of str
        JSON lines (the module docstring).
    timing : bool
        Keep each answer's ``seconds``.
    """
    for number, line in enumerate(lines, start=1):
        if not line.strip():
            continue
        try:
            try:
                record = json.loads(line)
            except json.JSONDecodeError as exc:
                raise InputError(f"not valid JSON: {exc.msg}") from None
            circle, reference = circle_from_record(record)
            answer = planner.update(circle, reference)
        except InputError as exc:
            yield {"line": number, "status": "error", "error": str(exc).splitlines()[0]}
            continue
        yield dict(answer.to_dict(timing), line=number)


def json_lines(planner: Planner, lines: Iterable[str], timing: bool = True) -> Iterator[str]:
    """:func:`track_lines` as strict JSON text, one line per answer (no newline): an answer
    that holds a non-finite number, which JSON cannot carry, becomes that line's error record."""
    for record in track_lines(planner, lines, timing):
        try:
            yield json.dumps(record, allow_nan=False)
        except ValueError:
            _log.error("line %s: the answer holds a non-finite number: %r", record.get("line"), record)
            error = "the answer held a non-finite number (a bug: please report it with this input line)"
            yield json.dumps({"line": record.get("line"), "status": "error", "error": error}, allow_nan=False)
