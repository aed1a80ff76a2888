"""The physics check, measured: how often the statics' prediction of whether a grasp holds agrees
with PyElastica, and the simulated least squeeze against the predicted one.

    nice python benchmarks/bench_physics.py [--out results] [--quick]

Cylinders of radius 12-30 cm are placed where the OctArm wraps them (seeded): Model 1 on radii
12-14.2 cm (axes tilted up to 30 degrees from vertical), Model 2 on 24-28.4 cm (placed by
construction: a circle tangent to section 1's tip), each with gravity along its axis, so that the
closed form applies (a wrap of at least 180 degrees: least squeeze W / mu); and a few with wraps
under 180 degrees, where it does not. Each grasp (the search's best) is actuated to a squeeze S0
(twice the least squeeze of a base mass: 0.5, 1 or 1.5 kg) and simulated holding masses of
``f mu S0 / g`` for f in FACTORS: the prediction is that it holds for f <= 1 (more exactly: for
W <= mu times the squeeze simulated before the weight). The simulated least squeeze lies between
the squeezes of the largest f held and the smallest f dropped: its ratio to the predicted one is
bracketed by 1/f.

Three arms (VARIANTS): EI 20 N m^2 (the default) on every grasp; on every other grasp EI 200 (a
stiff arm) and EI 20 with the squeeze held under the load (``hold_squeeze``: the actuation keeps
being corrected so that the squeeze stays S0, as the prediction assumes; otherwise the rest
curvature reached before the weight stays fixed and the load may change the squeeze). Each run also
records how fast the object still slipped over its last END_S (``end_rate_cm_s``): a miss that was
still sliding, against one whose slip gathered while the load came on and then stopped.

Each simulation is one line of ``results/physics.jsonl`` (kept: a second run resumes), and the
summary is ``results/physics.md`` with ``results/physics.png``.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import time
from pathlib import Path

import numpy as np
import trimesh

from octgrasp_nlp import __version__, grasp
from octgrasp_nlp.core.kinematics import frames_from_config
from octgrasp_nlp.physics.settings import GRAVITY_M_S2, SimulationSettings

ROOT = Path(__file__).resolve().parents[1]
COMMAND = "`nice python benchmarks/bench_physics.py`"
#: weight over the predicted capacity mu x S0
FACTORS = (0.7, 0.9, 1.1, 1.4)
FRICTIONS = (0.3, 0.5, 0.8)
BASE_MASSES_KG = (0.5, 1.0, 1.5)
HEIGHT_CM = 40.0
#: the end of a run over which the slip's rate is taken, s; at over SLIDING_CM_S the object was still sliding
END_S = 0.5
SLIDING_CM_S = 0.5
#: (EI N m^2, squeeze held): the default stiffness, a stiff arm, and the default with a force-controlled squeeze
VARIANTS = ((20.0, False), (200.0, False), (20.0, True))


def _axis_turn(axis: np.ndarray) -> np.ndarray:
    """(4, 4) rotation taking z to ``axis``."""
    z = np.array([0.0, 0.0, 1.0])
    v = np.cross(z, axis)
    if np.linalg.norm(v) < 1e-12:
        return np.eye(4)
    return trimesh.transformations.rotation_matrix(math.atan2(np.linalg.norm(v), z @ axis), v)


def _cylinder(radius: float, axis: np.ndarray) -> trimesh.Trimesh:
    mesh = trimesh.creation.cylinder(radius=radius, height=HEIGHT_CM, sections=96)
    mesh.apply_transform(_axis_turn(axis / np.linalg.norm(axis)))
    return mesh


def _model1_placement(rng: np.random.Generator, radius_range: tuple[float, float]) -> dict:
    tilt, turn = rng.uniform(0, math.radians(30)), rng.uniform(0, 2 * math.pi)
    axis = np.array([math.sin(tilt) * math.cos(turn), math.sin(tilt) * math.sin(turn), math.cos(tilt)])
    at = [rng.uniform(25, 40), rng.uniform(10, 38), rng.uniform(50, 65)]
    return {"radius": rng.uniform(*radius_range), "axis": axis, "at": at}


def _model2_placement(rng: np.random.Generator, radius_range: tuple[float, float]) -> dict:
    """A circle tangent to section 1's tip (so that Model 2 has an exact solution)."""
    radius = rng.uniform(*radius_range)
    config = np.array([[rng.uniform(-0.01, 0.02), rng.uniform(29, 41), rng.uniform(-math.pi, math.pi)]])
    frames = frames_from_config(config)
    tip, frame = frames.points[-1], frames.tip_frames[-1]
    angle = rng.uniform(0, 2 * math.pi)
    towards = math.cos(angle) * frame[:, 0] + math.sin(angle) * frame[:, 1]
    axis = np.cross(frame[:, 2], towards)
    return {"radius": radius, "axis": axis if axis[2] >= 0 else -axis, "at": list(tip + (radius + 2.5) * towards)}


