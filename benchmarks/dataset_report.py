"""Write results/dataset.md and results/dataset.png from a run of benchmarks/make_dataset.py.

    python benchmarks/dataset_report.py [FOLDER] [--results results]

FOLDER (default build/dataset) holds what ``make_dataset.py`` wrote (``objects.jsonl``,
``jobs.jsonl``), the batch's ``records.jsonl`` and ``runs.jsonl`` (the wall time of each ``--run``).
Per object its record says: **graspable geometrically** when the search found a penetration-free
wrap that touches it (``grasps`` not empty: the grasps listed whether or not they hold, which is
``--mass 0``'s status ``ok``), **held** when a grasp holds its weight (status ``ok``: the job's
mass, else water's density times its volume, with the safety factor), a **failure** when the
record is an error, **cut short** when partial.  The time per object is the record's ``seconds``
(the search's wall time in its worker); the wall time is the sum of the runs'.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
#: The size bands of the table and the picture, cm.
BANDS_CM = (20.0, 25.0, 30.0, 35.0, 40.0, 45.0, 50.0)
GOAL_WALL_S = 30 * 60.0


def read_jsonl(path: Path) -> list[dict[str, Any]]:
    """A JSON Lines file's rows (none when it does not exist); a torn last line is skipped."""
    if not path.exists():
        return []
    rows = []
    for line in path.read_text().splitlines():
        try:
            rows.append(json.loads(line))
        except json.JSONDecodeError:  # a line torn by a killed run: the batch redoes its job
            continue
    return rows


def joined(folder: Path) -> list[dict[str, Any]]:
    """Each object of ``objects.jsonl`` with its record (``None`` when not run yet), by mesh path.

    Returns
    -------
    list of dict
        ``{"id", "size_cm", "seed", "record"}`` per object with a job, in the objects' order.
    """
    records = {}
    for record in read_jsonl(folder / "records.jsonl"):
        if "key" in record:  # the first line is the run's header
            records[str(Path(record["file"]).resolve())] = record
    return [
        {"id": o["id"], "size_cm": o["size_cm"], "seed": o.get("seed"),
         "record": records.get(str(Path(o["mesh"]).resolve()))}
        for o in read_jsonl(folder / "objects.jsonl") if "skipped" not in o
    ]  # fmt: skip


def skipped(folder: Path) -> list[dict[str, Any]]:
    """The objects ``make_dataset.py`` gave no job (a mesh no loader reads), with the reason."""
    return [o for o in read_jsonl(folder / "objects.jsonl") if "skipped" in o]


def verdicts(rows: list[dict[str, Any]]) -> dict[str, np.ndarray]:
    """Per object run: size (cm), seconds, and the booleans geometric, held, failed, partial."""
    done = [r for r in rows if r["record"] is not None]
    status = [r["record"]["status"] for r in done]
    return {
        "size_cm": np.array([r["size_cm"] for r in done]),
        "seconds": np.array([r["record"].get("seconds", np.nan) for r in done], dtype=float),
        "geometric": np.array([bool(r["record"].get("grasps")) for r in done]),
        "held": np.array([s == "ok" for s in status]),
        "failed": np.array([s == "error" for s in status]),
        "partial": np.array([s == "partial" for s in status]),
    }


def _share(flags: np.ndarray) -> str:
    return "-" if flags.size == 0 else f"{flags.sum()} ({100.0 * flags.mean():.1f} %)"


def summary_lines(rows: list[dict[str, Any]], runs: list[dict[str, Any]]) -> list[str]:
    """The main table: counts, shares, the time per object's percentiles, the wall time."""
    v = verdicts(rows)
    seconds = v["seconds"][np.isfinite(v["seconds"])]
    p50, p90, p99, top = (np.percentile(seconds, q) for q in (50, 90, 99, 100)) if seconds.size else (np.nan,) * 4
    wall = sum(run["seconds"] for run in runs)
    wall_text = f"{wall:.0f} s ({wall / 60.0:.1f} min) in {len(runs)} run(s)" if runs else "not measured"
    return [
        "| objects | run | graspable (geometric) | held (default density) | cut short | failures | "
        "p50 s | p90 s | p99 s | max s | sum of seconds | wall time |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|",
        f"| {len(rows)} | {v['size_cm'].size} | {_share(v['geometric'])} | {_share(v['held'])} | "
        f"{_share(v['partial'])} | {_share(v['failed'])} | {p50:.2f} | {p90:.2f} | {p99:.2f} | {top:.2f} | "
        f"{seconds.sum():.0f} | {wall_text} |",
    ]  # fmt: skip


