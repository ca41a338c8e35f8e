#!/usr/bin/env python3
"""The README's measured tables, regenerated from fresh runs so that its figures cannot drift.

Each table sits in README.md between `<!-- table:NAME -->` and `<!-- /table:NAME -->`. This script
re-runs what the table reports (the designer, `testbench run`, `worst`, `sweep-gains`, `platoon`)
into a temporary folder and formats the figures the same way every time.

usage: scripts/readme_tables.py [--check | --write] [--bin DIR] [--fmu FILE] [TABLE ...]

  --check   compare README.md with the fresh tables; exit 1 and print a diff where they differ
  --write   put the fresh tables into README.md
  (neither) print the fresh tables
TABLE: measured, crossing, sweep, designer-paper, worst, gains-sweep, platoon, platoon-designed
(default: all of them).

The benchmark tables (bench-sim, designer-bench, fmu-bench, sweep-throughput) are timings of a
shared machine, not deterministic figures: `make bench` measures them and they are quoted as run.
"""
import argparse
import csv
import difflib
import json
import pathlib
import re
import subprocess
import sys
import tempfile

ROOT = pathlib.Path(__file__).resolve().parent.parent
MODELS = ROOT / "models"

# The paper's gains of Example 1 (K1, Theorem 1) and Example 2 (K2, Theorem 2), per axis (kp, kv).
K1 = (-19.7203, -47.1743)
K2 = (-8.6539, -6.1034)


def sci(v, digits):
    """`v` in scientific notation with `digits` decimals and no exponent padding: 6.328e-5."""
    if v is None:
        return "-"
    mantissa, exp = f"{v:.{digits}e}".split("e")
    return f"{mantissa}e{int(exp)}"


def gains_matrix(kp, kv):
    return [[kp, 0.0, kv, 0.0], [0.0, kp, 0.0, kv]]


class Tools:
    """The project's binaries, run into one temporary folder."""

    def __init__(self, bindir, fmu, work):
        self.designer = str(bindir / "designer")
        self.testbench = str(bindir / "testbench")
        self.fmu = str(fmu)
        self.work = work

    def run(self, *args):
        done = subprocess.run(args, cwd=ROOT, capture_output=True, text=True)
        if done.returncode != 0:
            sys.exit(f"readme_tables: `{' '.join(args)}` failed ({done.returncode}):\n{done.stderr}")
        return done.stdout

    def design(self, spec, *extra):
        return json.loads(self.run(self.designer, "design", str(spec), *extra))

    def certify(self, spec, kp, kv):
        gains = self.write(f"gains_{kp}_{kv}.json", json.dumps({"K": gains_matrix(kp, kv)}))
        return json.loads(self.run(self.designer, "certify", str(spec), "--gains", str(gains)))

    def sampled(self, scenario, i):
        """The designer's sampled-loop certificate (`designer worst-case`) of a scenario's first
        follower: its gains and `[certify]` spec, over the box its noise draws from."""
        scenario = pathlib.Path(scenario)
        text = scenario.read_text()
        robot = _toml(scenario)["robots"][1]
        gains = robot.get("gains")
        k = robot["K"] if gains is None else json.loads((scenario.parent / gains).read_text())["K"]
        # The scenario's [certify] table has the keys of a design spec (docs/testbench.md).
        certify = re.search(r"^\[certify\]\n(.*?)(?=^\[)", text, flags=re.M | re.S).group(1)
        spec = self.write(f"sampled{i}.design.toml", certify)
        kfile = self.write(f"sampled{i}.gains.json", json.dumps({"K": k}))
        noise = robot["noise"]
        box = f"{noise['pos']['lo']},{noise['pos']['hi']},{noise['vel']['lo']},{noise['vel']['hi']}"
        out = json.loads(self.run(self.designer, "worst-case", str(spec), "--gains", str(kfile),
                                  "--box", box))
        return out["sampled"]

    def write(self, name, text):
        path = self.work / name
        path.write_text(text)
        return path

    def testbench_json(self, command, scenario, out_name, result_file, *extra):
        out = self.work / out_name
        self.run(self.testbench, command, str(scenario), "--fmu", self.fmu, "--out", str(out), *extra)
        return json.loads((out / result_file).read_text())


# --- measured: the demo's four runs ------------------------------------------------------------

MEASURED = [
    # scenario, label, what the paper reports
    ("example1", "example1 (K1)",
     "r = 4e-3, error 1.5e-3 (the transient; [why](docs/paper.md#what-the-simulations-say))"),
    ("example1_designed", "example1_designed", "-"),
    ("example2", "example2 (K2)", "bound 8.1e-3 (per-component Delta), error 3e-3"),
    ("example2_theorem2", "example2_theorem2", "-"),
]
BOUND_NAME = {"theorem1-r": "r", "theorem2-e_p_bar": "e_p_bar"}


