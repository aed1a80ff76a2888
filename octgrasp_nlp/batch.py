"""Grasps of many objects: one JSON record per object, resumable.

:func:`grasp_batch` runs :func:`grasping.grasp_object` on every object of a
folder or a glob and appends one JSON line per object to an output file,
skipping objects already recorded there; a bad object becomes a record with
``"status": "error"`` instead of stopping the batch.
"""

from __future__ import annotations

import glob
import json
import warnings
from pathlib import Path
from typing import Any, Callable

import numpy as np

from .errors import InputError
from .grasping import grasp_object
from .objects import check_units, load_object
from .options import GraspOptions
from .robot import Robot


def batch_files(target: str | Path) -> list[Path]:
    """The object files of a folder (hidden files left out) or a glob, sorted."""
    folder = Path(target)
    if folder.is_dir():
        files = sorted(p for p in folder.iterdir() if p.is_file() and not p.name.startswith("."))
    else:
        files = sorted(Path(p) for p in glob.glob(str(target)))
    if not files:
        raise InputError(f"no objects match {target}")
    return files


def recorded_files(out: Path) -> set[str]:
    """The ``file`` of every complete record already in ``out`` (none when it
    does not exist); a line cut short by an interrupted run is redone."""
    done = set()
    if out.exists():
        for line in out.read_text().splitlines():
            try:
                done.add(json.loads(line)["file"])
            except (ValueError, KeyError, TypeError):
                continue
    return done


def grasp_batch(
    objects: str | Path,
    out: str | Path,
    robot: Robot | None = None,
    translation: np.ndarray | None = None,
    rotation: np.ndarray | None = None,
    grasp_point: np.ndarray | None = None,
    timing: bool = True,
    on_record: Callable[[dict[str, Any]], None] | None = None,
    units: str | None = None,
    at: np.ndarray | None = None,
    **settings: Any,
) -> list[dict[str, Any]]:
    """Grasp every object of a folder or glob, appending JSON lines to ``out``.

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
    units : {"mm", "cm", "m"}, optional
        Of every mesh's coordinates (default: each file's, else cm).
    **settings
        :class:`options.GraspOptions` fields.

    Returns
    -------
    list of dict
        The records written by this run.
    """
    GraspOptions(**settings)  # bad options fail before any object is read
    check_units("cm" if units is None else units)
    files, out = batch_files(objects), Path(out)
    done = recorded_files(out)
    try:
        handle = out.open("a")
    except OSError as exc:
        raise InputError(f"cannot write {out}: {exc.strerror}") from None
    written = []
    with handle:
        for path in files:
            if str(path) in done:
                continue
            try:
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore")
                    obj = load_object(path, translation, rotation, grasp_point, units, at)
                record = grasp_object(obj, robot=robot, **settings).to_dict(timing=timing)
            except InputError as exc:  # one bad object does not stop the batch
                record = {"status": "error", "error": str(exc)}
            record["file"] = str(path)
            handle.write(json.dumps(record) + "\n")
            handle.flush()
            written.append(record)
            if on_record is not None:
                on_record(record)
    return written