GROUPS = {
    # name: (placement, radius range cm, grasps wanted, factors)
    "model 1, wrap >= 180 deg": (_model1_placement, (12.0, 14.2), 16, FACTORS),
    "model 2, wrap >= 180 deg": (_model2_placement, (24.0, 28.4), 16, FACTORS),
    "wrap < 180 deg": (_model1_placement, (15.0, 17.5), 6, (0.7,)),
}


def cases(quick: bool) -> list[dict]:
    """The grasps: each group's placements (seeded) until it has enough with a grasp."""
    rng = np.random.default_rng(20261220)
    found = []
    for group, (place, radii, wanted, factors) in GROUPS.items():
        wanted = 2 if quick else wanted
        tries = 0
        while sum(c["group"] == group for c in found) < wanted and tries < 20 * wanted:
            tries += 1
            spot = place(rng, radii)
            gravity = -spot["axis"] / np.linalg.norm(spot["axis"])
            mu = FRICTIONS[len(found) % len(FRICTIONS)]
            closed = ">=" in group  # where the closed form applies
            mesh = _cylinder(spot["radius"], spot["axis"])
            # weightless: the search ranks by geometry and grasp quality; each run gives its own mass, and
            # the grasp's hold analysis (per newton of weight) predicts for it
            result = grasp(mesh, at=spot["at"], planes=8, wrap=1.0 if closed else 0.7, top=1, friction=mu,
                           gravity=tuple(gravity), mass=0.0)  # fmt: skip
            if not result.grasps or closed != (result.grasps[0].wrap_angle >= math.pi):
                continue
            base = BASE_MASSES_KG[len(found) % len(BASE_MASSES_KG)]
            found.append({
                "id": len(found), "group": group, "radius_cm": spot["radius"], "axis": list(spot["axis"]),
                "at": spot["at"], "friction": mu, "gravity": list(gravity), "result": result,
                "squeeze_N": 2 * base * GRAVITY_M_S2 / mu, "factors": factors,
            })  # fmt: skip
    return found


def _capacity(record: dict, squeeze: str) -> float:
    """The weight over mu times a squeeze of the record (``settled_squeeze_N`` or ``squeeze_N``)."""
    return record["weight_N"] / (record["friction"] * record[squeeze])


def _end_rate(sim) -> float:
    """How fast the object was still slipping at the end of the run, cm/s (over its last END_S)."""
    t, slip = np.asarray(sim.history["t_s"]), np.asarray(sim.history["slip_cm"])
    before = np.nonzero(t <= t[-1] - END_S + 1e-9)[0]
    first = before[-1] if before.size else 0
    return float((slip[-1] - slip[first]) / max(t[-1] - t[first], 1e-9))


