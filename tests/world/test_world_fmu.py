"""The world FMU of Example 2 in fmpy: it validates, and fmpy's master loop of the world plus one
FormationFollower per robot (docs/cosim-research.md section 4: measure at t, feedthrough, hold
over [t, t + h]) reproduces `testbench run`'s trajectory.csv bit for bit, so every follower's
bound holds in fmpy's run too."""

import csv
import json
import math
import pathlib
import subprocess

from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave
from fmpy.validation import validate_fmu

ROOT = pathlib.Path(__file__).resolve().parents[2]
IN = ["rel_x", "rel_y", "rel_vx", "rel_vy", "theta", "v"]
PARAMS = ["d_x0", "d_xf", "d_y0", "d_yf", "lambda_d", "v_min", "u_max", "a_max", "omega_max"]


def test_world_fmu_validates(artifacts):
    _, _, world = artifacts
    md = read_model_description(world, validate=True)
    assert md.coSimulation.modelIdentifier == "FormationWorld"
    assert validate_fmu(world) == []
    names = {v.name for v in md.modelVariables}
    for r in ("leader", "follower1", "follower2"):
        assert {f"{r}.a", f"{r}.omega", f"{r}.rel_x", f"{r}.e_vy", f"{r}.x"} <= names
    assert {"seed", "plant", "collisions", "min_distance"} <= names


class Slave:
    def __init__(self, path, name, unzipdir=None):
        md = read_model_description(path)
        self.vr = {v.name: v.valueReference for v in md.modelVariables}
        self.fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzipdir or extract(path),
                             modelIdentifier=md.coSimulation.modelIdentifier, instanceName=name)
        self.fmu.instantiate()

    def init(self, real=None, integer=None):
        self.fmu.setupExperiment(startTime=0.0)
        if real:
            self.fmu.setReal([self.vr[k] for k in real], [float(x) for x in real.values()])
        if integer:
            self.fmu.setInteger([self.vr[k] for k in integer], list(integer.values()))
        self.fmu.enterInitializationMode()
        self.fmu.exitInitializationMode()

    def close(self):
        self.fmu.terminate()
        self.fmu.freeInstance()


def controller_params(p):
    """The FMU parameters of a robot as summary.json reports them (robots[].params)."""
    out = {f"K[{i + 1},{j + 1}]": p["K"][i][j] for i in range(2) for j in range(4)}
    out.update({k: p[k] for k in PARAMS})
    return out


def test_fmpy_master_loop_equals_testbench_run(artifacts, tmp_path):
    testbench, fmu, world_fmu = artifacts
    out = tmp_path / "run"
    subprocess.run([testbench, "run", str(ROOT / "models" / "example2.toml"), "--out", str(out),
                    "--no-plots", "--fmu", fmu, "--plant", "rapier"],
                   check=True, capture_output=True, text=True)
    summary = json.loads((out / "summary.json").read_text())
    robots = [r["name"] for r in summary["robots"]]
    h, steps = summary["control_period"], summary["steps"]

    world = Slave(world_fmu, "world")
    world.init(integer={"plant": 1})
    unz = extract(fmu)
    ctrls = {r["name"]: Slave(fmu, f"ctrl_{r['name']}", unz) for r in summary["robots"]}
    for r in summary["robots"]:
        ctrls[r["name"]].init(real=controller_params(r["params"]))
    out_vr = [world.vr[f"{r}.{v}"] for r in robots for v in IN]
    state_vr = [world.vr[f"{r}.{v}"] for r in robots for v in ("x", "y", "theta", "v")]
    cmd_vr = [world.vr[f"{r}.{v}"] for r in robots for v in ("a", "omega")]
    err_vr = {r: [world.vr[f"{r}.e_px"], world.vr[f"{r}.e_py"]] for r in robots}
    got, errors = [], {r: [] for r in robots}
    for k in range(steps):
        t = k * h
        y = world.fmu.getReal(out_vr)
        got.append(world.fmu.getReal(state_vr))
        for r in robots:
            errors[r].append(world.fmu.getReal(err_vr[r]))
        cmds = []
        for i, r in enumerate(robots):
            c = ctrls[r]
            c.fmu.setReal([c.vr[v] for v in IN], y[6 * i:6 * i + 6])
            cmds += c.fmu.getReal([c.vr["a"], c.vr["omega"]])
        world.fmu.setReal(cmd_vr, cmds)
        world.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=h)
        for c in ctrls.values():
            c.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=h)
    for s in [world, *ctrls.values()]:
        s.close()

    # trajectory.csv: one row per step and robot in scenario order, shortest round-trip
    # decimals, so float(text) is the testbench's double exactly: compare with ==.
    with open(out / "trajectory.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == steps * len(robots)
    differ = []
    for k in range(steps):
        for i, r in enumerate(robots):
            row = rows[k * len(robots) + i]
            assert row["robot"] == r
            want = [float(row[c]) for c in ("x", "y", "theta", "v")]
            if want != got[k][4 * i:4 * i + 4]:
                differ.append((k, r, want, got[k][4 * i:4 * i + 4]))
    assert not differ, f"{len(differ)} robot-steps differ from testbench run, first {differ[0]}"

    # The bound in fmpy's own run: every certified follower's true ||e_p|| (the world's
    # outputs) stays below its certified r over the steady part (t >= steady_from), and so
    # does the testbench's steady figure.
    steady_from = 30.0  # models/example2.toml's steady_from
    for f in summary["followers"]:
        assert f["bound"] is not None and f["e_p_ss"] is not None, f["name"]
        e_p = [math.hypot(*e) for k, e in enumerate(errors[f["name"]]) if k * h >= steady_from]
        assert e_p and max(e_p) < f["bound"], (f["name"], max(e_p), f["bound"])
        assert f["e_p_ss"] < f["bound"], (f["name"], f["e_p_ss"], f["bound"])
