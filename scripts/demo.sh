#!/usr/bin/env bash
# The demo (`make demo`, after `make fmu design`): the paper's Example 1 and Example 2 on the
# rapier plant, each follower driven by its own instance of the packed FMU through the fmi
# crate; then where the reports are and the table of measured against certified values.
set -euo pipefail
cd "$(dirname "$0")/.."

TESTBENCH=target/release/testbench
FMU=target/fmu/FormationFollower.fmu
RUN=${RUN:-run}
SCENARIOS=${SCENARIOS:-"example1 example1_designed example2 example2_theorem2"}

for f in "$TESTBENCH" "$FMU"; do
    [[ -f $f ]] || { echo "demo: $f is missing (run \`make fmu\`)" >&2; exit 1; }
done

echo "Pre-flight verdict: \"certified\" = the gains' guarantee holds for this robot at its stated speeds, else it names the limit that breaks it; after each run a line per follower says if it stayed inside."
for name in $SCENARIOS; do
    echo "== $name"
    # Example 2 also as run.mcap, for Foxglove and Rerun (docs/testbench.md).
    extra=()
    [[ $name == example2 ]] && extra=(--mcap)
    "$TESTBENCH" run "models/$name.toml" --fmu "$FMU" --out "$RUN/$name" "${extra[@]}"
done

# The same closed loop as a standard co-simulation: Example 2's world FMU plus one controller FMU
# per robot in an SSP package (docs/ssp.md), for fmpy, libcosim or any SSP importer.
WORLD_LIB=${WORLD_LIB:-target/fmu/libformation_world.so}
echo "== example2 as an SSP package"
"$TESTBENCH" export-ssp models/example2.toml -o "$RUN/example2.ssp" --fmu "$FMU" --lib "$WORLD_LIB"

PY=.venv/bin/python
[[ -x $PY ]] || PY=python3
"$PY" - "$RUN" $SCENARIOS <<'PYEOF'
import json, pathlib, sys
run, names = pathlib.Path(sys.argv[1]), sys.argv[2:]
def sci(v):
    return "-" if v is None else f"{v:.3e}"
print()
print("Reports:")
for n in names:
    print(f"  {run / n / 'report.html'}")
print()
head = f"{'scenario':<18} {'follower':<10} {'e_p_ss [m]':>11} {'certified [m]':>13} {'kind':>16} {'holds':>6} {'max ||s_l||':>11} {'rho':>5} {'collisions':>10}"
print(head)
print("-" * len(head))
bad = 0
for n in names:
    s = json.loads((run / n / "summary.json").read_text())
    for f in s["followers"]:
        holds = f["holds"]
        bad += holds is not True
        print(f"{n:<18} {f['name']:<10} {sci(f['e_p_ss']):>11} {sci(f['bound']):>13} "
              f"{f['certify']['kind']:>16} {str(holds):>6} {s['leader']['max_accel']:>11.5f} "
              f"{s['leader']['rho']:>5} {len(s['collisions']):>10}")
print()
print("e_p_ss: max ||e_p|| over each follower's steady-state window (summary.json);")
print("certified: the designer's certify result for the same gains (Theorem 1 r or Theorem 2 e_p_bar).")
print()
print(f"Example 2 as an SSP package: {run / 'example2.ssp'}; run it in fmpy (or --importer libcosim,")
print("--importer master-loop for the testbench's exchange, bit for bit):")
print(f"  .venv/bin/python scripts/run_ssp.py {run / 'example2.ssp'} --importer fmpy")
if (run / "example2" / "run.mcap").is_file():
    print()
    print(f"Example 2 for Foxglove or Rerun: {run / 'example2' / 'run.mcap'} (docs/testbench.md#mcap-for-foxglove-and-rerun)")
sys.exit(1 if bad else 0)
PYEOF
