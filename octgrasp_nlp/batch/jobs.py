"""Batch jobs: one object, its pose and its options; from a folder, a glob, a manifest or a list.

A **job** is one grasp search of a batch: an object file and the settings of
its own (a pose, units, a scale, grasp options) over the run's.  A folder or a
glob gives one job per object file (:func:`batch_files`: a mesh trimesh reads,
or a TOML file with an ``[object]`` table), with no settings of its own; its
other files (images, materials, URDF, robot or problem TOML ...) are skipped
and named once, in one message, and get no record.  A **manifest** gives
one job a line, as JSON Lines (``.jsonl``) or CSV (``.csv``, a header row of
the same names)::

    {"mesh": "objects/bottle.stl", "at": [45, 37.5, 60], "units": "m", "wrap": 0.7, "planes": 64}

Keys: ``mesh`` (required; relative to the manifest's folder), then optionally
``at`` or ``translation``, ``rotation``, ``grasp_point`` (3-vectors, cm and
rad), ``units``, ``scale`` (a factor) and any field of :class:`options.GraspOptions` but
``workers`` (a run setting), under its name with ``_`` (``max_solves``) or
its command-line name (``max-solves``).  In a CSV a vector is written
``45 37.5 60`` or ``[45, 37.5, 60]``; an empty cell is a key not given.
Blank lines are skipped.  Every line is checked before anything runs (its
keys, types and ranges with the run's other options, its mesh's existence)
and all bad lines are reported by line number in one :class:`ManifestError`.

A job's **key** (:func:`job_key`) is its object's :func:`object_key` and,
when it has settings of its own, their canonical JSON after a ``?``: the
same mesh in two poses is two jobs, and a job of a folder and a manifest
line with the mesh alone share a key.
"""

from __future__ import annotations

import csv
import dataclasses
import glob
import hashlib
import io
import json
import math
import os
import re
import warnings
from pathlib import Path
from typing import Any, Callable, Iterable, Mapping

from ..core.errors import InputError, did_you_mean
from ..core.limits import (
    MAX_COORDINATE_CM,
    MAX_MESH_BYTES,
    MAX_ROTATION_RAD,
    bounded_vector,
    cell_number,
    check_scale,
    read_regular_file,
    regular_file_size,
)
from ..core.options import GraspOptions
from ..core.problem import read_toml
from ..objects.loading import mesh_file
from ..objects.pose import KEYS as POSE_KEYS
from ..objects.world import WORLD_KEYS, World

#: Suffixes that make a batch's target a manifest.
MANIFEST_SUFFIXES = (".jsonl", ".csv")
#: Largest manifest, bytes, and most jobs in one.
MAX_MANIFEST_BYTES = 256 << 20
MAX_JOBS = 1_000_000
#: Grasp options a job may set (``workers`` is the run's).
OPTION_KEYS = tuple(f.name for f in dataclasses.fields(GraspOptions) if f.name != "workers")
JOB_KEYS = ("mesh", *POSE_KEYS, *WORLD_KEYS, *OPTION_KEYS)
VECTOR_KEYS = ("at", "translation", "rotation", "grasp_point", "gravity")
_TYPES = {f.name: str(f.type) for f in dataclasses.fields(GraspOptions)}
#: Errors named in a ManifestError's message (all are in its ``errors``), files in a skip message.
SHOWN_ERRORS = 10


class ManifestError(InputError):
    """Bad lines of a manifest (or entries of a job list), all of them.

    Attributes
    ----------
    errors : list of str
        One message per bad line, ``"line 3: unknown key 'plnes' ..."``, in order.
    """

    def __init__(self, source: str, errors: list[str]) -> None:
        if len(errors) == 1:
            message = f"{source} {errors[0]}"
        else:
            shown = "; ".join(errors[:SHOWN_ERRORS])
            more = f"; and {len(errors) - SHOWN_ERRORS} more" if len(errors) > SHOWN_ERRORS else ""
            noun = "lines" if errors[0].startswith("line") else "jobs"
            message = f"{source}: {len(errors)} bad {noun}, nothing run: {shown}{more}"
        super().__init__(message)
        self.errors = errors


@dataclasses.dataclass(frozen=True)
class Job:
    """One grasp search of a batch.

    Attributes
    ----------
    path : Path
        The object file (a mesh or a TOML ``[object]``), as found.
    own : dict
        The job's own settings over the run's: pose keys and grasp options,
        JSON types (vectors as lists of float); empty for a folder's file.
    """

    path: Path
    own: dict[str, Any] = dataclasses.field(default_factory=dict)


def is_manifest(target: str | Path) -> bool:
    """Whether a batch's target is a manifest: an existing file named ``*.jsonl`` or ``*.csv``."""
    return Path(target).suffix.lower() in MANIFEST_SUFFIXES and os.path.isfile(target)


