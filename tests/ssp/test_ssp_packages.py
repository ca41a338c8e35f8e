"""The SSP package the ssp-pack crate writes (two FormationFollower controllers wired to each
other: r1.a -> r2.rel_x, r2.a -> r1.rel_x, each with an SSV parameter set) validates against
fmpy's XSDs, loads and runs in libcosim and in fmpy's simulate_ssp with its SSV values applied,
and its fmucontainer description builds a container FMU that fmpy runs with its start values.

The controllers are static maps of (time, inputs), so each importer's exchange can be checked
exactly against the NumPy law of tests/fmu/fmu_support.py: with theta = v = 0 (unconnected, at
their start value 0), the v guard is on and a = u1 = K[1,1] (rel_x - d_x(t)) - K[1,2] d_y(t),
clipped to a_max. 1e-12 relative is the agreement of that law with the FMU's
(tests/fmu/test_open_loop.py); any wrong value, time or exchange order is off by far more."""

import json
import shutil

import numpy as np
import pytest

import cosim
from fmu_support import K1, close, law, params_dict

H = 0.01
N = 100

# The example's SSV values (crates/ssp-pack/examples/two_controllers.rs).
R1 = {"K[1,1]": -1.0, "a_max": 0.5, "d_x0": 0.1 + 0.2}
R2 = {"d_x0": 2.0, "lambda_d": 0.7}


def params(over):
    K = K1.copy()
    if "K[1,1]" in over:
        K[0, 0] = over["K[1,1]"]
    return params_dict(K, **{k: v for k, v in over.items() if not k.startswith("K[")})


P1, P2 = params(R1), params(R2)


def a_of(p, t, rel_x):
    x = dict(rel_x=rel_x, rel_y=0.0, rel_vx=0.0, rel_vy=0.0, theta=0.0, v=0.0)
    return law(p, t, x)[0][0]


def test_validate_reads_the_crate_package_and_refuses_broken_ones(pair, tmp_path):
    for where in (pair["ssp"], pair["folder"], pair["folder"] / "SystemStructure.ssd"):
        got = cosim.validate(where)
        # Bit-exact values: the SSV text round-trips f64 (0.1 + 0.2 has no short decimal form).
        assert got == {"r1": R1, "r2": R2}, where
    broken = tmp_path / "broken"
    shutil.copytree(pair["folder"], broken)
    ssd = broken / "SystemStructure.ssd"
    ssd.write_text(ssd.read_text().replace('name="rel_x" kind="input"', 'name="rel_x"', 1))
    with pytest.raises(Exception, match="attribute 'kind' is required"):
        cosim.validate(broken)
    broken_ssv = tmp_path / "broken_ssv"
    shutil.copytree(pair["folder"], broken_ssv)
    ssv = broken_ssv / "resources" / "r2.ssv"
    ssv.write_text(ssv.read_text().replace('value="2.0"', 'value="two"'))
    with pytest.raises(Exception, match="double"):
        cosim.validate(broken_ssv)


def test_libcosim_runs_the_folder_with_the_ssv_values_and_a_jacobi_exchange(pair):
    run = cosim.run_libcosim(pair["folder"], H, N, {"r1": ["a", "rel_x"], "r2": ["a", "rel_x"]},
                             check_parameters=True)
    assert np.allclose(run["time"], H * np.arange(1, N + 1), rtol=0, atol=1e-12)
    t = run["time"]
    # An observed input is the value used during the step just done; the output after step k
    # is the law at t_k on it (doStep advances the FMU's clock first).
    for comp, p in (("r1", P1), ("r2", P2)):
        want = [a_of(p, t[k], run[f"{comp}.rel_x"][k]) for k in range(N)]
        assert close(run[f"{comp}.a"], want).all(), comp
    # Jacobi: the input used in step k+1 is the other's output after step k.
    assert (run["r1.rel_x"][1:] == run["r2.a"][:-1]).all()
    assert (run["r2.rel_x"][1:] == run["r1.a"][:-1]).all()
    # r1's a_max = 0.5 from its SSV is what bounds it.
    assert np.max(np.abs(run["r1.a"])) == 0.5


def test_fmpy_simulate_ssp_applies_the_bindings_and_starts_from_zero(pair):
    run = cosim.run_fmpy_ssp(pair["ssp"], H, N)  # exactly N steps (the stop = N h - h/2 rule)
    t = run["time"]
    # Columns are connector values after the step's transfer: X.rel_x[k] = the other's a[k].
    assert (run["r2.rel_x"] == run["r1.a"]).all() and (run["r1.rel_x"] == run["r2.a"]).all()
    # Step 1 ran on all-zero connectors (no initial propagation): rel_x = 0 for both.
    assert close(run["r1.a"][0], a_of(P1, t[0], 0.0)) and close(run["r2.a"][0], a_of(P2, t[0], 0.0))
    # Then Jacobi, with the SSV values applied through the parameter_set workaround: with fmpy's
    # default parameters (K[1,1] = -19.7203, d_x0 = 0.4, lambda_d = 1) these would differ.
    for comp, other, p in (("r1", "r2", P1), ("r2", "r1", P2)):
        want = [a_of(p, t[k], run[f"{other}.a"][k - 1]) for k in range(1, N)]
        assert close(run[f"{comp}.a"][1:], want).all(), comp
    # From step 3 on it equals libcosim's run: r1's a saturates at -a_max in both by step 2,
    # which erases the zero-start transient of this pair (not true of a closed loop in general).
    lc = cosim.run_libcosim(pair["folder"], H, N, {"r1": ["a"], "r2": ["a"]})
    for n in ("r1.a", "r2.a"):
        assert close(run[n][2:], lc[n][2:]).all(), n
        assert not close(run[n][:2], lc[n][:2]).all(), n  # the transient is real


@pytest.mark.parametrize("sequential", [True, False])
def test_container_fmu_from_the_crate_json_runs_in_fmpy_with_the_start_values(pair, tmp_path, sequential):
    desc = json.loads(pair["json"].read_text())
    assert desc["sequential"] is True  # as the crate wrote it; the Jacobi case flips it here
    desc["sequential"] = sequential
    src = tmp_path / "pair.container.json"
    src.write_text(json.dumps(desc))
    shutil.copy(pair["dir"] / "FormationFollower.fmu", tmp_path)
    fmu = cosim.build_container(src, tmp_path / "container")
    run = cosim.run_container(fmu, H, N, ["r1_a", "r2_a"])
    t = run["time"]
    # Sequential (fmu order r1, r2): r2 steps on the a r1 has just computed, r1 on r2's from the
    # step before. Not sequential: both on the other's from the step before (Jacobi, as libcosim).
    # The start values (the SSV values) are applied: a_max bounds r1.
    r2_seen = run["r1_a"] if sequential else np.concatenate([[np.nan], run["r1_a"][:-1]])
    first = 0 if sequential else 1
    r2_want = [a_of(P2, t[k], r2_seen[k]) for k in range(first, N)]
    r1_want = [a_of(P1, t[k], run["r2_a"][k - 1]) for k in range(1, N)]
    assert close(run["r2_a"][first:], r2_want).all()
    assert close(run["r1_a"][1:], r1_want).all()
    assert np.max(np.abs(run["r1_a"])) == 0.5
