"""Example 2 as a standard co-simulation (issue 11): `testbench export-ssp models/example2.toml`
(the world FMU of the scenario plus one FormationFollower per robot, the scenario's gains, offsets
and limits as SSV parameter sets) run in every importer, against `testbench run` on the same
scenario and seed (rapier plant, 6000 steps of h = 0.01).

- fmpy's master loop in the testbench's exchange (Gauss-Seidel) and the container FMU (world first,
  sequential) reproduce trajectory.csv bit for bit;
- libcosim equals fmpy's Jacobi master loop (the same exchange), and both, and fmpy's simulate_ssp,
  stay within the one-step-delay tolerance of docs/ssp.md of the testbench's trajectory;
- in every importer's run each follower's true ||e_p|| stays below its certified bound over the
  scenario's steady window.

trajectory.csv row k holds the state at t_k before step k; the harness' column k holds the value
after step k, at t_{k+1}: run column k is compared with trajectory row k + 1."""

import csv
import json
import math
import subprocess

import numpy as np
import pytest

import cosim
from ssp_support import ROOT, TESTBENCH, WORLD_LIB

SCENARIO = ROOT / "models" / "example2.toml"
STATE = ["x", "y", "theta", "v"]
REL = ["rel_x", "rel_y", "rel_vx", "rel_vy"]


def tb(*args):
    return subprocess.run([str(TESTBENCH), *map(str, args)], check=True, capture_output=True, text=True)