def is_object_file(path: Path) -> bool:
    """Whether a folder's or a glob's file is a batch's object: a mesh trimesh reads
    (:func:`objects.mesh_file`, by its name) or a TOML file with an ``object`` key (a
    TOML file that cannot be read is one too: its error record says why)."""
    if path.suffix.lower() != ".toml":
        return mesh_file(path)
    try:
        return "object" in read_toml(path)
    except InputError:
        return True


def _listed(paths: list[Path], in_folder: bool) -> tuple[int, str]:
    """How many paths, and the first :data:`SHOWN_ERRORS` of them named (then how many more):
    by name in a folder, as matched by a glob."""
    names = [p.name if in_folder else str(p) for p in paths]
    more = f" and {len(names) - SHOWN_ERRORS} more" if len(names) > SHOWN_ERRORS else ""
    return len(names), ", ".join(names[:SHOWN_ERRORS]) + more


def skipped_message(target: str | Path, skipped: list[Path]) -> str:
    """The one line that names the files and folders of a folder or glob a batch skips.  A
    folder's files are not taken (a glob with ``**`` takes them): the line says so."""
    in_folder = Path(target).is_dir()
    folders = [p for p in skipped if p.is_dir()]
    files = [p for p in skipped if p not in folders]
    parts = []
    if files:
        count, shown = _listed(files, in_folder)
        noun = "file that is neither a mesh" if count == 1 else "files that are neither meshes"
        parts.append(f"skipped {count} {noun} trimesh reads nor object files ([object] TOML): {shown}")
    if folders:
        count, shown = _listed(folders, in_folder)
        pattern = Path(target) / "**" / "*" if in_folder else "a pattern with **"
        noun = "folder" if count == 1 else "folders"
        parts.append(f"skipped {count} {noun}, whose files {pattern} would take: {shown}")
    return "; ".join(parts)


def batch_files(target: str | Path, exclude: Iterable[str | Path] = ()) -> tuple[list[Path], list[Path]]:
    """The object files (:func:`is_object_file`) of a folder (hidden ones left out, its
    subfolders not entered) or a glob (``**``: any depth of folders, none included), sorted,
    without the files of ``exclude`` (compared by resolved path); and the other files and the
    folders, skipped.  No object file at all is an InputError (naming the skipped), and so is
    a path, not a glob, that does not exist."""
    folder = Path(target)
    if folder.is_dir():
        found = sorted(p for p in folder.iterdir() if not p.name.startswith("."))
    elif not glob.has_magic(str(target)) and not folder.exists():
        raise InputError(f"no such file or folder: {target}")
    else:
        found = sorted(Path(p) for p in glob.glob(str(target), recursive=True))
    skip = {os.path.realpath(p) for p in exclude}
    files = [p for p in found if p.is_file() and os.path.realpath(p) not in skip]
    kinds = [is_object_file(p) for p in files]
    objects = [p for p, kind in zip(files, kinds) if kind]
    skipped = [p for p, kind in zip(files, kinds) if not kind] + [p for p in found if p.is_dir()]
    if not objects:
        raise InputError(f"no objects match {target}" + (f": {skipped_message(target, skipped)}" if skipped else ""))
    return objects, skipped


def _hash_file(digest: Any, path: Path) -> None:
    regular_file_size(path, MAX_MESH_BYTES, "object file")  # never a FIFO or a device
    with open(path, "rb") as handle:
        for block in iter(lambda: handle.read(1 << 20), b""):
            digest.update(block)


def object_key(path: str | Path) -> str:
    """The record key of an object file: its resolved path and the SHA-256 of
    its bytes and, for a TOML ``[object]`` with ``shape = "mesh"``, of the
    mesh it names; ``#unreadable`` instead of the hash when it cannot be read."""
    resolved = Path(os.path.realpath(path))
    digest = hashlib.sha256()
    try:
        _hash_file(digest, resolved)
    except (OSError, InputError):
        return f"{resolved}#unreadable"
    if resolved.suffix.lower() == ".toml":
        try:
            table = read_toml(resolved).get("object")
            if isinstance(table, dict) and table.get("shape") == "mesh" and isinstance(table.get("file"), str):
                _hash_file(digest, resolved.parent / table["file"])
        except (OSError, InputError):
            digest.update(b"#mesh unreadable")  # the object is an error record; redone once its mesh is there
    return f"{resolved}#sha256={digest.hexdigest()}"


def job_key(key_of_object: str, own: Mapping[str, Any]) -> str:
    """A job's record key: its object's key, and its own settings as canonical JSON after ``?``."""
    if not own:
        return key_of_object
    return f"{key_of_object}?{json.dumps(dict(own), sort_keys=True, separators=(',', ':'), allow_nan=False)}"


