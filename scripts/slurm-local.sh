#!/usr/bin/env bash
# scripts/slurm-study.sbatch end to end on this machine: starts a one-node Slurm cluster
# (munged, slurmctld, slurmd) in a fresh folder, submits SPEC as a job array of N shards
# and the dependent merge job exactly as the sbatch script's header says, waits for both,
# compares the merge with the unsharded `mclab run SPEC` (every column but the timings),
# resubmits the array to check that every task skips its complete part, and stops the
# cluster.
#
#   scripts/slurm-local.sh [SPEC] [N]        (default: experiments/convergence.toml, 4)
#
# Run as root (slurmd starts the jobs). Needs Debian's slurm-wlm (22.05; it brings munge):
# `apt-get install slurm-wlm`. The cluster's configuration, munge key and socket, state,
# logs and the study's parts live under WORK (default: a fresh folder under /tmp, removed
# after a success; a given WORK is kept), so the machine's own /etc/slurm and munge are
# untouched. MCLAB names the
# binary (default: target/release/mclab); QUICK=1 (the default here) or FULL=1 choose
# the size, as for the sbatch script.
set -euo pipefail
cd "$(dirname "$0")/.."
repo=$(pwd)
spec=$(realpath "${1:-experiments/convergence.toml}")
n=${2:-4}
mclab=$(realpath "${MCLAB:-target/release/mclab}")
export QUICK=${QUICK-1}
for tool in munged mungekey slurmctld slurmd sbatch squeue scontrol python3; do
    command -v "$tool" >/dev/null || { echo "$0: $tool not found (apt-get install slurm-wlm)" >&2; exit 2; }
done
[ "$(id -u)" = 0 ] || { echo "$0: must run as root (slurmd starts the jobs)" >&2; exit 2; }
work=${WORK:-$(mktemp -d /tmp/mclab-slurm.XXXXXX)}
mkdir -p "$work"/{spool,state,log}
work=$(realpath "$work")
host=$(hostname -s)
cpus=$(nproc)
mem=$(awk '/MemTotal/ { print int($2 / 1024 * 0.9) }' /proc/meminfo)

pids=()
stop() {
    for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
    for p in "${pids[@]}"; do
        for _ in $(seq 50); do kill -0 "$p" 2>/dev/null || break; sleep 0.1; done
    done
}
trap stop EXIT

# munge: its own key, socket and files.
mungekey --create --keyfile="$work/munge.key" --force
chmod 600 "$work/munge.key"
munged --force --socket="$work/munge.socket" --key-file="$work/munge.key" \
    --pid-file="$work/munged.pid" --log-file="$work/log/munged.log" \
    --seed-file="$work/munge.seed"
pids+=("$(cat "$work/munged.pid")")

export SLURM_CONF=$work/slurm.conf
cat >"$SLURM_CONF" <<EOF
ClusterName=mclab-local
SlurmctldHost=$host
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$work/munge.socket
CredType=cred/munge
SlurmctldPort=16817
SlurmdPort=16818
StateSaveLocation=$work/state
SlurmdSpoolDir=$work/spool
SlurmctldPidFile=$work/slurmctld.pid
SlurmdPidFile=$work/slurmd.pid
SlurmctldLogFile=$work/log/slurmctld.log
SlurmdLogFile=$work/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
ReturnToService=2
MpiDefault=none
MinJobAge=600
NodeName=$host CPUs=$cpus RealMemory=$mem State=UNKNOWN
PartitionName=local Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF
slurmctld -D >"$work/log/slurmctld.out" 2>&1 &
pids+=("$!")
slurmd -D >"$work/log/slurmd.out" 2>&1 &
pids+=("$!")
for _ in $(seq 100); do
    sinfo -h -o %T 2>/dev/null | grep -q idle && break
    sleep 0.2
done
sinfo
sinfo -h -o %T | grep -q idle || { echo "$0: the node did not come up (logs: $work/log)" >&2; exit 1; }

# The study, as scripts/slurm-study.sbatch's header submits it (one core per task here).
export SPEC=$spec OUT=$work/study N=$n MCLAB=$mclab
cd "$work"
submit() {
    jid=$(sbatch --parsable --cpus-per-task=1 --array=1-"$N" --export=ALL \
        "$repo/scripts/slurm-study.sbatch")
    mid=$(sbatch --parsable --cpus-per-task=1 --dependency=afterok:"$jid" \
        --export=ALL,MERGE=1 "$repo/scripts/slurm-study.sbatch")
    echo "submitted array job $jid ($N tasks) and merge job $mid" >&2
    for _ in $(seq 3000); do
        [ -z "$(squeue -h -j "$jid,$mid" 2>/dev/null)" ] && break
        sleep 0.2
    done
    state=$(scontrol show job "$mid" | sed -n 's/.*JobState=\([A-Z_]*\).*/\1/p')
    echo "merge job $mid: $state" >&2
    [ "$state" = COMPLETED ] || { cat mclab-study-*.log >&2; exit 1; }
}
submit
size=()
[ "$QUICK" = 1 ] && size=(--quick)
[ "${FULL:-}" = 1 ] && size=(--full)
"$mclab" run "$spec" "${size[@]}" --out "$work/whole" >/dev/null
python3 - "$work/study/results.csv" "$work/whole/results.csv" <<'EOF'
import csv, sys
timing = {"seconds", "ns_per_sample", "efficiency", "efficiency_ci_lo", "efficiency_ci_hi",
          "time_to_1pct", "samples_per_second", "rays_per_second"}
def rows(path):
    with open(path, newline="") as f:
        return [{k: v for k, v in r.items() if k not in timing} for r in csv.DictReader(f)]
a, b = rows(sys.argv[1]), rows(sys.argv[2])
if a != b:
    sys.exit(f"the Slurm study's results.csv differs from the unsharded run's ({len(a)} vs {len(b)} rows)")
print(f"the Slurm study's results.csv equals the unsharded run's: {len(a)} rows, timings aside")
EOF
mkdir -p first-submission
mv mclab-study-*.log first-submission/
submit
skipped=$(grep -l "exists (complete), skipped" mclab-study-*_*.log | wc -l)
echo "resubmitted: $skipped of $N tasks skipped their complete part" >&2
[ "$skipped" = "$N" ] || exit 1
stop
trap - EXIT
if [ -n "${WORK:-}" ]; then
    echo "slurm-local: OK (logs, parts and outputs in $work)"
else
    rm -rf "$work"
    echo "slurm-local: OK"
fi
