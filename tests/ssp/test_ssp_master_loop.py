"""The fmpy master loop (cosim.run_master_loop) with two FormationFollower FMUs and the stand-in
world (tests/ssp/standin.py): the Gauss-Seidel scheme is exactly the testbench's exchange and the
Jacobi scheme exactly libcosim's one-step measurement delay, each checked against the same world
driven by the NumPy law; the two differ by no more than the delay tolerance of docs/ssp.md; and
the world sees one batched getReal and one setReal per step.

Both robots track the reference point, a circle at 1 m/s (robot r1 with the FMU's default d(t),
Example 1's; r2 with the mirrored offset), each with the default K1. At Example 1's 0.05 m/s the
delayed (Jacobi) loop of this start is violent (omega = u_perp / v amplifies the delay; headings
jumped by 2 rad in one step) and so sensitive that the 1e-15 rounding differences between the FMU
and the NumPy law grew to 8e-4 m within 0.25 s: no exact comparison is possible there (the
delay tolerance below still held, 0.09 m against 1.3 m)."""

import math

import numpy as np
import pytest

import cosim
from fmu_support import K1, law, params_dict
from standin import StandInWorld

H = 0.01
N = 1000  # 10 s: the initial transient and the approach to the steady state
INIT = {"r1": (10.5, 0.4, math.pi / 2, 1.0), "r2": (9.7, -0.6, math.pi / 2, 1.0)}
MIRROR = dict(d_x0=-0.4, d_xf=-1.4, d_y0=-0.5, d_yf=-0.4)
PARAMS = {"r1": {}, "r2": MIRROR}  # what the FMU instances get (r1: its defaults)
LAW = {"r1": params_dict(K1), "r2": params_dict(K1, **MIRROR)}
IN = cosim.CONTROLLER_INPUTS


def reference_run(scheme):
    """The stand-in world driven by the NumPy law, with the scheme written out directly."""
    w = StandInWorld(INIT)
    w.init({}, 0.0, N * H)
    rows = []
    y_prev = None
    for k in range(N):
        t = k * H
        y = w.values()
        # Gauss-Seidel: law(t_k, y(t_k)); Jacobi: law(t_k, y(t_{k-1})), and law(0, y(0)) at k = 0.
        seen = y if scheme == "gauss-seidel" or k == 0 else y_prev
        for r in INIT:
            out, _ = law(LAW[r], t, {v: seen[f"{r}.{v}"] for v in IN})
            w.cmd[r] = (out[0], out[1])
        w.step(t, H)
        y_prev = y
        rows.append(w.values())
    return {n: np.array([row[n] for row in rows]) for n in w.outputs}


def run(fmu_path, scheme):
    world = StandInWorld(INIT)
    ctrls = {r: (fmu_path, PARAMS[r]) for r in INIT}
    return cosim.run_master_loop(world, ctrls, H, N, scheme=scheme), world


@pytest.mark.parametrize("scheme", ["gauss-seidel", "jacobi"])
def test_master_loop_is_exactly_its_scheme(fmu_path, scheme):
    got, world = run(fmu_path, scheme)
    want = reference_run(scheme)
    assert np.allclose(got["time"], H * np.arange(1, N + 1), rtol=0, atol=1e-12)
    # The FMU's law and the NumPy law agree to 1e-12 relative per evaluation
    # (tests/fmu/test_open_loop.py); the stable closed loop keeps that rounding from growing, so
    # 1e-9 m holds over 1000 steps, while the other scheme's one-step shift moves positions by
    # about 2e-3 m (measured by the next test).
    for n in world.outputs:
        assert np.max(np.abs(got[n] - want[n])) <= 1e-9, n
    # Batched: one getReal per step (plus the first measurement) and one setReal per step
    # (plus Jacobi's initialization) on the world, whatever the number of robots.
    assert world.calls == dict(get=N + 1, set=N + (scheme == "jacobi"), step=N)


def measured(out, robot):
    """The measured relative state [rel_x, rel_y, rel_vx, rel_vy] of (3)-(4) at each t_k."""
    return np.stack([out[f"{robot}.{n}"] for n in IN[:4]], axis=1)


def test_jacobi_stays_within_the_one_step_delay_tolerance(fmu_path):
    gs, _ = run(fmu_path, "gauss-seidel")
    ja, _ = run(fmu_path, "jacobi")
    # docs/ssp.md: the delayed command law(t_k, y(t_{k-1})) differs from law(t_k, y(t_k)) by
    # K (y_k - y_{k-1}) (d(t_k) cancels), at most |K| max_k |y_k - y_{k-1}| (+ 2 |K| delta_bar
    # with noise; none here), y the measured relative state. Each axis of the
    # error obeys e'' = kp e + kv e' + w with K1's overdamped kp, kv (real poles), whose impulse
    # response is positive with integral 1/|kp|, so a command error bounded by |dU| moves e_p by
    # at most |dU| / |kp| per axis, sqrt(2) |dU| / |kp| in norm.
    kp = abs(K1[0, 0])
    assert K1[0, 2] ** 2 > 4 * kp  # overdamped: the 1/|kp| gain above holds
    norm_k = np.linalg.norm(K1, 2)
    for r in INIT:
        dy = max(float(np.max(np.linalg.norm(np.diff(measured(o, r), axis=0), axis=1))) for o in (gs, ja))
        tol = math.sqrt(2) * norm_k * dy / kp
        dev = float(np.max(np.hypot(ja[f"{r}.x"] - gs[f"{r}.x"], ja[f"{r}.y"] - gs[f"{r}.y"])))
        print(f"{r}: max |p_jacobi - p_gs| = {dev:.3e} m, tolerance {tol:.3e} m")
        assert dev <= tol, (r, dev, tol)
        assert dev > 1e-6  # the delay is real: the schemes do differ


def test_master_loop_refuses_an_unknown_scheme(fmu_path):
    with pytest.raises(ValueError, match="scheme"):
        cosim.run_master_loop(StandInWorld(INIT), {}, H, 1, scheme="sequential")