def one_or_all(values):
    return values[0] if len(set(values)) == 1 else " / ".join(values)


def envelope_cell(f):
    """A follower's pre-flight verdict (its binding limits) and its envelope over the run
    (summary.json's `actuators` and `envelope`): `certified; held`, or `not certified
    (tau_max); left at t = 7.30 s (speed)`."""
    a, e = f["actuators"], f["envelope"]
    verdict = "certified" if a["certified"] else f"not certified ({', '.join(a['bindings'])})"
    if e["held"]:
        return f"{verdict}; held"
    first = e["reasons"][0].split(" at t = ")[0]
    return f"{verdict}; left at t = {e['left_at']:.2f} s ({first})"


def table_measured(t):
    rows = ["| scenario | follower | steady \\|\\|e_p\\|\\| [m] | certified bound, continuous time [m] | "
            "sampled-loop bound [m] | leader's largest \\|\\|s\\|\\| [m/s^2] (rho) | collisions | "
            "pre-flight; envelope over the run | paper |",
            "|---|---|---:|---:|---:|---:|---:|---|---|"]
    for name, label, paper in MEASURED:
        s = t.testbench_json("run", MODELS / f"{name}.toml", f"run_{name}", "summary.json", "--no-plots")
        fs = s["followers"]
        bounds = [f"{BOUND_NAME[f['certify']['kind']]} = {sci(f['bound'], 3)}" for f in fs]
        # The designer's e_p_sampled at the scenario's control period (summary.json's
        # sampled_bound): the loop the FMU closes, between the samples included.
        sampled = [f"e_p_sampled = {sci(f['sampled_bound'], 3)}" for f in fs]
        envelope = [envelope_cell(f) for f in fs]
        rows.append(f"| {label} | {' / '.join(f['name'] for f in fs)} | "
                    f"{' / '.join(sci(f['e_p_ss'], 3) for f in fs)} | {one_or_all(bounds)} | "
                    f"{one_or_all(sampled)} | "
                    f"{s['leader']['max_accel']:.4f} ({s['leader']['rho']:g}) | {len(s['collisions'])} | "
                    f"{one_or_all(envelope)} | {paper} |")
    return rows


def table_crossing(t):
    s = t.testbench_json("run", MODELS / "crossing.toml", "run_crossing", "summary.json", "--no-plots")
    rows = ["| contact | time [s] | pair | impulse [N s] |", "|---:|---:|---|---:|"]
    for i, c in enumerate(s["collisions"], 1):
        rows.append(f"| {i} | {c['time']:.3f} | {' / '.join(c['pair'])} | {sci(c['impulse'], 3)} |")
    lead = s["leader"]
    rows.append(f"| | | leader's largest \\|\\|s\\|\\| {lead['max_accel']:.3f} m/s^2 (rho {lead['rho']:g}) | |")
    for f in s["followers"]:
        rows.append(f"| | | {f['name']}: steady \\|\\|e_p\\|\\| {sci(f['e_p_ss'], 3)} m from "
                    f"t = {f['steady_window']['from']:g} s, bound {sci(f['bound'], 3)} m, holds {f['holds']} | |")
    return rows


# --- sweep: 200 seeds of Example 2 ------------------------------------------------------------

def table_sweep(t):
    d = t.testbench_json("sweep", MODELS / "example2.toml", "sweep", "sweep.json",
                         "--seeds", "200", "--plant", "unicycle")
    rows = ["| follower | runs held | e_p_ss: min / median / max [m] | bound [m] | e_p_ss / bound: min / "
            "median / p99 / max |", "|---|---:|---|---:|---|"]
    for f in d["followers"]:
        e, r = f["e_p_ss"], f["ratio"]
        rows.append(f"| {f['name']} | {f['held']}/{d['runs']} | {sci(e['min'], 3)} / {sci(e['p50'], 3)} / "
                    f"{sci(e['max'], 3)} | {sci(f['bound_max'], 3)} | {r['min']:.4f} / {r['p50']:.4f} / "
                    f"{r['p99']:.4f} / {r['max']:.4f} |")
    rows.append(f"| all | {d['held']}/{d['runs']} | | | worst: seed {d['worst_seed']} "
                f"({d['worst_follower']}), ratio {d['max_ratio']:.4f} |")
    return rows


# --- designer-paper: the paper's numbers against the designer's ----------------------------------