def _record(case: dict, factor: float, seconds: float, variant: tuple[float, bool]) -> dict:
    """One simulation of a case at one weight factor and one variant (bending stiffness, squeeze held)."""
    stiffness, held = variant
    mass = factor * case["friction"] * case["squeeze_N"] / GRAVITY_M_S2
    check = case["result"].simulate(
        0, mass_kg=mass, friction=case["friction"], gravity=case["gravity"], squeeze_N=case["squeeze_N"],
        settings=SimulationSettings(seconds=seconds, bending_stiffness_Nm2=stiffness, hold_squeeze=held),
    )  # fmt: skip
    sim, best = check.simulation, case["result"].grasps[0]
    speed = np.gradient(sim.history["slip_cm"], sim.history["t_s"]) if len(sim.history["t_s"]) > 1 else [0.0]
    slipping = [s / (sim.friction * n) for s, n, v in zip(sim.history["support_N"], sim.history["squeeze_N"], speed)
                if v > 1.0 and n > 0]  # fmt: skip
    record = {
        "case": case["id"], "group": case["group"], "factor": factor, "stiffness_Nm2": stiffness, "held": held,
        "radius_cm": case["radius_cm"], "model": best.model.number, "wrap_rad": best.wrap_angle,
        "friction": case["friction"], "target_squeeze_N": case["squeeze_N"], "mass_kg": mass,
        "weight_N": sim.weight_N, "settled_squeeze_N": sim.settled_squeeze_N, "squeeze_N": sim.squeeze_N,
        "support_N": sim.support_N, "least_squeeze_N": check.closed_form.least_squeeze_N,
        "predicted_holds": check.closed_form.holds(sim.settled_squeeze_N), "stays": sim.stays, "slip_cm": sim.slip_cm,
        "seconds": sim.seconds, "tighten": sim.tighten, "touching": sim.touching,
        "creep_bound_cm": sim.creep_bound_cm, "slipping_friction_ratio": float(np.mean(slipping)) if slipping else None,
        "end_rate_cm_s": _end_rate(sim), "wall_seconds": round(sim.wall_seconds, 2),
        "config": [[float(v) for v in row] for row in best.config],
    }  # fmt: skip
    # the closed form with the squeeze the arm keeps under the load (None where it does not apply)
    record["holds_loaded"] = None if record["least_squeeze_N"] is None else bool(_capacity(record, "squeeze_N") <= 1)
    return record


def _with_hold(record: dict, case: dict) -> dict:
    """The record with the hold analysis's prediction for its weight (the least squeeze per newton
    of the case's grasp, refined over its contact, is linear in the weight), after checking that the
    record was simulated on this grasp."""
    best = case["result"].grasps[0]
    same = record["model"] == best.model.number and record["radius_cm"] == case["radius_cm"]
    if "config" in record:
        same = same and np.allclose(record["config"], best.config, rtol=0, atol=1e-9)
    else:  # the first runs kept no configuration: their wrap angle (the circle's radius moves in the 9th digit)
        same = same and abs(record["wrap_rad"] - best.wrap_angle) < 1e-6
    if not same:
        raise SystemExit(f"physics.jsonl's case {case['id']} was simulated on another grasp: remove its lines")
    hold = best.hold
    per_newton = None if hold is None else (math.inf if hold.squeeze_per_N is None else hold.squeeze_per_N)
    least = None if per_newton is None else per_newton * record["weight_N"]
    return {
        **record,
        "hold_least_squeeze_N": least if least is None or math.isfinite(least) else None,
        "hold_holdable": None if least is None else math.isfinite(least),
        "hold_predicted_holds": None if least is None else bool(record["settled_squeeze_N"] >= least),
        "hold_holds_loaded": None if least is None else bool(record["squeeze_N"] >= least),
        "hold_payload_N": None if hold is None else hold.payload_N,
    }


def _variant(record: dict) -> tuple[float, bool]:
    return record["stiffness_Nm2"], bool(record.get("held", False))


def variant_name(variant: tuple[float, bool]) -> str:
    stiffness, held = variant
    return f"EI {stiffness:g} N m^2" + (", the squeeze held under the load" if held else "")


