"""Grasps of many objects: one JSON line per object, resumable, one run at a time.

:func:`grasp_batch` runs :func:`grasping.grasp_object` on every object of a
folder or a glob and appends one JSON line per object to an output file; a
bad object becomes a record with ``"status": "error"`` instead of stopping
the batch.  The output is JSON Lines (UTF-8, one JSON object a line):

- its first line is a **header**, ``{"format": "octgrasp-batch", "version": 1,
  "options": {...}}``: the grasp options, the arm and the pose of the run (not
  ``workers``, which changes how fast, not what is searched);
- every other line is a **record**: the :class:`grasping.GraspResult`'s dict
  (or ``status``/``error``) with ``file`` (the path as found) and ``key``, the
  object's resolved path and the SHA-256 of its bytes (of the mesh a TOML
  ``[object]`` names too): ``"/abs/mug.stl#sha256=..."``;
- a later header (a resume with other options and ``force``) holds for the
  records after it; the last record of a key is the one that counts.

A run resumes where the last one stopped: objects whose key is recorded are
skipped (error records too, unless ``retry_errors``), so another spelling of
the same folder or a moved file finds its records, and an edited file is
redone.  A resume with other options is refused unless ``force``.  Before
appending, a torn last line (a run killed mid-write, a full disk) is cut off
and logged.  The run holds an exclusive ``flock`` on ``.OUT.lock`` beside the
output (holding "pid N on HOST"): a second run on the same output is refused
and told who holds it; the kernel releases the lock when the run ends,
crashes or is killed.  The output and its lock file are never read as objects.
"""

from __future__ import annotations

import dataclasses
import fcntl
import glob
import hashlib
import json
import logging
import os
import socket
import stat
import warnings
from pathlib import Path
from typing import Any, Callable, Iterator

import numpy as np

from .errors import InputError
from .grasping import grasp_object
from .interrupts import interrupted
from .limits import MAX_MESH_BYTES, regular_file_size
from .objects import check_units, load_object
from .options import GraspOptions
from .problem import read_toml
from .robot import Robot, octarm

_log = logging.getLogger("octgrasp_nlp")

FORMAT = "octgrasp-batch"
VERSION = 1
#: How every header line starts (its keys are written in this order).
_HEADER_START = b'{"format": "octgrasp-batch"'
#: Longest line read back from an output (a record is a few kB).
_MAX_LINE_BYTES = 64 << 20


def batch_files(target: str | Path, exclude: tuple[str | Path, ...] = ()) -> list[Path]:
    """The object files of a folder (hidden files left out) or a glob, sorted,
    without the files of ``exclude`` (compared by resolved path)."""
    folder = Path(target)
    if folder.is_dir():
        files = sorted(p for p in folder.iterdir() if p.is_file() and not p.name.startswith("."))
    else:
        files = sorted(Path(p) for p in glob.glob(str(target)))
    skip = {os.path.realpath(p) for p in exclude}
    files = [p for p in files if os.path.realpath(p) not in skip]
    if not files:
        raise InputError(f"no objects match {target}")
    return files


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


def check_output(out: str | Path) -> Path:
    """The output path if a batch may write it: a regular file or a new name
    in an existing folder; a directory, a device, a FIFO or a missing folder
    is an InputError (checked by ``stat``, nothing opened)."""
    if not str(out):
        raise InputError("the output path must not be empty")
    out = Path(out)
    try:
        mode = os.stat(out).st_mode
    except FileNotFoundError:
        if not os.path.isdir(os.path.dirname(os.path.realpath(out))):
            raise InputError(f"cannot write {out}: its folder does not exist") from None
        return out
    except OSError as exc:
        raise InputError(f"cannot use {out} as the output: {exc.strerror}") from None
    if stat.S_ISDIR(mode):
        raise InputError(f"cannot use {out} as the output: it is a directory")
    if not stat.S_ISREG(mode):
        raise InputError(f"cannot use {out} as the output: it is not a regular file (a device, FIFO or socket)")
    return out


def lock_path(out: str | Path) -> Path:
    """The lock file of an output: ``.NAME.lock`` beside the file it names."""
    real = Path(os.path.realpath(out))
    return real.with_name(f".{real.name}.lock")