def table_designer_paper(t):
    ex1, ex2 = MODELS / "example1.design.toml", MODELS / "example2.design.toml"
    th2 = t.design(ex2)
    spec2 = _toml(ex2)
    eps0, cap = spec2["eps0"], spec2.get("eps0_cap", spec2["eps0"])
    kp, kv = th2["K"][0][0], th2["K"][0][2]
    sweep = json.loads(t.run(t.designer, "sweep-b", str(ex2)))
    cert_k2 = t.certify(ex2, *K2)
    cert_k1 = t.certify(ex1, *K1)
    th1 = t.design(ex1)
    s_max = _toml(ex1)["theorem1"]["s_max"]
    k1p, k1v = th1["K"][0][0], th1["K"][0][2]
    b = th2["bounds"]["b"]
    return [
        "| quantity | paper | this designer | note |",
        "|---|---|---|---|",
        f"| Theorem 2, Example 2, b = {b:g}: K per axis | ({K2[0]}, {K2[1]}) | ({kp:.4f}, {kv:.4f}) | "
        "kv = -b is forced by (29) ([why](docs/paper.md#why-kv-is-minus-b)); independent of eps0 |",
        f"| delta eps0_cap, gamma1 eps0_cap | | {th2['delta'] * cap:.3f}, {th2['gamma1'] * cap:.4f} | "
        f"times eps0_cap, the velocity cap of (28b): `models/example2.design.toml` has eps0_cap = {cap:g} "
        f"and eps0 = {eps0:g}, so its delta = {th2['delta']:.1f}, gamma1 = {th2['gamma1']:.1f}, i.e. "
        f"delta eps0 = {th2['delta'] * eps0:.4f}, gamma1 eps0 = {th2['gamma1'] * eps0:.4f} "
        "([why](docs/paper.md#one-eps0-two-roles)) |",
        f"| e_p_bar of (38), b = {b:g} (norm2) | 8.1e-3 | {sci(th2['bounds']['e_p_bar'], 4)} | the paper's "
        "figure needs the invalid per-component reading "
        "([why](docs/paper.md#the-delta-convention-norm2-or-per-component)) |",
        f"| best e_p_bar over b | | {sci(sweep['e_p_bar_min'], 4)} at b = {sweep['b_min']:.1f} | "
        "`designer sweep-b models/example2.design.toml` |",
        f"| certify K2, b = {b:g} (norm2) | 8.1e-3 | {sci(cert_k2['bounds']['e_p_bar'], 3)} | |",
        f"| certify K1 (Theorem 1) | r = 4e-3 | r = {sci(cert_k1['bounds']['r'], 5)} | just above the "
        "Gramian infimum r* (the strict margin); 4e-3 = 5.647e-3 / sqrt 2 "
        "([why](docs/paper.md#the-radius-of-example-1)) |",
        f"| Theorem 1, R >= I, s_max = {s_max:g} | K1 = ({K1[0]}, {K1[1]}) | K = ({k1p:.3f}, {k1v:.3f}), "
        f"delta = {th1['delta']:.3f}, r = {sci(th1['bounds']['r'], 3)} | flat optimum "
        "([why](docs/paper.md#the-normalisation-the-designer-uses)) |",
    ]


def _toml(path):
    import tomllib
    return tomllib.loads(path.read_text())


# --- worst: the exact worst case against the certified bound -------------------------------------

def min_bound_scenario(t, s_max=63.0):
    """Example 2 with the min-bound design's gains (spec: example2.design.toml, method min-bound)."""
    spec = (MODELS / "example2.design.toml").read_text()
    spec = re.sub(r'^method = "theorem2"', 'method = "min-bound"', spec, flags=re.M)
    spec += f"\n[min_bound]\ns_max = {s_max}\n"
    spec_path = t.write("min_bound.design.toml", spec)
    result = t.design(spec_path)
    t.write("min_bound.gains.json", json.dumps(result))
    scenario = (MODELS / "example2.toml").read_text()
    scenario = re.sub(r"^K = .*$", 'gains = "min_bound.gains.json"', scenario, flags=re.M)
    return t.write("example2_min_bound.toml", scenario), result["K"]


