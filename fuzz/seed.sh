#!/usr/bin/env bash
# Seeds fuzz/corpus/<target>/ (ignored by git) with valid inputs: the shipped scenes and
# specs, every warp with typical parameters, and example command lines. libFuzzer mutates
# from these; without them it must first discover TOML and the argument grammar.
set -euo pipefail
cd "$(dirname "$0")"
root=..
mkdir -p corpus/params corpus/cli corpus/scene corpus/spec
for f in "$root"/experiments/scenes/*.toml; do cp "$f" corpus/scene/; done
printf '%s\0light.radius=0.05\0camera.width=16' "$(cat "$root/experiments/scenes/shadow.toml")" \
    > corpus/scene/shadow-with-sets
for f in "$root"/experiments/*.toml; do cp "$f" corpus/spec/; done
# params: first byte = warp index in the catalog, then key=value lines.
params=(
    "radius=0.5" "radius=2" "center=0,0,1\nnormal=0,1,1\nradius=0.3" "" "center=1,2,3\nradius=0.1"
    "" "" "" "exponent=20\naxis=1,0,1" "cos_theta_max=-0.5"
    "vertices=0,0,0;1,0,0;0,1,0" "center=0,0,1\nedge_u=1,0,0\nedge_v=0,2,0"
    "center=0,0,3\nradius=1" "vertices=-1,-1,1;1,-1,1;0,1,1" "center=0,0,1\nedge_u=2,0,0\nedge_v=0,1,0"
    "a=0\nb=1" "radius=3" "rate=2\nx_max=1" "values=1,0,3\nmin=-1\nmax=2"
    "values=1,2,3,4,5,6\nnu=3\nnv=2" "weights=1,0,2"
)
for i in "${!params[@]}"; do
    { printf "\\x$(printf %02x "$i")"; printf "${params[$i]}"; } > "corpus/params/warp-$i"
done
printf 'sample\0uniform-cone\0-n\00010\0--seed\0001\0--param\0cos_theta_max=0.5' > corpus/cli/sample
printf 'warp-test\0--all\0--samples\0001000\0--json' > corpus/cli/warp-test
printf 'render\0experiments/scenes/shadow.toml\0--integrator\0mis\0--spp\0004\0--set\0light.radius=0.1\0--out\0x.pfm\0--region\0000,0,8,8' \
    > corpus/cli/render
printf 'run\0experiments/convergence.toml\0--out\0dir\0--quick\0--json' > corpus/cli/run
printf 'list\0--json' > corpus/cli/list
# harness: a domain byte, then a sample dump (its lines double as a child's answer).
mkdir -p corpus/harness
printf '\x03x,y,pdf\n0.1,0.2,0.3183\n-0.5,0.5,0.3183\n' > corpus/harness/disk-dump
printf '\x01x,y,z,pdf\n0,0,1,0.3183\n0.6,0,0.8,0.2546\n' > corpus/harness/hemisphere-dump
printf '\x08k,pdf\n0,0.25\n3,0.25\n' > corpus/harness/discrete-dump
printf '\x1b0.1 0.2 0.9 0.28\n0.3 nan 0.1 inf\n' > corpus/harness/answer-4-fields
echo "seeded: $(ls corpus/params | wc -l) params, $(ls corpus/cli | wc -l) cli, $(ls corpus/scene | wc -l) scene, $(ls corpus/spec | wc -l) spec, $(ls corpus/harness | wc -l) harness"
