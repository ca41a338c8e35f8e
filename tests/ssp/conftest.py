import os
import pathlib
import subprocess
import sys

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
HERE = pathlib.Path(__file__).resolve().parent
sys.path.insert(0, str(ROOT / "tests" / "fmu"))  # fmu_support: the NumPy law, the packed FMU's path
sys.path.insert(0, str(HERE))

from fmu_support import require_fmu  # noqa: E402


@pytest.fixture(scope="session")
def fmu_path():
    return require_fmu()


@pytest.fixture(scope="session")
def pair(fmu_path, tmp_path_factory):
    """The two-controller package the ssp-pack crate's example writes: {ssp, folder, json, dir}."""
    out = tmp_path_factory.mktemp("pair")
    cargo = os.environ.get("CARGO", "cargo")
    subprocess.run([cargo, "run", "--release", "--quiet", "-p", "ssp-pack", "--example", "two_controllers",
                    "--", fmu_path, str(out)], cwd=ROOT, check=True)
    return dict(ssp=out / "pair.ssp", folder=out / "pair", json=out / "pair.container.json", dir=out)
