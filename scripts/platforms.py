#!/usr/bin/env python3
"""The follower FMU's binary for every desktop platform (issue 21; docs/platforms.md).

The one table of the platforms: FMI 3.0 tuple, FMI 2.0 folder, Rust target, the target
cargo-zigbuild links for (the Linux ones against glibc 2.17) and the file names. Used by the
Makefile (`make fmu-cross`, `make fmu-all`) and by tests/platforms.

    platforms.py check              what a cross build needs and whether this machine has it
    platforms.py build OUT          check, then build every platform in one cargo invocation,
                                    strip the debug information and lay the binaries out as
                                    OUT/<tuple>/FormationFollower.<ext> (and OUT/darwin64/, the
                                    universal x86_64 + arm64 dylib of FMI 2.0's one folder)
    platforms.py pack-args 2|3 OUT  the --lib PLATFORM=PATH arguments of pack-fmu for that FMI
                                    version, from the binaries under OUT

A machine without a target's standard library or one of the tools gets a message naming what
is missing and how to get it, and exit status 1, before anything is built.
"""

from __future__ import annotations

import argparse
import dataclasses
import os
import pathlib
import shutil
import subprocess
import sys
import time

ROOT = pathlib.Path(__file__).resolve().parent.parent
PACKAGE = "formation-follower"  # crates/formation-follower
MODEL = "FormationFollower"  # the modelIdentifier: the binary's name inside the FMU


@dataclasses.dataclass(frozen=True)
class Platform:
    """One platform the FMU ships a binary for."""

    tuple: str  # FMI 3.0 platform tuple: the folder under binaries/ of an FMI 3.0 FMU
    fmi2: str | None  # FMI 2.0 folder (None: FMI 2.0 has no name for it)
    rust_target: str  # the Rust target whose standard library rustup installs
    zig_target: str  # what cargo-zigbuild builds (a glibc version after the Linux triples)
    cdylib: str  # the file cargo writes
    suffix: str  # the binary's extension inside the FMU

    @property
    def file_name(self) -> str:
        return MODEL + self.suffix


PLATFORMS = (
    Platform("x86_64-linux", "linux64", "x86_64-unknown-linux-gnu",
             "x86_64-unknown-linux-gnu.2.17", "libformation_follower.so", ".so"),
    Platform("aarch64-linux", None, "aarch64-unknown-linux-gnu",
             "aarch64-unknown-linux-gnu.2.17", "libformation_follower.so", ".so"),
    Platform("x86_64-windows", "win64", "x86_64-pc-windows-gnu",
             "x86_64-pc-windows-gnu", "formation_follower.dll", ".dll"),
    Platform("x86_64-darwin", None, "x86_64-apple-darwin",
             "x86_64-apple-darwin", "libformation_follower.dylib", ".dylib"),
    Platform("aarch64-darwin", None, "aarch64-apple-darwin",
             "aarch64-apple-darwin", "libformation_follower.dylib", ".dylib"),
)
BY_TUPLE = {p.tuple: p for p in PLATFORMS}

# FMI 2.0 has one macOS folder, darwin64, for both Intel and Apple silicon Macs: it holds the
# universal (fat) Mach-O of the two darwin dylibs.
DARWIN64 = "darwin64"
DARWIN_TUPLES = ("x86_64-darwin", "aarch64-darwin")
# The pinned tools of scripts/cross-requirements.txt live in the project's venv.
VENV_BIN = ROOT / ".venv" / "bin"


def binary(out: pathlib.Path, tuple_or_folder: str) -> pathlib.Path:
    """Where `build` puts the binary of a tuple (or of FMI 2.0's darwin64)."""
    suffix = ".dylib" if tuple_or_folder == DARWIN64 else BY_TUPLE[tuple_or_folder].suffix
    return out / tuple_or_folder / (MODEL + suffix)


def llvm_tool(name: str) -> str | None:
    """An LLVM tool by name: on PATH, else Debian's versioned one (llvm-lipo-14 and the like)."""
    found = shutil.which(name)
    if found:
        return found
    for bindir in sorted(pathlib.Path("/usr/lib").glob("llvm-*/bin"), reverse=True):
        if (bindir / name).is_file():
            return str(bindir / name)
    return None


def tool_env() -> dict[str, str]:
    """The environment of the cross build: the venv's bin first, so cargo-zigbuild finds the
    pinned zig (`python3 -m ziglang`) and not some other; and the release profile without debug
    information (the workspace keeps it for profiling the host build; the shipped binaries are
    stripped of it anyway), which saves a fifth of the cross build's CPU time."""
    env = dict(os.environ)
    env["PATH"] = f"{VENV_BIN}{os.pathsep}{env.get('PATH', '')}"
    env["CARGO_PROFILE_RELEASE_DEBUG"] = "false"
    return env