def job_keys(jobs: list[Job]) -> list[str]:
    """The key of every job (each object file hashed once)."""
    cache: dict[str, str] = {}
    keys = []
    for job in jobs:
        real = os.path.realpath(job.path)
        if real not in cache:
            cache[real] = object_key(job.path)
        keys.append(job_key(cache[real], job.own))
    return keys


def _vector(value: Any, key: str) -> list[float]:
    if isinstance(value, str):  # a CSV cell: "45 37.5 60" or "[45, 37.5, 60]"
        text = value.strip()
        try:
            value = json.loads(text) if text.startswith("[") else [float(v) for v in re.split(r"[\s,;]+", text) if v]
        except ValueError:
            raise InputError(f"{key} must be three numbers, got {text!r}") from None
    if not isinstance(value, list) or any(isinstance(v, bool) or not isinstance(v, (int, float)) for v in value):
        raise InputError(f"{key} must be three numbers, got {value!r}")
    limit = MAX_ROTATION_RAD if key == "rotation" else MAX_COORDINATE_CM
    return list(bounded_vector(value, key, limit if key != "gravity" else math.inf))


def _scalar(value: Any, key: str) -> Any:
    """A CSV cell as the type of its option (JSON values are checked by GraspOptions as they are)."""
    kind = _TYPES.get(key, "str")
    if not isinstance(value, str) or "str" in kind:
        return float(value) if "float" in kind and isinstance(value, int) and not isinstance(value, bool) else value
    try:
        return int(value) if "int" in kind else float(value)
    except ValueError:
        raise InputError(f"{key} must be {'an integer' if 'int' in kind else 'a number'}, got {value!r}") from None


def _scale(value: Any) -> float:
    """A job's scale as a float (a CSV cell parsed), checked: ``1`` and ``1.0`` give one key."""
    return check_scale(cell_number(value, "scale must be a number"))


def _key_name(raw: Any) -> str:
    """A job key under its ``_`` name, or an InputError naming the known ones."""
    key = str(raw).replace("-", "_")
    if key == "workers":
        raise InputError("workers is a setting of the run (--workers), not of a job")
    if key not in JOB_KEYS:
        near = did_you_mean(key, JOB_KEYS)
        hint = f"{near} " if near else ""
        raise InputError(f"unknown key {str(raw)!r} ({hint}known: {', '.join(JOB_KEYS)})")
    return key


def _own_settings(entry: Mapping[str, Any]) -> dict[str, Any]:
    """The entry's settings but ``mesh``, named with ``_``, typed and canonical."""
    own: dict[str, Any] = {}
    for raw, value in entry.items():
        key = _key_name(raw)
        if key in own:
            raise InputError(f"{key} given twice")
        if key in (*POSE_KEYS, *WORLD_KEYS) and value is None:
            continue  # null: not given
        if key in WORLD_KEYS:
            own[key] = _world_value(key, value)
        elif key == "scale":
            own[key] = _scale(value)
        elif key != "mesh":
            own[key] = _vector(value, key) if key in VECTOR_KEYS and value is not None else _scalar(value, key)
    if "at" in own and "translation" in own:
        raise InputError("at and translation both given (at places the grasp point: give one)")
    if own.get("units", "cm") not in ("mm", "cm", "m"):
        raise InputError(f"unknown units {own['units']!r} (known: mm, cm, m)")
    return own


def job_options(run: Mapping[str, Any], own: Mapping[str, Any]) -> dict[str, Any]:
    """A job's grasp options: the run's with the job's own over them, a job's ``mass`` or
    ``density`` replacing both of the run's (one object, one weight)."""
    options = dict(run)
    if "mass" in own or "density" in own:
        options.pop("mass", None), options.pop("density", None)
    options.update({k: own[k] for k in OPTION_KEYS if k in own})
    return options


def _world_value(key: str, value: Any) -> Any:
    """A job's world key as JSON types, checked (:class:`objects.world.World`): ``obstacles`` a
    list of paths (a CSV cell: separated by ``;``)."""
    if key == "obstacles":
        if isinstance(value, str):
            value = [p.strip() for p in value.split(";") if p.strip()]
        if not isinstance(value, list) or not all(isinstance(p, str) and p.strip() for p in value):
            raise InputError(f"obstacles must be a list of mesh paths, got {value!r}")
        return value
    return getattr(World(**{key: value}), key)


