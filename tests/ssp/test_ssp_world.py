"""The real world FMU (`FormationWorld`, written by `testbench export-world`) in the master loop:
its variables follow the contract the harness relies on, and both exchange schemes run it with
one FormationFollower per robot. Skipped while the file does not exist (ssp_support.WORLD_FMU,
or the FORMATION_WORLD_FMU environment variable)."""

import numpy as np
import pytest

import cosim
from ssp_support import WORLD_FMU

pytestmark = pytest.mark.skipif(not WORLD_FMU.is_file(),
                                reason=f"{WORLD_FMU} does not exist yet (testbench export-world)")

H = 0.01
N = 200
PER_ROBOT_OUT = ["rel_x", "rel_y", "rel_vx", "rel_vy", "theta", "v", "x", "y", "vx", "vy",
                 "e_px", "e_py", "e_vx", "e_vy"]


def contract():
    from fmpy import read_model_description

    md = read_model_description(str(WORLD_FMU))
    assert md.coSimulation.modelIdentifier == "FormationWorld"
    var = {v.name: v for v in md.modelVariables}
    robots = sorted(n[: -len(".a")] for n, v in var.items() if n.endswith(".a") and v.causality == "input")
    return var, robots


def test_world_fmu_has_the_contract_variables():
    var, robots = contract()
    assert robots, "no robot inputs R.a"
    for p in ("seed", "plant"):
        assert var[p].causality == "parameter" and var[p].type == "Integer", p
    for r in robots:
        assert var[f"{r}.omega"].causality == "input"
        for n in PER_ROBOT_OUT:
            assert var[f"{r}.{n}"].causality == "output", f"{r}.{n}"
    for n in ("collisions", "min_distance"):
        assert var[n].causality == "output", n


@pytest.mark.parametrize("scheme", ["gauss-seidel", "jacobi"])
def test_master_loop_runs_the_world(fmu_path, scheme):
    _, robots = contract()
    ctrls = {r: (fmu_path, {}) for r in robots}  # the FMU's defaults; the scenario's gains come with the SSP glue
    out = cosim.run_master_loop(str(WORLD_FMU), ctrls, H, N, scheme=scheme,
                                world_params={"seed": 1},
                                outputs=[f"{r}.{n}" for r in robots for n in ("x", "y")] + ["min_distance"])
    for n, x in out.items():
        assert x.shape == (N,) and np.isfinite(x).all(), n
    assert np.allclose(out["time"], H * np.arange(1, N + 1), rtol=0, atol=1e-12)
