"""Shared by the FMU tests: where the packed FMU is, an independent NumPy implementation of the
control law, the open-loop input sequence, and an fmpy driver.

The NumPy law is written from the paper and docs/fmu.md, not from the Rust source:
  d(t) = d_f + (d_0 - d_f) exp(-lambda_d t)                                (Assumption 1)
  e    = [rel_x - d_x(t), rel_y - d_y(t), rel_vx, rel_vy]                  (2)-(4)
  u    = K e, scaled so that ||u||_2 <= u_max                              (9)
  a    = cos(theta) u1 + sin(theta) u2                                     inversion of (6)
  omega = (-sin(theta) u1 + cos(theta) u2) / v_eff,
  v_eff = sign(v) max(|v|, v_min), sign(0) = +1                            Remark 2
  then |a| <= a_max, |omega| <= omega_max.
"""

import math
import os
import pathlib

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[2]
FMU = pathlib.Path(os.environ.get("FORMATION_FMU", ROOT / "target" / "fmu" / "FormationFollower.fmu"))

INPUTS = ["rel_x", "rel_y", "rel_vx", "rel_vy", "theta", "v"]
OUTPUTS = ["a", "omega", "e_px", "e_py", "e_vx", "e_vy", "u1", "u2"]  # the Real outputs
INTEGER_OUTPUTS = ["limited"]

# The bits of the Integer output `limited` (docs/fmu.md): which limit was active.
LIMIT_BITS = dict(u_bounded=1, a_saturated=2, omega_saturated=4, v_guard=8)
K_NAMES = [f"K[{i},{j}]" for i in (1, 2) for j in (1, 2, 3, 4)]

K1 = np.array([[-19.7203, 0.0, -47.1743, 0.0], [0.0, -19.7203, 0.0, -47.1743]])

DEFAULTS = dict(d_x0=0.4, d_xf=1.4, d_y0=0.5, d_yf=0.4, lambda_d=1.0, v_min=0.01,
                u_max=1e6, a_max=1e6, omega_max=1e6)


def require_fmu():
    if not FMU.is_file():
        raise FileNotFoundError(f"{FMU} is missing: run `make fmu` first")
    return str(FMU)


def params_dict(K, **over):
    p = dict(DEFAULTS)
    p.update(over)
    p.update({n: float(k) for n, k in zip(K_NAMES, np.asarray(K).ravel())})
    return p


def law(p, t, x):
    """Returns (outputs in OUTPUTS order, dict of which limits engaged)."""
    K = np.array([[p[f"K[{i},{j}]"] for j in (1, 2, 3, 4)] for i in (1, 2)])
    decay = np.exp(-p["lambda_d"] * t)
    d = np.array([p["d_xf"] + (p["d_x0"] - p["d_xf"]) * decay,
                  p["d_yf"] + (p["d_y0"] - p["d_yf"]) * decay])
    rel = np.array([x["rel_x"], x["rel_y"], x["rel_vx"], x["rel_vy"]])
    e = rel - np.concatenate([d, [0.0, 0.0]])
    u = K @ e
    norm = float(np.linalg.norm(u))
    bounded = norm > p["u_max"]
    if bounded:
        u = u * (p["u_max"] / norm)
    th, v = x["theta"], x["v"]
    sign = -1.0 if v < 0 else 1.0
    guard = abs(v) < p["v_min"]
    v_eff = sign * max(abs(v), p["v_min"])
    a_raw = np.cos(th) * u[0] + np.sin(th) * u[1]
    w_raw = (-np.sin(th) * u[0] + np.cos(th) * u[1]) / v_eff
    a = float(np.clip(a_raw, -p["a_max"], p["a_max"]))
    w = float(np.clip(w_raw, -p["omega_max"], p["omega_max"]))
    active = dict(v_guard=guard, u_bounded=bounded, a_saturated=a != a_raw,
                  omega_saturated=w != w_raw)
    return np.array([a, w, *e, *u]), active


def limited_bits(active):
    """The `limited` bit set of an `active` dict returned by `law`."""
    return sum(bit for name, bit in LIMIT_BITS.items() if active[name])


