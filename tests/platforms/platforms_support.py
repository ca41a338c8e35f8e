"""Shared by the platform tests (docs/platforms.md): where each platform's binary is, the C
importer (crates/follower-model/tests/c/importer.c) built for Linux x86-64, Linux aarch64 and Windows, how to run
it there (natively, qemu-aarch64, wine64), and its closed-loop trace.

The binaries are those of the FMUs `make fmu-all` packed into ALL_DIR, unzipped (aarch64-linux
from the FMI 3.0 FMU, the others from the FMI 2.0 FMU), so the archives themselves are what is
tested.
"""

from __future__ import annotations

import os
import pathlib
import re
import shutil
import subprocess
import sys
import zipfile

ROOT = pathlib.Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "scripts"))
import platforms  # noqa: E402  scripts/platforms.py: the one table of the platforms

HOST_FMU = ROOT / "target" / "fmu" / "FormationFollower.fmu"
ALL_DIR = pathlib.Path(os.environ.get("ALL_DIR", ROOT / "target" / "fmu" / "all-platforms"))
IMPORTER_C = ROOT / "crates" / "follower-model" / "tests" / "c" / "importer.c"


# The C importer for each platform it runs on: compiler, libraries, and how to run the program.
# The same flags everywhere: ISO C with no FMA contraction, so that its plant arithmetic gives the
# same bits on every platform (importer.c's plant_sin_cos).
CFLAGS = ["-std=gnu11", "-O1", "-Wall", "-Wextra", "-Werror", "-ffp-contract=off"]
AARCH64_SYSROOT = "/usr/aarch64-linux-gnu"  # Debian's libc6-arm64-cross


def wine64() -> str:
    """Debian's wine64 (the package wine64 puts its launcher in /usr/lib/wine)."""
    return shutil.which("wine64") or "/usr/lib/wine/wine64"


IMPORTERS = {
    "x86_64-linux": dict(cc="gcc", libs=["-ldl", "-lm"], exe="importer", run=lambda: []),
    "aarch64-linux": dict(cc="aarch64-linux-gnu-gcc", libs=["-ldl", "-lm"], exe="importer-aarch64",
                          run=lambda: ["qemu-aarch64-static", "-L", AARCH64_SYSROOT]),
    "x86_64-windows": dict(cc="x86_64-w64-mingw32-gcc", libs=["-lm"], exe="importer.exe",
                           run=lambda: [wine64()]),
}


def build_importer(tuple_: str, out: pathlib.Path) -> pathlib.Path:
    spec = IMPORTERS[tuple_]
    exe = out / spec["exe"]
    subprocess.run([spec["cc"], *CFLAGS, "-o", str(exe), str(IMPORTER_C), *spec["libs"]],
                   check=True)
    return exe


def wine_env(prefix: pathlib.Path) -> dict[str, str]:
    """A private wine prefix (created on first use) and no wine debug chatter."""
    env = dict(os.environ)
    env.update(WINEPREFIX=str(prefix), WINEDEBUG="-all", WINEDLLOVERRIDES="mscoree,mshtml=")
    return env


def run_importer(tuple_: str, exe: pathlib.Path, fmu_dir: pathlib.Path, *args: str,
                 env: dict[str, str] | None = None) -> subprocess.CompletedProcess:
    cmd = [*IMPORTERS[tuple_]["run"](), str(exe), str(fmu_dir), "--trace", *args]
    return subprocess.run(cmd, capture_output=True, text=True, env=env, timeout=600)


def trace_of(run: subprocess.CompletedProcess) -> list[list[str]]:
    """The importer's closed-loop trace: per step, the 6 inputs and 6 Real outputs as the 16 hex
    digits of their bits, then `limited`."""
    rows = [line.split()[2:] for line in run.stdout.splitlines() if line.startswith("trace ")]
    for row in rows:
        assert len(row) == 13 and all(re.fullmatch(r"[0-9a-f]{16}", x) for x in row[:12]), row
    return rows


TRACE_COLUMNS = ["rel_x", "rel_y", "rel_vx", "rel_vy", "theta", "v",
                 "a", "omega", "e_px", "e_py", "u1", "u2", "limited"]


def first_difference(rows: list[list[str]], reference: list[list[str]]) -> str | None:
    """None if the traces are equal bit for bit, else where they first differ."""
    if len(rows) != len(reference):
        return f"{len(rows)} steps against {len(reference)}"
    for k, (row, ref) in enumerate(zip(rows, reference)):
        for name, x, y in zip(TRACE_COLUMNS, row, ref):
            if x != y:
                return f"step {k}, {name}: {x} against {y}"
    return None


def summary_ok(run: subprocess.CompletedProcess) -> bool:
    """The importer's last line says every check passed (and its exit status agrees)."""
    return run.returncode == 0 and re.search(r"importer: \d+ checks, 0 failed", run.stdout) is not None


def unzip(fmu: pathlib.Path, dest: pathlib.Path) -> pathlib.Path:
    if not fmu.is_file():
        raise FileNotFoundError(f"{fmu} is missing: run `make fmu` (or `make fmu-all`) first")
    with zipfile.ZipFile(fmu) as z:
        z.extractall(dest)
    return dest


def lay_out(dest: pathlib.Path) -> pathlib.Path:
    """The multi-platform FMI 2.0 FMU of `make fmu-all`, unzipped, with the FMI 3.0 FMU's
    aarch64-linux binary beside (FMI 2.0 has no folder for it; the importer's aarch64 build
    looks there)."""
    unzip(ALL_DIR / "FormationFollower.fmu", dest)
    with zipfile.ZipFile(ALL_DIR / "FormationFollower-fmi3.fmu") as z:
        name = "binaries/aarch64-linux/FormationFollower.so"
        (dest / "binaries" / "aarch64-linux").mkdir(parents=True, exist_ok=True)
        (dest / name).write_bytes(z.read(name))
    return dest


def shipped_binaries(fmu_dir: pathlib.Path) -> dict[str, pathlib.Path]:
    """Every binary to check, by FMI 3.0 tuple (and darwin64, the universal dylib of the FMI 2.0
    FMU): the packed FMI 3.0 FMU's."""
    out = fmu_dir.parent / "fmi3"
    unzip(ALL_DIR / "FormationFollower-fmi3.fmu", out)
    found = {p.tuple: out / "binaries" / p.tuple / p.file_name for p in platforms.PLATFORMS}
    found[platforms.DARWIN64] = fmu_dir / "binaries" / "darwin64" / "FormationFollower.dylib"
    for path in found.values():
        if not path.is_file():
            raise FileNotFoundError(f"{path} is missing: run `make fmu-all` first")
    return found
