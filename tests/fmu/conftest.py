import pytest

from fmu_support import require_fmu


@pytest.fixture(scope="session")
def fmu_path():
    return require_fmu()
