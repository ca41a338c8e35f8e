"""Closed loop driven by fmpy: Example 1 with K1. Leader and follower are unicycles (model (1))
integrated with RK4; the FMU's commands are held over each 10 ms control period. The leader runs
the circle of radius 2 at 0.025 rad/s (v = 0.05 m/s, a = 0, omega = 0.025), the follower starts
at (2.9, 0.3) (Example 1's initial positions put the leader at (2, 0) on its circle).

||e_p|| settles at the forced response of the closed loop (8)-(9) to the leader's centripetal
acceleration (docs/paper.md, "What the simulations say"), computed here from K1 and the circle;
the error must be steady (it varies by less than 1% over the last 10 s)."""

import math

import numpy as np

from fmu_support import K1, FmpySlave, OUTPUTS, rk4

H = 0.01
T_END = 60.0
W = 0.025


def offset(t):
    return np.array([0.4 + (1.0 - math.exp(-t)), 0.5 - 0.1 * (1.0 - math.exp(-t))])


def simulate(fmu_path):
    leader = np.array([2.0, 0.0, math.pi / 2, 2.0 * W])
    follower = np.array([2.9, 0.3, math.pi / 2, 2.0 * W])
    s = FmpySlave(fmu_path)
    s.start({}, t0=0.0, stop=T_END)  # the defaults are K1 and Example 1's d(t)
    n = int(round(T_END / H))
    t = 0.0
    ep = np.empty(n)
    ep_fmu = np.empty(n)
    for k in range(n):
        vel = lambda q: q[3] * np.array([math.cos(q[2]), math.sin(q[2])])
        rel = follower[:2] - leader[:2]
        rel_v = vel(follower) - vel(leader)
        s.set(dict(rel_x=rel[0], rel_y=rel[1], rel_vx=rel_v[0], rel_vy=rel_v[1],
                   theta=follower[2], v=follower[3]))
        a, omega, e_px, e_py = s.get(OUTPUTS[:4])
        ep[k] = np.linalg.norm(rel - offset(t))
        ep_fmu[k] = math.hypot(e_px, e_py)
        follower = rk4(follower, a, omega, H)
        leader = rk4(leader, 0.0, W, H)
        s.step(H)
        t += H
    s.close()
    return ep, ep_fmu


def test_example1_steady_position_error(fmu_path):
    ep, ep_fmu = simulate(fmu_path)
    # The FMU's own e_p (measured at its own time) is the plant's true error: no noise here.
    assert np.allclose(ep, ep_fmu, rtol=1e-9, atol=1e-15)
    tail = ep[int(50.0 / H):]
    steady = float(np.mean(tail))
    print(f"steady ||e_p|| = {steady:.5e} m (min {tail.min():.5e}, max {tail.max():.5e})")
    # Per axis e'' = kp e + kv e' - a_l, with a_l = v W = 2 W^2 rotating at W (the leader's
    # centripetal acceleration): in steady state |e| = |a_l| / |kp + W^2 + i W kv| (signs of
    # K1's negative kp, kv), K1 being the FMU's default gain (Example 1).
    kp, kv = K1[0, 0], K1[0, 2]
    forced = 2.0 * W**2 / abs(complex(kp + W**2, W * kv))
    # The 10 ms hold of (a, omega) and RK4 move it by about 2e-6 relative (measured); 1e-4 keeps
    # margin, while K off by 1 % or a wrong sign moves it by 1 % or more.
    assert abs(steady - forced) <= 1e-4 * forced, (steady, forced)
    assert (tail.max() - tail.min()) <= 0.01 * steady
    # It converged from the initial 0.54 m error.
    assert ep[0] > 0.5
