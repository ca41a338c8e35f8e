"""Runs a formation's SSP package (`testbench export-ssp`) in fmpy or libcosim and prints each
robot's position error: the co-simulation counterpart of `testbench run` (docs/ssp.md).

    .venv/bin/python scripts/run_ssp.py run/example2.ssp [--importer fmpy|libcosim|master-loop]
                                        [--csv OUT.csv]

The stop time and the step come from the package's DefaultExperiment (fmpy's simulate_ssp reads
neither, so they are passed to it). fmpy's simulate_ssp also ignores the SSD's ParameterBindings
(FMPy issue #234): they are handed to it as its parameter_set. `master-loop` drives the same FMUs
in fmpy with the testbench's exchange (measure at t, hold over [t, t + h]), which reproduces
`testbench run` bit for bit; the other two delay the measurement by one step (Jacobi)."""

import argparse
import pathlib
import sys
import tempfile
import zipfile

import numpy as np
from lxml import etree

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests" / "ssp"))

import cosim  # noqa: E402

NS = {"ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription",
      "osp": "http://opensimulationplatform.com/SSP/OSPAnnotations"}


def experiment(root):
    """(stop, h) of the package's DefaultExperiment and its OSP step annotation."""
    de = root.find("ssd:DefaultExperiment", NS)
    step = root.find(".//osp:FixedStepAlgorithm", NS)
    if de is None or step is None:
        raise SystemExit("the package has no DefaultExperiment with an OSP FixedStepAlgorithm step")
    return float(de.get("stopTime")) - float(de.get("startTime", "0")), float(step.get("baseStepSize"))


def robots_of(root):
    """The robots R of the world's `R.a` input connectors, in package order."""
    world = root.find(".//ssd:Component[@name='world']", NS)
    return [c.get("name")[:-2] for c in world.iter("{%s}Connector" % NS["ssd"])
            if c.get("kind") == "input" and c.get("name").endswith(".a")]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("ssp", type=pathlib.Path)
    ap.add_argument("--importer", choices=["fmpy", "libcosim", "master-loop"], default="fmpy")
    ap.add_argument("--csv", type=pathlib.Path, help="write every robot's x, y, e_px, e_py per step")
    a = ap.parse_args()
    folder = pathlib.Path(tempfile.mkdtemp(prefix="run-ssp-"))
    with zipfile.ZipFile(a.ssp) as z:
        z.extractall(folder)
    root = etree.parse(str(folder / "SystemStructure.ssd")).getroot()
    duration, h = experiment(root)
    n = int(round(duration / h))
    robots = robots_of(root)
    names = [f"{r}.{v}" for r in robots for v in ("x", "y", "e_px", "e_py")]
    if a.importer == "fmpy":
        res = cosim.run_fmpy_ssp(a.ssp, h, n)
        cols = {m: res[f"world.{m}"] for m in names}
    elif a.importer == "libcosim":
        res = cosim.run_libcosim(folder, h, n, {"world": names})
        cols = {m: res[f"world.{m}"] for m in names}
    else:
        bound = cosim.validate(folder)
        ctrl = str(folder / "resources" / "FormationFollower.fmu")
        res = cosim.run_master_loop(str(folder / "resources" / "FormationWorld.fmu"),
                                    {r: (ctrl, bound[f"{r}_ctrl"]) for r in robots}, h, n,
                                    world_params=bound["world"], outputs=names)
        cols = {m: res[m] for m in names}
    print(f"{a.ssp.name} in {a.importer}: {n} steps of {h} s")
    print(f"{'robot':<12} {'final ||e_p|| [m]':>18} {'max ||e_p||, 2nd half [m]':>26}")
    for r in robots:
        e_p = np.hypot(cols[f"{r}.e_px"], cols[f"{r}.e_py"])
        print(f"{r:<12} {e_p[-1]:>18.3e} {e_p[n // 2:].max():>26.3e}")
    if a.csv:
        data = np.column_stack([res["time"]] + [cols[m] for m in names])
        np.savetxt(a.csv, data, delimiter=",", header=",".join(["t"] + names), comments="", fmt="%.17g")
        print(f"wrote {a.csv}")


if __name__ == "__main__":
    main()
