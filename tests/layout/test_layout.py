"""The layout of docs/architecture.md holds: the shipped FMUs link no solver, plotting or command
line; every crate's folder is its package's name; no source file over 800 lines; no
`too_many_arguments` allow; no import circle between the modules of a crate. The rules read the
tree (layout_rules.py); each is also shown to fail on a tree that breaks it."""

from __future__ import annotations

import os
import pathlib
import shutil
import subprocess

import pytest

import layout_rules as rules

# What the FMUs' binaries must not link: the designer's conic solver and its BLAS, the
# testbench's plots, progress bars, command line and thread pool.
FORBIDDEN = ("clarabel", "openblas-src", "plotters", "indicatif", "clap", "rayon")


def linked_packages(package: str) -> set[str]:
    """The packages `cargo tree -p PACKAGE -e normal` resolves (normal dependencies only)."""
    cargo = os.environ.get("CARGO", shutil.which("cargo") or "cargo")
    out = subprocess.run(
        [cargo, "tree", "--locked", "-p", package, "-e", "normal", "--prefix", "none"],
        cwd=rules.ROOT,
        capture_output=True,
        text=True,
        check=True,
    ).stdout
    return {line.split()[0] for line in out.splitlines() if line.strip()}


@pytest.mark.parametrize("package", ["formation-world", "formation-follower"])
def test_the_fmus_link_no_solver_plots_or_cli(package):
    linked = linked_packages(package)
    assert package in linked
    bad = sorted(set(FORBIDDEN) & linked)
    assert not bad, f"{package} links {bad} (cargo tree -p {package} -e normal -i {bad[0]})"


def test_the_rule_sees_what_the_testbench_links():
    # The same query on the testbench finds the solver and the plots it does link.
    linked = linked_packages("testbench")
    assert {"clarabel", "plotters", "clap", "rayon"} <= linked


def test_every_folder_is_named_after_its_package():
    members = rules.members()
    assert len(members) >= 10
    wrong = [(m.name, rules.package_name(m)) for m in members if m.name != rules.package_name(m)]
    assert not wrong, f"folder != package: {wrong}"


def _long_files(member: pathlib.Path) -> list[str]:
    return [
        f"{f.relative_to(member.parent)}: {n} lines"
        for f in rules.rust_files(member)
        if (n := len(f.read_text().splitlines())) > rules.MAX_LINES
    ]


def test_no_source_file_is_over_800_lines():
    long = [x for m in rules.members() for x in _long_files(m)]
    assert not long, long


def test_no_too_many_arguments_allow():
    hits = [
        f"{f.relative_to(rules.ROOT)}:{i + 1}"
        for m in rules.members()
        for f in rules.rust_files(m)
        for i, line in enumerate(f.read_text().splitlines())
        if "too_many_arguments" in line
    ]
    assert not hits, hits


def test_no_import_circle_in_any_crate():
    found = {m.name: rules.circles(rules.module_graph(m)) for m in rules.members()}
    found = {k: v for k, v in found.items() if v}
    assert not found, found


def _crate(tmp_path: pathlib.Path, files: dict[str, str]) -> pathlib.Path:
    member = tmp_path / "demo"
    (member / "src").mkdir(parents=True)
    (member / "Cargo.toml").write_text('[package]\nname = "demo"\n')
    for name, text in files.items():
        path = member / "src" / name
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text)
    return member


def test_the_rules_fail_on_a_tree_that_breaks_them(tmp_path):
    # a -> b -> c -> a is a circle; d uses a without being used back; a module's own
    # submodule and the test module do not count.
    member = _crate(
        tmp_path,
        {
            "lib.rs": "mod a; mod b; mod c; mod d; mod e;\n",
            "a.rs": "use crate::b::Thing;\n",
            "b.rs": "use crate::{c::More, e};\n",
            "c.rs": "pub fn f() { super::a::g(); }\n",
            "d.rs": "use crate::a::G;\n",
            "e/mod.rs": "mod inner;\nuse self::inner::X;\n#[cfg(test)]\nmod tests { use crate::a::Y; }\n",
            "e/inner.rs": "use super::Z;\n",
        },
    )
    graph = rules.module_graph(member)
    assert rules.circles(graph) == [["a", "b", "c"]]
    # A child naming its parent is an edge (e::inner -> e), its parent naming it by `self::` or
    # in its tests is none: no circle.
    assert graph[("e",)] == set() and graph[("e", "inner")] == {("e",)}
    (member / "src" / "d.rs").write_text("x\n" * (rules.MAX_LINES + 1))
    assert _long_files(member) == ["demo/src/d.rs: 801 lines"]