def band_lines(rows: list[dict[str, Any]]) -> list[str]:
    """The shares and the median time per size band."""
    v = verdicts(rows)
    lines = ["| size cm | objects | graspable (geometric) | held | median s |", "|---|---|---|---|---|"]
    for low, high in zip(BANDS_CM[:-1], BANDS_CM[1:]):
        inside = (v["size_cm"] >= low) & (v["size_cm"] < high)
        median = f"{np.median(v['seconds'][inside]):.2f}" if inside.any() else "-"
        lines.append(f"| {low:g}-{high:g} | {inside.sum()} | {_share(v['geometric'][inside])} | "
                     f"{_share(v['held'][inside])} | {median} |")  # fmt: skip
    return lines


def failure_lines(rows: list[dict[str, Any]]) -> list[str]:
    """The failed and cut-short objects with their errors or reasons, and the five slowest."""
    lines = []  # the failures, or a line saying there are none
    for r in rows:
        record = r["record"]
        if record is not None and record["status"] in ("error", "partial"):
            said = record.get("error") or record.get("reason") or ""
            lines.append(f"- {r['id']} ({r['size_cm']:.1f} cm): {record['status']}: {said}")
    lines = lines or ["No failures, no search cut short."]
    done = [r for r in rows if r["record"] is not None and "seconds" in r["record"]]
    slowest = sorted(done, key=lambda r: -r["record"]["seconds"])[:5]
    lines += ["", "The slowest: " + ", ".join(
        f"{r['id']} ({r['size_cm']:.1f} cm, {r['record']['seconds']:.1f} s, {r['record']['status']})" for r in slowest
    ) + "."]  # fmt: skip
    return lines


def run_line(run: dict[str, Any]) -> str:
    """One run of ``runs.jsonl``: when, how long, what it recorded, the load and the unit around it."""
    line = f"- {run['started']}: {run['seconds']:.0f} s, records {run['recorded_before']} -> {run['recorded_after']}"
    if "unit_before_s" in run:
        line += (f", load average {run['load_before']:.1f} -> {run['load_after']:.1f}, unit "
                 f"{run['unit_before_s']:.3f} -> {run['unit_after_s']:.3f} s")  # fmt: skip
    return line + f", exit {run['exit']}"


def plot(rows: list[dict[str, Any]], path: Path) -> None:
    """The graspable and held shares against size (per band), and each object's time against size."""
    import matplotlib  # deferred: only for the picture

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt  # deferred: as above

    v = verdicts(rows)
    centres = (np.array(BANDS_CM[:-1]) + np.array(BANDS_CM[1:])) / 2.0
    shares = {"geometric": [], "held": []}
    for low, high in zip(BANDS_CM[:-1], BANDS_CM[1:]):
        inside = (v["size_cm"] >= low) & (v["size_cm"] < high)
        for name in shares:
            shares[name].append(100.0 * v[name][inside].mean() if inside.any() else np.nan)
    fig, (left, right) = plt.subplots(1, 2, figsize=(10, 4))
    left.plot(centres, shares["geometric"], "o-", label="graspable (geometric)")
    left.plot(centres, shares["held"], "s-", label="held (default density)")
    left.set(xlabel="largest extent, cm (5 cm bands)", ylabel="share of objects, %", ylim=(-2, 102))
    left.legend()
    left.grid(alpha=0.3)
    colours = np.where(v["held"], "tab:green", np.where(v["geometric"], "tab:blue", "tab:gray"))
    right.scatter(v["size_cm"], v["seconds"], s=8, c=colours)
    right.set(xlabel="largest extent, cm", ylabel="search wall time, s", yscale="log")
    right.set_title("green: held, blue: graspable only, grey: neither", fontsize=9)
    right.grid(alpha=0.3)
    fig.suptitle(f"pybullet_data random_urdfs: {v['size_cm'].size} objects")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def _wall_goal(count: int, runs: list[dict[str, Any]], unrun: int, wall: float) -> str:
    """Whether the wall-time goal is met, or why it cannot be said."""
    if count < 1000 or not runs:
        return "not the 1,000 here"
    if unrun:
        return f"{unrun} objects not run yet"
    return "met" if wall <= GOAL_WALL_S else "missed"