def table_worst(t):
    rows = ["| gains | worst, noise in the scenario's box | simulated, unicycle | simulated, rapier | "
            "leader, rho sum\\|g\\| | total | worst over the certificate's Deltas | certified bound | "
            "tightness total / bound | sampled-loop bound | total / sampled |",
            "|---|---|---|---|---|---|---|---|---|---|---|"]
    mb_scenario, mb_k = min_bound_scenario(t)
    def per_axis(k):
        return f"({k[0][0]:g}, {k[0][2]:g})"

    def scenario_k(name):  # the first follower's K (every robot of these scenarios has the same)
        return per_axis(_toml(MODELS / name)["robots"][1]["K"])

    cases = [
        (f"paper K2 {scenario_k('example2.toml')}", MODELS / "example2.toml"),
        (f"Theorem 2, b = 20 {scenario_k('example2_theorem2.toml')}", MODELS / "example2_theorem2.toml"),
        (f"min-bound, s_max = 63 ({mb_k[0][0]:.4f}, {mb_k[0][2]:.4f})", mb_scenario),
    ]
    for i, (label, scenario) in enumerate(cases):
        sampled = t.sampled(scenario, i)
        uni = t.testbench_json("worst", scenario, f"worst{i}_u", "worst.json", "--plant", "unicycle")
        rap = t.testbench_json("worst", scenario, f"worst{i}_r", "worst.json", "--plant", "rapier")
        f, fr = uni["followers"][0], rap["followers"][0]
        ratio = f"{f['ratio_total']:.3f}"
        if abs(f["ratio_certificate_total"] - f["ratio_total"]) >= 5e-4:
            ratio += f" ({f['ratio_certificate_total']:.3f} over the Deltas)"
        rows.append(f"| {label} | {sci(f['noise_only'], 4)} | {sci(f['simulated'], 4)} | "
                    f"{sci(fr['simulated'], 4)} | {sci(f['leader_only'], 4)} | {sci(f['total'], 4)} | "
                    f"{sci(f['certificate_noise_only'], 4)} | {sci(f['bound'], 4)} | {ratio} | "
                    f"{sci(sampled['e_p_sampled'], 4)} | {f['total'] / sampled['e_p_sampled']:.4f} |")
    return rows


# --- gains-sweep: Theorem 2 over b, 20 seeds per point --------------------------------------------

def table_gains_sweep(t):
    d = t.testbench_json("sweep-gains", MODELS / "example2.toml", "gains_sweep", "gains_sweep.json",
                         "--grid", "b=3:20:6", "--design", str(MODELS / "example2.design.toml"),
                         "--seeds", "20", "--plant", "unicycle")
    rows = ["| b | kp | kv | design e_p_bar (38) | certified for that K | worst e_p_ss | ratio | held |",
            "|---|---|---|---|---|---|---|---|"]
    for p in d["points"]:
        rows.append(f"| {p['value']:.1f} | {p['K'][0][0]:.4f} | {p['K'][0][2]:.4f} | "
                    f"{sci(p['design_bound'], 4)} | {sci(p['bound'], 4)} | {sci(p['worst_e_p_ss'], 4)} | "
                    f"{p['ratio']:.3f} | {p['held']}/{p['runs']} |")
    return rows


# --- platoon: the error along the chain ----------------------------------------------------------

def growth(study, column):
    fit = next((g["fit"] for g in study["growth"] if g["column"] == column), None)
    if not fit:
        return "-"
    return f"x{fit['ratio_per_step']:.3f} (R^2 {fit['r2_log']:.2f})"


def table_platoon(t):
    scenario = MODELS / "platoon.toml"
    runs = [
        ("unicycle", t.testbench_json("platoon", scenario, "pl_u", "platoon_study.json",
                                      "--seeds", "10", "--plant", "unicycle")),
        ("unicycle, zero-mean (+-8e-5 / +-1e-4)",
         t.testbench_json("platoon", scenario, "pl_z", "platoon_study.json", "--seeds", "10",
                          "--plant", "unicycle", "--noise-pos=-8e-5:8e-5", "--noise-vel=-1e-4:1e-4")),
        ("rapier", t.testbench_json("platoon", scenario, "pl_r", "platoon_study.json",
                                    "--seeds", "10", "--plant", "rapier")),
    ]
    names = [r["name"] for r in runs[0][1]["rows"]]
    rows = [f"| plant | e_p [m] | {' | '.join(names)} | growth per robot |",
            "|---|---|" + "---:|" * len(names) + "---|"]
    what = [("noise-free e_p_ss", "e_p_ss_free"), ("noisy e_p_ss, max over seeds", "e_p_ss_noisy_max"),
            ("noisy, settled max", "e_p_settled_noisy_max")]
    for plant, study in runs:
        for label, column in what:
            if plant.startswith("unicycle, zero") and column == "e_p_ss_free":
                continue  # the same noise-free runs as the row above
            cells = [sci(r[column], 2) for r in study["rows"]]
            rows.append(f"| {plant} | {label} | {' | '.join(cells)} | {growth(study, column)} |")
    return rows


