"""A formation's package in the standard layout (the ssp-pack crate's `formation` example) and
the world FMU's contract (`FormationWorld`, written by `testbench export-world`, docs/world-fmu.md).

The package validates, and libcosim's refusal of a world that lacks the contract's variables
comes back as a readable error; the exported world FMU of Example 2 validates in fmpy and has
every variable of the contract. Runs of the whole formation are in test_example2_cosim.py."""

import shutil
import subprocess

import pytest
from lxml import etree

import cosim
from fmu_support import assert_fmutool_clean
from ssp_support import ROOT, TESTBENCH, WORLD_LIB, write_formation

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


@pytest.fixture(scope="module")
def world_fmu(tmp_path_factory):
    out = tmp_path_factory.mktemp("world") / "Example2.world.fmu"
    subprocess.run([str(TESTBENCH), "export-world", str(ROOT / "models" / "example2.toml"), "-o", str(out),
                    "--lib", str(WORLD_LIB)], check=True, capture_output=True, text=True)
    return out


def test_world_fmu_validates_and_has_the_contract_variables(world_fmu):
    from fmpy import read_model_description
    from fmpy.validation import validate_fmu

    md = read_model_description(str(world_fmu), validate=True)
    assert validate_fmu(str(world_fmu)) == []
    assert md.coSimulation.modelIdentifier == "FormationWorld"
    assert md.coSimulation.canBeInstantiatedOnlyOncePerProcess is False
    var = {v.name: v for v in md.modelVariables}
    robots = sorted(n[: -len(".a")] for n, v in var.items() if n.endswith(".a") and v.causality == "input")
    assert robots == ["follower1", "follower2", "leader"]
    for p in ("seed", "plant"):
        assert var[p].causality == "parameter" and var[p].type == "Integer", p
    for r in robots:
        assert var[f"{r}.omega"].causality == "input"
        for n in PER_ROBOT_OUT:
            assert var[f"{r}.{n}"].causality == "output" and var[f"{r}.{n}"].type == "Real", f"{r}.{n}"
            assert var[f"{r}.{n}"].unit, f"{r}.{n} has no unit"
    assert var["collisions"].causality == "output" and var["collisions"].type == "Integer"
    assert var["min_distance"].causality == "output" and var["min_distance"].unit == "m"


def test_fmutool_check_reports_no_problems_in_the_world_fmu(world_fmu):
    assert_fmutool_clean(world_fmu)
