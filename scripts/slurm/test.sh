#!/usr/bin/env bash
# `make test-slurm`: docs/sweeps.md's Slurm array, run on a real single-node Slurm cluster.
#
# Installs Debian's slurm-wlm and munge if missing, starts munged, slurmctld and slurmd on
# localhost from a config written into a temporary state folder, submits the docs' array script
# (unchanged but for its sizes), runs the docs' merge step and checks the merged sweep.csv and
# sweep.json equal an unsharded local sweep byte for byte. Then one array task is cancelled while
# it runs: merge must refuse (missing indices); the task is requeued and the merge then matches.
# Every daemon it started is stopped on exit (trap). Exits non-zero on any failure, saying what.
# Needs root (as another user with password-less sudo it runs itself again under sudo) and the
# built target/release/testbench and target/fmu/FormationFollower.fmu (`make test-slurm` builds).
#
# Sizes (environment): SLURM_TEST_SHARDS (4), SLURM_TEST_SEEDS (400), SLURM_TEST_TIMEOUT (seconds
# per wait, 300). SLURM_TEST_KEEP=1 keeps the state folder (config, logs, outputs) on success.
set -euo pipefail
cd "$(dirname "$0")/../.."
REPO=$PWD
SHARDS=${SLURM_TEST_SHARDS:-4}
SEEDS=${SLURM_TEST_SEEDS:-400}
TIMEOUT=${SLURM_TEST_TIMEOUT:-300}
KILLED=2 # the array task cancelled on purpose in the second half
T0=$SECONDS

say() { echo "test-slurm: $*"; }
fail() {
    echo "test-slurm: FAILED: $*" >&2
    exit 1
}

# --- prerequisites ---------------------------------------------------------------------------------
[ -x target/release/testbench ] || fail "no target/release/testbench (run: make build)"
[ -f target/fmu/FormationFollower.fmu ] || fail "no target/fmu/FormationFollower.fmu (run: make fmu)"
[ "$SHARDS" -ge "$KILLED" ] || fail "SLURM_TEST_SHARDS=$SHARDS: need at least $KILLED shards"

# The cluster daemons need root (slurmd starts jobs as their user; munged's key is root's): as
# another user with password-less sudo the script runs itself again under sudo, else it stops.
if [ "$(id -u)" -ne 0 ]; then
    if command -v sudo >/dev/null 2>&1 && sudo -n true 2>/dev/null; then
        say "the cluster daemons need root: running again with sudo"
        exec sudo -n env PATH="$PATH" SLURM_TEST_SHARDS="$SHARDS" SLURM_TEST_SEEDS="$SEEDS" \
            SLURM_TEST_TIMEOUT="$TIMEOUT" SLURM_TEST_KEEP="${SLURM_TEST_KEEP:-0}" "$REPO/scripts/slurm/test.sh"
    fi
    echo "test-slurm: error: the Slurm and munge daemons need root or password-less sudo" >&2
    echo "test-slurm: run it as root (sudo ./scripts/slurm/test.sh after make fmu)." >&2
    exit 1
fi

# Debian packages, installed (as root, see above) the way scripts/setup.sh installs its own.
DEB_PACKAGES=(slurm-wlm munge)
missing=()
for pkg in "${DEB_PACKAGES[@]}"; do
    dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q "install ok installed" || missing+=("$pkg")
