"""The README's measured tables equal a fresh run of what they report (scripts/readme_tables.py).

The runs are deterministic (seeded noise, fixed steps), so a table that differs is stale: the fix is
`scripts/readme_tables.py --write` after the change that moved the figure, never a looser test.
"""
import pathlib
import subprocess
import sys

ROOT = pathlib.Path(__file__).resolve().parents[2]


def test_readme_tables_match_fresh_runs():
    done = subprocess.run([sys.executable, str(ROOT / "scripts" / "readme_tables.py"), "--check"],
                          cwd=ROOT, capture_output=True, text=True)
    assert done.returncode == 0, done.stdout + done.stderr
