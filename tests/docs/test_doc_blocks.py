"""The doc runner: every fenced shell block of README.md and docs/*.md runs, so a doc cannot drift.

`make test-docs` (part of `make test`, after the FMU and the world FMU are built) runs this module;
plain `pytest tests` skips it (it is gated on DOC_RUNNER=1 so it does not run twice in `make test`).

The rules (docs/architecture.md, "The doc runner"):

- A shell block is a fence whose info string starts with sh, bash, console or shell. The docs are
  read when the tests run (they are being edited), never from a snapshot.
- Each block runs as one script under `bash -e`, with a per-block timeout (DOC_RUNNER_TIMEOUT
  seconds, default 120). A ```console block runs its `$ ` lines (a trailing backslash continues a
  command); its other lines are output and are not run.
- The blocks of one file run in order, in one scratch folder per file: it links every top-level
  entry of the repository (the sources, models/, the built target/release and target/fmu) but
  has fresh, empty output folders (run/, sweep/, sweep-gains/, platoon/) and its own target/ with
  links to the built folders. So a block may use what `make test`'s prerequisites build (the
  binaries, the FMU, the world FMU) and what an earlier block of its file wrote, and its outputs go
  to the scratch folder. `designer` and `testbench` without a path are the release binaries
  (target/release is first on PATH); `make` runs in the repository itself (`make -C`), whose
  outputs are the build's own (git-ignored target/ and run/), and only the targets of
  MAKE_TARGETS (the prerequisites, already built: quick); `make test` would run this runner
  again and is refused like `make demo`, the benchmarks and `make clean`.
- The tree stays clean: the last test fails if a new untracked (not ignored) file appeared in
  the repository while the blocks ran (a file created by hand during the run counts too).
- A block that cannot run here is skipped by a comment on the line before its fence,
  `<!-- doc-runner: skip: REASON -->`, and the reason is required. Skips are for `make demo` /
  `make test` themselves, a cluster, or runs of minutes.
- A fence without a language that holds commands would escape the runner: it is an error too
  (fence commands as sh, other text as text).
"""
import os
import re
import shutil
import signal
import subprocess
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
SHELL_LANGS = ("sh", "bash", "console", "shell")
TIMEOUT = float(os.environ.get("DOC_RUNNER_TIMEOUT", "120"))
# Output folders a doc command may write: fresh and empty in each scratch folder.
OUTPUT_DIRS = ("run", "sweep", "sweep-gains", "platoon")
SKIP = re.compile(r"<!--\s*doc-runner:\s*skip\s*(?::\s*(?P<reason>.*?))?\s*-->")
FENCE = re.compile(r"^(?P<indent>\s*)(?P<fence>`{3,}|~{3,})\s*(?P<info>[^`]*)$")
# The start of a line that is a command of this project (for unlabelled fences).
COMMAND = re.compile(r"^\s*(\$ )?(target/release/|make\b|testbench\b|designer\b|cargo\b|\./scripts/)")

if os.environ.get("DOC_RUNNER") != "1":
    pytest.skip("the doc runner runs in `make test-docs` (DOC_RUNNER=1)", allow_module_level=True)


@dataclass
class Block:
    """One fenced block: where it is, its language, its lines, the skip before it."""

    doc: Path
    line: int  # 1-based line of the opening fence
    lang: str
    lines: list = field(default_factory=list)
    skip: str | None = None  # the reason, "" when the marker has none
    marker_line: int | None = None

    @property
    def where(self):
        return f"{shown(self.doc)}:{self.line}"

    def script(self):
        """The block as a bash script whose line i + 1 is the block's line i (for error lines)."""
        if self.lang != "console":
            return "\n".join(self.lines)
        out, continuing = [], False
        for text in self.lines:
            if text.startswith("$ ") or continuing:
                command = text[2:] if text.startswith("$ ") and not continuing else text
                out.append(command)
                continuing = command.rstrip().endswith("\\")
            else:
                out.append("")  # output, not run
        return "\n".join(out)


def shown(doc):
    """A doc's path as the reports write it: relative to the repository when inside it."""
    try:
        return str(doc.relative_to(ROOT))
    except ValueError:
        return str(doc)


def docs():
    """README.md and docs/*.md, as they are now."""
    return [ROOT / "README.md"] + sorted((ROOT / "docs").glob("*.md"))


