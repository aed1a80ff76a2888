"""Time `solve` on the paper's Table I (median of 5 warm runs, one process).

    python benchmarks/bench_solve.py [--repeat 5]

Prints one line per (problem, method, objective): median seconds, solutions,
families, and for the NLP the IPOPT success rate and median ms per call.
Speed targets live here, not in the timed tests.
"""

from __future__ import annotations

import argparse
import platform
import statistics
import time
from pathlib import Path

from octgrasp_nlp import load_problem, solve

ROOT = Path(__file__).resolve().parents[1]
CASES = [
    ("table1-row1", "nlp", "feasible"), ("table1-row1", "exact", "feasible"),
    ("table1-row1", "nlp", "max-wrap"), ("table1-row1", "nlp", "min-s1"),
    ("table1-row2", "nlp", "feasible"), ("table1-row2", "exact", "feasible"),
    ("table1-row3", "nlp", "feasible"),
]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args()
    print(f"# {platform.node()} {platform.processor() or platform.machine()}, python {platform.python_version()}")
    print(f"{'problem':<12} {'method':<6} {'objective':<9} {'median_s':>9} {'sols':>5} {'fams':>5} "
          f"{'seeded_ok':>10} {'seeded_ms':>9} {'random_ok':>10} {'random_ms':>9}")
    for name, method, objective in CASES:
        problem = load_problem(ROOT / "problems" / f"{name}.toml")
        solve(problem, method=method, objective=objective)  # warm-up: imports, CasADi code generation
        times, result = [], None
        for _ in range(args.repeat):
            started = time.perf_counter()
            result = solve(problem, method=method, objective=objective)
            times.append(time.perf_counter() - started)
        st = result.stats
        cells = []
        for kind in ("seeded", "random"):
            calls = st.get(f"{kind}_calls")
            ok = f"{st[f'{kind}_successes']}/{calls}" if calls else ""
            ms = st.get(f"{kind}_median_ms")
            cells += [f"{ok:>10}", f"{'' if ms is None else f'{ms:.2f}':>9}"]
        print(f"{name:<12} {method:<6} {objective:<9} {statistics.median(times):>9.3f} {len(result.solutions):>5d} "
              f"{result.families:>5d} " + " ".join(cells))


if __name__ == "__main__":
    main()
