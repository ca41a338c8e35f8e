"""Fixtures of the report's browser tests: the testbench binary (built by `make test` before
pytest runs) and one headless Debian chromium, driven by Playwright without its own browser
download: no network, a fresh profile per session."""

import os
import pathlib
import tempfile

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
TESTBENCH = pathlib.Path(os.environ.get("TESTBENCH", ROOT / "target" / "release" / "testbench"))
CHROMIUM = os.environ.get("CHROMIUM", "/usr/bin/chromium")
# Headless, and nothing that would reach out: no QUIC, no background, component or sync traffic.
ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
        "--disable-background-networking", "--disable-component-update", "--disable-sync"]


@pytest.fixture(scope="session")
def testbench():
    if not TESTBENCH.is_file():
        raise FileNotFoundError(f"{TESTBENCH} is missing: run `cargo build --release -p testbench` first")
    return str(TESTBENCH)


@pytest.fixture(scope="session")
def browser_context():
    """A persistent chromium context on a fresh user-data dir, closed after the session."""
    if not pathlib.Path(CHROMIUM).is_file():
        raise FileNotFoundError(f"{CHROMIUM} is missing: run `make setup` (Debian package chromium)")
    from playwright.sync_api import sync_playwright

    with tempfile.TemporaryDirectory(prefix="replay-profile-") as profile, sync_playwright() as p:
        ctx = p.chromium.launch_persistent_context(
            profile, executable_path=CHROMIUM, args=ARGS, headless=True,
            viewport={"width": 1100, "height": 1000})
        yield ctx
        ctx.close()
