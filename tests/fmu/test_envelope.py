"""The FMU watches its certificate's envelope (docs/fmu.md, "The envelope"), driven by fmpy.

An FMU exported by `designer export-fmu --spec models/example2_body.design.toml` (Example 2 on a
body: h = 10 ms, speeds 0.6-1.0 m/s, tau_max 0.6 N m) carries the spec's limits and period as
start values. In a closed loop (leader and follower unicycles of model (1), RK4, the commands
held over each step, as tests/fmu/test_closed_loop.py) with a leader at constant speed, the run
at the certified step keeps `in_envelope` true and `envelope_flags` 0 after the transient; at
twice the step, with the leader below speed_min, and with a leader that turns at 20 rho for
0.3 s, exactly one bit is set (step 1, speed 2, error 32) and logged once in logEnvelope."""

import ctypes as C
import json
import math
import subprocess

import numpy as np
import pytest
from fmpy import read_model_description

from fmu_support import ROOT, FmpySlave, rk4

DESIGNER = ROOT / "target" / "release" / "designer"
SPEC = ROOT / "models" / "example2_body.design.toml"
H = 0.01
T_END = 20.0
STEP, SPEED, ERROR = 1, 2, 32


@pytest.fixture(scope="module")
def exported(fmu_path, tmp_path_factory):
    if not DESIGNER.is_file():
        pytest.fail(f"{DESIGNER} is missing: run `cargo build --release -p designer`")
    d = tmp_path_factory.mktemp("envelope")
    gains = d / "gains.json"
    subprocess.run([str(DESIGNER), "design", str(SPEC), "-o", str(gains)], check=True)
    out = d / "certified.fmu"
    subprocess.run([str(DESIGNER), "export-fmu", str(gains), "--spec", str(SPEC), "-o", str(out),
                    "--base", fmu_path], check=True)
    return str(out), json.loads(gains.read_text())


LOGGER6 = C.CFUNCTYPE(None, C.c_void_p, C.c_char_p, C.c_int, C.c_char_p, C.c_char_p, C.c_char_p)


class Log:
    """fmpy callbacks whose logger takes the message of the FMU's `"%s"` format (the FMU calls
    `logger(env, name, status, category, "%s", message)`; fmpy's type stops at the format)."""

    def __init__(self):
        from fmpy.fmi2 import defaultCallbacks, fmi2CallbackFunctions, fmi2CallbackLoggerTYPE
        self.messages = []

        def log(env, name, status, category, fmt, msg):
            self.messages.append((category.decode(), msg.decode()))

        self._log = LOGGER6(log)
        self.callbacks = fmi2CallbackFunctions()
        self.callbacks.logger = C.cast(self._log, fmi2CallbackLoggerTYPE)
        self.callbacks.allocateMemory = defaultCallbacks.allocateMemory
        self.callbacks.freeMemory = defaultCallbacks.freeMemory

    def envelope(self):
        return [m for c, m in self.messages if c == "logEnvelope"]


def test_the_exported_fmu_has_the_specs_limits_and_period(exported):
    path, designed = exported
    md = read_model_description(path)
    start = {v.name: v.start for v in md.modelVariables}
    # a_max = 2 tau_max / (m r_w) = 2 * 0.6 / (1 kg * 0.03 m) (the default body's mass, wheel).
    assert float(start["a_max"]) == pytest.approx(40.0, rel=1e-12)
    assert float(start["h"]) == 0.01
    assert float(start["speed_min"]) == 0.6 and float(start["speed_max"]) == 1.0
    assert float(start["e_p_bound"]) == designed["sampled"]["e_p_sampled"]
    assert float(start["noise_p"]) == pytest.approx(8e-4 * math.sqrt(2.0), rel=1e-12)
    assert md.defaultExperiment.stepSize == "0.01" or float(md.defaultExperiment.stepSize) == 0.01
    assert float(start["K[1,1]"]) == designed["K"][0][0]


def run(path, h=H, leader_v=0.8, turn=None):
    """The closed loop for T_END s at step h; `turn` = (t0, duration, omega) of the leader.
    Returns (t, in_envelope, envelope_flags) per step and the logEnvelope messages."""
    log = Log()
    s = FmpySlave(path, logger=log.callbacks, logging_on=True)
    # A constant offset d = d_f (the spec names none: the FMU's default d_f = (1.4, 0.4)).
    s.start(dict(d_x0=1.4, d_y0=0.4), t0=0.0, stop=T_END + 1.0)
    d = np.array([1.4, 0.4])
    leader = np.array([0.0, 0.0, 0.0, leader_v])
    # 5 cm off the offset: a transient before the error enters its set.
    follower = np.array([1.45, 0.4, 0.0, leader_v])
    vin, vflags = s.vr["in_envelope"], s.vr["envelope_flags"]
    rows = []
    t = 0.0
    for _ in range(int(round(T_END / h))):
        vel = lambda q: q[3] * np.array([math.cos(q[2]), math.sin(q[2])])
        rel = follower[:2] - leader[:2]
        rel_v = vel(follower) - vel(leader)
        s.set(dict(rel_x=rel[0], rel_y=rel[1], rel_vx=rel_v[0], rel_vy=rel_v[1],
                   theta=follower[2], v=follower[3]))
        a, omega = s.get(["a", "omega"])
        follower = rk4(follower, a, omega, h)
        w = turn[2] if turn and turn[0] <= t < turn[0] + turn[1] else 0.0
        leader = rk4(leader, 0.0, w, h)
        s.step(h)
        t += h
        inside = bool(s.fmu.getBoolean([vin])[0])
        rows.append((t, inside, s.fmu.getInteger([vflags])[0]))
    s.close()
    assert np.linalg.norm(follower[:2] - leader[:2] - d) < 0.05, "the loop converged"
    return rows, log.envelope()


def entered_at(rows):
    return next(t for t, inside, _ in rows if inside)


def test_at_the_certified_step_the_run_stays_inside(exported):
    rows, logged = run(exported[0])
    t_in = entered_at(rows)
    # The 5 cm transient decays at the slow pole (~1/s): inside after about 2 s, not at once.
    assert 0.5 < t_in < 5.0, t_in
    after = [(inside, flags) for t, inside, flags in rows if t >= t_in]
    assert all(inside and flags == 0 for inside, flags in after), after[:5]
    assert logged == []


@pytest.mark.parametrize("case, bit, words", [
    ("twice the step", STEP, "step (bit 1): step 0.02 s differs from the certified h = 0.01 s"),
    ("below speed_min", SPEED, "speed (bit 2): v = "),
    ("leader beyond rho", ERROR, "error (bit 32): ||e_p|| = "),
])
def test_a_broken_assumption_sets_its_bit_and_logs_it_once(exported, case, bit, words):
    path = exported[0]
    if case == "twice the step":
        rows, logged = run(path, h=2 * H)
    elif case == "below speed_min":
        rows, logged = run(path, leader_v=0.4)
    else:
        # A turn at 1 rad/s for 0.3 s at 0.8 m/s: a centripetal 0.8 m/s2 = 20 rho.
        rows, logged = run(path, turn=(10.0, 0.3, 1.0))
    flags = rows[-1][2]
    assert flags == bit, (case, flags)
    assert not rows[-1][1] or bit != STEP
    assert len(logged) == 1, logged
    assert logged[0].startswith("left the envelope at t = ") and words in logged[0], logged[0]
    if case == "leader beyond rho":
        # Inside before the turn, the bit from the turn on.
        before = [flags for t, _, flags in rows if t < 10.0]
        assert before[-1] == 0 and rows[int(9.0 / H)][1]
