"""The replay in report.html (docs/testbench.md, "The replay"), in headless chromium: the page
loads with no console error and no request but its own file:// files and data: URLs; moving
the slider to frame k draws the robots where trajectory.csv has them at that frame's time;
hovering and clicking a robot shows its values. Screenshots for the docs go to
run/screenshots/. Also the size and load time of a 1000-robot run's page."""

import csv
import json
import pathlib
import re
import subprocess
import time

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
SCREENSHOTS = ROOT / "run" / "screenshots"
# Positions are embedded rounded to 0.1 mm; trajectory.csv keeps more digits.
POS_TOL = 2e-4


def shortened(src: pathlib.Path, dst: pathlib.Path, duration: float) -> pathlib.Path:
    """A copy of scenario `src` with its duration (and any steady_from) cut to `duration`."""
    text = src.read_text()
    text = re.sub(r"(?m)^duration = .*$", f"duration = {duration}", text)
    text = re.sub(r"(?m)^steady_from = .*$", f"steady_from = {duration / 2}", text)
    dst.write_text(text)
    return dst


def platoon_toml(n: int, duration: float) -> str:
    """`testbench bench`'s generated platoon (crates/testbench/src/bench.rs `platoon_toml`): n robots
    in a chain on the ramp at 0.05 m/s, 0.5 m apart."""
    k = "[[-19.7203, 0.0, -47.1743, 0.0], [0.0, -19.7203, 0.0, -47.1743]]"
    s = (f'name = "platoon{n}"\nseed = 1\nduration = {duration}\nphysics_step = 0.001\n'
         'control_period = 0.01\nplant = "rapier"\n\n[reference]\nkind = "ramp"\n'
         'start = [0.0, 0.0]\nvelocity = [0.05, 0.0]\n\n[certify]\nmethod = "theorem1"\n'
         'alpha = 0.8\nrho = 0.04\neps0 = 1e-6\ntheorem1 = { s_max = 63.0 }\n')
    for i in range(n):
        s += f'\n[[robots]]\nname = "r{i}"\nx = {-0.5 * i!r}\ny = 0.0\ntheta = 0.0\nv = 0.05\nK = {k}\n'
        if i > 0:
            s += f'leader = "r{i - 1}"\nd0 = [-0.5, 0.0]\n'
        if i == n - 1:
            s += "body = { accel_limit = 1.0 }\n"
    return s


def run(testbench, scenario: pathlib.Path, out: pathlib.Path) -> pathlib.Path:
    subprocess.run([testbench, "run", str(scenario), "--out", str(out)], check=True,
                   capture_output=True, cwd=ROOT)
    return out


def trajectory_at(out: pathlib.Path):
    """trajectory.csv as {(time string, robot): (t, x, y)}."""
    rows = {}
    with open(out / "trajectory.csv", newline="") as f:
        for r in csv.DictReader(f):
            rows.setdefault(float(r["t"]), {})[r["robot"]] = (float(r["x"]), float(r["y"]))
    return rows


class Page:
    """A report.html opened in the session's browser, with what it logged and requested."""

    def __init__(self, ctx, html: pathlib.Path):
        self.page = ctx.new_page()
        self.errors, self.requests = [], []
        self.page.on("console", lambda m: self.errors.append(m.text) if m.type == "error" else None)
        self.page.on("pageerror", lambda e: self.errors.append(str(e)))
        self.page.on("request", lambda r: self.requests.append(r.url))
        t0 = time.perf_counter()
        # Not waiting for the load event: a large run has thousands of PNGs below the replay.
        self.page.goto(html.as_uri(), wait_until="commit")
        self.page.wait_for_function("window.replay && window.replay.ready")
        self.load_seconds = time.perf_counter() - t0
        self.html = html

    def foreign_requests(self):
        """Every request that is neither a file of the run's folder nor a data: URL."""
        own = self.html.parent.as_uri() + "/"
        return [u for u in self.requests if not (u.startswith(own) or u.startswith("data:"))]

    def slide_to(self, k: int):
        """Moves the slider to frame k as a user would: its value, then an input event."""
        self.page.eval_on_selector(
            "#replay-slider",
            "(s, k) => { s.value = String(k); s.dispatchEvent(new Event('input')); }", k)
        return self.page.evaluate("({t: window.replay.t, robots: window.replay.robots})")