class OutputLock:
    """An exclusive ``flock`` on an output's lock file, for ``with``.

    The lock file holds the holder's "pid N on HOST"; it is removed on
    release (a run that finds the file it locked removed meanwhile retries).
    """

    def __init__(self, out: str | Path) -> None:
        self.out, self.path, self.fd = out, lock_path(out), -1

    def __enter__(self) -> OutputLock:
        while True:
            try:
                fd = os.open(self.path, os.O_RDWR | os.O_CREAT, 0o666)
            except OSError as exc:
                raise InputError(f"cannot lock {self.out}: {exc.strerror}") from None
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                holder = os.pread(fd, 200, 0).decode("utf-8", "replace").strip() or "a process"
                os.close(fd)
                raise InputError(
                    f"{self.out} is in use by another batch run ({holder}): wait for it or choose another --out"
                ) from None
            except OSError as exc:  # a file system without locks
                os.close(fd)
                raise InputError(f"cannot lock {self.out}: {exc.strerror}") from None
            try:
                same = os.stat(self.path).st_ino == os.fstat(fd).st_ino
            except FileNotFoundError:
                same = False
            if same:
                break
            os.close(fd)  # locked a file its last holder had removed: lock the new one
        os.ftruncate(fd, 0)
        os.pwrite(fd, f"pid {os.getpid()} on {socket.gethostname()}\n".encode(), 0)
        self.fd = fd
        return self

    def __exit__(self, *exc: object) -> None:
        try:
            os.unlink(self.path)
        except OSError:
            pass
        os.close(self.fd)


@dataclasses.dataclass
class Existing:
    """What an output already holds.

    Attributes
    ----------
    options : dict or None
        The last header's options (None: an empty or new file).
    done : dict
        Record key to the status of its last record.
    size : int
        Bytes of complete lines; a torn last line lies beyond.
    """

    options: dict[str, Any] | None
    done: dict[str, str]
    size: int


def _lines(out: Path) -> Iterator[tuple[int, bytes]]:
    """(offset, line) of every line of ``out``, the last without its newline if torn."""
    offset = 0
    with open(out, "rb") as handle:
        while True:
            line = handle.readline(_MAX_LINE_BYTES)
            if not line:
                return
            if len(line) == _MAX_LINE_BYTES and not line.endswith(b"\n"):
                raise InputError(f"{out} is not an octgrasp batch output (a line longer than 64 MB)")
            yield offset, line
            offset += len(line)


def read_output(out: Path) -> Existing:
    """Scan an existing output (see the module docstring); a file that is not
    a batch output (binary, another JSONL, an older octgrasp's) is an
    InputError, a complete line that is not a record is logged and skipped."""
    existing = Existing(None, {}, 0)
    if not out.exists():
        return existing
    for number, (offset, line) in enumerate(_lines(out), start=1):
        if not line.endswith(b"\n"):
            if number == 1 and not (line.startswith(_HEADER_START) or _HEADER_START.startswith(line)):
                break  # one line, no header: refused below
            return existing  # a torn last line: cut off before appending
        if number == 1 and not line.startswith(_HEADER_START):
            break
        try:
            entry = json.loads(line)
        except ValueError:
            entry = None
        if isinstance(entry, dict) and entry.get("format") == FORMAT:
            existing.options = entry.get("options")
        elif isinstance(entry, dict) and isinstance(entry.get("key"), str):
            existing.done[entry["key"]] = str(entry.get("status"))
        else:
            _log.warning("%s: line %d is not a batch record; skipped (its object is redone)", out, number)
        existing.size = offset + len(line)
    else:
        return existing
    raise InputError(f"{out} is not an octgrasp batch output (no batch header line): choose another --out")


def run_options(options: GraspOptions, robot: Robot | None, pose: dict[str, Any]) -> dict[str, Any]:
    """The header's options: what decides a record (as JSON gives them back)."""
    fields = {k: v for k, v in dataclasses.asdict(options).items() if k != "workers"}
    fields["robot"] = dataclasses.asdict(robot if robot is not None else octarm())
    fields.update(
        {k: v if v is None or isinstance(v, str) else np.asarray(v, dtype=float).tolist() for k, v in pose.items()}
    )
    return json.loads(json.dumps(fields, allow_nan=False))


def _changes(old: dict[str, Any], new: dict[str, Any]) -> str:
    keys = sorted(k for k in set(old) | set(new) if old.get(k) != new.get(k))
    return ", ".join(f"{k} {old.get(k)!r} -> {new.get(k)!r}" if k != "robot" else "the arm" for k in keys)


def _append(fd: int, out: Path, entry: dict[str, Any]) -> None:
    """Write one complete line, or nothing: a failed or interrupted write is
    cut back off (a full disk is an InputError)."""
    data = (json.dumps(entry, allow_nan=False) + "\n").encode()
    start = os.lseek(fd, 0, os.SEEK_END)
    try:
        view = memoryview(data)
        while view:
            view = view[os.write(fd, view) :]
        os.fsync(fd)
    except BaseException as exc:
        try:
            os.ftruncate(fd, start)
        except OSError:
            pass
        if isinstance(exc, OSError):
            raise InputError(f"cannot write {out}: {exc.strerror}") from None
        raise


