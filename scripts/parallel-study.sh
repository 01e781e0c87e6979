#!/usr/bin/env bash
# Run an experiment spec as N shards with GNU parallel, then merge the parts.
#
#   scripts/parallel-study.sh SPEC.toml N OUT [GNU parallel options...]
#
# Shard i of N writes OUT.parts/part-i-of-N.json (mclab run SPEC --shard i/N); when all N
# exist, `mclab merge` writes OUT/ (results.csv and figures), exactly what
# `mclab run SPEC --out OUT` writes (timing columns aside; docs/distributed.md).
#
# Resume: parts are written atomically, and a part ends with its end line, so shards whose
# part exists and ends with it are not started again (mclab checks the rest, and computes
# again a part left empty or cut short); rerun the same command after an interruption.
#
# One machine:  scripts/parallel-study.sh experiments/convergence.toml 8 out/convergence -j 2
# Many hosts (OUT.parts on a filesystem every host mounts at the same path, mclab on PATH
# or MCLAB set to a path valid on every host):
#               scripts/parallel-study.sh SPEC 64 /shared/study -S 4/host1,4/host2
#               scripts/parallel-study.sh SPEC 64 /shared/study --sshloginfile hosts.txt
# Without a shared filesystem, let parallel copy the spec there and the parts back:
#               ... --sshloginfile hosts.txt --basefile SPEC --return OUT.parts/part-{}-of-N.json
#   (give SPEC and OUT as relative paths, run from the folder that holds them, and make
#   sure OUT.parts exists on the remote side, e.g. --workdir ... ; see docs/distributed.md).
#
# Environment: MCLAB (default: mclab on PATH), QUICK=1 or FULL=1 for --quick / --full.
set -euo pipefail
if [ $# -lt 3 ]; then
    echo "usage: $0 SPEC.toml N OUT [GNU parallel options...]" >&2
    exit 2
fi
spec=$1 n=$2 out=$3
shift 3
mclab=${MCLAB:-mclab}
parts="$out.parts"
size=()
[ "${QUICK:-}" = 1 ] && size=(--quick)
[ "${FULL:-}" = 1 ] && size=(--full)
command -v parallel >/dev/null || { echo "$0: GNU parallel is not installed" >&2; exit 2; }
case $n in '' | *[!0-9]* | 0) echo "$0: N must be an integer >= 1, got '$n'" >&2; exit 2 ;; esac
mkdir -p "$parts"
# Whether the part at $1 ends with its end line (docs/distributed.md).
complete() { [ -f "$1" ] && tail -c 256 "$1" | tail -n 1 | grep -q '^{"end":"mclab-part"'; }
todo=()
for i in $(seq "$n"); do
    complete "$parts/part-$i-of-$n.json" || todo+=("$i")
done
echo "$spec: ${#todo[@]} of $n shards to run, $((n - ${#todo[@]})) already complete" >&2
if [ ${#todo[@]} -gt 0 ]; then
    parallel --halt now,fail=1 "$@" \
        "$mclab" run "$spec" "${size[@]}" --shard {}/"$n" --out "$parts" ::: "${todo[@]}"
fi
parts_list=()
for i in $(seq "$n"); do parts_list+=("$parts/part-$i-of-$n.json"); done
"$mclab" merge "${parts_list[@]}" --out "$out"
