"""Typed counts of a stage: :class:`Stats`, the base of every result's ``stats``.

A stage's counts are a dataclass whose fields, in order, are the JSON's keys (:meth:`Stats.to_dict`):
a field marked :func:`optional` is left out while it is None (a count only some paths make), one
marked :func:`spread` is another stage's Stats whose keys stand in its place (or nothing, while it is
None).  A later stage may add keys of its own (``stats["approach"] = ...``); they follow the fields.
A Stats reads like the dict it writes (``stats["pairs"]``, ``stats.get("reason")``, ``"grid" in
stats``), so that scripts keep indexing it by the JSON's keys.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field, fields
from typing import Any, Iterator

__all__ = ["Stats", "optional", "spread"]


def optional() -> Any:
    """A field left out of :meth:`Stats.to_dict` while it is None (default None)."""
    return field(default=None, metadata={"omit": True})


def spread() -> Any:
    """A field holding another stage's Stats, whose keys stand in its place (default None: none)."""
    return field(default=None, metadata={"spread": True})


@dataclass(eq=False)
class Stats(Mapping):
    """Counts of a stage; the subclasses' fields are the keys (see the module docstring).
    Compares equal to any mapping with the same keys and values (as a dict would)."""

    def to_dict(self) -> dict[str, Any]:
        """The JSON-ready counts: the fields in order, then the keys added later."""
        out: dict[str, Any] = {}
        for f in fields(self):
            value = getattr(self, f.name)
            if f.metadata.get("spread"):
                out.update(value.to_dict() if value is not None else {})
            elif value is not None or not f.metadata.get("omit"):
                out[f.name] = value
        out.update(self.__dict__.get("_added", {}))
        return out

    def __getitem__(self, key: str) -> Any:
        return self.to_dict()[key]

    def __iter__(self) -> Iterator[str]:
        return iter(self.to_dict())

    def __len__(self) -> int:
        return len(self.to_dict())

    def __setitem__(self, key: str, value: Any) -> None:
        """A field by its name, or a key a later stage adds (after the fields)."""
        if key in {f.name for f in fields(self)}:
            setattr(self, key, value)
        else:
            self.__dict__.setdefault("_added", {})[key] = value
