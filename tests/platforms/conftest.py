import pathlib
import sys

import pytest

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))

import platforms_support as ps  # noqa: E402


@pytest.fixture(scope="session")
def fmu_dir(tmp_path_factory):
    """The unzipped multi-platform FMU (platforms_support.lay_out)."""
    return ps.lay_out(tmp_path_factory.mktemp("platforms") / "FormationFollower")


@pytest.fixture(scope="session")
def binaries(fmu_dir):
    return ps.shipped_binaries(fmu_dir)


@pytest.fixture(scope="session")
def importers(tmp_path_factory):
    """The C importer built once per platform it runs on (lazily: a failing cross compiler fails
    only the tests of that platform)."""
    out = tmp_path_factory.mktemp("importers")
    built = {}

    def get(tuple_):
        if tuple_ not in built:
            built[tuple_] = ps.build_importer(tuple_, out)
        return built[tuple_]

    return get


@pytest.fixture(scope="session")
def reference_trace(importers, tmp_path_factory):
    """The closed-loop trace of the host binary that `make fmu` packed, loaded by the host build
    of the importer: what every other platform's run is compared with."""
    host = ps.unzip(ps.HOST_FMU, tmp_path_factory.mktemp("host") / "FormationFollower")
    run = ps.run_importer("x86_64-linux", importers("x86_64-linux"), host)
    assert ps.summary_ok(run), run.stdout[-2000:] + run.stderr[-2000:]
    rows = ps.trace_of(run)
    assert len(rows) == 3000
    return rows
