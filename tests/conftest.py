"""Shared by every Python test: what the tests, the libraries they call (fmpy's `extract`, for
one) and the programs they start (the testbench, fmusim, wine) put in a temporary folder goes
into this run's pytest temporary folder, which pytest.ini's retention policy removes after a run
that passed. Without it each run left unzipped FMUs behind in the system temporary folder."""

import os
import tempfile

import pytest


@pytest.fixture(scope="session", autouse=True)
def _temporary_files_inside_the_runs_folder(tmp_path_factory):
    folder = str(tmp_path_factory.mktemp("tempfile", numbered=False))
    before = tempfile.tempdir, os.environ.get("TMPDIR")
    tempfile.tempdir = folder
    os.environ["TMPDIR"] = folder  # for the programs the tests start
    yield
    tempfile.tempdir = before[0]
    if before[1] is None:
        os.environ.pop("TMPDIR", None)
    else:
        os.environ["TMPDIR"] = before[1]
