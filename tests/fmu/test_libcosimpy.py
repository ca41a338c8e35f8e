"""A second, independent importer: libcosim (through libcosimpy, FMI Library underneath) runs the
open-loop case and agrees with fmpy and with the NumPy law to 1e-12 relative.

libcosim applies the overridden inputs, calls doStep(t_k, h) and then reads the outputs, so its
k-th sample is the law at t_{k+1} with the inputs x_k; fmpy is driven the same way here."""

import numpy as np

from fmu_support import INPUTS, OUTPUTS, FmpySlave, close, input_sequence, law, limited_params

H_NS = 10_000_000  # libcosim counts time in nanoseconds: h = 0.01 s
H = H_NS * 1e-9
N = 200


def run_libcosim(fmu_path, params, xs):
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimManipulator import CosimManipulator
    from libcosimpy.CosimObserver import CosimObserver
    from libcosimpy.CosimSlave import CosimLocalSlave

    log_output_level(CosimLogLevel.ERROR)
    ex = CosimExecution.from_step_size(step_size=H_NS)
    slave = CosimLocalSlave(fmu_path=fmu_path, instance_name="follower")
    idx = ex.add_local_slave(local_slave=slave)
    vr = {v.name.decode(): v.reference for v in ex.slave_variables(idx)}
    manipulator = CosimManipulator.create_override()
    observer = CosimObserver.create_last_value()
    ex.add_manipulator(manipulator)
    ex.add_observer(observer)
    for name, value in params.items():
        ex.real_initial_value(idx, vr[name], value)
    rows, times = [], []
    for x in xs:
        manipulator.slave_real_values(idx, [vr[n] for n in INPUTS], [x[n] for n in INPUTS])
        assert ex.step()
        rows.append(observer.last_real_values(idx, [vr[n] for n in OUTPUTS]))
        times.append(ex.status().current_time * 1e-9)
    return np.array(rows), np.array(times)


def run_fmpy(fmu_path, params, xs):
    s = FmpySlave(fmu_path)
    s.start(params)
    rows = []
    for x in xs:
        s.set(x)
        s.step(H)
        rows.append(s.get(OUTPUTS))
    s.close()
    return np.array(rows)


def test_libcosim_agrees_with_fmpy_and_numpy(fmu_path):
    p = limited_params()
    xs = input_sequence(N)
    cosim, times = run_libcosim(fmu_path, p, xs)
    fmpy_rows = run_fmpy(fmu_path, p, xs)
    assert np.allclose(times, H * np.arange(1, N + 1), rtol=0, atol=1e-12)
    assert close(cosim, fmpy_rows).all(), np.argwhere(~close(cosim, fmpy_rows))[:5]
    t = 0.0
    engaged = set()
    for k, x in enumerate(xs):
        t += H  # the FMU's own time after k + 1 steps
        want, active = law(p, t, x)
        engaged |= {name for name, on in active.items() if on}
        assert close(cosim[k], want).all(), (k, cosim[k], want)
    assert engaged == {"v_guard", "u_bounded", "a_saturated", "omega_saturated"}
