"""Paths shared by the SSP tests."""

import os
import pathlib

ROOT = pathlib.Path(__file__).resolve().parents[2]
# The world FMU of Example 2 (`testbench export-world models/example2.toml -o ...`); the tests that
# need it are skipped while it does not exist.
WORLD_FMU = pathlib.Path(os.environ.get("FORMATION_WORLD_FMU", ROOT / "target" / "fmu" / "example2.world.fmu"))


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
