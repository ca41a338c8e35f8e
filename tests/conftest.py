"""Shared by every Python test: what the tests and the libraries they call (fmpy's `extract`, for
one) make with `tempfile` goes into this run's pytest temporary folder, which pytest.ini's
retention policy removes after a run that passed. Without it each run left its unzipped FMUs
behind in the system temporary folder."""

import tempfile

import pytest


@pytest.fixture(scope="session", autouse=True)
def _tempfile_inside_the_runs_temporary_folder(tmp_path_factory):
    before = tempfile.tempdir
    tempfile.tempdir = str(tmp_path_factory.mktemp("tempfile", numbered=False))
    yield
    tempfile.tempdir = before
