"""Open loop through fmpy: every output equals the independent NumPy law to 1e-12 relative, at
the FMU's own time (start time plus the completed steps), on points where the v_min guard, the
u_max bound and the a_max / omega_max saturation engage."""

import numpy as np

from fmu_support import (INPUTS, OUTPUTS, FmpySlave, close, input_sequence, law, limited_params,
                         params_dict, K1)


def run_open_loop(fmu_path, params, xs, t0, steps):
    """Sets x_k at t_k, reads the outputs, compares, then doStep(t_k, h_k)."""
    s = FmpySlave(fmu_path)
    s.start(params, t0=t0)
    engaged = dict(v_guard=False, u_bounded=False, a_saturated=False, omega_saturated=False)
    t = t0
    worst = 0.0
    for k, (x, h) in enumerate(zip(xs, steps)):
        s.set(x)
        got = s.get(OUTPUTS)
        want, active = law(params, t, x)
        ok = close(got, want)
        assert ok.all(), (k, t, [OUTPUTS[i] for i in np.flatnonzero(~ok)], got, want)
        worst = max(worst, float(np.max(np.abs(got - want) / np.maximum(1.0, np.abs(want)))))
        for key, on in active.items():
            engaged[key] |= on
        s.step(h)
        t += h
        # Read again before new inputs arrive: the outputs follow the FMU's time alone.
        assert close(s.get(OUTPUTS), law(params, t, x)[0]).all(), (k, t, "after doStep")
    s.close()
    return engaged, worst


def test_every_output_matches_numpy_on_every_branch(fmu_path):
    xs = input_sequence(300)
    # Variable step sizes: the FMU's time is the sum of the steps actually taken.
    steps = [0.01 + 0.003 * (k % 4) for k in range(len(xs))]
    engaged, worst = run_open_loop(fmu_path, limited_params(), xs, t0=0.5, steps=steps)
    assert all(engaged.values()), engaged
    print(f"largest relative deviation {worst:.2e}")


def test_defaults_are_k1_and_example1_offset(fmu_path):
    """Without setting any parameter the FMU computes the law with K1 and Example 1's d(t)."""
    s = FmpySlave(fmu_path)
    s.start({}, t0=0.0)
    p = params_dict(K1)
    t = 0.0
    for x in input_sequence(30):
        s.set(x)
        assert close(s.get(OUTPUTS), law(p, t, x)[0]).all()
        s.step(0.05)
        t += 0.05
    s.close()


def test_time_convention_matters(fmu_path):
    """The check above is sensitive to time: the law evaluated one step late differs."""
    p = limited_params()
    x = input_sequence(3)[2]
    assert not close(law(p, 0.51, x)[0], law(p, 0.5, x)[0]).all()
    assert set(INPUTS) == set(x)
