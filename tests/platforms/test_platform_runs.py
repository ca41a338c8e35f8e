"""The C importer (crates/follower-model/tests/c/importer.c) runs each binary where this machine can run it: the
x86_64 Linux binary (glibc 2.17) natively, the aarch64 Linux binary under qemu-aarch64, the
Windows DLL under wine64. Each run must pass the importer's misuse catalogue and closed loop, and
its closed-loop trace (every step's inputs and outputs, as bits) is compared with the trace of
the host binary that `make fmu` packs.

The Linux binaries call the C library's exp, sin and cos (glibc on both architectures) and
agree bit for bit. The Windows DLL carries its own exp, sin and cos (zig links a C library
into it statically), which are not glibc's: they differ from glibc's in the last bit for some
headings, so its trace may differ. That difference is bounded here (test_windows_trace_...)."""

import struct
import sys

import pytest

import platforms_support as ps

EPS = sys.float_info.epsilon  # 2^-52


@pytest.fixture(scope="session")
def wine(tmp_path_factory, importers):
    """wine64 with a private prefix, and on its DLL path the stand-in bcryptprimitives.dll that
    wine 8.0 lacks (tests/platforms/bcryptprimitives.c says why)."""
    out = tmp_path_factory.mktemp("wine")
    stub = out / "dlls"
    stub.mkdir()
    ps.subprocess.run(["x86_64-w64-mingw32-gcc", *ps.CFLAGS, "-shared", "-o",
                       str(stub / "bcryptprimitives.dll"),
                       str(ps.ROOT / "tests" / "platforms" / "bcryptprimitives.c"), "-lbcrypt"],
                      check=True)
    env = ps.wine_env(out / "prefix")
    env["WINEPATH"] = "Z:" + str(stub).replace("/", "\\")
    return env


def run(tuple_, importers, fmu_dir, *args, env=None):
    r = ps.run_importer(tuple_, importers(tuple_), fmu_dir, *args, env=env)
    r.stdout = r.stdout.replace("\r\n", "\n")
    return r


def assert_passed(r):
    assert ps.summary_ok(r), f"exit {r.returncode}\n{r.stdout[-1500:]}\n{r.stderr[-1500:]}"


def test_x86_64_linux_glibc_2_17_build_equals_host_build(importers, fmu_dir, reference_trace):
    r = run("x86_64-linux", importers, fmu_dir)
    assert_passed(r)
    assert ps.first_difference(ps.trace_of(r), reference_trace) is None


def test_aarch64_linux_under_qemu_equals_host(importers, fmu_dir, reference_trace):
    r = run("aarch64-linux", importers, fmu_dir)
    assert_passed(r)
    assert ps.first_difference(ps.trace_of(r), reference_trace) is None


def floats(rows, column):
    return [struct.unpack(">d", bytes.fromhex(row[column]))[0] for row in rows]


@pytest.fixture(scope="session")
def windows_run(importers, fmu_dir, wine):
    # --uri rooted: file:///dir/resources, which wine resolves on its current drive (see
    # test_windows_drive_letter_resource_uri for the form Windows tools pass).
    return run("x86_64-windows", importers, fmu_dir, "--uri", "rooted", env=wine)


def test_windows_under_wine_passes_the_importer(windows_run):
    assert_passed(windows_run)


def test_windows_trace_within_bound_of_host(windows_run, reference_trace):
    """Bit for bit, or within the bound that the DLL's own exp/sin/cos allow.

    Both C libraries' exp, sin and cos are faithful (within 1 ulp of the true value), so one
    evaluation of the law on the same inputs differs by at most 2 ulp in each of them; the law's
    arithmetic after them is the same IEEE operations, which adds a few roundings of the
    output's size: 16 eps of each output's scale over the run bounds one evaluation. The loop
    feeds that back: the closed loop of K1 is exponentially stable with its slowest pole at
    -0.42/s, so a difference injected at every 10 ms step accumulates at most 1 / (1 -
    exp(-0.42 * 0.01)) = 239 times, times 10 for the transient growth of the non-normal loop:
    16 * 239 * 10 eps = 8.5e-12 of the scale. A wrong gain, sign or term in the law moves the
    outputs by 1e-3 of their scale or more."""
    rows = ps.trace_of(windows_run)
    assert len(rows) == len(reference_trace)
    if ps.first_difference(rows, reference_trace) is None:
        return
    bound = 16 * 239 * 10 * EPS
    for column, name in enumerate(ps.TRACE_COLUMNS[:12]):
        ref, got = floats(reference_trace, column), floats(rows, column)
        scale = max(abs(x) for x in ref)
        worst = max(abs(x - y) for x, y in zip(ref, got))
        assert worst <= bound * scale, (name, worst, scale)
    assert [r[12] for r in rows] == [r[12] for r in reference_trace]  # the same limits engaged


def test_windows_drive_letter_resource_uri(importers, fmu_dir, wine):
    """file:///C:/dir/resources, the form fmpy and other Windows tools pass: the DLL opens its
    resources there (fmi2cs::uri drops the slash before the drive letter on Windows)."""
    r = run("x86_64-windows", importers, fmu_dir, env=wine)
    assert_passed(r)