def _record(path: Path, robot: Robot | None, pose: dict[str, Any], timing: bool, settings: dict) -> dict[str, Any]:
    """One object's record (an error record when it cannot be grasped)."""
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            obj = load_object(
                path, pose["translation"], pose["rotation"], pose["grasp_point"], pose["units"], pose["at"]
            )
        record = grasp_object(obj, robot=robot, **settings).to_dict(timing=timing)
        json.dumps(record, allow_nan=False)  # a non-finite number is a bug: an error record, not invalid JSON
    except InputError as exc:  # one bad object does not stop the batch
        record = {"status": "error", "error": str(exc)}
    except Exception as exc:  # nor does a failure of a library on it (logged in full)
        if interrupted() is not None:  # a pool broken by the signal that stops the run: not this object's fault
            raise
        _log.exception("%s: unexpected failure", path)
        record = {"status": "error", "error": f"unexpected {type(exc).__name__}: {str(exc)[:200]}"}
    return record


def _start(fd: int, out: Path, existing: Existing, options: dict[str, Any], force: bool) -> None:
    """Check the options against the output's, cut a torn line, write a header when needed."""
    if existing.options is not None and existing.options != options and not force:
        raise InputError(
            f"{out} was made with other options ({_changes(existing.options, options)}): "
            "use --force to add records made with these, or another --out"
        )
    torn = os.fstat(fd).st_size - existing.size
    if torn > 0:
        _log.warning("%s: dropped a torn last line (%d bytes) left by an interrupted run", out, torn)
        os.ftruncate(fd, existing.size)
    if existing.options != options:
        _append(fd, out, {"format": FORMAT, "version": VERSION, "options": options})


def _open_appending(out: Path) -> int:
    try:
        return os.open(out, os.O_WRONLY | os.O_CREAT | os.O_APPEND, 0o666)
    except OSError as exc:
        raise InputError(f"cannot write {out}: {exc.strerror}") from None


def _to_do(files: list[Path], existing: Existing, retry_errors: bool) -> Iterator[tuple[Path, str]]:
    """(path, key) of the objects not recorded yet (or recorded as errors, to retry)."""
    for path in files:
        key = object_key(path)
        status = existing.done.get(key)
        if status is None or (retry_errors and status == "error"):
            yield path, key


def grasp_batch(
    objects: str | Path,
    out: str | Path,
    robot: Robot | None = None,
    translation: np.ndarray | None = None,
    rotation: np.ndarray | None = None,
    grasp_point: np.ndarray | None = None,
    timing: bool = True,
    on_record: Callable[[dict[str, Any]], None] | None = None,
    force: bool = False,
    retry_errors: bool = False,
    units: str | None = None,
    at: np.ndarray | None = None,
    **settings: Any,
) -> list[dict[str, Any]]:
    """Grasp every object of a folder or glob, appending JSON lines to ``out``
    (the format, the resume and the lock: the module docstring).

    Parameters
    ----------
    objects : str or Path
        A folder of objects or a glob pattern.
    out : str or Path
        The JSONL output; objects already recorded there are skipped.
    robot : Robot, optional
    translation, rotation, grasp_point, at : (3,) float, optional
        Pose (cm, rotation vector in rad), grasp point or ``at`` (cm) for every object.
    timing : bool
        Keep wall times in the records.
    on_record : callable, optional
        Called with each record once it is written (progress).
    force, retry_errors : bool
        Resume an output made with other options (a new header line says
        so); redo the objects whose last record is an error.
    units : {"mm", "cm", "m"}, optional
        Of every mesh's coordinates (default: each file's, else cm).
    **settings
        :class:`options.GraspOptions` fields.

    Returns
    -------
    list of dict
        The records written by this run.  (InputError: bad options; an output that is
        a directory, a device, not a batch output, in use or made with other options; a full disk.)
    """
    options = GraspOptions(**settings)  # bad options fail before any object is read
    check_units("cm" if units is None else units)
    pose = {"translation": translation, "rotation": rotation, "grasp_point": grasp_point, "units": units, "at": at}
    wanted = run_options(options, robot, pose)
    out = check_output(out)
    files = batch_files(objects, exclude=(out, lock_path(out)))
    written: list[dict[str, Any]] = []
    with OutputLock(out):
        existing = read_output(out)
        fd = _open_appending(out)
        try:
            _start(fd, out, existing, wanted, force)
            for path, key in _to_do(files, existing, retry_errors):
                written.append(dict(_record(path, robot, pose, timing, settings), file=str(path), key=key))
                _append(fd, out, written[-1])
                if on_record is not None:
                    on_record(written[-1])
        finally:
            os.close(fd)
    return written
