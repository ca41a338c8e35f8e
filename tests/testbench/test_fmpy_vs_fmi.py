"""Two importers, one FMU: the unicycle plant driven through the `fmi` crate (the Rust
testbench) and the same loop driven by fmpy (testbench_support.run_python) agree to 1e-9 in
every trajectory sample, with the same noise sequence from a shared file."""

import csv
import json
import pathlib
import subprocess

import pytest
import re

from testbench_support import ROOT, run_python

COLUMNS = ["x", "y", "theta", "v", "vx", "vy", "omega", "e_px", "e_py", "e_vx", "e_vy",
           "m_e_px", "m_e_py", "m_e_vx", "m_e_vy", "a", "omega_cmd", "u1", "u2"]
TOL = 1e-9


def rust_run(testbench, fmu, scenario, out):
    noise = out / "noise.csv"
    subprocess.run([testbench, "run", str(scenario), "--plant", "unicycle", "--fmu", fmu,
                    "--out", str(out), "--noise-out", str(noise), "--no-plots"],
                   check=True, capture_output=True, text=True)
    rows = {}
    with open(out / "trajectory.csv") as fh:
        for r in csv.DictReader(fh):
            rows.setdefault(r["robot"], []).append(r)
    return rows, json.loads((out / "summary.json").read_text()), noise


@pytest.mark.parametrize("name", ["example2", "example1"])
def test_fmpy_and_fmi_crate_agree(artifacts, tmp_path, name):
    testbench, fmu = artifacts
    # 20 s of the bundled scenario (Example 1 then still saturates in its transient, Example 2
    # carries the paper's noise): the same file for both importers.
    text = (ROOT / "models" / f"{name}.toml").read_text()
    assert "duration = 60.0" in text
    scenario = tmp_path / f"{name}.toml"
    text = re.sub(r"(?m)^steady_from = .*$", "steady_from = 10.0", text)
    scenario.write_text(text.replace("duration = 60.0", "duration = 20.0"))
    rust, summary, noise = rust_run(testbench, fmu, scenario, tmp_path / "rust")
    py = run_python(scenario, summary, noise, fmu)
    assert set(py) == set(rust)
    worst = (0.0, None)
    for robot, rows in py.items():
        assert len(rows) == len(rust[robot]) == 2000
        for mine, theirs in zip(rows, rust[robot]):
            assert float(theirs["t"]) == mine["t"]
            for c in COLUMNS:
                d = abs(float(theirs[c]) - mine[c])
                if d > worst[0]:
                    worst = (d, (robot, c, mine["t"]))
    print(f"{name}: largest |fmpy - fmi crate| = {worst[0]:.3e} at {worst[1]}")
    assert worst[0] <= TOL, f"largest difference {worst[0]:.3e} at {worst[1]}"
    if name == "example2":
        # The noise was really there (the comparison would be weaker without it).
        with open(noise) as fh:
            assert any(float(r["d_px"]) != 0.0 for r in csv.DictReader(fh))
