"""A formation's package in the standard layout (the ssp-pack crate's `formation` example) and
the real world FMU (`FormationWorld`, written by `testbench export-world`).

Without the world FMU: the package validates, and libcosim's refusal of a world that lacks the
contract's variables comes back as a readable error. With it (ssp_support.WORLD_FMU, or the
FORMATION_WORLD_FMU environment variable; skipped while the file does not exist): its variables
follow the contract, the master loop runs it in both schemes, libcosim runs the package exactly
like the Jacobi master loop, and simulate_ssp and the container FMU run it."""

import shutil

import numpy as np
import pytest
from lxml import etree

import cosim
from ssp_support import WORLD_FMU, write_formation

needs_world = pytest.mark.skipif(not WORLD_FMU.is_file(),
                                 reason=f"{WORLD_FMU} does not exist yet (testbench export-world)")

H = 0.01
N = 200
PER_ROBOT_OUT = ["rel_x", "rel_y", "rel_vx", "rel_vy", "theta", "v", "x", "y", "vx", "vy",
                 "e_px", "e_py", "e_vx", "e_vy"]
SSD_NS = {"ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription"}


def test_formation_package_validates_and_a_wrong_world_is_refused_readably(fmu_path, tmp_path):
    # The controller FMU stands in for the world's file: valid XML, but none of the world's
    # variables, which only a loader that opens the FMU can notice.
    fake = tmp_path / "placeholder.world.fmu"
    shutil.copy(fmu_path, fake)
    pkg = write_formation(fake, fmu_path, tmp_path / "out", H, N, 1, ["r1", "r10"])
    assert cosim.validate(pkg["ssp"]) == {"world": {"seed": 1}}
    assert cosim.validate(pkg["folder"]) == {"world": {"seed": 1}}
    root = etree.parse(str(pkg["folder"] / "SystemStructure.ssd")).getroot()
    assert len(root.findall(".//ssd:Connection", SSD_NS)) == 2 * 8  # 6 measurements + 2 commands
    names = [c.get("name") for c in root.findall(".//ssd:Component", SSD_NS)]
    assert names == ["world", "r1_ctrl", "r10_ctrl"]
    with pytest.raises(RuntimeError, match="No such variable: world:r1"):
        cosim.run_libcosim(pkg["folder"], H, 1, {})


def contract():
    from fmpy import read_model_description

    md = read_model_description(str(WORLD_FMU))
    assert md.coSimulation.modelIdentifier == "FormationWorld"
    var = {v.name: v for v in md.modelVariables}
    robots = sorted(n[: -len(".a")] for n, v in var.items() if n.endswith(".a") and v.causality == "input")
    return var, robots


@needs_world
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


def positions(robots):
    return [f"{r}.{v}" for r in robots for v in ("x", "y")]


def master(fmu_path, robots, scheme):
    # The controllers keep the FMU's defaults: the scenario's gains come with the testbench's export.
    ctrls = {r: (fmu_path, {}) for r in robots}
    return cosim.run_master_loop(str(WORLD_FMU), ctrls, H, N, scheme=scheme, world_params={"seed": 1},
                                 outputs=positions(robots) + ["min_distance"])


@needs_world
@pytest.mark.parametrize("scheme", ["gauss-seidel", "jacobi"])
def test_master_loop_runs_the_world(fmu_path, scheme):
    _, robots = contract()
    out = master(fmu_path, robots, scheme)
    for n, x in out.items():
        assert x.shape == (N,) and np.isfinite(x).all(), n


@needs_world
def test_libcosim_runs_the_formation_like_the_jacobi_master_loop(fmu_path, tmp_path):
    _, robots = contract()
    pkg = write_formation(WORLD_FMU, fmu_path, tmp_path, H, N, 1, robots)
    assert cosim.validate(pkg["ssp"])["world"] == {"seed": 1}
    lc = cosim.run_libcosim(pkg["folder"], H, N, {"world": positions(robots)})
    ja = master(fmu_path, robots, "jacobi")
    # The same exchange on the same FMUs: only the time arithmetic may differ (libcosim passes
    # t in integer ns), far below 1e-9 m; a one-step shift would be of order 1e-3 m.
    for n in positions(robots):
        assert np.max(np.abs(lc[f"world.{n}"] - ja[n])) <= 1e-9, n
    fm = cosim.run_fmpy_ssp(pkg["ssp"], H, N)
    for n in positions(robots):
        assert np.isfinite(fm[f"world.{n}"]).all(), n


@needs_world
def test_container_fmu_of_the_formation_runs(fmu_path, tmp_path):
    _, robots = contract()
    pkg = write_formation(WORLD_FMU, fmu_path, tmp_path, H, N, 1, robots)
    fmu = cosim.build_container(pkg["json"], tmp_path / "container")
    names = [n.replace(".", "_") for n in positions(robots)]
    out = cosim.run_container(fmu, H, N, names)
    gs = master(fmu_path, robots, "gauss-seidel")
    # World first, sequential: the testbench's scheme from the second step on (docs/ssp.md, not
    # yet measured); printed for the record, asserted only finite.
    dev = max(float(np.max(np.abs(out[c][1:] - gs[n][1:]))) for c, n in zip(names, positions(robots)))
    print(f"container vs Gauss-Seidel master loop: max |dp| = {dev:.3e} m")
    for c in names:
        assert np.isfinite(out[c]).all(), c
