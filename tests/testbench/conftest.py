import pytest

from testbench_support import require


@pytest.fixture(scope="session")
def artifacts():
    """(testbench binary, packed FMU), both built by `make test` before pytest runs."""
    return require()