def blocks(doc):
    """Every fenced block of a Markdown file, with the skip marker on the line before it."""
    text = doc.read_text(encoding="utf-8").splitlines()
    found, open_block, prev = [], None, None
    for i, line in enumerate(text, start=1):
        m = FENCE.match(line)
        if open_block is None:
            if m:
                info = m["info"].strip().split()
                open_block = Block(doc, i, info[0].lower() if info else "")
                open_block.fence, open_block.indent = m["fence"], len(m["indent"])
                if prev is not None and (s := SKIP.fullmatch(text[prev - 1].strip())):
                    open_block.skip = s["reason"] or ""
                    open_block.marker_line = prev
            elif line.strip():
                prev = i
        elif m and m["fence"][0] == open_block.fence[0] and len(m["fence"]) >= len(open_block.fence) \
                and not m["info"].strip():
            found.append(open_block)
            open_block, prev = None, None
        else:
            cut = len(line) - len(line.lstrip())
            open_block.lines.append(line[min(cut, open_block.indent):])
    return found


def stray_markers(doc):
    """Skip markers that are not on the line before a shell fence (stale or misplaced)."""
    text = doc.read_text(encoding="utf-8").splitlines()
    used = {b.marker_line for b in blocks(doc) if b.lang in SHELL_LANGS}
    return [i for i, line in enumerate(text, start=1)
            if SKIP.fullmatch(line.strip()) and i not in used]


def shell_blocks():
    return [b for d in docs() for b in blocks(d) if b.lang in SHELL_LANGS]


def untracked():
    """The repository's untracked, not ignored files (what a doc command must not add)."""
    out = subprocess.run(["git", "-C", str(ROOT), "ls-files", "--others", "--exclude-standard"],
                         capture_output=True, text=True, check=True).stdout
    return set(out.splitlines())


UNTRACKED_BEFORE = untracked()


@pytest.fixture(scope="module")
def scratch():
    """One scratch folder per doc file (blocks of a file share it, in order)."""
    made, base = {}, Path(tempfile.mkdtemp(prefix="doc-runner-"))

    def folder(doc):
        if doc not in made:
            w = base / doc.stem
            w.mkdir()
            for entry in ROOT.iterdir():
                if entry.name in OUTPUT_DIRS or entry.name in ("target", ".git"):
                    continue
                (w / entry.name).symlink_to(entry)
            for out in OUTPUT_DIRS:
                (w / out).mkdir()
            (w / "target").mkdir()
            for built in (ROOT / "target").iterdir() if (ROOT / "target").is_dir() else []:
                (w / "target" / built.name).symlink_to(built)
            made[doc] = w
        return made[doc]

    yield folder
    shutil.rmtree(base, ignore_errors=True)


# The make targets a block may run (in the repository: what `make test`'s prerequisites already
# built, so they are quick); any other (`make test` itself, which would run this runner again,
# `make demo`, the benchmarks, `make clean`) is refused with the way out: a skip marker.
MAKE_TARGETS = ("setup", "build", "fmu", "world", "design")

# The script's prelude: one line, so a block's line i is the script's line i + 1.
PRELUDE = ("make() { local t; for t in \"$@\"; do case \" $DOC_RUNNER_MAKE \" in *\" $t \"*) ;; *) "
           "echo \"doc-runner: make $t is not run here (only: $DOC_RUNNER_MAKE): mark the block "
           "<!-- doc-runner: skip: REASON -->\" >&2; "
           "echo \"doc-runner: exit 1 at block line $((BASH_LINENO[0] - 1)): make $*\" >&2; "
           "exit 1;; esac; done; "
           "command make -C \"$DOC_RUNNER_ROOT\" \"$@\"; }; "
           "trap 'echo \"doc-runner: exit $? at block line $((LINENO - 1)): $BASH_COMMAND\" >&2' ERR")


def run_block(block, cwd):
    env = dict(os.environ)
    env["PATH"] = f"{ROOT / 'target' / 'release'}{os.pathsep}{env.get('PATH', '')}"
    env["DOC_RUNNER_ROOT"] = str(ROOT)
    env["DOC_RUNNER_MAKE"] = " ".join(MAKE_TARGETS)
    script = PRELUDE + "\n" + block.script() + "\n"
    proc = subprocess.Popen(["bash", "-e", "-c", script, f"doc-runner {block.where}"], cwd=cwd,
                            env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                            start_new_session=True)
    timed_out = False
    try:
        out, _ = proc.communicate(timeout=TIMEOUT)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        out, _ = proc.communicate()
        timed_out = True
    if timed_out:
        pytest.fail(f"{block.where}: the block ran over the doc runner's {TIMEOUT:.0f} s timeout "
                    f"(a run of minutes gets a skip marker with its reason)\n"
                    f"--- output (last lines) ---\n{tail(out)}", pytrace=False)
    return proc.returncode, out


