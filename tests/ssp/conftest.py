import pathlib
import sys

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
HERE = pathlib.Path(__file__).resolve().parent
sys.path.insert(0, str(ROOT / "tests" / "fmu"))  # fmu_support: the NumPy law, the packed FMU's path
sys.path.insert(0, str(HERE))

from fmu_support import require_fmu  # noqa: E402
from ssp_support import run_example  # noqa: E402


@pytest.fixture(scope="session")
def fmu_path():
    return require_fmu()


@pytest.fixture(scope="session")
def pair(fmu_path, tmp_path_factory):
    """The two-controller package the ssp-pack crate's example writes: {ssp, folder, json, dir}."""
    out = tmp_path_factory.mktemp("pair")
    run_example("two_controllers", fmu_path, out)
    return dict(ssp=out / "pair.ssp", folder=out / "pair", json=out / "pair.container.json", dir=out)
