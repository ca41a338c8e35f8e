"""The layout's rules, read from the tree (docs/architecture.md): every workspace member's folder
is named after its package, no source file is longer than MAX_LINES, no `too_many_arguments`
allow, and no module of a crate imports (through a chain) a module that imports it back."""

from __future__ import annotations

import pathlib
import re

ROOT = pathlib.Path(__file__).resolve().parents[2]
CRATES = ROOT / "crates"
MAX_LINES = 800

_PATH = re.compile(r"(?<!\$)\b(crate|super)((?:::[A-Za-z_][A-Za-z0-9_]*)+)")


def members() -> list[pathlib.Path]:
    return sorted(p.parent for p in CRATES.glob("*/Cargo.toml"))


def package_name(member: pathlib.Path) -> str:
    text = (member / "Cargo.toml").read_text()
    m = re.search(r'^\[package\][^\[]*?^name\s*=\s*"([^"]+)"', text, re.M | re.S)
    assert m, f"{member}/Cargo.toml has no [package] name"
    return m.group(1)


def rust_files(member: pathlib.Path) -> list[pathlib.Path]:
    return sorted(p for p in member.rglob("*.rs") if "target" not in p.parts)


def _module_of(src: pathlib.Path, f: pathlib.Path) -> tuple[str, ...]:
    """`src/a/b.rs` and `src/a/b/mod.rs` are module ("a", "b"); lib.rs/main.rs the root ()."""
    rel = f.relative_to(src).with_suffix("")
    parts = rel.parts
    if parts[-1] in ("mod", "lib", "main"):
        parts = parts[:-1]
    return tuple(parts)


def _strip_comments(text: str) -> str:
    text = re.sub(r"/\*.*?\*/", "", text, flags=re.S)
    return "\n".join(line.split("//", 1)[0] for line in text.splitlines())


def _strip_tests(text: str) -> str:
    """The module's text without its `#[cfg(test)] mod tests { ... }` (tests may use anything)."""
    i = text.find("#[cfg(test)]")
    return text if i < 0 else text[:i]


def _inline_modules_as_self(text: str) -> str:
    """`super::` inside an inline `mod name { ... }` names the file's own module: written as
    `self::` so that it is no edge."""
    out, i = [], 0
    for m in re.finditer(r"\bmod\s+\w+\s*\{", text):
        if m.start() < i:
            continue
        depth, j = 0, m.end() - 1
        while j < len(text):
            depth += {"{": 1, "}": -1}.get(text[j], 0)
            if depth == 0:
                break
            j += 1
        out.append(text[i : m.end()])
        out.append(text[m.end() : j].replace("super::", "self::"))
        i = j
    out.append(text[i:])
    return "".join(out)


def module_graph(member: pathlib.Path) -> dict[tuple[str, ...], set[tuple[str, ...]]]:
    """The edges module -> module of a crate's `src/`: every `crate::a::b` or `super::x` path,
    resolved to the longest module it names."""
    src = member / "src"
    # The library's modules (a binary beside it, src/main.rs or src/bin/, is a crate of its own).
    files = [
        f
        for f in rust_files(src)
        if "bin" not in f.relative_to(src).parts
        and not (f == src / "main.rs" and (src / "lib.rs").exists())
    ]
    mods = {_module_of(src, f): f for f in files}
    graph: dict[tuple[str, ...], set[tuple[str, ...]]] = {m: set() for m in mods}
    for mod, f in mods.items():
        text = _inline_modules_as_self(_strip_tests(_strip_comments(f.read_text())))
        # `use crate::{a, b::c}` groups: expand the first level.
        for base, group in re.findall(r"(?<!\$)\b(crate|super)::\{([^}]*)\}", text):
            for item in group.split(","):
                item = item.strip().split(" as ")[0]
                if item:
                    text += f"\n{base}::{item}"
        for base, tail in _PATH.findall(text):
            names = tail.strip(":").split("::")
            start = () if base == "crate" else mod[:-1]
            while names and names[0] == "super":
                start, names = start[:-1], names[1:]
            target = start
            for n in names:
                if target + (n,) in mods:
                    target = target + (n,)
                else:
                    break
            if target != mod:
                graph[mod].add(target)
    return graph


def circles(graph: dict[tuple[str, ...], set[tuple[str, ...]]]) -> list[list[str]]:
    """The strongly connected components with more than one module (Tarjan)."""
    index: dict = {}
    low: dict = {}
    stack: list = []
    on: set = set()
    out: list[list[str]] = []
    counter = [0]

    def visit(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in graph.get(v, ()):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append("::".join(w))
                if w == v:
                    break
            if len(comp) > 1:
                out.append(sorted(comp))

    for v in graph:
        if v not in index:
            visit(v)
    return out


if __name__ == "__main__":
    for m in members():
        for c in circles(module_graph(m)):
            print(f"{m.name}: {' <-> '.join(c)}")
        for f in rust_files(m):
            n = len(f.read_text().splitlines())
            if n > MAX_LINES:
                print(f"{f.relative_to(ROOT)}: {n} lines")
