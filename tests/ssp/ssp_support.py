"""Paths shared by the SSP tests."""

import os
import pathlib

ROOT = pathlib.Path(__file__).resolve().parents[2]
# The release testbench (writes the world FMU and the packages) and the world's cdylib.
TESTBENCH = pathlib.Path(os.environ.get("TESTBENCH", ROOT / "target" / "release" / "testbench"))
WORLD_LIB = pathlib.Path(os.environ.get("WORLD_LIB", ROOT / "target" / "release" / "libformation_world.so"))


def run_example(name, *args):
    """Runs the ssp-pack crate's example `name` (built on first use) with args."""
    import subprocess

    cargo = os.environ.get("CARGO", "cargo")
    subprocess.run([cargo, "run", "--release", "--quiet", "-p", "ssp-pack", "--example", name, "--",
                    *map(str, args)], cwd=ROOT, check=True)


def write_formation(world_fmu, controller_fmu, out, h, steps, seed, robots):
    """The formation package of the `formation` example: {ssp, folder, json, dir}."""
    run_example("formation", world_fmu, controller_fmu, out, repr(h), steps, seed, *robots)
    out = pathlib.Path(out)
    return dict(ssp=out / "formation.ssp", folder=out / "formation", json=out / "formation.container.json",
                dir=out)
