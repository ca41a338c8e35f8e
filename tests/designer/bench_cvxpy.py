"""Timings of the Python reference (cvxpy + Clarabel) beside the `designer` process, on this machine.

Usage: .venv/bin/python tests/designer/bench_cvxpy.py [--fresh N] [--resolves N] [--points N]
                                                      [--runs N]

Theorem 2 on the paper's Example 2 (4 x 4; `models/example2.design.toml` if present, else the
paper's alpha 0.8, b 20, Omega (-1, -1, 5, -5), eps0 1e-3):
- first solve: build a fresh cvxpy problem and solve it (compile + solve), median over N problems
  (b a constant, as one would write a single solve; also with b a Parameter, which compiles slower
  or faster depending on cvxpy's DPP path);
- re-solve: the same problem with b as a cvxpy Parameter, a new b each time (median);
- b sweep: 200 values of b over (2.5, 40) on the parametrised problem, total time;
- designer: `target/release/designer design models/example2.design.toml` as a process, median.
All cvxpy solves here use Clarabel's default settings (what a plain `prob.solve()` costs; the
cross-check test solves tighter). One warm-up solve is not counted.
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import tempfile
import time
import warnings
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent.parent
sys.path.insert(0, str(HERE))

import reference as ref  # noqa: E402

EXAMPLE2 = ROOT / "models" / "example2.design.toml"
BIN = ROOT / "target" / "release" / "designer"


def example2_spec() -> tuple[ref.RefSpec, str]:
    if EXAMPLE2.exists():
        return ref.load_spec(EXAMPLE2), str(EXAMPLE2.relative_to(ROOT))
    A, B = ref.double_integrator()
    d = dict(method="theorem2", alpha=0.8, rho=0.04, eps0=1e-3, A=A.tolist(), B=B.tolist(),
             theorem2=dict(b=20.0, omega=[-1.0, -1.0, 5.0, -5.0]),
             noise=dict(pos_bound=8e-4, vel_bound=1e-3, convention="norm2"))
    return ref.spec_from_dict(d), "the paper's Example 2 (built in)"


def ms(seconds: float) -> float:
    return 1e3 * seconds


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--fresh", type=int, default=10, help="fresh problems for the first solve")
    ap.add_argument("--resolves", type=int, default=30, help="re-solves with b as a Parameter")
    ap.add_argument("--points", type=int, default=200, help="points of the b sweep")
    ap.add_argument("--runs", type=int, default=20, help="designer process runs")
    args = ap.parse_args()
    warnings.simplefilter("ignore")

    s, origin = example2_spec()
    ref.Theorem2Problem(s).solve(refine=False)  # warm-up (imports, caches)

    def fresh(b_parameter: bool):
        total, compile_t, solver_t = [], [], []
        for _ in range(args.fresh):
            t0 = time.perf_counter()
            P = ref.Theorem2Problem(s, b_parameter=b_parameter)
            P.prob.solve(solver=ref.SOLVER)
            total.append(time.perf_counter() - t0)
            compile_t.append(P.prob.compilation_time)
            solver_t.append(P.prob.solver_stats.solve_time)
            assert P.prob.status == "optimal", P.prob.status
        return P, total, compile_t, solver_t

    P, first, compile_t, solver_t = fresh(False)
    kp, kv = ref.per_axis_gain(P.S.value @ np.linalg.inv(P.R.value))
    _, first_dpp, _, _ = fresh(True)

    P = ref.Theorem2Problem(s)
    P.prob.solve(solver=ref.SOLVER)
    rng = np.random.default_rng(0)
    resolve = []
    for b in rng.uniform(10.0, 30.0, args.resolves):
        P.b.value = float(b)
        t0 = time.perf_counter()
        P.prob.solve(solver=ref.SOLVER)
        resolve.append(time.perf_counter() - t0)

    P = ref.Theorem2Problem(s)
    statuses = []
    t0 = time.perf_counter()
    for b in np.linspace(2.5, 40.0, args.points):
        P.b.value = float(b)
        try:
            P.prob.solve(solver=ref.SOLVER)
            statuses.append(P.prob.status)
        except Exception:  # a solver failure at one b is counted, not fatal
            statuses.append("error")
    sweep = time.perf_counter() - t0
    n_opt = statuses.count("optimal")

    rows = [
        ("cvxpy Theorem 2 first solve (build+compile+solve)", ms(statistics.median(first)),
         f"median of {args.fresh} fresh problems, b a constant"),
        ("  of which cvxpy compile", ms(statistics.median(compile_t)), "median"),
        ("  of which Clarabel solve", ms(statistics.median(solver_t)), "median"),
        ("cvxpy Theorem 2 first solve, b a Parameter (DPP)", ms(statistics.median(first_dpp)),
         f"median of {args.fresh} fresh problems"),
        ("cvxpy Theorem 2 re-solve, b a Parameter", ms(statistics.median(resolve)),
         f"median of {args.resolves}"),
        (f"cvxpy b sweep, {args.points} points over (2.5, 40)", ms(sweep),
         f"total; {n_opt}/{args.points} 'optimal'"),
    ]
    if BIN.exists() and EXAMPLE2.exists():
        proc_t, solve_ms = [], []
        with tempfile.TemporaryDirectory() as tmp:
            out = Path(tmp) / "example2.json"
            cmd = [str(BIN), "design", str(EXAMPLE2), "-o", str(out)]
            subprocess.run(cmd, check=True, capture_output=True, cwd=ROOT)  # warm-up (page cache)
            for _ in range(args.runs):
                t0 = time.perf_counter()
                subprocess.run(cmd, check=True, capture_output=True, cwd=ROOT)
                proc_t.append(time.perf_counter() - t0)
                solve_ms.append(float(json.loads(out.read_text())["solver"]["milliseconds"]))
        rows.append(("designer process, Example 2 end to end", ms(statistics.median(proc_t)),
                     f"median of {args.runs} runs"))
        rows.append(("  designer's reported solver time", statistics.median(solve_ms), "median"))
    else:
        rows.append(("designer process, Example 2 end to end", float("nan"),
                     f"skipped: {BIN.relative_to(ROOT)} or {EXAMPLE2.relative_to(ROOT)} missing"))

    print(f"Python reference timings (cvxpy {__import__('cvxpy').__version__}, clarabel "
          f"{__import__('clarabel').__version__}), spec: {origin}")
    print(f"  Theorem 2 at b = {s.b:g}: K per axis = ({kp:.4f}, {kv:.4f})")
    w = max(len(r[0]) for r in rows)
    print(f"{'what'.ljust(w)}  {'ms':>9}  note")
    print(f"{'-' * w}  {'-' * 9}  {'-' * 30}")
    for name, value, note in rows:
        print(f"{name.ljust(w)}  {value:9.3f}  {note}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