@pytest.fixture(scope="module")
def example2(fmu_path, tmp_path_factory):
    """testbench run's trajectory and summary, and the exported package (.ssp, folder, container
    JSON) of the same scenario with the same controller FMU."""
    d = tmp_path_factory.mktemp("example2")
    tb("run", SCENARIO, "--out", d / "run", "--no-plots", "--fmu", fmu_path, "--plant", "rapier")
    tb("export-ssp", SCENARIO, "-o", d / "example2.ssp", "--fmu", fmu_path, "--lib", WORLD_LIB,
       "--folder", d / "example2", "--container-json", d / "container" / "example2.json")
    summary = json.loads((d / "run" / "summary.json").read_text())
    robots = [r["name"] for r in summary["robots"]]
    with open(d / "run" / "trajectory.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    steps = summary["steps"]
    assert len(rows) == steps * len(robots)
    traj = {r: {c: np.array([float(rows[k * len(robots) + i][c]) for k in range(steps)])
                for c in STATE + ["e_px", "e_py"]}
            for i, r in enumerate(robots)}
    return dict(dir=d, ssp=d / "example2.ssp", folder=d / "example2",
                json=d / "container" / "example2.json", summary=summary, robots=robots,
                traj=traj, h=summary["control_period"], steps=steps)


def controllers(ex):
    """Each robot's controller as the package binds it (its SSV, read back by fmpy's reader)."""
    bound = cosim.validate(ex["folder"])
    world = ex["folder"] / "resources" / "FormationFollower.fmu"
    return {r: (str(world), bound[f"{r}_ctrl"]) for r in ex["robots"]}, bound["world"]


def master(ex, scheme, extra=()):
    ctrls, world_params = controllers(ex)
    names = [f"{r}.{v}" for r in ex["robots"] for v in STATE + REL + ["e_px", "e_py"]] + list(extra)
    return cosim.run_master_loop(str(ex["folder"] / "resources" / "FormationWorld.fmu"), ctrls,
                                 ex["h"], ex["steps"], scheme=scheme, world_params=world_params,
                                 outputs=names)


def deviation(ex, run, robot, prefix=""):
    """max_k |p_run(t_{k+1}) - p_testbench(t_{k+1})| over the run (m)."""
    t = ex["traj"][robot]
    dx = run[f"{prefix}{robot}.x"][:-1] - t["x"][1:]
    dy = run[f"{prefix}{robot}.y"][:-1] - t["y"][1:]
    return float(np.max(np.hypot(dx, dy)))


def assert_bounds_hold(ex, run, prefix=""):
    """Every follower's true ||e_p|| in `run` below its certified bound over the steady window."""
    h = ex["h"]
    for f in ex["summary"]["followers"]:
        w = f["steady_window"]
        k0 = int(round(w["from"] / h))  # run column k is t_{k+1}
        e_p = np.hypot(run[f"{prefix}{f['name']}.e_px"], run[f"{prefix}{f['name']}.e_py"])[k0 - 1:]
        assert f["bound"] is not None
        assert e_p.max() < f["bound"], (f["name"], float(e_p.max()), f["bound"])


def delay_tolerance(ex, gs, robot, params):
    """docs/ssp.md: a one-step measurement delay changes the command by at most
    |du| <= |K| max_k |y_k - y_{k-1}| (d(t_k) cancels), and the position by at most
    sqrt(2) |du| L1, with L1 the integral of |impulse response| of e'' = kv e' + kp e + w
    (per axis of (8)-(9), 1/|kp| when overdamped), computed here; plus the leader's own deviation."""
    K = np.array([[params[f"K[{i},{j}]"] for j in range(1, 5)] for i in (1, 2)])
    assert K[0, 1] == K[1, 0] == K[0, 3] == K[1, 2] == 0 and K[0, 0] == K[1, 1] and K[0, 2] == K[1, 3]
    kp, kv = K[0, 0], K[0, 2]
    y = np.stack([gs[f"{robot}.{v}"] for v in REL], axis=1)
    dy = float(np.max(np.linalg.norm(np.diff(y, axis=0), axis=1)))
    # Impulse response of e'' = kv e' + kp e (e(0) = 0, e'(0) = 1), semi-implicit Euler at
    # 1e-4 s over 40 time constants of its slowest pole.
    slowest = min(abs(np.roots([1.0, -kv, -kp]).real))
    dt, e, v, l1 = 1e-4, 0.0, 1.0, 0.0
    for _ in range(int(40.0 / slowest / dt)):
        v += dt * (kv * v + kp * e)
        e += dt * v
        l1 += dt * abs(e)
    # Plus a rounding floor: the runs compute the same law at times that differ in the last bits
    # (libcosim passes t in integer ns); over 6000 steps at positions of a few m that stays far
    # below 1e-12 m (the leader, which barely moves off its reference, measured 1e-13 m).
    return math.sqrt(2) * np.linalg.norm(K, 2) * dy * l1 + 1e-12


def test_the_package_validates_and_binds_the_scenarios_parameters(example2):
    bound = cosim.validate(example2["ssp"])
    assert bound == cosim.validate(example2["folder"])
    assert bound["world"] == {"seed": example2["summary"]["seed"], "plant": 1}
    for r in example2["summary"]["robots"]:
        p = bound[f"{r['name']}_ctrl"]
        assert [p[f"K[{i},{j}]"] for i in (1, 2) for j in range(1, 5)] == sum(r["params"]["K"], [])
        for k in ("d_x0", "d_xf", "d_y0", "d_yf", "lambda_d", "v_min", "u_max", "a_max", "omega_max"):
            assert p[k] == r["params"][k], (r["name"], k)


def test_gauss_seidel_master_loop_is_testbench_run_bit_for_bit(example2):
    gs = master(example2, "gauss-seidel")
    for r in example2["robots"]:
        for c in STATE:
            got, want = gs[f"{r}.{c}"][:-1], example2["traj"][r][c][1:]
            bad = np.flatnonzero(got != want)
            assert bad.size == 0, f"{r}.{c} differs first at step {bad[0] + 1}: {got[bad[0]]!r} != {want[bad[0]]!r}"
    assert_bounds_hold(example2, gs)


def test_container_fmu_world_first_is_testbench_run_bit_for_bit(example2):
    fmu = cosim.build_container(example2["json"], example2["dir"] / "container-fmu")
    names = [f"{r}_{v}" for r in example2["robots"] for v in ("x", "y", "e_px", "e_py")]
    out = cosim.run_container(fmu, example2["h"], example2["steps"], names)
    run = {n.replace("_", ".", 1): out[n] for n in names}
    for r in example2["robots"]:
        assert deviation(example2, run, r) == 0.0, r
    assert_bounds_hold(example2, run)


def test_libcosim_is_the_jacobi_master_loop_within_the_delay_tolerance(example2):
    robots = example2["robots"]
    observe = {"world": [f"{r}.{v}" for r in robots for v in ("x", "y", "e_px", "e_py")]}
    lc = cosim.run_libcosim(example2["folder"], example2["h"], example2["steps"], observe)
    ja = master(example2, "jacobi")
    gs = master(example2, "gauss-seidel")
    ctrls, _ = controllers(example2)
    for r in robots:
        # The same exchange on the same FMUs: only libcosim's integer-ns time may differ.
        for v in ("x", "y"):
            assert np.max(np.abs(lc[f"world.{r}.{v}"] - ja[f"{r}.{v}"])) <= 1e-9, (r, v)
    leader_dev = {}
    for r in robots:  # scenario order: a leader comes before its followers
        lead = next((f["leader"] for f in example2["summary"]["followers"] if f["name"] == r), None)
        tol = delay_tolerance(example2, gs, r, ctrls[r][1]) + leader_dev.get(lead, 0.0)
        dev = deviation(example2, lc, r, "world.")
        leader_dev[r] = dev
        print(f"libcosim {r}: max |dp| = {dev:.3e} m against the testbench, tolerance {tol:.3e} m")
        assert dev <= tol, (r, dev, tol)
    assert_bounds_hold(example2, lc, "world.")


def test_fmpy_simulate_ssp_holds_the_bounds_within_the_delay_tolerance(example2):
    fm = cosim.run_fmpy_ssp(example2["ssp"], example2["h"], example2["steps"])
    gs = master(example2, "gauss-seidel")
    ctrls, _ = controllers(example2)
    h = example2["h"]
    leader_dev = {}
    for r in example2["robots"]:
        p = ctrls[r][1]
        # Beyond the delay: simulate_ssp's two-step zero-input start (docs/ssp.md). Over those
        # 2h the command differs by at most 2 a_max and 2 omega_max; with speed v the position
        # moves by at most (2h)^2 a_max + v (2h)^2 omega_max more than in the delayed loop, and
        # the closed loop then contracts that initial offset (bounded by it, no noise term).
        v_max = float(np.max(np.abs(gs[f"{r}.v"])))
        transient = (2 * h) ** 2 * (p["a_max"] + v_max * p["omega_max"])
        lead = next((f["leader"] for f in example2["summary"]["followers"] if f["name"] == r), None)
        tol = delay_tolerance(example2, gs, r, p) + transient + leader_dev.get(lead, 0.0)
        dev = deviation(example2, fm, r, "world.")
        leader_dev[r] = dev
        print(f"simulate_ssp {r}: max |dp| = {dev:.3e} m against the testbench, tolerance {tol:.3e} m")
        assert dev <= tol, (r, dev, tol)
    assert_bounds_hold(example2, fm, "world.")
