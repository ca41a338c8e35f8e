"""Real-time factor of a scenario (default Example 2: 60 s at h = 0.01, rapier) in each importer,
beside `testbench run` in the same command: the cost of each master's data exchange (issue 11).

    .venv/bin/python tests/ssp/bench_cosim.py [models/example2.toml] [--repeat 3]

Prints one row per importer: the median wall time of the run loop over the repeats (set-up and
loading excluded where the importer separates them), and simulated seconds per wall second.
`make bench-cosim` runs it. The machine is shared: compare rows of one run, not across runs."""

import argparse
import json
import pathlib
import statistics
import subprocess
import sys
import tempfile
import time

HERE = pathlib.Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
sys.path.insert(0, str(HERE.parent / "fmu"))

import cosim  # noqa: E402
from ssp_support import ROOT, TESTBENCH, WORLD_LIB  # noqa: E402

FMU = ROOT / "target" / "fmu" / "FormationFollower.fmu"


def timed(f):
    t = time.perf_counter()
    f()
    return time.perf_counter() - t


def libcosim_one_call(folder, h, n):
    """libcosim stepping n steps in one call (no observer): the master's own cost."""
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level

    log_output_level(CosimLogLevel.ERROR)
    ex = CosimExecution.from_ssp_file(str(folder), step_size=int(round(h * 1e9)))
    return timed(lambda: ex.step(n))


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("scenario", nargs="?", default=str(ROOT / "models" / "example2.toml"))
    ap.add_argument("--repeat", type=int, default=3)
    a = ap.parse_args()
    d = pathlib.Path(tempfile.mkdtemp(prefix="bench-cosim-"))
    subprocess.run([str(TESTBENCH), "export-ssp", a.scenario, "-o", str(d / "x.ssp"), "--fmu", str(FMU),
                    "--lib", str(WORLD_LIB), "--folder", str(d / "x"), "--container-json",
                    str(d / "c" / "x.json")], check=True, capture_output=True)
    subprocess.run([str(TESTBENCH), "run", a.scenario, "--out", str(d / "run"), "--no-plots", "--fmu",
                    str(FMU)], check=True, capture_output=True)
    s = json.loads((d / "run" / "summary.json").read_text())
    h, n = s["control_period"], s["steps"]
    simulated = h * n
    bound = cosim.validate(d / "x")
    robots = [r["name"] for r in s["robots"]]
    ctrls = {r: (str(d / "x" / "resources" / "FormationFollower.fmu"), bound[f"{r}_ctrl"]) for r in robots}
    world = str(d / "x" / "resources" / "FormationWorld.fmu")
    observe = {"world": [f"{r}.{v}" for r in robots for v in ("x", "y")]}
    container = cosim.build_container(d / "c" / "x.json", d / "cfmu")
    cols = [f"{r}_{v}" for r in robots for v in ("x", "y")]
    rows = {
        "testbench run (whole process, incl. certify and CSV)": lambda: subprocess.run(
            [str(TESTBENCH), "run", a.scenario, "--out", str(d / "run"), "--no-plots", "--fmu", str(FMU)],
            check=True, capture_output=True),
        "libcosim, ex.step(n) in one call": None,
        "libcosim, step(1) + observer read per step (cosim.run_libcosim)": lambda: cosim.run_libcosim(
            d / "x", h, n, observe, check_parameters=False),
        "fmpy master loop, Gauss-Seidel (cosim.run_master_loop)": lambda: cosim.run_master_loop(
            world, ctrls, h, n, world_params=bound["world"], outputs=observe["world"]),
        "fmpy simulate_ssp (cosim.run_fmpy_ssp)": lambda: cosim.run_fmpy_ssp(d / "x.ssp", h, n),
        "container FMU in fmpy simulate_fmu (cosim.run_container)": lambda: cosim.run_container(
            container, h, n, cols),
    }
    print(f"{pathlib.Path(a.scenario).name}: {len(robots)} robots, {n} steps of {h} s "
          f"({simulated:g} s simulated), median of {a.repeat}")
    print(f"| {'importer':<66} | {'wall [s]':>8} | {'x real time':>11} |")
    print(f"|{'-' * 68}|{'-' * 10}|{'-' * 13}|")
    for name, f in rows.items():
        walls = [libcosim_one_call(d / "x", h, n) if f is None else timed(f) for _ in range(a.repeat)]
        w = statistics.median(walls)
        print(f"| {name:<66} | {w:>8.3f} | {simulated / w:>11.1f} |", flush=True)


if __name__ == "__main__":
    main()
