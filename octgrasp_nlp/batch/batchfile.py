"""The batch output file: a header, one record a line, resumable, one writer at a time.

The format (the header, the records and their keys, torn lines, the lock)
is described in :mod:`batch`.  Here: checking the output path, the
exclusive lock beside it, reading what an output holds, and appending whole
lines only (a failed or interrupted write is cut back off).
"""

from __future__ import annotations

import dataclasses
import fcntl
import json
import logging
import os
import socket
import stat
from pathlib import Path
from typing import Any, Iterator

from ..core.errors import InputError

_log = logging.getLogger("octgrasp_nlp")

FORMAT = "octgrasp-batch"
VERSION = 1
#: How every header line starts (its keys are written in this order).
_HEADER_START = b'{"format": "octgrasp-batch"'
#: Longest line read back from an output (a record is a few kB).
_MAX_LINE_BYTES = 64 << 20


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


def changes(old: dict[str, Any], new: dict[str, Any]) -> str:
    keys = sorted(k for k in set(old) | set(new) if old.get(k) != new.get(k))
    return ", ".join(f"{k} {old.get(k)!r} -> {new.get(k)!r}" if k != "robot" else "the arm" for k in keys)


def append_line(fd: int, out: Path, entry: dict[str, Any]) -> None:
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


def start_output(fd: int, out: Path, existing: Existing, options: dict[str, Any], force: bool) -> None:
    """Check the options against the output's, cut a torn line, write a header when needed.  Records
    of another kind (a reach map's, ``"records": "reach"``, and a grasp batch's) are refused even
    with ``force``, which adds records of other options of the same kind."""
    if existing.options is not None and existing.options.get("records") != options.get("records"):
        kinds = {None: "grasp-batch", "reach": "reach-map"}
        said, wanted = (kinds.get(o.get("records"), str(o.get("records"))) for o in (existing.options, options))
        raise InputError(f"{out} holds {said} records, not {wanted} ones (--force does not mix them): another --out")
    if existing.options is not None and existing.options != options and not force:
        raise InputError(
            f"{out} was made with other options ({changes(existing.options, options)}): "
            "use --force to add records made with these, or another --out"
        )
    torn = os.fstat(fd).st_size - existing.size
    if torn > 0:
        _log.warning("%s: dropped a torn last line (%d bytes) left by an interrupted run", out, torn)
        os.ftruncate(fd, existing.size)
    if existing.options != options:
        append_line(fd, out, {"format": FORMAT, "version": VERSION, "options": options})


def open_appending(out: Path) -> int:
    try:
        return os.open(out, os.O_WRONLY | os.O_CREAT | os.O_APPEND, 0o666)
    except OSError as exc:
        raise InputError(f"cannot write {out}: {exc.strerror}") from None
