"""Writing output files so that a reader never sees half of one.

A file is written to a temporary file in the same folder and moved over the
target with ``os.replace`` (atomic on POSIX file systems): an interrupted or
failed write (a full disk, a signal) leaves the old file or none, never a
truncated one.
"""

from __future__ import annotations

import os
import secrets
from pathlib import Path

from .errors import InputError


def write_atomic(path: str | Path, data: bytes) -> None:
    """Write ``data`` to ``path`` through a temporary file in the same folder and ``os.replace``,
    so that a reader never sees half a file; the temporary file is made like ``open`` makes files
    (mode 0666 less the umask, which the kernel applies), not 0600 like ``mkstemp``."""
    path = Path(path)
    temporary = path.with_name(f".{path.name}.{secrets.token_hex(6)}.tmp")
    try:
        fd = os.open(temporary, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666)
    except OSError as exc:
        raise InputError(f"cannot write {path}: {exc.strerror}") from None
    try:
        with os.fdopen(fd, "wb") as handle:
            handle.write(data)
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(temporary, path)
    except OSError as exc:
        try:
            os.unlink(temporary)
        except OSError:
            pass
        raise InputError(f"cannot write {path}: {exc.strerror}") from None
