"""A second importer of the same FMU: the testbench's unicycle loop written again in Python and
driven by fmpy, to be compared sample by sample with the Rust run through the `fmi` crate.

What is shared with the Rust run, and how:
- the FMU file (target/fmu/FormationFollower.fmu);
- the scenario: its reference and timing from the TOML; each robot's initial state and the
  FMU parameters it was given from the run's summary.json (`robots[].init`, `robots[].params`),
  so the scenario's defaults and derivations (u_max from rho, a_max from the wheels) have one
  home, the Rust scenario loader;
- the noise: the Rust run writes the samples it used (`--noise-out`), this loop reads them.

What is written again here, from the paper and docs/fmu.md (not from the Rust source):
- model (1) integrated with the classical RK4 at the physics step, commands held per control
  period;
- the loop: inputs measured at t = k h (follower minus leader, or minus the reference),
  set inputs, read outputs, integrate over [t, t + h], then doStep(t_c, h) with the FMU's own
  clock t_c = sum of completed h.
"""

import csv
import math
import os
import pathlib
import tomllib

from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

ROOT = pathlib.Path(__file__).resolve().parents[2]
FMU = pathlib.Path(os.environ.get("FORMATION_FMU", ROOT / "target" / "fmu" / "FormationFollower.fmu"))
TESTBENCH = pathlib.Path(os.environ.get("TESTBENCH", ROOT / "target" / "release" / "testbench"))

INPUTS = ["rel_x", "rel_y", "rel_vx", "rel_vy", "theta", "v"]
OUTPUTS = ["a", "omega", "e_px", "e_py", "e_vx", "e_vy", "u1", "u2"]
PARAMS = ["d_x0", "d_xf", "d_y0", "d_yf", "lambda_d", "v_min", "u_max", "a_max", "omega_max"]


def require():
    for p, how in ((TESTBENCH, "cargo build --release -p testbench"), (FMU, "make fmu")):
        if not p.is_file():
            raise FileNotFoundError(f"{p} is missing: run `{how}` first")
    return str(TESTBENCH), str(FMU)


def reference(ref, t):
    """Position and velocity of the scenario's reference at t (circle or ramp)."""
    if ref["kind"] == "circle":
        (cx, cy), r, w = ref["center"], ref["radius"], ref["rate"]
        ang = w * t + ref.get("phase", 0.0)
        s, c = math.sin(ang), math.cos(ang)
        return (cx + r * c, cy + r * s), (-r * w * s, r * w * c)
    if ref["kind"] == "ramp":
        (x0, y0), (vx, vy) = ref["start"], ref["velocity"]
        return (x0 + vx * t, y0 + vy * t), (vx, vy)
    raise ValueError(f"reference kind {ref['kind']!r} is not replicated here")


def f(s, a, omega):
    """Model (1): x' = v cos theta, y' = v sin theta, theta' = omega, v' = a."""
    return [s[3] * math.cos(s[2]), s[3] * math.sin(s[2]), omega, a]


def rk4(s, a, omega, dt):
    k1 = f(s, a, omega)
    k2 = f([s[i] + 0.5 * dt * k1[i] for i in range(4)], a, omega)
    k3 = f([s[i] + 0.5 * dt * k2[i] for i in range(4)], a, omega)
    k4 = f([s[i] + dt * k3[i] for i in range(4)], a, omega)
    return [s[i] + dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]) for i in range(4)]


def read_noise(path, robots, steps):
    noise = [[(0.0, 0.0, 0.0, 0.0)] * robots for _ in range(steps)]
    with open(path) as fh:
        for row in csv.DictReader(fh):
            noise[int(row["step"])][int(row["robot"])] = tuple(
                float(row[k]) for k in ("d_px", "d_py", "d_vx", "d_vy"))
    return noise


