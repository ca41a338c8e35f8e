import os
import pathlib
import subprocess

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
TESTBENCH = pathlib.Path(os.environ.get("TESTBENCH", ROOT / "target" / "release" / "testbench"))
FMU = pathlib.Path(os.environ.get("FORMATION_FMU", ROOT / "target" / "fmu" / "FormationFollower.fmu"))
WORLD_LIB = pathlib.Path(os.environ.get("WORLD_LIB", ROOT / "target" / "release" / "libformation_world.so"))


@pytest.fixture(scope="session")
def artifacts(tmp_path_factory):
    """(testbench, controller FMU, Example 2's world FMU): the world FMU exported here with the
    release testbench from the release cdylib (`make world` builds both)."""
    for p, how in (
        (TESTBENCH, "cargo build --release -p physics-sim"),
        (FMU, "make fmu"),
        (WORLD_LIB, "cargo build --release -p formation-world --lib"),
    ):
        if not p.is_file():
            raise FileNotFoundError(f"{p} is missing: run `{how}` first")
    world = tmp_path_factory.mktemp("world") / "Example2.world.fmu"
    subprocess.run(
        [str(TESTBENCH), "export-world", str(ROOT / "models" / "example2.toml"), "-o", str(world),
         "--lib", str(WORLD_LIB)],
        check=True, capture_output=True, text=True,
    )
    return str(TESTBENCH), str(FMU), str(world)