def check_job(entry: Any, folder: Path, defaults: Mapping[str, Any]) -> Job:
    """One manifest line or job dict as a :class:`Job`, or an InputError saying what is wrong.

    Parameters
    ----------
    entry : dict, str or Path
        The job's keys (a path alone: the mesh with no settings of its own).
    folder : Path
        What a relative ``mesh`` is relative to.
    defaults : dict
        The run's grasp options: the job's are checked together with them.
    """
    if isinstance(entry, (str, Path)):
        entry = {"mesh": str(entry)}
    if not isinstance(entry, Mapping):
        raise InputError(f"not a JSON object with a mesh key: {str(entry)[:60]!r}")
    own = _own_settings(entry)
    mesh = entry.get("mesh")
    if not isinstance(mesh, str) or not mesh.strip():
        raise InputError("no mesh (a path to a mesh or object file)")
    path = folder / mesh if not os.path.isabs(mesh) else Path(mesh)
    if not os.path.lexists(path):
        raise InputError(f"mesh not found: {mesh}" + (f" (looked for {path})" if str(path) != mesh else ""))
    regular_file_size(path, MAX_MESH_BYTES, "mesh")
    if "obstacles" in own:  # relative to the manifest, as the mesh is
        own["obstacles"] = [str(folder / p) if not os.path.isabs(p) else p for p in own["obstacles"]]
        for obstacle in own["obstacles"]:
            regular_file_size(obstacle, MAX_MESH_BYTES, "obstacle")
    GraspOptions(**job_options(defaults, own))
    return Job(path, own)


def _manifest_rows(path: Path) -> Iterable[tuple[int, Any]]:
    """(line number, parsed entry or the InputError of its line) of a manifest."""
    text = read_regular_file(path, MAX_MANIFEST_BYTES, "manifest").decode("utf-8", "replace")
    if path.suffix.lower() == ".csv":
        reader = csv.DictReader(io.StringIO(text))
        try:  # the columns are checked once, on the header row
            if "mesh" not in [_key_name(c) for c in reader.fieldnames or []]:
                raise InputError("no mesh column")
        except InputError as exc:
            yield 1, exc
            return
        for row in reader:
            if None in row:
                yield reader.line_num, InputError(f"more cells than the header has columns: {row[None]!r}")
                continue
            cells = {k: v for k, v in row.items() if v is not None and v.strip() != ""}
            if cells:
                yield reader.line_num, cells
        return
    for number, line in enumerate(text.splitlines(), start=1):
        if not line.strip():
            continue
        try:
            yield number, json.loads(line)
        except json.JSONDecodeError as exc:
            yield number, InputError(f"not JSON ({exc.msg} at column {exc.colno})")


def collect_jobs(
    source: Any,
    defaults: Mapping[str, Any],
    exclude: Iterable[str | Path] = (),
    on_message: Callable[[str], None] | None = None,
) -> list[Job]:
    """The jobs of a folder, a glob, a manifest path or a list of job dicts (see the module docstring).

    Parameters
    ----------
    source : str, Path or list
        A folder or glob (one job per object file, ``exclude`` left out), a
        manifest (``.jsonl``, ``.csv``), or a list of job dicts (or paths),
        relative paths meaning the current folder.
    defaults : dict
        The run's grasp options (jobs' options are checked with them).
    on_message : callable, optional
        Told the folder's or glob's skipped files, in one line (:func:`skipped_message`);
        without it, that line is a warning (``UserWarning``).

    Raises
    ------
    ManifestError
        Every bad line or entry, by number; one InputError when there is no job at all.
    """
    if isinstance(source, (str, Path)) and not is_manifest(source):
        if Path(source).suffix.lower() in MANIFEST_SUFFIXES and not glob.has_magic(str(source)):
            regular_file_size(source, MAX_MANIFEST_BYTES, "manifest")  # says why: missing, a directory ...
        files, skipped = batch_files(source, exclude)
        if skipped:
            said = f"{source}: {skipped_message(source, skipped)}"
            if on_message is not None:
                on_message(said)
            else:
                warnings.warn(said, stacklevel=2)
        return [Job(path) for path in files]
    if isinstance(source, (str, Path)):
        where, folder, label, entries = str(source), Path(source).parent, "line", _manifest_rows(Path(source))
    else:
        where, folder, label, entries = "jobs", Path("."), "job", enumerate(source, start=1)
    jobs: list[Job] = []
    errors: list[str] = []
    seen: dict[tuple[str, str], int] = {}
    for number, entry in entries:
        try:
            if isinstance(entry, InputError):
                raise entry
            job = entry if isinstance(entry, Job) else check_job(entry, folder, defaults)
            same = seen.setdefault((os.path.realpath(job.path), job_key("", job.own)), number)
            if same != number:
                raise InputError(f"the same job as {label} {same} (same mesh, pose and options)")
            jobs.append(job)
        except InputError as exc:
            errors.append(f"{label} {number}: {exc}")
        if len(jobs) > MAX_JOBS:
            raise InputError(f"{where} has more than {MAX_JOBS} jobs")
    if errors:
        raise ManifestError(where, errors)
    if not jobs:
        raise InputError(f"{where} has no jobs")
    return jobs
