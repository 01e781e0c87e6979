#!/usr/bin/env bash
# A Slurm job array running an experiment spec as N shards; a dependent job merges them.
#
# Submit (N = 64 shards, at most 16 at once), then the merge once every shard succeeded:
#
#   export SPEC=experiments/convergence.toml OUT=/shared/studies/convergence N=64
#   jid=$(sbatch --parsable --array=1-$N%16 --export=ALL scripts/slurm-study.sbatch)
#   sbatch --dependency=afterok:$jid --export=ALL,MERGE=1 scripts/slurm-study.sbatch
#
# Each array task runs `mclab run $SPEC --shard $SLURM_ARRAY_TASK_ID/$N` and writes
# $OUT.parts/part-I-of-N.json (atomically); the merge job writes $OUT/ exactly as the
# unsharded `mclab run $SPEC --out $OUT` would (docs/distributed.md). $OUT must be on a
# filesystem every node mounts.
#
# Resume: resubmit the same array; a task whose part exists, complete, returns at once
# ("exists (complete), skipped"), so only the shards that failed or were preempted run
# again (a part left incomplete is computed again). To resubmit only those:
# --array=$(missing indices, comma-separated).
#
# Environment: MCLAB (default: mclab on PATH), QUICK=1 or FULL=1 for --quick / --full
# (the same for every task). scripts/slurm-local.sh runs this on a one-node cluster.
#
#SBATCH --job-name=mclab-study
#SBATCH --cpus-per-task=4
#SBATCH --time=01:00:00
#SBATCH --output=mclab-study-%A_%a.log
set -euo pipefail
: "${SPEC:?set SPEC}" "${OUT:?set OUT}" "${N:?set N}"
mclab=${MCLAB:-mclab}
size=()
[ "${QUICK:-}" = 1 ] && size=(--quick)
[ "${FULL:-}" = 1 ] && size=(--full)
export RAYON_NUM_THREADS=${SLURM_CPUS_PER_TASK:-1}
if [ "${MERGE:-0}" = 1 ]; then
    parts=()
    for i in $(seq "$N"); do parts+=("$OUT.parts/part-$i-of-$N.json"); done
    exec "$mclab" merge "${parts[@]}" --out "$OUT"
fi
mkdir -p "$OUT.parts"
exec "$mclab" run "$SPEC" "${size[@]}" --shard "${SLURM_ARRAY_TASK_ID}/${N}" --out "$OUT.parts"
