"""Latency of the re-planning `Planner` on a moving object circle, one core.

    python benchmarks/bench_planner.py [--steps 200] [--seed 0 [1 ...]] [--mode follow|fixed|both]
                                       [--multistart N] [--check] [--out MD]

The circle starts at Table I row 1's and moves each step by 1 cm (a smoothly
turning random direction) and turns its normal by 0.02 rad (a random axis
perpendicular to it), a step drawn again when the arm could not grasp the
circle there (the circle is near the edge of the arm's reach).  Two uses are timed:

- ``follow``: ``update(circle)`` with no reference: the nearest grasp to
  the previous answer (the arm stays near its grasp);
- ``fixed``: a standing reference configuration (:data:`FIXED_REFERENCE`):
  the global nearest can jump between families, the harder case.

For each: the median, 99th percentile and largest wall time per update
(the first update, the initial full search, included and also shown on its
own), the median CPU time, and the share of updates served warm.  Then,
untimed, every answer is re-checked (`check_configuration`) and compared
with a cold `solve(problem, objective="near", reference=...)` with the same
reference: *equal* means the same distance, within :data:`DISTANCE_TOL`.
Both are optima of one smooth problem (IPOPT's and Newton's, converged to
1e-10): they differ by about 1e-9 in distance and 1e-7 in the variables
where the minimum is sharp; where it is flat in some direction the two
configurations can differ by 1e-5 in the metric (the largest such gap is
printed) at the same distance.  Distinct local minima differ by more than
1e-3 in distance on these runs, so 1e-6 does not admit another one.
``--check`` asserts the goals on the re-planning updates (the first update,
the initial full search, is reported on its own): median <= 5 ms,
p99 <= 50 ms, every answer verified and equal.

The cold search shares the planner's closed-form grid (:mod:`background_grid`)
and family map (:mod:`familymap`): a grasp that both miss is missed by
both, and they agree.  ``--multistart N`` adds a reference independent of
both (:class:`MultistartReference`): IPOPT alone, from the reference
configuration and N uniform random points of the box, on the ``near`` NLP
with IPOPT's own start options; each answer is re-checked and measured in
the metric, and the nearest is the reference's answer.  A multistart is no
certificate, so an update falls in one of three classes: *equal* (within
:data:`DISTANCE_TOL`), *planner nearer* (the multistart missed the
planner's basin) or *multistart nearer* (the planner missed a nearer
grasp: a failure, listed with its step).  The planner's constants were
tuned on seeds 0-5; seeds 6 and up are trajectories it has not seen.
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")  # one core: set before numpy is imported

import argparse  # noqa: E402
import math  # noqa: E402
import platform  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402
from typing import Callable  # noqa: E402

import numpy as np  # noqa: E402

from octgrasp_nlp import ObjectCircle, Robot, check_configuration, load_problem, solve  # noqa: E402
from octgrasp_nlp.core.kinematics import wrap_to_pi  # noqa: E402
from octgrasp_nlp.core.metric import config_distance  # noqa: E402
from octgrasp_nlp.core.models import GraspModel  # noqa: E402
from octgrasp_nlp.core.problem import Problem  # noqa: E402
from octgrasp_nlp.exact.closedform import first_solution  # noqa: E402
from octgrasp_nlp.online.planner import Planner  # noqa: E402
from octgrasp_nlp.optim.nlp import GraspNLP  # noqa: E402
from octgrasp_nlp.solving.warm_start import nearest_reading, side_bounds  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
#: The standing reference of the ``fixed`` run (1/cm, cm, rad).
FIXED_REFERENCE = np.array([[0.01, 35.0, 0.5], [0.02, 35.0, 1.0], [0.0444, 53.5, 0.0]])
DISTANCE_TOL = 1e-6
#: Draws of a step at most, to find a circle the arm can grasp.
REDRAWS = 20
GOAL_MEDIAN_MS, GOAL_P99_MS = 5.0, 50.0
#: IPOPT's own start options (its defaults), for the multistart's random
#: starts: the package's NLPs are tuned for exact seeds on a bound (a small
#: barrier and bound push, :data:`nlp.DEFAULT_IPOPT_OPTIONS`).
RANDOM_START_OPTIONS = {"ipopt.mu_init": 0.1, "ipopt.bound_push": 1e-2, "ipopt.bound_frac": 1e-2}


class MultistartReference:
    """The nearest grasp to a reference by IPOPT alone from many starts: no
    family map, no closed-form grid, no Newton steps, no tracks.

    The ``near`` NLP (the metric to the reference, :mod:`metric`, under the
    model's circle conditions) is solved from the reference itself and from
    ``starts`` uniform random points of the box, its curvatures held to the
    canonical side (kappa >= 0 where the range allows, so that the NLP's
    distance as written is the metric) and its phis to [-3 pi, 3 pi] (no
    seam).  Every converged answer is re-checked
    (:func:`models.check_configuration`) and measured by
    :func:`metric.config_distance`; the nearest is the reference's answer.

    Parameters
    ----------
    robot : Robot
    model : GraspModel
    starts : int
        Random starts per call, besides the reference.
    seed : int
        Seed of the starts; a call's generator is seeded with (seed, step).
    """

    def __init__(self, robot: Robot, model: GraspModel, starts: int, seed: int = 0) -> None:
        self.robot, self.model, self.starts, self.seed = robot, model, starts, seed
        self.nlp = GraspNLP(robot, model, "near", RANDOM_START_OPTIONS)

    def __call__(self, circle: ObjectCircle, reference: np.ndarray, step: int = 0) -> tuple[float, np.ndarray | None]:
        """The nearest grasp found for ``circle``: (its distance to
        ``reference`` ((n, 3), canonical), dimensionless; its configuration
        (n, 3)); (inf, None) when no start converged to a grasp."""
        robot = self.robot
        bounds = self.nlp.bounds(circle)
        if bounds is None:
            return math.inf, None
        # a start with every kappa 0 selects the side kappa >= 0 of every full-turn section
        lower, upper = side_bounds(bounds, np.zeros((robot.n_sections, 3)), robot)
        draw_lo, draw_hi = lower.copy(), upper.copy()
        draw_lo[2::3], draw_hi[2::3] = np.maximum(lower[2::3], -math.pi), np.minimum(upper[2::3], math.pi)
        rng = np.random.default_rng([self.seed, step])
        starts = [reference.reshape(-1)] + list(draw_lo + rng.random((self.starts, lower.size)) * (draw_hi - draw_lo))
        best: tuple[float, np.ndarray | None] = (math.inf, None)
        for x0 in starts:
            reading = nearest_reading(x0.reshape(-1, 3), reference, robot)
            out = self.nlp.solve(circle, x0, (lower, upper), x_ref=reading)
            config = out.config.copy()
            config[:, 2] = wrap_to_pi(config[:, 2])
            if not out.success or not check_configuration(config, robot, self.model, circle).accepted:
                continue
            distance = config_distance(config, reference, robot)
            if distance < best[0]:
                best = (distance, config)
        return best


def trajectory(
    robot: Robot, start: ObjectCircle, steps: int, seed: int, step_cm: float = 1.0, turn_rad: float = 0.02
) -> list:
    """``steps`` circles from ``start``, each moved by ``step_cm`` and turned
    by ``turn_rad`` about a random axis perpendicular to its normal, along a
    smoothly turning random heading; a step whose circle the arm cannot
    grasp (no :func:`closedform.first_solution`) is drawn again (up to
    :data:`REDRAWS` times), so that the circle stays graspable: Table I row
    1's circle is near the edge of the arm's reach."""
    rng = np.random.default_rng(seed)
    heading = rng.normal(size=3)
    heading /= np.linalg.norm(heading)
    circles = [start]
    for _ in range(steps - 1):
        c = circles[-1]
        for _attempt in range(REDRAWS):
            trial = heading + 0.3 * rng.normal(size=3)
            trial /= np.linalg.norm(trial)
            axis = np.cross(c.normal, rng.normal(size=3))
            axis /= np.linalg.norm(axis)
            normal = c.normal * np.cos(turn_rad) + np.cross(axis, c.normal) * np.sin(turn_rad)
            moved = ObjectCircle(c.center + step_cm * trial, normal, c.radius)
            if first_solution(robot, moved) is not None:
                break
            heading = rng.normal(size=3)  # turn away from where the grasps end
            heading /= np.linalg.norm(heading)
        heading = trial
        circles.append(moved)
    return circles


def compare_multistart(circles: list, answers: list, multistart: MultistartReference) -> dict:
    """Each answer against the multistart's nearest grasp for its circle and
    reference (untimed): the counts of the three classes (the module
    docstring), the steps of the unequal ones with their gaps, the largest
    gap among the equal, and the multistart's seconds per update."""
    equal, planner_nearer, multistart_nearer = 0, [], []
    worst = 0.0
    started = time.perf_counter()
    for step, (circle, answer) in enumerate(zip(circles, answers)):
        if answer.reference is None:
            continue
        found, _config = multistart(circle, answer.reference, step)
        mine = answer.distance if answer.status == "ok" else math.inf
        gap = mine - found
        if abs(gap) <= DISTANCE_TOL or mine == found == math.inf:
            equal += 1
            worst = max(worst, abs(gap)) if math.isfinite(gap) else worst
        elif gap < 0:
            planner_nearer.append((step, float(f"{-gap:.2g}")))
        else:
            multistart_nearer.append((step, float(f"{gap:.2g}")))
    compared = equal + len(planner_nearer) + len(multistart_nearer)
    return {
        "ms_compared": compared,
        "ms_equal": equal,
        "ms_worst_gap": worst,
        "ms_planner_nearer": planner_nearer,
        "ms_multistart_nearer": multistart_nearer,
        "ms_seconds": (time.perf_counter() - started) / max(compared, 1),
    }


def run(
    problem: Problem, circles: list, reference: np.ndarray | None, multistart: MultistartReference | None = None
) -> dict:
    """Time every update, then verify and compare each answer with a cold
    solve, and with the multistart when one is given."""
    planner = Planner(problem.robot, problem.model, reference=reference)
    answers, cpu = [], []
    for circle in circles:
        started = time.process_time()
        answers.append(planner.update(circle))
        cpu.append(time.process_time() - started)
    verified = equal = 0
    worst = apart = 0.0
    unequal = []
    for step, (circle, answer) in enumerate(zip(circles, answers)):
        if answer.status != "ok":
            continue
        check = check_configuration(answer.config, problem.robot, problem.model, circle)
        verified += check.accepted
        cold = solve(Problem(problem.robot, problem.model, circle), objective="near", reference=answer.reference)
        if cold.solutions:
            gap = abs(answer.distance - cold.stats["distance"])
            same = config_distance(answer.config, cold.solutions[0].config, problem.robot)
            worst = max(worst, gap)
            equal += gap <= DISTANCE_TOL
            apart = max(apart, same) if gap <= DISTANCE_TOL else apart
            if gap > DISTANCE_TOL:
                unequal.append((step, float(f"{gap:.2g}"), float(f"{same:.2g}")))
    wall = 1000 * np.array([a.seconds for a in answers])
    independent = compare_multistart(circles, answers, multistart) if multistart is not None else {}
    return independent | {
        "median_ms": float(np.median(wall[1:])),
        "median_all_ms": float(np.median(wall)),
        "p99_ms": float(np.percentile(wall, 99)),
        "max_ms": float(wall.max()),
        "first_ms": float(wall[0]),
        "p99_after_first_ms": float(np.percentile(wall[1:], 99)),
        "cpu_median_ms": float(np.median(1000 * np.array(cpu))),
        "warm": sum(a.warm for a in answers),
        "ok": sum(a.status == "ok" for a in answers),
        "verified": verified,
        "equal": equal,
        "worst_gap": worst,
        "apart": apart,
        "not_warm": [(k, a.kind, a.reason) for k, a in enumerate(answers) if not a.warm],
        "full": sum(a.kind == "full" for a in answers),
        "recovered": sum(a.kind == "recovered" for a in answers),
        "updates": len(answers),
        "unequal": unequal,
    }


def report_run(
    problem: Problem,
    seed: int,
    steps: int,
    modes: tuple[str, ...],
    say: Callable[[str], None],
    multistart: MultistartReference | None = None,
) -> list:
    """Run the modes on one trajectory, print their figures; the goals missed."""
    circles = trajectory(problem.robot, problem.circle, steps, seed)
    failed = []
    for mode in modes:
        out = run(problem, circles, FIXED_REFERENCE if mode == "fixed" else None, multistart)
        n = out["updates"]
        say(
            f"seed {seed} {mode:<6} re-planning: median {out['median_ms']:.2f} ms, "
            f"p99 {out['p99_after_first_ms']:.1f} ms; with the first: p99 {out['p99_ms']:.1f} ms, "
            f"max {out['max_ms']:.0f} ms; first {out['first_ms']:.0f} ms; "
            f"CPU median {out['cpu_median_ms']:.2f} ms; warm {out['warm']}/{n}, recovered {out['recovered']}, "
            f"full searches {out['full']}; "
            f"verified {out['verified']}/{out['ok']}; "
            f"equal to a cold solve {out['equal']}/{out['ok']} (largest distance gap {out['worst_gap']:.1e}; "
            f"equal answers apart by at most {out['apart']:.1e} in the metric)"
        )
        say(f"       not warm (step, how, why): {out['not_warm']}")
        if out["unequal"]:
            say(f"       not equal (step, distance gap, metric between the two): {out['unequal']}")
        if multistart is not None:
            say(
                f"       multistart ({multistart.starts} random starts + the reference, "
                f"{out['ms_seconds']:.1f} s an update): equal {out['ms_equal']}/{out['ms_compared']} "
                f"(largest distance gap {out['ms_worst_gap']:.1e}); planner nearer (step, by): "
                f"{out['ms_planner_nearer']}; multistart nearer (step, by): {out['ms_multistart_nearer']}"
            )
        name = f"seed {seed} {mode}"
        if out["median_ms"] > GOAL_MEDIAN_MS:
            failed.append(f"{name}: median {out['median_ms']:.2f} ms > {GOAL_MEDIAN_MS} ms")
        if out["p99_after_first_ms"] > GOAL_P99_MS:
            failed.append(f"{name}: p99 {out['p99_after_first_ms']:.1f} ms > {GOAL_P99_MS} ms")
        if out["verified"] != out["ok"] or out["equal"] != out["ok"]:
            failed.append(f"{name}: {out['ok'] - out['verified']} unverified, {out['ok'] - out['equal']} not equal")
        if out.get("ms_multistart_nearer"):
            failed.append(f"{name}: the multistart found nearer grasps at steps {out['ms_multistart_nearer']}")
    return failed


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=200)
    parser.add_argument("--seed", type=int, nargs="+", default=[0], help="one or more trajectories (default 0)")
    parser.add_argument("--mode", choices=("follow", "fixed", "both"), default="both")
    parser.add_argument(
        "--multistart",
        type=int,
        metavar="N",
        default=0,
        help="also compare with IPOPT alone from N random starts per update (no map, no grid; slow: ~N x 15 ms)",
    )
    parser.add_argument("--check", action="store_true", help="assert the goals")
    parser.add_argument("--out", type=Path, help="also write the report to this file (results/planner.md)")
    args = parser.parse_args()
    if hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {min(os.sched_getaffinity(0))})
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    report: list[str] = []

    def say(line: str) -> None:
        print(line)
        report.append(line)

    say(
        f"# {platform.node()} {platform.machine()}, one core of {os.cpu_count()}, python {platform.python_version()}; "
        f"{args.steps} steps of 1 cm and 0.02 rad from Table I row 1; load average {load:.2f} at the start, "
        f"{time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}"
    )
    problem = load_problem(ROOT / "problems" / "table1-row1.toml")
    modes = ("follow", "fixed") if args.mode == "both" else (args.mode,)
    multistart = MultistartReference(problem.robot, problem.model, args.multistart) if args.multistart > 0 else None
    failed = [f for seed in args.seed for f in report_run(problem, seed, args.steps, modes, say, multistart)]
    say("goals: " + ("met" if not failed else "; ".join(failed)))
    if args.out:
        seeds = " ".join(map(str, args.seed))
        command = f"python benchmarks/bench_planner.py --steps {args.steps} --seed {seeds} --mode {args.mode}"
        command += f" --multistart {args.multistart}" if args.multistart else ""
        args.out.write_text(f"# Planner latency\n\n`{command}`\n\n```\n" + "\n".join(report) + "\n```\n")
    if args.check:
        assert not failed, "; ".join(failed)


if __name__ == "__main__":
    main()