# --- platoon-designed: the chain designed link by link (design-chain), 20 seeds on rapier ---------

def table_platoon_designed(t):
    chain = json.loads(t.run(t.designer, "design-chain", str(MODELS / "platoon_designed.design.toml"),
                             "--robots", "10"))
    links = {f"r{l['robot']}": l for l in chain["links"]}
    t.testbench_json("sweep", MODELS / "platoon_designed.toml", "pd", "sweep.json",
                     "--seeds", "20", "--plant", "rapier")
    with open(t.work / "pd" / "sweep.csv", newline="") as f:
        records = list(csv.DictReader(f))
    rows = ["| link | rho [m/s^2] | tau_max [N m] | certified (continuous) | sampled-loop bound | "
            "max e_p_ss, 20 seeds | max / sampled | held | saturated, max over seeds |",
            "|---|---:|---:|---:|---:|---:|---:|---|---:|"]
    for name, link in links.items():
        mine = [r for r in records if r["follower"] == name]
        worst = max(float(r["e_p_ss"]) for r in mine)
        held = sum(r["holds"] == "true" for r in mine)
        clipped = max(float(r["saturated_fraction"]) for r in mine)
        rows.append(f"| {name} | {link['rho']:.4g} | {link['tau_max']:.4g} | "
                    f"{sci(float(mine[0]['bound']), 3)} | {sci(link['e_p_sampled'], 3)} | "
                    f"{sci(worst, 3)} | {worst / link['e_p_sampled']:.3f} | {held}/{len(mine)} | "
                    f"{100 * clipped:.1f} % |")
    return rows


TABLES = {
    "measured": table_measured,
    "crossing": table_crossing,
    "sweep": table_sweep,
    "designer-paper": table_designer_paper,
    "worst": table_worst,
    "gains-sweep": table_gains_sweep,
    "platoon": table_platoon,
    "platoon-designed": table_platoon_designed,
}


def block(text, name):
    m = re.search(rf"<!-- table:{name} -->\n(.*?)<!-- /table:{name} -->", text, re.S)
    if not m:
        sys.exit(f"readme_tables: README.md has no `<!-- table:{name} -->` ... `<!-- /table:{name} -->`")
    return m


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    mode = ap.add_mutually_exclusive_group()
    mode.add_argument("--check", action="store_true", help="compare README.md with fresh tables")
    mode.add_argument("--write", action="store_true", help="write the fresh tables into README.md")
    ap.add_argument("--bin", type=pathlib.Path, default=ROOT / "target" / "release")
    ap.add_argument("--fmu", type=pathlib.Path, default=ROOT / "target" / "fmu" / "FormationFollower.fmu")
    ap.add_argument("--readme", type=pathlib.Path, default=ROOT / "README.md")
    ap.add_argument("tables", nargs="*", metavar="TABLE", help=", ".join(TABLES))
    args = ap.parse_args()
    names = args.tables or list(TABLES)
    unknown = [n for n in names if n not in TABLES]
    if unknown:
        ap.error(f"unknown table(s) {', '.join(unknown)}; known: {', '.join(TABLES)}")
    for f in (args.bin / "designer", args.bin / "testbench", args.fmu):
        if not f.is_file():
            sys.exit(f"readme_tables: {f} is missing (run `make fmu`)")
    readme = args.readme.read_text()
    fresh = {}
    with tempfile.TemporaryDirectory() as work:
        tools = Tools(args.bin, args.fmu, pathlib.Path(work))
        for name in names:
            fresh[name] = "\n".join(TABLES[name](tools)) + "\n"
    if args.check:
        stale = 0
        for name in names:
            have = block(readme, name).group(1)
            if have != fresh[name]:
                stale += 1
                print(f"README.md table `{name}` differs from a fresh run:")
                sys.stdout.writelines(difflib.unified_diff(
                    have.splitlines(True), fresh[name].splitlines(True), "README.md", "fresh run"))
        if stale:
            print(f"{stale} stale table(s): run `scripts/readme_tables.py --write` and commit README.md")
        sys.exit(1 if stale else 0)
    if args.write:
        for name in names:
            m = block(readme, name)
            readme = readme[:m.start(1)] + fresh[name] + readme[m.end(1):]
        args.readme.write_text(readme)
        print(f"wrote {len(names)} table(s) into {args.readme}")
        return
    for name in names:
        print(f"<!-- table:{name} -->\n{fresh[name]}<!-- /table:{name} -->\n")


if __name__ == "__main__":
    main()
