#!/usr/bin/env bash
# The peak memory of a sharded render's merge (docs/distributed.md): renders the shadow
# scene at WIDTHxHEIGHT and SPP in N shards, merges the parts under /usr/bin/time -v and
# prints one line: the parts' total size, the merge's peak resident set and wall time,
# and the largest shard's peak resident set.
#
#   scripts/merge-memory.sh WIDTH HEIGHT SPP N [WORKDIR]
#
# WORKDIR (default: a fresh folder under /tmp) holds the parts and images; it is removed
# at the end unless given. MCLAB names the binary (default: target/release/mclab).
set -euo pipefail
if [ $# -lt 4 ]; then
    echo "usage: $0 WIDTH HEIGHT SPP N [WORKDIR]" >&2
    exit 2
fi
w=$1 h=$2 spp=$3 n=$4
mclab=${MCLAB:-target/release/mclab}
[ -x /usr/bin/time ] || { echo "$0: /usr/bin/time (GNU time) is needed" >&2; exit 2; }
if [ $# -ge 5 ]; then
    work=$5
    mkdir -p "$work"
    keep=1
else
    work=$(mktemp -d /tmp/mclab-merge-memory.XXXXXX)
    keep=0
fi
render=(render experiments/scenes/shadow.toml --integrator mis --spp "$spp" --seed 1
    --set "camera.width=$w" --set "camera.height=$h")
peak() { sed -n 's/.*Maximum resident set size (kbytes): //p' "$1"; }
shard_peak=0
for i in $(seq 1 "$n"); do
    /usr/bin/time -v -o "$work/shard.time" "$mclab" "${render[@]}" --out "$work/img.pfm" \
        --shard "$i/$n" >/dev/null
    k=$(peak "$work/shard.time")
    [ "$k" -gt "$shard_peak" ] && shard_peak=$k
done
parts_mb=$(du -cm "$work"/img.part-*-of-"$n".json | tail -1 | cut -f1)
/usr/bin/time -v -o "$work/merge.time" "$mclab" merge "$work"/img.part-*-of-"$n".json \
    --out "$work/merged.pfm" >/dev/null
merge_kb=$(peak "$work/merge.time")
wall=$(sed -n 's/.*Elapsed (wall clock) time (h:mm:ss or m:ss): //p' "$work/merge.time")
echo "${w}x${h} spp ${spp}, ${n} shards: parts ${parts_mb} MB; merge peak RSS $((merge_kb / 1024)) MB, wall ${wall}; largest shard peak RSS $((shard_peak / 1024)) MB"
[ "$keep" = 1 ] || rm -rf "$work"