def run(out: Path, quick: bool, variants: tuple[tuple[float, bool], ...]) -> list[dict]:
    """Every case at every factor and variant (the first on every grasp, the others on every other
    one: the machine is shared), resuming from ``physics.jsonl``."""
    path = out / ("physics-quick.jsonl" if quick else "physics.jsonl")
    done = [json.loads(line) for line in path.read_text().splitlines()] if path.exists() else []
    have = {(r["case"], r["factor"], _variant(r)) for r in done}
    found = cases(quick)
    by_id = {case["id"]: case for case in found}
    done = [_with_hold(r, by_id[r["case"]]) for r in done]
    for variant in variants:
        for case in found:
            if variant != variants[0] and case["id"] % 2:
                continue
            for factor in case["factors"]:
                if (case["id"], factor, variant) in have:
                    continue
                record = _record(case, factor, 0.8 if quick else 2.0, variant)
                done.append(_with_hold(record, case))
                with path.open("a") as stream:
                    stream.write(json.dumps(record, allow_nan=False) + "\n")
                print(f"{variant_name(variant)}, case {case['id']} ({case['group']}, r {case['radius_cm']:.1f}, mu "
                      f"{case['friction']}) f {factor}: {'stays' if record['stays'] else 'drops'} (slip "
                      f"{record['slip_cm']:.2f} cm), predicted {record['predicted_holds']}, "
                      f"{record['wall_seconds']} s", flush=True)  # fmt: skip
    return [r for r in done if _variant(r) in variants]


def _bracket(rows: list[dict]) -> tuple[float | None, float | None]:
    """The simulated least squeeze over the predicted, bracketed by the runs of one grasp: holding W
    with a squeeze N puts the least squeeze for W at most N, so the ratio is at most 1 / (W / mu N)
    over the held runs and at least that over the dropped ones (N: the squeeze before the weight)."""
    held = [_capacity(r, "settled_squeeze_N") for r in rows if r["stays"]]
    dropped = [_capacity(r, "settled_squeeze_N") for r in rows if not r["stays"]]
    return (1 / min(dropped) if dropped else None), (1 / max(held) if held else None)


def _agreement_lines(records: list[dict]) -> list[str]:
    judged = [r for r in records if r["predicted_holds"] is not None]
    groups = [g for g in GROUPS if any(r["group"] == g for r in judged)]
    lines = [
        "| weight / (mu x squeeze before it) | predicted | "
        + " | ".join(f"{g}: stays" for g in groups)
        + " | agree | agree, with the squeeze under load |",
        "|---|---|" + "---|" * len(groups) + "---|---|",
    ]

    def row(label: str, said: str, rows: list[dict]) -> str:
        per_group = [[r for r in rows if r["group"] == g] for g in groups]
        stays = " | ".join(f"{sum(r['stays'] for r in these)} of {len(these)}" for these in per_group)
        agree = sum(r["predicted_holds"] == r["stays"] for r in rows)
        loaded = sum(r["holds_loaded"] == r["stays"] for r in rows)
        n = max(len(rows), 1)
        return (f"| {label} | {said} | {stays} | {agree} of {len(rows)} ({100 * agree / n:.0f} %) | "
                f"{loaded} of {len(rows)} ({100 * loaded / n:.0f} %) |")  # fmt: skip

    for factor in FACTORS:
        rows = [r for r in judged if r["factor"] == factor]
        if rows:
            lines.append(row(f"{factor:g}", "holds" if factor <= 1 else "drops", rows))
    lines.append(row("all", "", judged))
    return lines


