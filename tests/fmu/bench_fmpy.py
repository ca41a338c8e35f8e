"""Per-step cost of an fmpy co-simulation loop on the FMU (setReal of the 6 inputs, doStep,
getReal of the 2 commands), beside fmpy's floor on the same machine: the same Python loop with the
FMU calls left out. Usage: bench_fmpy.py PATH/FormationFollower.fmu [steps] [repeats]"""

import statistics
import sys
import time

sys.path.insert(0, __import__("os").path.dirname(__file__))
from fmu_support import INPUTS, FmpySlave  # noqa: E402


def loop_with_fmu(s, n):
    fmu, vr_in, vr_out = s.fmu, [s.vr[k] for k in INPUTS], [s.vr["a"], s.vr["omega"]]
    values = [1.2, 0.35, 0.01, -0.02, 0.8, 0.05]
    t, h = s.t, 0.01
    t0 = time.perf_counter()
    for _ in range(n):
        fmu.setReal(vr_in, values)
        fmu.doStep(currentCommunicationPoint=t, communicationStepSize=h)
        t += h
        a, omega = fmu.getReal(vr_out)
    s.t = t
    return (time.perf_counter() - t0) / n


def loop_empty_calls(s, n):
    """Three fmpy calls per step that do no work in the FMU (nvr = 0): fmpy's per-call cost."""
    fmu = s.fmu
    t0 = time.perf_counter()
    for _ in range(n):
        fmu.setReal([], [])
        fmu.getReal([])
        fmu.getReal([])
    return (time.perf_counter() - t0) / n


def loop_floor(n):
    vr_in, vr_out = list(range(17, 23)), [23, 24]
    values = [1.2, 0.35, 0.01, -0.02, 0.8, 0.05]
    t, h = 0.0, 0.01
    t0 = time.perf_counter()
    for _ in range(n):
        _ = (vr_in, values)
        t += h
        a, omega = values[:2]
    _ = vr_out
    return (time.perf_counter() - t0) / n


def main():
    path = sys.argv[1]
    n = int(sys.argv[2]) if len(sys.argv) > 2 else 20000
    repeats = int(sys.argv[3]) if len(sys.argv) > 3 else 15
    s = FmpySlave(path)
    s.start({})
    loop_with_fmu(s, 1000)  # warm up
    with_fmu = [loop_with_fmu(s, n) for _ in range(repeats)]
    empty = [loop_empty_calls(s, n) for _ in range(repeats)]
    floor = [loop_floor(n) for _ in range(repeats)]
    s.close()
    med_fmu, med_floor = statistics.median(with_fmu), statistics.median(floor)
    med_empty = statistics.median(empty)
    print(f"fmpy {__import__('fmpy').__version__}, {n} steps x {repeats} repeats, medians:")
    print("| loop | per step |")
    print("|---|---|")
    print(f"| fmpy: setReal(6), doStep, getReal(2) | {med_fmu * 1e6:.2f} us |")
    print(f"| the same Python loop without FMU calls (floor) | {med_floor * 1e6:.3f} us |")
    print(f"| fmpy: 3 calls that do no work in the FMU (nvr = 0) | {med_empty * 1e6:.2f} us |")
    print(f"| FMU calls through fmpy (first minus floor) | {(med_fmu - med_floor) * 1e6:.2f} us |")


if __name__ == "__main__":
    main()