def start_fmu(fmu, md, unzipdir, name, params):
    vr = {v.name: v.valueReference for v in md.modelVariables}
    s = FMU2Slave(guid=md.guid, unzipDirectory=unzipdir,
                  modelIdentifier=md.coSimulation.modelIdentifier, instanceName=name)
    s.instantiate()
    s.setupExperiment(startTime=0.0)
    names = [f"K[{i + 1},{j + 1}]" for i in range(2) for j in range(4)] + PARAMS
    values = [params["K"][i][j] for i in range(2) for j in range(4)] + [params[p] for p in PARAMS]
    s.setReal([vr[n] for n in names], values)
    s.enterInitializationMode()
    s.exitInitializationMode()
    return s, [vr[n] for n in INPUTS], [vr[n] for n in OUTPUTS]


def run_python(scenario_toml, summary, noise_csv, fmu):
    """The unicycle run of the scenario, driven by fmpy. Returns rows per robot name, each a
    dict with the trajectory.csv columns this loop produces."""
    sc = tomllib.loads(pathlib.Path(scenario_toml).read_text())
    h = sc.get("control_period", 0.01)
    dt = sc.get("physics_step", 0.001)
    steps = round(sc["duration"] / h)
    sub = round(h / dt)
    robots = summary["robots"]
    names = [r["name"] for r in robots]
    leader = [names.index(r["leader"]) if r["leader"] is not None else None for r in robots]
    md = read_model_description(fmu)
    unzipdir = extract(fmu)
    slaves = [start_fmu(fmu, md, unzipdir, r["name"], r["params"]) for r in robots]
    noise = read_noise(noise_csv, len(robots), steps)
    x = [[r["init"][k] for k in ("x", "y", "theta", "v")] for r in robots]
    last_omega = [0.0] * len(robots)
    rows = {n: [] for n in names}
    t_fmu = 0.0
    try:
        for k in range(steps):
            t = k * h
            p_ref, v_ref = reference(sc["reference"], t)
            state = [(s[0], s[1], s[2], s[3], s[3] * math.cos(s[2]), s[3] * math.sin(s[2]))
                     for s in x]
            cmds = []
            for i, r in enumerate(robots):
                xs, ys, th, v, vx, vy = state[i]
                if leader[i] is None:
                    p, pv = p_ref, v_ref
                    d = (0.0, 0.0)
                else:
                    j = leader[i]
                    p, pv = (state[j][0], state[j][1]), (state[j][4], state[j][5])
                    par = r["params"]
                    decay = math.exp(-par["lambda_d"] * t)
                    d = (par["d_xf"] + (par["d_x0"] - par["d_xf"]) * decay,
                         par["d_yf"] + (par["d_y0"] - par["d_yf"]) * decay)
                rel = (xs - p[0], ys - p[1])
                rel_v = (vx - pv[0], vy - pv[1])
                dn = noise[k][i]
                inputs = [rel[0] + dn[0], rel[1] + dn[1], rel_v[0] + dn[2], rel_v[1] + dn[3], th, v]
                slave, in_vr, out_vr = slaves[i]
                slave.setReal(in_vr, inputs)
                out = slave.getReal(out_vr)
                cmds.append((out[0], out[1]))
                rows[r["name"]].append(dict(
                    t=t, x=xs, y=ys, theta=th, v=v, vx=vx, vy=vy, omega=last_omega[i],
                    e_px=rel[0] - d[0], e_py=rel[1] - d[1], e_vx=rel_v[0], e_vy=rel_v[1],
                    m_e_px=out[2], m_e_py=out[3], m_e_vx=out[4], m_e_vy=out[5],
                    a=out[0], omega_cmd=out[1], u1=out[6], u2=out[7]))
            for i, (a, om) in enumerate(cmds):
                for _ in range(sub):
                    x[i] = rk4(x[i], a, om, dt)
                last_omega[i] = om
            for slave, _, _ in slaves:
                slave.doStep(currentCommunicationPoint=t_fmu, communicationStepSize=h)
            t_fmu += h
    finally:
        for slave, _, _ in slaves:
            slave.terminate()
            slave.freeInstance()
    return rows