done
if [ ${#missing[@]} -gt 0 ]; then
    say "installing Debian packages: ${missing[*]}"
    apt-get update -qq || fail "apt-get update failed"
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${missing[@]}" \
        >/dev/null || fail "apt-get install ${missing[*]} failed"
fi
T_INSTALL=$((SECONDS - T0))

# --- state folder, clean-up trap -------------------------------------------------------------------
STATE=$(mktemp -d -t test-slurm.XXXXXX)
chmod 755 "$STATE"
mkdir -p "$STATE"/{munge,state,spool,log,jobs,results}
chmod 700 "$STATE/munge"
export SLURM_CONF=$STATE/slurm.conf
PIDS=()      # the daemons this script started, stopped in reverse order on exit
JOBS=()      # the Slurm jobs it submitted, cancelled on exit if still there
SAVED=""     # a sweep/example2 found before the test, moved aside and put back on exit
OUT=sweep/example2 # where the docs' array script writes (relative to the repository)
ok=0

cleanup() {
    local rc=$?
    set +e
    if [ ${#JOBS[@]} -gt 0 ] && command -v scancel >/dev/null; then
        scancel "${JOBS[@]}" 2>/dev/null
        for _ in $(seq 50); do
            [ -z "$(squeue -h -j "$(IFS=,; echo "${JOBS[*]}")" 2>/dev/null)" ] && break
            sleep 0.2
        done
    fi
    # The job steps (slurmstepd, under init) end with their jobs: let them go before slurmd.
    for _ in $(seq 50); do pgrep -x slurmstepd >/dev/null || break; sleep 0.2; done
    for ((i = ${#PIDS[@]} - 1; i >= 0; i--)); do
        kill "${PIDS[i]}" 2>/dev/null
    done
    for pid in "${PIDS[@]}"; do
        for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.2; done
        if kill -0 "$pid" 2>/dev/null; then
            echo "test-slurm: daemon $pid did not stop on SIGTERM: SIGKILL" >&2
            kill -9 "$pid" 2>/dev/null
        fi
    done
    pgrep -a -x slurmstepd >&2 && echo "test-slurm: job steps above still run after the cluster stopped" >&2
    # The test's own shard folders go; a sweep/example2 that was there before comes back.
    rm -rf "$REPO/$OUT"
    if [ -n "$SAVED" ]; then
        mv "$SAVED" "$REPO/$OUT" && echo "test-slurm: restored $OUT"
    fi
    rmdir "$REPO/sweep" 2>/dev/null
    if [ "$ok" -eq 1 ] && [ "${SLURM_TEST_KEEP:-0}" != 1 ]; then
        rm -rf "$STATE"
    else
        echo "test-slurm: config, daemon logs, job outputs and results kept in $STATE" >&2
    fi
    exit "$rc"
}
trap cleanup EXIT
trap 'exit 130' INT TERM

# --- munge: a generated key, its own socket ----------------------------------------------------------
dd if=/dev/urandom of="$STATE/munge/munge.key" bs=1024 count=1 status=none
chmod 400 "$STATE/munge/munge.key"
MUNGE_SOCKET=$STATE/munge/munge.socket
munged --foreground --force --key-file="$STATE/munge/munge.key" --socket="$MUNGE_SOCKET" \
    --pid-file="$STATE/munge/munged.pid" --log-file="$STATE/log/munged.log" \
    --seed-file="$STATE/munge/munged.seed" 2>>"$STATE/log/munged.log" &
PIDS+=($!)
for _ in $(seq 50); do [ -S "$MUNGE_SOCKET" ] && break; sleep 0.1; done
munge -n --socket="$MUNGE_SOCKET" | unmunge --socket="$MUNGE_SOCKET" >/dev/null ||
    fail "munged does not answer on $MUNGE_SOCKET (log: $STATE/log/munged.log)"

# --- slurm.conf ------------------------------------------------------------------------------------
# Two free TCP ports (another cluster on this machine keeps its 6817/6818).
port_free() { ! (exec 3<>"/dev/tcp/127.0.0.1/$1") 2>/dev/null; }
CTLD_PORT=""
for p in $(seq 6817 2 6899); do
    if port_free "$p" && port_free $((p + 1)); then CTLD_PORT=$p; break; fi
done
[ -n "$CTLD_PORT" ] || fail "no two free ports in 6817-6900 for slurmctld and slurmd"
# The node as slurmd sees it (CPUs, boards, sockets, cores, threads, memory), named localhost.
NODE=$(slurmd -C | head -1 | sed 's/^NodeName=[^ ]*/NodeName=localhost NodeAddr=127.0.0.1/')
[[ $NODE == *CPUs=* && $NODE == *RealMemory=* ]] || fail "slurmd -C gave no CPUs/RealMemory: $NODE"
cat >"$SLURM_CONF" <<EOF
# Written by scripts/slurm/test.sh: one node on localhost, no cgroups, no accounting database.
ClusterName=testbench
SlurmctldHost=localhost
SlurmctldPort=$CTLD_PORT
SlurmdPort=$((CTLD_PORT + 1))
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$MUNGE_SOCKET
CredType=cred/munge
StateSaveLocation=$STATE/state
SlurmdSpoolDir=$STATE/spool
SlurmctldPidFile=$STATE/slurmctld.pid
SlurmdPidFile=$STATE/slurmd.pid
SlurmctldLogFile=$STATE/log/slurmctld.log
SlurmdLogFile=$STATE/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
# CPUs are the consumable (not memory: a job without --mem would take the whole node).
SelectTypeParameters=CR_CPU
SchedulerType=sched/backfill
MpiDefault=none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/filetxt
JobCompLoc=$STATE/log/jobcomp.txt
# Finished jobs stay visible to scontrol for the whole test (no accounting database for sacct).
MinJobAge=3600
MailProg=/bin/true
ReturnToService=2
$NODE State=UNKNOWN
PartitionName=test Nodes=localhost Default=YES MaxTime=INFINITE State=UP
EOF

slurmctld -D -i -f "$SLURM_CONF" >>"$STATE/log/slurmctld.stderr" 2>&1 &
PIDS+=($!)
slurmd -D -N localhost -f "$SLURM_CONF" >>"$STATE/log/slurmd.stderr" 2>&1 &
PIDS+=($!)

wait_until() { # wait_until WHAT SECONDS COMMAND...: polls COMMAND every 0.5 s
    local what=$1 limit=$2 t=$SECONDS
    shift 2
    until "$@"; do
        for pid in "${PIDS[@]}"; do
            kill -0 "$pid" 2>/dev/null || fail "a daemon (pid $pid) died while waiting for $what (logs: $STATE/log)"
        done
        [ $((SECONDS - t)) -lt "$limit" ] || fail "timeout after ${limit}s waiting for $what (logs: $STATE/log)"
        sleep 0.5
    done
}
node_idle() { [ "$(sinfo -h -N -n localhost -o %T 2>/dev/null)" = idle ]; }
wait_until "sinfo to show the node localhost idle" 60 node_idle
T_CLUSTER=$((SECONDS - T0))
say "cluster up: $(sinfo -h -N -o '%N %T cpus=%c mem=%mMB' | head -1), controller port $CTLD_PORT"

# --- the docs' array script and merge step -----------------------------------------------------------
DOC=docs/sweeps.md
# The ```bash block that starts with #!/bin/bash and names the job example2-sweep.
awk '/^```bash$/ { inb = 1; n = 0; buf = ""; next }
     /^```$/ && inb { if (buf ~ /^#!\/bin\/bash\n#SBATCH --job-name=example2-sweep\n/) { printf "%s", buf; exit } inb = 0; next }
     inb { buf = buf $0 "\n" }' "$DOC" >"$STATE/array.docs.sh"
[ -s "$STATE/array.docs.sh" ] || fail "$DOC: no \`\`\`bash block starting #!/bin/bash / #SBATCH --job-name=example2-sweep"
MERGE_CMD=$(awk '/^```bash$/ { inb = 1; next } /^```$/ { inb = 0; next }
                 inb && /^testbench merge / { print; exit }' "$DOC")
[ -n "$MERGE_CMD" ] || fail "$DOC: no \`\`\`bash block with a line starting \`testbench merge\`"
[[ $MERGE_CMD == "testbench merge $OUT/shard-* --out $OUT/all" ]] ||
    fail "$DOC: the merge step is now \`$MERGE_CMD\`: this test expects it to read $OUT/shard-* and write $OUT/all"

# Only the sizes change: each pattern must be there exactly once.
resize() { # resize PATTERN REPLACEMENT
    [ "$(grep -c -- "$1" "$STATE/array.sh")" -eq 1 ] ||
        fail "$DOC: the array script has not exactly one \`$1\` (sizes to change): $(cat "$STATE/array.docs.sh")"
    sed -i "s|$1|$2|" "$STATE/array.sh"
}
cp "$STATE/array.docs.sh" "$STATE/array.sh"
resize '^#SBATCH --array=[0-9-]*$' "#SBATCH --array=1-$SHARDS"
resize '^#SBATCH --cpus-per-task=[0-9]*$' '#SBATCH --cpus-per-task=1'
resize '^#SBATCH --time=[0-9:]*$' '#SBATCH --time=00:05:00'
resize '--seeds [0-9]*' "--seeds $SEEDS"
say "the docs' array script, sizes changed (diff docs -> submitted):"
diff "$STATE/array.docs.sh" "$STATE/array.sh" | sed 's/^/    /' || true

# The array writes into the repository's sweep/example2: a folder already there is moved aside.
if [ -e "$OUT" ]; then
    SAVED=$REPO/$OUT.before-test-slurm.$$
    mv "$OUT" "$SAVED"
    say "moved the existing $OUT aside to $SAVED (put back on exit)"
fi

export PATH=$REPO/target/release:$PATH

submit_array() { # prints the array's job id
    sbatch --parsable --chdir="$REPO" --output="$STATE/jobs/%x-%A_%a.out" "$STATE/array.sh" |
        cut -d';' -f1
}
array_done() { [ -z "$(squeue -h -j "$1" -o %i 2>/dev/null)" ]; }
task_state() { # task_state JOBID TASK: COMPLETED, CANCELLED, FAILED, ... of one array task
    scontrol -o show job "${1}_$2" 2>/dev/null | grep -o 'JobState=[A-Z_]*' | head -1 | cut -d= -f2
}
check_tasks() { # check_tasks JOBID TASK=STATE...: the states every task must have ended in
    local job=$1 t want have
    shift
    for t in $(seq "$SHARDS"); do
        want=COMPLETED
        for spec in "$@"; do [ "${spec%%=*}" = "$t" ] && want=${spec#*=}; done
        have=$(task_state "$job" "$t")
        [ "$have" = "$want" ] ||
            fail "array task ${job}_$t ended $have, expected $want (output: $STATE/jobs/example2-sweep-${job}_$t.out)"
    done
}
compare() { # compare DIR: its sweep.csv and sweep.json equal the unsharded sweep's, byte for byte
    local f
    for f in sweep.csv sweep.json; do
        cmp "$STATE/results/unsharded/$f" "$1/$f" ||
            fail "$1/$f differs from the unsharded sweep's ($STATE/results/unsharded/$f)"
    done
}

# --- 1. the array, the merge, the unsharded sweep -----------------------------------------------------
T1=$SECONDS
JOB=$(submit_array)
JOBS+=("$JOB")
say "submitted the array as job $JOB ($SHARDS tasks x $((SEEDS / SHARDS)) runs)"
wait_until "array job $JOB to finish" "$TIMEOUT" array_done "$JOB"
check_tasks "$JOB"
T_ARRAY=$((SECONDS - T1))
say "array $JOB done in ${T_ARRAY}s: every task COMPLETED"
for t in $(seq "$SHARDS"); do
    [ -f "$OUT/shard-$t/sweep.csv" ] || fail "array task ${JOB}_$t completed but wrote no $OUT/shard-$t/sweep.csv"
done

say "merge: $MERGE_CMD"
eval "$MERGE_CMD" >"$STATE/log/merge-1.out" 2>&1 || fail "the docs' merge step failed: $(cat "$STATE/log/merge-1.out")"

T2=$SECONDS
testbench sweep models/example2.toml --seeds "$SEEDS" --plant unicycle --out "$STATE/results/unsharded" \
    >"$STATE/log/unsharded.out" 2>&1 || fail "the unsharded sweep failed: $(cat "$STATE/log/unsharded.out")"
T_LOCAL=$((SECONDS - T2))
compare "$OUT/all"
say "merged $OUT/all/sweep.csv and sweep.json == the unsharded sweep's, byte for byte"
cp -r "$OUT/all" "$STATE/results/merged-1"

# --- 2. one task cancelled while it runs, merge refuses, the task requeued ----------------------------
T3=$SECONDS
rm -rf "$OUT"
JOB2=$(submit_array)
JOBS+=("$JOB2")
task_running() { [ "$(squeue -h -j "${JOB2}_$KILLED" -o %T 2>/dev/null)" = RUNNING ]; }
wait_until "array task ${JOB2}_$KILLED to run" "$TIMEOUT" task_running
scancel "${JOB2}_$KILLED"
say "cancelled array task ${JOB2}_$KILLED while it ran"
wait_until "array job $JOB2 to finish" "$TIMEOUT" array_done "$JOB2"
[ "$(task_state "$JOB2" "$KILLED")" != COMPLETED ] ||
    fail "array task ${JOB2}_$KILLED finished before scancel reached it (a larger SLURM_TEST_SEEDS gives it longer)"
check_tasks "$JOB2" "$KILLED=CANCELLED"

if eval "$MERGE_CMD" >"$STATE/log/merge-2.out" 2>&1; then
    fail "merge accepted the shards with task $KILLED cancelled: $(cat "$STATE/log/merge-2.out")"
fi
grep -qi missing "$STATE/log/merge-2.out" ||
    fail "merge refused the shards but named no missing indices: $(cat "$STATE/log/merge-2.out")"
[ ! -e "$OUT/all" ] || fail "the refused merge left $OUT/all behind"
say "merge refused, as it must: $(grep -i -m1 missing "$STATE/log/merge-2.out" | cut -c1-160)"

# The cancelled task re-run in its own array (same SLURM_ARRAY_TASK_ID and _COUNT).
scontrol requeue "${JOB2}_$KILLED" || fail "scontrol requeue ${JOB2}_$KILLED failed"
say "requeued array task ${JOB2}_$KILLED"
task_queued() { [ -n "$(squeue -h -j "${JOB2}_$KILLED" -o %T 2>/dev/null)" ]; }
wait_until "array task ${JOB2}_$KILLED to be queued again" 30 task_queued
# Slurm holds a requeued job for two minutes (BeginTime); nothing is left to clean up here.
scontrol update JobId="${JOB2}_$KILLED" StartTime=now ||
    say "could not lift the requeue's BeginTime hold: the task starts in about two minutes"
wait_until "array job $JOB2 to finish" "$TIMEOUT" array_done "$JOB2"
check_tasks "$JOB2"
eval "$MERGE_CMD" >"$STATE/log/merge-3.out" 2>&1 ||
    fail "merge after the requeue failed: $(cat "$STATE/log/merge-3.out")"
compare "$OUT/all"
say "after the requeue: merge completes, sweep.csv and sweep.json == the unsharded sweep's, byte for byte"
cp -r "$OUT/all" "$STATE/results/merged-2"

T_KILL=$((SECONDS - T3))

# --- report ----------------------------------------------------------------------------------------
ok=1
SWEEP_LINE=$(grep -m1 ' runs, ' "$STATE/log/merge-3.out" || true)
RUNS=$((SEEDS + SEEDS + SEEDS / SHARDS + SEEDS))
cat <<EOF
test-slurm: report
  cluster     one node (localhost), $(sinfo -h -N -o '%c CPUs, %m MB' | head -1), Slurm $(sinfo -V | cut -d' ' -f2)
  shards      $SHARDS array tasks x $((SEEDS / SHARDS)) runs (--seeds $SEEDS), twice; task $KILLED cancelled and requeued
  runs        $RUNS ($SEEDS + $SEEDS + a requeued $((SEEDS / SHARDS)) on Slurm, $SEEDS unsharded local)
  sweep       $SWEEP_LINE
  wall time   $((SECONDS - T0))s in all: install ${T_INSTALL}s, cluster up at ${T_CLUSTER}s, array ${T_ARRAY}s, unsharded local ${T_LOCAL}s, cancel/refuse/requeue ${T_KILL}s
  result      PASS: merged sweep.csv and sweep.json == unsharded, byte for byte (twice); merge refused the missing shard
EOF