def limited_params():
    """Gains with cross terms and limits that the open-loop sequence engages."""
    K = np.array([[-19.7203, 0.3, -47.1743, -0.2], [0.1, -19.7203, 0.4, -47.1743]])
    return params_dict(K, u_max=5.0, a_max=2.0, omega_max=40.0, lambda_d=0.7, d_x0=0.3)


def input_sequence(n):
    """Deterministic inputs: plain points, v = 0, |v| < v_min with either sign, large errors."""
    xs = []
    for i in range(n):
        s = float(i)
        v = [0.0, -0.004, 0.25 + 0.01 * s, -0.6, 0.006, 0.08 * np.sin(0.3 * s)][i % 6]
        xs.append(dict(
            rel_x=1.0 + 0.3 * np.sin(0.7 * s) * (12.0 if i % 5 == 0 else 1.0),
            rel_y=0.45 + 0.2 * np.cos(1.3 * s),
            rel_vx=0.05 * np.sin(0.9 * s),
            rel_vy=-0.04 * np.cos(0.4 * s),
            theta=-3.0 + 0.41 * s,
            v=v,
        ))
    return xs


def close(got, want):
    """|got - want| <= 1e-12 max(1, |want|), elementwise."""
    got, want = np.asarray(got, float), np.asarray(want, float)
    return np.abs(got - want) <= 1e-12 * np.maximum(1.0, np.abs(want))


class FmpySlave:
    """A thin fmpy FMU2Slave wrapper driven by variable names."""

    def __init__(self, path, name="follower", logger=None, logging_on=False, unzip=None):
        from fmpy import extract, read_model_description
        from fmpy.fmi2 import FMU2Slave

        self.md = read_model_description(path)
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        self.dir = unzip or extract(path)
        kwargs = dict(guid=self.md.guid, unzipDirectory=self.dir,
                      modelIdentifier=self.md.coSimulation.modelIdentifier, instanceName=name)
        if logger is not None:
            kwargs["fmiCallLogger"] = None
        self.fmu = FMU2Slave(**kwargs)
        self.fmu.instantiate(loggingOn=logging_on, callbacks=logger)
        self.t = None

    def start(self, params, t0=0.0, stop=None):
        self.set(params)
        self.fmu.setupExperiment(startTime=t0, stopTime=stop)
        self.fmu.enterInitializationMode()
        self.fmu.exitInitializationMode()
        self.t = t0

    def set(self, values):
        names = list(values)
        self.fmu.setReal([self.vr[n] for n in names], [float(values[n]) for n in names])

    def get(self, names):
        return np.array(self.fmu.getReal([self.vr[n] for n in names]))

    def get_int(self, names):
        return list(self.fmu.getInteger([self.vr[n] for n in names]))

    def step(self, h):
        self.fmu.doStep(currentCommunicationPoint=self.t, communicationStepSize=h)
        self.t += h

    def close(self):
        self.fmu.terminate()
        self.fmu.freeInstance()


def unicycle(s, a, omega):
    """Model (1): the rate of (x, y, theta, v) under the held command (a, omega)."""
    x, y, th, v = s
    return np.array([v * math.cos(th), v * math.sin(th), omega, a])


def rk4(s, a, omega, h):
    """One RK4 step of model (1) over h with (a, omega) held: the tests' plant."""
    k1 = unicycle(s, a, omega)
    k2 = unicycle(s + 0.5 * h * k1, a, omega)
    k3 = unicycle(s + 0.5 * h * k2, a, omega)
    k4 = unicycle(s + h * k3, a, omega)
    return s + (h / 6.0) * (k1 + 2 * k2 + 2 * k3 + k4)


def assert_fmutool_clean(fmu_path):
    """fmu-manipulation-toolbox's `fmutool -check` finds the FMU compliant, with no error or warning."""
    import subprocess
    import sys

    fmutool = pathlib.Path(sys.executable).with_name("fmutool")
    run = subprocess.run([str(fmutool), "-input", str(fmu_path), "-check"],
                         capture_output=True, text=True, timeout=120)
    out = run.stdout + run.stderr
    assert run.returncode == 0, out
    assert "This FMU seems to be compliant with FMI-2.0." in out, out
    assert "No semantic error against the FMI-2 standard." in out, out
    assert "ERROR" not in out and "WARNING" not in out, out