def check_positions(pg: Page, out: pathlib.Path, frames):
    """Each frame's drawn positions are trajectory.csv's at that frame's time."""
    rows = trajectory_at(out)
    times = sorted(rows)
    seen = set()
    for k in frames:
        state = pg.slide_to(k)
        t = min(times, key=lambda s: abs(s - state["t"]))
        assert abs(t - state["t"]) < 1e-6, (t, state["t"])
        for r in state["robots"]:
            x, y = rows[t][r["name"]]
            assert abs(r["x"] - x) <= POS_TOL and abs(r["y"] - y) <= POS_TOL, (k, r, x, y)
        seen.add(tuple((r["x"], r["y"]) for r in state["robots"]))
    assert len(seen) == len(frames), "the slider moves the robots"


def check_details(pg: Page, robot: int, name: str):
    """Hovering robot `robot` names it with its ||e_p|| and commands; a click keeps it."""
    pg.page.locator("#replay-arena").scroll_into_view_if_needed()
    p = pg.page.evaluate(f"window.replay.clientPoint({robot})")
    pg.page.mouse.move(p["x"], p["y"])
    text = pg.page.inner_text("#replay-info")
    assert text.startswith(name + " at t = "), text
    for part in ("||e_p|| = ", "a = ", "omega = ", "limits: "):
        assert part in text, text
    pg.page.mouse.click(p["x"], p["y"])
    pg.page.mouse.move(1, 1)
    assert pg.page.inner_text("#replay-info").startswith(name + " at t = ")


def test_example2_replay(testbench, browser_context, tmp_path):
    sc = shortened(ROOT / "models" / "example2.toml", tmp_path / "example2.toml", 20.0)
    out = run(testbench, sc, tmp_path / "out")
    pg = Page(browser_context, out / "report.html")
    assert pg.errors == []
    assert pg.foreign_requests() == []
    frames = pg.page.evaluate("window.replay.frames")
    assert 30 <= frames <= 300
    check_positions(pg, out, [0, frames // 3, frames - 1])
    pg.slide_to(frames // 2)
    check_details(pg, 1, "follower1")
    assert "bound 9.108e-3 m, sampled 6.761e-3 m" in pg.page.inner_text("#replay-info")
    # The tables: the sampled bound, the pre-flight verdict, "none" for absent limits.
    html = (out / "report.html").read_text()
    assert "sampled bound [m]" in html and "pre-flight verdict" in html
    assert "1.0000e6" not in html and "<td>none</td>" in html
    SCREENSHOTS.mkdir(parents=True, exist_ok=True)
    pg.page.locator("#replay").screenshot(path=str(SCREENSHOTS / "example2.png"))
    assert pg.errors == [] and pg.foreign_requests() == []
    pg.page.close()


def test_platoon_replay(testbench, browser_context, tmp_path):
    sc = shortened(ROOT / "models" / "platoon_designed.toml", tmp_path / "platoon.toml", 10.0)
    out = run(testbench, sc, tmp_path / "out")
    pg = Page(browser_context, out / "report.html")
    assert pg.errors == [] and pg.foreign_requests() == []
    frames = pg.page.evaluate("window.replay.frames")
    check_positions(pg, out, [0, frames // 2, frames - 1])
    # Play runs the frames forward by itself.
    pg.slide_to(0)
    pg.page.select_option("#replay-speed", "60")
    pg.page.click("#replay-play")
    pg.page.wait_for_function("window.replay.frame > 0")
    pg.page.click("#replay-play")
    names = pg.page.evaluate("window.replay.names")
    check_details(pg, 5, names[5])
    SCREENSHOTS.mkdir(parents=True, exist_ok=True)
    pg.page.locator("#replay").screenshot(path=str(SCREENSHOTS / "platoon.png"))
    assert pg.errors == [] and pg.foreign_requests() == []
    pg.page.close()


@pytest.mark.parametrize("robots", [1000])
def test_large_run_stays_within_budget(testbench, browser_context, tmp_path, robots):
    """A 1000-robot run (2 s here; the frame count and so the page size depend on the robots,
    not on the duration) keeps its page within budget and opens in a few seconds."""
    sc = tmp_path / "platoon.toml"
    sc.write_text(platoon_toml(robots, 2.0))
    out = run(testbench, sc, tmp_path / "out")
    html = out / "report.html"
    size = html.stat().st_size
    pg = Page(browser_context, html)
    assert pg.errors == [] and pg.foreign_requests() == []
    assert pg.page.evaluate("window.replay.frames") == 100
    print(f"\n{robots} robots: report.html {size / 1e6:.2f} MB, ready after {pg.load_seconds:.2f} s "
          f"(in-page: viewer started {pg.page.evaluate('window.replay.startMs'):.0f} ms, data parsed "
          f"{pg.page.evaluate('window.replay.parsedMs'):.0f} ms, ready {pg.page.evaluate('window.replay.loadMs'):.0f} ms)")
    assert size < 12e6
    assert pg.load_seconds < 10
    pg.page.close()