def report(folder: Path, results: Path) -> str:
    """results/dataset.md's text (and its picture written beside it)."""
    rows, runs, count = joined(folder), read_jsonl(folder / "runs.jsonl"), len(read_jsonl(folder / "objects.jsonl"))
    header = next(iter(read_jsonl(folder / "records.jsonl")), {}).get("options", {})
    seed = rows[0]["seed"] if rows else None
    # the repository's own paths shown relative to it (a run given the default --out has absolute ones)
    commands = sorted({" ".join(run["command"]).replace(f"{ROOT}/", "") for run in runs})
    plot(rows, results / "dataset.png")
    wall = sum(run["seconds"] for run in runs)
    failed, unrun = verdicts(rows)["failed"].sum(), sum(r["record"] is None for r in rows)
    lines = [
        "# A data set: pybullet_data's random objects",
        "",
        f"Generated by `python benchmarks/dataset_report.py` on {platform.node()} ({platform.machine()}, "
        f"{os.cpu_count()} cores, Python {platform.python_version()}), {time.strftime('%Y-%m-%d')}, from "
        f"`python benchmarks/make_dataset.py --count {count} --seed {seed} --run` (the batch: "
        + (", ".join(f"`{c}`" for c in commands) or "not run by it")
        + ").",
        "",
        "The objects: pybullet_data's `random_urdfs/NNN/NNN.urdf` (the first "
        f"{count}), each URDF's collision mesh scaled so that its largest extent is drawn uniformly in "
        "20-50 cm, turned by a uniform random rotation, its grasp point put at a uniform point of x 30-45, "
        f"y 30-45, z 55-65 cm (seed {seed}; the rule: `benchmarks/make_dataset.py`). The search: the batch "
        f"header's options ({header.get('planes', '?')} planes, wrap {header.get('wrap', '?')}, "
        f"density {header.get('density') or 'water'}, safety {header.get('safety', '?')}), one search per "
        "Dask worker. Graspable: a penetration-free wrap that touches the object (`--mass 0` would say `ok`); "
        "held: one holds its weight (status `ok`); time: each search's wall time in its worker.",
        "",
        *summary_lines(rows, runs),
        "",
        f"Goals (issue 24): the 1,000 within {GOAL_WALL_S / 60:.0f} min of wall time "
        f"({_wall_goal(count, runs, unrun, wall)}); no failures ({'met' if failed == 0 else 'missed'}).",
        "",
        "Runs (the wall time is their sum; a unit is `benchmarks/units.py`'s, idle about 0.13-0.20 s here):",
        "",
        *(run_line(run) for run in runs),
        "",
        "## By size",
        "",
        *band_lines(rows),
        "",
        "## Failures and the slowest",
        "",
        *failure_lines(rows),
        "",
        "Not in the manifest (a mesh no loader reads): "
        + (", ".join(f"{o['id']} ({o['skipped'].split('/')[-1]})" for o in skipped(folder)) or "none")
        + ".",
        "",
        "Picture: `dataset.png` (left: the shares per 5 cm band; right: each object's time against its size).",
    ]
    return "\n".join(lines) + "\n"


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("folder", nargs="?", default=str(ROOT / "build" / "dataset"))
    parser.add_argument("--results", default=str(ROOT / "results"))
    args = parser.parse_args()
    folder, results = Path(args.folder), Path(args.results)
    if not (folder / "objects.jsonl").exists():
        print(f"error: {folder / 'objects.jsonl'} not found: run benchmarks/make_dataset.py first", file=sys.stderr)
        return 2
    results.mkdir(parents=True, exist_ok=True)
    (results / "dataset.md").write_text(report(folder, results))
    print(f"wrote {results / 'dataset.md'} and {results / 'dataset.png'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
