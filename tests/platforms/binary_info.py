"""What a binary is and what it exports, read with LLVM's tools (one reader for ELF, PE/COFF and
Mach-O): llvm-objdump, llvm-nm and llvm-lipo (Debian's llvm package; scripts/setup.sh)."""

from __future__ import annotations

import pathlib
import re
import subprocess

import platforms_support as ps

ELF, PE, MACHO, FAT = "ELF", "PE", "Mach-O", "universal Mach-O"


def object_format(path: pathlib.Path) -> str:
    head = path.read_bytes()[:4]
    if head == b"\x7fELF":
        return ELF
    if head[:2] == b"MZ":
        return PE
    if head == b"\xcf\xfa\xed\xfe":  # MH_MAGIC_64, little-endian
        return MACHO
    if head == b"\xca\xfe\xba\xbe":  # FAT_MAGIC
        return FAT
    raise ValueError(f"{path}: not an ELF, PE or Mach-O file (starts with {head!r})")


def _run(*cmd: str) -> str:
    return subprocess.run(cmd, capture_output=True, text=True, check=True).stdout


def tool(name: str) -> str:
    found = ps.platforms.llvm_tool(name)
    if found is None:
        raise FileNotFoundError(f"{name} not found (Debian package llvm; scripts/setup.sh)")
    return found


def architectures(path: pathlib.Path) -> list[str]:
    """The CPU architectures of the binary, as llvm-lipo names them for Mach-O (x86_64, arm64)
    and llvm-objdump for ELF and PE (x86_64, aarch64)."""
    fmt = object_format(path)
    if fmt in (MACHO, FAT):
        return _run(tool("llvm-lipo"), "-archs", str(path)).split()
    text = _run(tool("llvm-objdump"), "-f", str(path))
    if fmt == PE:
        m = re.search(r"file format coff-(\S+)", text)
        return [m.group(1).replace("-", "_")] if m else []
    m = re.search(r"architecture: (\S+)", text)
    return [m.group(1)] if m else []


def exports(path: pathlib.Path, arch: str | None = None) -> set[str]:
    """The names the loader resolves in the binary: ELF's dynamic symbols (dlsym), the PE export
    table (GetProcAddress), the Mach-O export trie (dlsym; one architecture of a universal file),
    with Mach-O's leading underscore taken off."""
    fmt = object_format(path)
    if fmt == ELF:
        return set(_run(tool("llvm-nm"), "-D", "--defined-only", "-j", str(path)).split())
    if fmt == PE:
        text = _run(tool("llvm-objdump"), "-p", str(path))
        table = text.split("Export Table:", 1)[1] if "Export Table:" in text else ""
        return set(re.findall(r"^\s+\d+\s+0x[0-9a-f]+\s+(\S+)\s*$", table, re.M))
    args = [tool("llvm-objdump"), "--macho", "--exports-trie", str(path)]
    if arch:
        args.insert(2, f"--arch={arch}")
    names = re.findall(r"^0x[0-9A-Fa-f]+\s+(\S+)", _run(*args), re.M)
    return {n[1:] if n.startswith("_") else n for n in names}


def fmi_exports(path: pathlib.Path, prefix: str, arch: str | None = None) -> set[str]:
    return {n for n in exports(path, arch) if re.fullmatch(prefix + r"[A-Z]\w*", n)}
