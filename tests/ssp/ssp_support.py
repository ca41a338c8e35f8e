"""Paths shared by the SSP tests."""

import os
import pathlib

ROOT = pathlib.Path(__file__).resolve().parents[2]
# The world FMU of Example 2 (`testbench export-world models/example2.toml -o ...`); the tests that
# need it are skipped while it does not exist.
WORLD_FMU = pathlib.Path(os.environ.get("FORMATION_WORLD_FMU", ROOT / "target" / "fmu" / "example2.world.fmu"))