def _grasp_lines(records: list[dict]) -> list[str]:
    lines = [
        "| grasp | group | radius cm | model | wrap deg | mu | squeeze N: target, before, under load at f = 0.7 | "
        "stays at f = " + ", ".join(f"{f:g}" for f in FACTORS) + " (slip cm) | simulated / predicted least squeeze |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for case in sorted({r["case"] for r in records}):
        rows = sorted((r for r in records if r["case"] == case), key=lambda r: r["factor"])
        first = rows[0]
        verdicts = ", ".join(("yes" if r["stays"] else "no") + f" ({r['slip_cm']:.2f})" for r in rows)
        lower, upper = _bracket(rows)
        ratio = f"{'-' if lower is None else f'{lower:.2f}'} to {'-' if upper is None else f'{upper:.2f}'}"
        lines.append(
            f"| {case} | {first['group']} | {first['radius_cm']:.1f} | {first['model']} | "
            f"{math.degrees(first['wrap_rad']):.0f} | {first['friction']:g} | {first['target_squeeze_N']:.1f}, "
            f"{first['settled_squeeze_N']:.1f}, {first['squeeze_N']:.1f} | {verdicts} | "
            f"{ratio if first['least_squeeze_N'] else 'no closed form'} |"
        )
    return lines


def picture(records: list[dict], path: Path) -> None:
    """Each run's slip against its weight over mu times the squeeze, the squeeze before the weight
    (left: the prediction) and under it (middle), the prediction's line at 1, the limit at 1 cm; and
    (right) the runs predicted to hold against their weight in N: their slip grows with it."""
    from octgrasp_nlp.viz.views import pyplot, save_figure

    plt = pyplot()
    fig, panels = plt.subplots(1, 3, figsize=(16.0, 4.8), sharey=True)
    variants = sorted({_variant(r) for r in records}, key=lambda v: (v[1], v[0]))
    closed = [r for r in records if r["least_squeeze_N"] is not None]

    def label(variant: tuple[float, bool]) -> str:
        return variant_name(variant).replace(", the squeeze held under the load", ", held")

    views = (("settled_squeeze_N", "before the weight"), ("squeeze_N", "under the load"))
    for panel, (squeeze, what) in zip(panels, views):
        for variant, marker in zip(variants, "o^sv"):
            for stays, colour in ((True, "tab:green"), (False, "tab:red")):
                rows = [r for r in closed if r["stays"] == stays and _variant(r) == variant]
                panel.scatter([_capacity(r, squeeze) for r in rows], [max(r["slip_cm"], 1e-3) for r in rows],
                              color=colour, marker=marker, s=20, alpha=0.7,
                              label=f"{label(variant)}: {'stays' if stays else 'drops'}")  # fmt: skip
        panel.axvline(1.0, color="black", linestyle="--", label="closed form: holds left of 1")
        panel.set_xticks([0.5, *FACTORS, 2.0])
        panel.set_xlabel(f"weight / (mu x squeeze {what})")
    for variant, marker in zip(variants, "o^sv"):
        for model, colour in ((1, "tab:blue"), (2, "tab:orange")):
            rows = [r for r in closed if r["factor"] <= 1 and r["model"] == model and _variant(r) == variant]
            panels[2].scatter([r["weight_N"] for r in rows], [max(r["slip_cm"], 1e-3) for r in rows], color=colour,
                              marker=marker, s=20, alpha=0.7, label=f"{label(variant)}, model {model}")  # fmt: skip
    panels[2].set_xlabel("weight, N (runs predicted to hold: f = 0.7, 0.9)")
    for panel in panels:
        panel.axhline(1.0, color="tab:gray", linestyle=":", label="1 cm, the limit of 'stays'")
        panel.set_yscale("log")
    panels[0].set_ylabel("slip relative to the arm in 2 s, cm (runs stop at 5 cm)")
    panels[1].legend(fontsize=7, loc="lower right")
    panels[2].legend(fontsize=7, loc="lower right")
    save_figure(plt, fig, path, tight=True)


def _figures(records: list[dict]) -> dict:
    closed = [r for r in records if r["least_squeeze_N"] is not None]
    judged = [r for r in closed if r["predicted_holds"] is not None]
    brackets = [_bracket([r for r in closed if r["case"] == c]) for c in sorted({r["case"] for r in closed})]
    inside = sum((lo is None or lo <= 1) and (hi is None or hi >= 1) for lo, hi in brackets)
    ratios = [r["slipping_friction_ratio"] for r in records if r["slipping_friction_ratio"] is not None]
    loaded = [r["squeeze_N"] / r["settled_squeeze_N"] for r in closed if r["settled_squeeze_N"] > 0]
    return {
        "agree": sum(r["predicted_holds"] == r["stays"] for r in judged), "judged": len(judged),
        "agree_loaded": sum(r["holds_loaded"] == r["stays"] for r in judged),
        "grasps": len(brackets), "inside": inside, "brackets": brackets, "ratios": ratios, "loaded": loaded,
        "creep": max((r["creep_bound_cm"] for r in records if r["stays"]), default=0.0),
    }  # fmt: skip


def _hold_lines(rows: list[dict]) -> list[str]:
    """The hold analysis's prediction (``required_squeeze_N`` per newton, times each run's weight)."""
    judged = [r for r in rows if r["hold_predicted_holds"] is not None]
    if not judged:
        return []
    n = len(judged)
    agree = sum(r["hold_predicted_holds"] == r["stays"] for r in judged)
    loaded = sum(r["hold_holds_loaded"] == r["stays"] for r in judged)
    both = [r for r in judged if r["least_squeeze_N"] and r["hold_least_squeeze_N"]]
    ratios = [r["hold_least_squeeze_N"] / r["least_squeeze_N"] for r in both]
    under = [r for r in judged if r["least_squeeze_N"] is None]
    lines = [
        f"- **The hold analysis's prediction** (the least squeeze of `grasp`'s conic program over the grasp's "
        f"contact, per newton of weight, times the run's weight): **{agree} of {n} runs agree "
        f"({100 * agree / n:.0f} %)**; {loaded} of {n} ({100 * loaded / n:.0f} %) with the squeeze under the load.",
    ]
    if ratios:
        spread = f"{min(ratios):.4f}-{max(ratios):.4f}"
        lines.append(f"  Its least squeeze over W / mu where the closed form applies: {spread}.")
    if under:
        held = sum(r["stays"] for r in under)
        hits = sum(r["hold_predicted_holds"] == r["stays"] for r in under)
        lines.append(f"  On the wraps under 180 degrees, where only it predicts: {hits} of {len(under)} agree "
                     f"({held} held).")  # fmt: skip
    over = [r for r in judged if r["hold_payload_N"] is not None and r["weight_N"] > r["hold_payload_N"]]
    lines.append(
        f"  {len(over)} of {n} runs carry more than the grasp's payload within the arm's assumed limits (the "
        "simulation has no limits; `holds` would say no there)."
    )
    return lines


def _sliding_line(rows: list[dict]) -> list[str]:
    """Of the runs predicted to hold that slipped past the limit: how many still slid at the end."""
    missed = [r for r in rows if r["predicted_holds"] and not r["stays"]]
    if not missed:
        return []
    sliding = [r for r in missed if r.get("end_rate_cm_s", math.inf) > SLIDING_CM_S]
    return [
        f"- Of the {len(missed)} runs predicted to hold that slipped past 1 cm, {len(sliding)} were still sliding "
        f"at the end (faster than {SLIDING_CM_S:g} cm/s over the last {END_S:g} s) and {len(missed) - len(sliding)} "
        "had come almost to rest: their slip gathered while the load came on and the arm gave under it."
    ]


def _stiffness_section(records: list[dict], variant: tuple[float, bool]) -> list[str]:
    rows = [r for r in records if _variant(r) == variant]
    f = _figures(rows)
    n = max(f["judged"], 1)
    lows = [lo for lo, _ in f["brackets"] if lo is not None]
    highs = [hi for _, hi in f["brackets"] if hi is not None]
    other = [r for r in rows if r["least_squeeze_N"] is None]
    lines = [
        f"## {variant_name(variant)}",
        "",
        f"- **Agreement with the prediction: {f['agree']} of {f['judged']} runs ({100 * f['agree'] / n:.0f} %)**: "
        "the object stays exactly when W <= mu N, N the squeeze simulated before the weight.",
        f"- With the squeeze the arm keeps under the load instead: {f['agree_loaded']} of {f['judged']} "
        f"({100 * f['agree_loaded'] / n:.0f} %). The squeeze under the load is {np.mean(f['loaded']):.2f} times "
        f"the squeeze before it on average ({min(f['loaded']):.2f}-{max(f['loaded']):.2f}).",
        f"- **Simulated / predicted least squeeze**: the bracket of the runs contains 1 for {f['inside']} of "
        f"{f['grasps']} grasps; its lower ends reach {max(lows, default=float('nan')):.2f}, its upper ends go "
        f"down to {min(highs, default=float('nan')):.2f}.",
    ]
    if f["ratios"]:
        lines.append(
            f"- While the object slips (faster than 1 cm/s), the contact's force against gravity over mu times "
            f"the squeeze is {np.mean(f['ratios']):.3f} on average ({min(f['ratios']):.3f}-{max(f['ratios']):.3f}, "
            f"{len(f['ratios'])} runs)."
        )
    lines += [
        f"- The friction regularisation lets a held object creep at most {f['creep']:.3f} cm over a run (the arm "
        "at rest under the run's last contact forces).",
        *_sliding_line(rows),
        *_hold_lines(rows),
        "",
        *_agreement_lines(rows),
        "",
        "Per grasp (squeezes in N; the last column brackets the simulated least squeeze over W / mu):",
        "",
        *_grasp_lines(rows),
        "",
    ]
    if other:
        lines += [
            f"Wraps under 180 degrees (no closed form): {sum(r['stays'] for r in other)} of {len(other)} runs at "
            "0.7 x mu x the squeeze held.",
            "",
        ]
    return lines


def markdown(records: list[dict], quick: bool) -> str:
    settings = SimulationSettings()
    wall = sum(r["wall_seconds"] for r in records)
    run_s = 0.8 if quick else 2.0
    lines = [
        "# The physics check: the statics' prediction against PyElastica",
        "",
        f"Generated by {COMMAND}{' --quick' if quick else ''} (octgrasp {__version__}) on {platform.node()} "
        f"({platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}), "
        f"{time.strftime('%Y-%m-%d')}; {len(records)} simulations, {wall / 60:.0f} min of wall time on a shared "
        "machine. Method: the docstring of `benchmarks/bench_physics.py` and [docs/physics.md](../docs/physics.md).",
        "",
        "Cylinders of radius 12-28.4 cm (and 15-17.5 cm for wraps under 180 degrees), mu 0.3, 0.5, 0.8, each "
        "grasp actuated to a squeeze S0 and loaded with weights of f x mu x S0, f = "
        + ", ".join(f"{f:g}" for f in FACTORS)
        + ": the closed form W / mu says it holds for f <= 1. "
        f"Settings: time step {settings.time_step_s:g} s, elements of {settings.element_cm:g} cm, contact "
        f"{settings.contact_stiffness_N_m:g} N/m per element, {settings.settle_s:g} s of settling before the "
        f"weight, the weight ramped over the first {SimulationSettings(seconds=run_s).ramp_s:g} s of the {run_s:g} s "
        "with it; EI as below (the OctArm's is not known: 20 N m^2 is the default, 200 a stiff arm, run on "
        "every other grasp). The actuation is the rest curvature that gave S0 before the weight, kept fixed; or, in "
        "the last section (every other grasp), corrected while the weight is on so that the squeeze stays S0 (a "
        "force-controlled grasp: what the prediction assumes).",
        "",
        "![slip against weight over capacity, before and under the load](physics.png)",
        "",
    ]
    for variant in sorted({_variant(r) for r in records}, key=lambda v: (v[1], v[0])):
        lines += _stiffness_section(records, variant)
    return "\n".join(lines)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--out", type=Path, default=ROOT / "results", metavar="FOLDER",
        help="the folder of physics.md, physics.png and the kept runs physics.jsonl, which resume (results)",
    )  # fmt: skip
    parser.add_argument("--quick", action="store_true", help="2 grasps a group, 0.8 s with the weight on")
    parser.add_argument(
        "--stiffness",
        type=float,
        nargs="+",
        default=[v for v, held in VARIANTS if not held],
        metavar="EI",
        help="bending stiffnesses to run with the actuation fixed, N m^2 (20 200)",
    )
    parser.add_argument("--held", type=float, nargs="*", default=[v for v, held in VARIANTS if held], metavar="EI",
                        help="bending stiffnesses to run with the squeeze held under the load, N m^2 (20)")  # fmt: skip
    args = parser.parse_args()
    if args.out.suffix or (args.out.exists() and not args.out.is_dir()):  # physics.md given for the folder
        parser.error(f"--out is a folder (it gets physics.md, physics.png, physics.jsonl), not {args.out}")
    args.out.mkdir(parents=True, exist_ok=True)
    variants = tuple((v, False) for v in args.stiffness) + tuple((v, True) for v in args.held)
    records = run(args.out, args.quick, variants)
    stem = "physics-quick" if args.quick else "physics"
    picture(records, args.out / f"{stem}.png")
    (args.out / f"{stem}.md").write_text(markdown(records, args.quick))
    print(f"wrote {args.out / stem}.md and .png")


if __name__ == "__main__":
    main()
