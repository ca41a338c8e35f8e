"""Every platform's binary, checked where it cannot run as well as where it can: its format and
architecture, the glibc it needs (Linux), the DLLs it needs (Windows), and that it exports every
function of the FMI standard it implements (all platforms; the only check the macOS dylibs can
have here, docs/platforms.md)."""

import re
import subprocess

import pytest

import binary_info as bi
import platforms_support as ps
from fmi_functions import FMI2_CS_FUNCTIONS, FMI3_FUNCTIONS

# (what the file is, its architectures) per FMI 3.0 tuple and FMI 2.0's universal darwin64.
EXPECTED = {
    "x86_64-linux": (bi.ELF, ["x86_64"]),
    "aarch64-linux": (bi.ELF, ["aarch64"]),
    "x86_64-windows": (bi.PE, ["x86_64"]),
    "x86_64-darwin": (bi.MACHO, ["x86_64"]),
    "aarch64-darwin": (bi.MACHO, ["arm64"]),
    "darwin64": (bi.FAT, ["x86_64", "arm64"]),
}
# The glibc every Linux binary may need at most (issue 21: Ubuntu 20.04, RHEL 8 and older load it).
GLIBC_MAX = (2, 17)
OBJDUMP = {"x86_64-linux": "objdump", "aarch64-linux": "aarch64-linux-gnu-objdump"}
# The DLLs every Windows 10 and 11 has: what the Windows binary may import. Rust's standard library
# needs Windows 10 (bcryptprimitives' ProcessPrng, WaitOnAddress of the core-synch API set); the
# C runtime is the Universal CRT (api-ms-win-crt-*), part of Windows since 10.
WINDOWS_SYSTEM_DLLS = re.compile(
    r"(kernel32|ntdll|userenv|ws2_32|bcrypt|bcryptprimitives|advapi32|"
    r"api-ms-win-core-[a-z0-9-]+|api-ms-win-crt-[a-z0-9-]+)\.dll", re.I)


def glibc_versions(objdump_t: str) -> list[tuple[int, ...]]:
    """The GLIBC_x.y[.z] symbol versions in `objdump -T` output."""
    return sorted({tuple(int(p) for p in v.split("."))
                   for v in re.findall(r"\bGLIBC_(\d+(?:\.\d+)+)\b", objdump_t)})


def arch_of(name):
    """The architecture to read of a universal file (both, one at a time), else None."""
    return EXPECTED[name][1] if EXPECTED[name][0] == bi.FAT else [None]


def test_glibc_versions_parser():
    sample = ("0000000000000000      DF *UND*  0000000000000000 (GLIBC_2.2.5) memcpy\n"
              "0000000000000000      DF *UND*  0000000000000000  GLIBC_2.3.4 __memcpy_chk\n"
              "0000000000000000      DF *UND*  0000000000000000 (GLIBC_2.34) pthread_key_create\n")
    assert glibc_versions(sample) == [(2, 2, 5), (2, 3, 4), (2, 34)]
    assert max(glibc_versions(sample)) > GLIBC_MAX


@pytest.mark.parametrize("name", list(EXPECTED))
def test_format_and_architecture(binaries, name):
    fmt, archs = EXPECTED[name]
    assert bi.object_format(binaries[name]) == fmt
    assert bi.architectures(binaries[name]) == archs


@pytest.mark.parametrize("name", ["x86_64-linux", "aarch64-linux"])
def test_linux_binary_needs_no_glibc_after_2_17(binaries, name):
    dump = subprocess.run([OBJDUMP[name], "-T", str(binaries[name])], capture_output=True,
                          text=True, check=True).stdout
    versions = glibc_versions(dump)
    assert versions, f"no GLIBC symbol versions in objdump -T of {binaries[name]}"
    assert max(versions) <= GLIBC_MAX, [v for v in versions if v > GLIBC_MAX]


def test_windows_binary_imports_only_system_dlls(binaries):
    dump = subprocess.run([bi.tool("llvm-objdump"), "-p", str(binaries["x86_64-windows"])],
                          capture_output=True, text=True, check=True).stdout
    dlls = re.findall(r"DLL Name: (\S+)", dump)
    assert dlls, "no imported DLLs found"
    assert [d for d in dlls if not WINDOWS_SYSTEM_DLLS.fullmatch(d)] == []


@pytest.mark.parametrize("name", list(EXPECTED))
def test_exports_every_fmi2_function(binaries, name):
    """Every common and co-simulation function of fmi2Functions.h, and the same fmi2* set as the
    host binary that the other tests load."""
    host = bi.fmi_exports(ps.platforms.ROOT / "target" / "fmu" / "libformation_follower.so", "fmi2")
    for arch in arch_of(name):
        found = bi.fmi_exports(binaries[name], "fmi2", arch)
        assert sorted(set(FMI2_CS_FUNCTIONS) - found) == [], arch
        assert found == host, arch


@pytest.mark.parametrize("name", list(EXPECTED))
def test_exports_every_fmi3_function(binaries, name):
    """Every function of fmi3Functions.h (issue 21: those that do not apply return fmi3Error)."""
    for arch in arch_of(name):
        found = bi.fmi_exports(binaries[name], "fmi3", arch)
        assert sorted(set(FMI3_FUNCTIONS) - found) == [], arch


def test_packed_fmus_carry_every_platform():
    """`unzip -l` of the two FMUs of make fmu-all: FMI 2.0 has linux64, win64 and darwin64 (and
    nothing for aarch64 Linux, which FMI 2.0 has no folder for); FMI 3.0 has all five tuples."""
    import zipfile

    def binaries_in(fmu):
        with zipfile.ZipFile(fmu) as z:
            return sorted(n for n in z.namelist() if n.startswith("binaries/") and not n.endswith("/"))

    assert binaries_in(ps.ALL_DIR / "FormationFollower.fmu") == sorted([
        "binaries/linux64/FormationFollower.so", "binaries/win64/FormationFollower.dll",
        "binaries/darwin64/FormationFollower.dylib"])
    assert binaries_in(ps.ALL_DIR / "FormationFollower-fmi3.fmu") == sorted(
        f"binaries/{p.tuple}/{p.file_name}" for p in ps.platforms.PLATFORMS)