def missing() -> list[str]:
    """What this machine lacks for the cross builds, each with how to get it; empty if nothing."""
    problems = []
    rustup = shutil.which("rustup")
    if rustup is None:
        problems.append("rustup is not on PATH: the cross targets' standard libraries come from "
                        "`rustup target add`")
    else:
        run = subprocess.run([rustup, "target", "list", "--installed"], capture_output=True,
                             text=True)
        installed = set(run.stdout.split())
        for p in PLATFORMS:
            if p.rust_target not in installed:
                problems.append(f"{p.tuple}: the Rust standard library for {p.rust_target} is not "
                                f"installed (`rustup target add {p.rust_target}`; "
                                "scripts/setup.sh tries it)")
    if not (VENV_BIN / "cargo-zigbuild").is_file():
        problems.append("cargo-zigbuild is not in .venv (scripts/setup.sh installs "
                        "scripts/cross-requirements.txt there)")
    zig = subprocess.run([str(VENV_BIN / "python3"), "-m", "ziglang", "version"],
                         capture_output=True, text=True) if (VENV_BIN / "python3").exists() else None
    if zig is None or zig.returncode != 0:
        problems.append("zig (the PyPI package ziglang) is not in .venv (scripts/setup.sh "
                        "installs scripts/cross-requirements.txt there)")
    for tool in ("llvm-objcopy", "llvm-lipo"):
        if llvm_tool(tool) is None:
            problems.append(f"{tool} not found (Debian package llvm; scripts/setup.sh installs it)")
    return problems


def check() -> int:
    problems = missing()
    for line in problems:
        print(f"fmu-cross: cannot build: {line}", file=sys.stderr)
    if problems:
        print("fmu-cross: nothing built, nothing packed", file=sys.stderr)
        return 1
    return 0


def build(out: pathlib.Path) -> int:
    if check():
        return 1
    targets = [arg for p in PLATFORMS for arg in ("--target", p.zig_target)]
    cmd = [str(VENV_BIN / "cargo-zigbuild"), "zigbuild", "--release", "-p", PACKAGE, *targets]
    print("fmu-cross:", " ".join(cmd[1:]), flush=True)
    start = time.monotonic()
    subprocess.run(cmd, cwd=ROOT, env=tool_env(), check=True)
    print(f"fmu-cross: cargo zigbuild took {time.monotonic() - start:.1f} s", flush=True)
    objcopy = llvm_tool("llvm-objcopy")
    for p in PLATFORMS:
        built = ROOT / "target" / p.rust_target / "release" / p.cdylib
        dest = binary(out, p.tuple)
        dest.parent.mkdir(parents=True, exist_ok=True)
        # Without the debug information, as `make fmu` packs the host binary.
        subprocess.run([objcopy, "--strip-debug", str(built), str(dest)], check=True)
    universal = binary(out, DARWIN64)
    universal.parent.mkdir(parents=True, exist_ok=True)
    subprocess.run([llvm_tool("llvm-lipo"), "-create",
                    *(str(binary(out, t)) for t in DARWIN_TUPLES), "-output", str(universal)],
                   check=True)
    for p in (*(binary(out, p.tuple) for p in PLATFORMS), universal):
        print(f"fmu-cross: {p.relative_to(ROOT) if p.is_relative_to(ROOT) else p} "
              f"({p.stat().st_size} bytes)")
    return 0


def pack_args(fmi: str, out: pathlib.Path) -> list[str]:
    """pack-fmu's --lib arguments: FMI 3.0 gets every tuple; FMI 2.0 gets linux64, win64 and
    the universal darwin64 dylib (as x86_64-darwin, which pack-fmu files under darwin64), and no
    aarch64-linux, for which FMI 2.0 has no folder."""
    if fmi == "3":
        libs = [(p.tuple, binary(out, p.tuple)) for p in PLATFORMS]
    else:
        libs = [(p.tuple, binary(out, p.tuple)) for p in PLATFORMS if p.fmi2]
        libs.append(("x86_64-darwin", binary(out, DARWIN64)))
    absent = [str(path) for _, path in libs if not path.is_file()]
    if absent:
        raise SystemExit(f"fmu-all: not built: {', '.join(absent)} (make fmu-cross)")
    return [arg for t, path in libs for arg in ("--lib", f"{t}={path}")]


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)
    sub.add_parser("check")
    b = sub.add_parser("build")
    b.add_argument("out", type=pathlib.Path)
    a = sub.add_parser("pack-args")
    a.add_argument("fmi", choices=("2", "3"))
    a.add_argument("out", type=pathlib.Path)
    args = parser.parse_args()
    if args.command == "check":
        return check()
    if args.command == "build":
        return build(args.out.resolve())
    print(" ".join(pack_args(args.fmi, args.out.resolve())))
    return 0


if __name__ == "__main__":
    sys.exit(main())