def tail(text, lines=40):
    kept = text.splitlines()[-lines:]
    return "\n".join(kept)


def failing_command(block, out):
    """file:line and the text of the command the ERR trap named."""
    m = re.findall(r"doc-runner: exit \d+ at block line (\d+): (.*)", out)
    if not m:
        return block.where, "(the block)"
    offset, command = int(m[-1][0]), m[-1][1]
    return f"{shown(block.doc)}:{block.line + offset}", command


@pytest.mark.parametrize("block", shell_blocks(), ids=lambda b: b.where)
def test_shell_block_runs(block, scratch):
    if block.skip is not None:
        assert block.skip.strip(), f"{block.where}: a doc-runner skip needs a reason " \
                                   "(`<!-- doc-runner: skip: REASON -->`)"
        pytest.skip(f"{block.where}: {block.skip}")
    rc, out = run_block(block, scratch(block.doc))
    if rc != 0:
        where, command = failing_command(block, out)
        pytest.fail(f"{where}: `{command}` failed (exit {rc}) in the block of {block.where}\n"
                    f"--- output (last lines) ---\n{tail(out)}", pytrace=False)


@pytest.mark.parametrize("doc", docs(), ids=lambda d: str(d.relative_to(ROOT)))
def test_no_unlabelled_fence_holds_commands_and_every_skip_marker_has_its_block(doc):
    problems = []
    for b in blocks(doc):
        if b.lang == "":
            commands = [line for line in b.lines if COMMAND.match(line)]
            if commands:
                problems.append(f"{b.where}: a fence without a language holds commands "
                                f"(`{commands[0].strip()}`): fence it as sh to run it, or as text")
    for line in stray_markers(doc):
        problems.append(f"{doc.relative_to(ROOT)}:{line}: a doc-runner marker not on the line "
                        "before a shell fence")
    assert not problems, "\n".join(problems)


SYNTHETIC = """# A doc

Text.

```sh
echo one > one.txt   # a comment
test -s one.txt
```

```console
$ echo two \\
    three
two three
$ cat one.txt
one
```

<!-- doc-runner: skip: needs a Slurm cluster -->
```bash
exit 7
```

<!-- doc-runner: skip -->
```sh
true
```

```toml
x = 1
```

```sh
true
false
true
```

```sh
true
make demo
```

```
target/release/designer --help
```
"""


def test_the_runner_on_a_synthetic_doc(tmp_path):
    """The runner itself: fences, console prompts, skips, the failing line, make's guard."""
    doc = tmp_path / "synthetic.md"
    doc.write_text(SYNTHETIC)
    found = blocks(doc)
    assert [(b.line, b.lang) for b in found] == [
        (5, "sh"), (10, "console"), (19, "bash"), (24, "sh"), (28, "toml"), (32, "sh"), (38, "sh"),
        (43, "")]
    ok, console, slurm, no_reason, _, failing, make_demo, unlabelled = found
    assert (slurm.skip, slurm.marker_line) == ("needs a Slurm cluster", 18)
    assert no_reason.skip == ""  # a marker without a reason: the test of the block fails
    assert ok.skip is None and console.skip is None
    # A console block runs its $ lines (with the continuation), not its output lines.
    assert console.script().split("\n") == ["echo two \\", "    three", "", "cat one.txt", ""]
    work = tmp_path / "work"
    work.mkdir()
    assert run_block(ok, work)[0] == 0 and (work / "one.txt").read_text() == "one\n"
    rc, out = run_block(console, work)
    assert rc == 0 and out.splitlines() == ["two three", "one"]
    rc, out = run_block(failing, work)
    assert rc == 1
    assert failing_command(failing, out) == (f"{doc}:34", "false")
    rc, out = run_block(make_demo, work)
    assert rc == 1 and "make demo is not run here" in out, out
    assert failing_command(make_demo, out) == (f"{doc}:40", "make demo")
    # The unlabelled fence holds a command; a marker must stay next to its fence.
    assert unlabelled.lang == "" and COMMAND.match(unlabelled.lines[0])
    assert stray_markers(doc) == []
    doc.write_text(SYNTHETIC.replace("```bash\nexit 7", "Some text.\n```bash\nexit 7"))
    assert stray_markers(doc) == [18]


def test_the_blocks_left_no_file_in_the_tree():
    """Runs last (pytest keeps the file's order): the doc commands wrote only to scratch folders."""
    added = sorted(untracked() - UNTRACKED_BEFORE)
    assert not added, f"doc blocks wrote into the repository: {added}"
